// The finite-volume residual of the central scheme (solver.scheme "jst"):
// central fluxes plus Jameson-type 2nd/4th-difference dissipation with a
// pressure sensor, the spectral radii scaled by direction (Martinelli), the
// dissipated vector [rho, rho u, rho H] (total enthalpy stays uniform); the slip
// wall's pressure flux; the conical layer's k faces (both carry the cell's own
// state: conical similarity) and the frame source -rho omega x u.
//
//   R = sum of outward face fluxes - V * source   (so dQ/dt = -R / V)
//
// A second flux scheme is a sibling class with the same evaluate().  The ghost
// cells must be filled before evaluate() (FlowSolver's boundary conditions).
#pragma once

#include <vector>

#include "core/flow/field.hpp"
#include "core/flow/solver_options.hpp"

namespace wr {

class CentralResidual {
 public:
  CentralResidual(const FlowField& layout, const SolverOptions& options, double gamma);

  void evaluate(const Grid& grid, const FlowField& field, const GridFluxes& gf, const Vec3& omega,
                std::vector<State>& R);
  /// The directional spectral radii of the last evaluate(), per padded cell (the
  /// local time steps use them).
  double lambda_i(long padded) const { return lam_i_[padded]; }
  double lambda_j(long padded) const { return lam_j_[padded]; }

 private:
  SolverOptions options_;
  double gamma_;
  std::vector<double> p_, lam_i_, lam_j_;    // padded, per cell
  std::vector<double> scaled_i_, scaled_j_;  // direction-scaled spectral radii
};

/// Wall pressure of the wall face (i, 0, k): extrapolated from the first two cells.
double wall_pressure(const FlowField& field, int i, int k, double gamma);

}  // namespace wr
