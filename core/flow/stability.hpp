// Linear stability of a steady flow: the least-stable eigenvalues of the flow
// linearised about it, by Arnoldi iterations (Spectra's implicitly restarted
// Arnoldi) on the linearised time march.
//
// The time-stepper form: the operator is the march over a horizon T,
//   A v = [Phi_T(q0 + eps v) - Phi_T(q0)] / eps,
// the Jacobian-vector product of the map q(0) -> q(T) (BDF2 in physical time with
// the solver's subiterations, from q0 with no history).  Its eigenvalues are
// mu = exp(lambda T) for the eigenvalues lambda of the linearised flow, so the
// largest |mu| are the least-stable lambda (Arnoldi on the residual's Jacobian
// itself would find the acoustic modes of largest |lambda| first).  A real
// eigenvalue crosses zero where mu crosses 1 whatever dt and the subiterations:
// a vector with J v = 0 is fixed by every linearised subiteration, so the
// bifurcation point does not depend on the march's own accuracy; the growth rates
// away from it carry the march's error (dt, subiterations).  Frequencies are
// determined up to aliasing at pi / T.
//
// The symmetry: the conical and 3-D grids are mirror-symmetric in y (cell i <->
// (ni/2 - 1 - i) mod ni); the mirror of a state flips its y momentum.  About a
// symmetric steady flow the antisymmetric and symmetric perturbations are
// invariant subspaces, and the search can be held to one of them.
#pragma once

#include <complex>
#include <functional>
#include <vector>

#include "core/flow/solver.hpp"

namespace wr {

/// The leading eigenpairs (largest |mu|) of a real linear operator of size n given
/// by its action y = A x.  Spectra's GenEigsSolver; `start` (size n, optional) is
/// the first Krylov vector.
struct ArnoldiOptions {
  int eigenvalues = 4;  // wanted
  int krylov = 20;      // Krylov subspace size (> eigenvalues + 1)
  int max_restarts = 50;
  double tolerance = 1e-8;  // Spectra's relative tolerance on |mu|
};
struct ArnoldiResult {
  std::vector<std::complex<double>> values;                // by decreasing |mu|
  std::vector<std::vector<std::complex<double>>> vectors;  // unit 2-norm
  std::vector<double> residuals;                           // ||A v - mu v|| of each pair
  int operations = 0;                                      // applications of A
  int restarts = 0;
  bool converged = false;
};
ArnoldiResult leading_eigenpairs(int n, const std::function<void(const double*, double*)>& apply,
                                 const ArnoldiOptions& options,
                                 const std::vector<double>& start = {});

enum class ModeSymmetry { antisymmetric, symmetric, all };

struct FlowStabilityOptions {
  int modes = 0;         // 0: no stability analysis
  double horizon = 1.0;  // T of the march map
  double dt = 0.05;      // its physical step
  int krylov = 0;        // 0: max(20, 3 modes + 2)
  int max_restarts = 40;
  double tolerance = 1e-6;
  double epsilon = 1e-7;  // the disturbance's RMS size per conserved variable
  ModeSymmetry symmetry = ModeSymmetry::antisymmetric;
  /// Throws InputError naming the stability.* key.
  void validate() const;
  /// The Krylov size used: krylov, or max(20, 3 modes + 2) when it is 0.
  int krylov_size() const { return krylov > 0 ? krylov : (3 * modes + 2 > 20 ? 3 * modes + 2 : 20); }
  int steps() const;  // horizon / dt, rounded
};

struct FlowEigenmode {
  std::complex<double> multiplier;  // mu of the march over T
  double growth_rate = 0.0;         // Re lambda = ln|mu| / T
  double frequency = 0.0;           // Im lambda = arg(mu) / T (>= 0; 0 for a real mode)
  double residual = 0.0;            // of the eigenpair of the map, relative to |mu|
  double antisymmetry = 0.0;        // share of the mode in the antisymmetric subspace (0-1)
  std::vector<State> shape;         // the real part, interior cells in the solver's order, unit RMS
};

struct FlowStability {
  std::vector<FlowEigenmode> modes;  // least stable first
  int operations = 0;                // linearised marches
  int restarts = 0;
  int steps_per_operation = 0;
  bool converged = false;
  double base_drift =
      0.0;  // RMS change of the base flow itself over T (0 for an exact steady state)
};

/// Cell i's mirror cell (same j, k) of a mirror-symmetric grid; throws
/// std::invalid_argument when the grid's centroids are not mirror images.
std::vector<int> mirror_cells(const Grid& grid);

/// The least-stable modes of the solver's current (steady) flow with the frame at
/// `frame` fixed.  The solver's state is restored on return.  `progress` hears each
/// linearised march (count so far).  Throws DivergenceError if a march does.
FlowStability flow_stability(FlowSolver& solver, const RollState& frame,
                             const FlowStabilityOptions& options,
                             const std::function<void(int)>& progress = {});

}  // namespace wr
