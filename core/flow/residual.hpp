// The finite-volume residual R of the flow equations (so dQ/dt = -R / V): the
// interface that the flux schemes share, and the parts common to all of them.
//
//   CentralResidual (central_residual)  central fluxes + JST 2nd/4th-difference
//                                       dissipation (solver.scheme "central")
//   UpwindResidual (upwind_residual)    Roe's approximate Riemann solver on MUSCL-
//                                       reconstructed primitive variables with a
//                                       limiter (solver.scheme "upwind")
//
// Common: the pressure and the directional spectral radii of every cell (the
// local time steps and the implicit operator use them), the slip wall's pressure
// flux, the conical layer's k faces (both carry the cell's own state: conical
// similarity) and the frame source -rho omega x u.  The ghost cells must be
// filled before evaluate() (FlowSolver's boundary conditions).
#pragma once

#include <memory>
#include <vector>

#include "core/flow/field.hpp"
#include "core/flow/solver_options.hpp"

namespace wr {

class Residual {
 public:
  virtual ~Residual() = default;
  /// The scheme of options.scheme, with work arrays sized for the layout.
  static std::unique_ptr<Residual> make(const FlowField& layout, const SolverOptions& options,
                                        double gamma);

  virtual void evaluate(const Grid& grid, const FlowField& field, const GridFluxes& gf,
                        const Vec3& omega, std::vector<State>& R) = 0;
  /// The directional spectral radii of the last evaluate(), per padded cell.
  double lambda_i(long padded) const { return lam_i_[padded]; }
  double lambda_j(long padded) const { return lam_j_[padded]; }
  /// The spectral radius on the conical layer's k faces' difference (interior cells);
  /// 3-D: on the mean k face, per padded cell.
  double lambda_k(long padded) const { return lam_k_[padded]; }

 protected:
  Residual(const FlowField& layout, const SolverOptions& options, double gamma);
  // cell_terms() and add_conical_faces_and_source() are work-shared loops (omp for):
  // called inside a parallel region their cells are shared among its threads.

  /// Pressure, velocity and spectral radii of every cell, ghosts included; with `scaled`,
  /// also the direction-scaled radii lambda_i (1 + (lambda_j / lambda_i)^sigma).
  void cell_terms(const Grid& grid, const FlowField& f, const GridFluxes& gf, const Vec3& omega,
                  bool scaled);
  /// cell_terms() of the central scheme on a rigid grid with sigma = 0.5, a row at a
  /// time in one vectorised loop.
  template <bool ThreeD>
  void cell_rows(const FlowField& f, const Vec3& omega);
  /// The slip wall's pressure flux (0, p_w S, p_w sg) of face (i, 0, k), subtracted.
  void add_wall_face(const Grid& grid, const FlowField& f, const GridFluxes& gf, const Vec3& omega,
                     int i, int k, std::vector<State>& R) const;
  /// The k faces of the conical layer and the frame source, added to R (after
  /// cell_terms()); also their spectral radius.  Conical layers only: the 3-D central
  /// residual adds the frame source as it writes R from its planes.
  /// With `planes` (five planes of the interior cells, the central scheme's sums) they
  /// are added there instead, before R is written from them: the same sums in the same
  /// order.
  void add_conical_faces_and_source(const Grid& grid, const FlowField& f, const GridFluxes& gf,
                                    const Vec3& omega, std::vector<State>& R,
                                    double* const* planes = nullptr);

  SolverOptions options_;
  double gamma_;
  std::vector<double> p_, lam_i_, lam_j_, lam_k_;  // padded, per cell
  std::vector<double> ux_, uy_, uz_;               // padded, per cell: the velocity
  // The central scheme's planes of the state (structure of arrays, padded, filled by
  // cell_terms() when sized): rho, rho u, rho v, rho w, rho E and rho H = rho E + p.
  std::vector<double> q0_, q1_, q2_, q3_, q4_, h_;
  // The cells' mean face vectors and moments in i and j (clamped into the grid for
  // the ghosts), per padded cell, for the grid of metrics `metrics_revision_`.
  std::vector<Vec3> si_mean_, sj_mean_, mi_mean_, mj_mean_;
  std::vector<Vec3> sk_mean_, mk_mean_;              // 3-D only
  std::vector<double> si_norm_, sj_norm_, sk_norm_;  // |S| of the mean face vectors
  // Conical layer, per interior cell: dS_k = S_k+ - S_k-, |dS_k|^2 and the k faces'
  // moments (for the grid of metrics `conical_revision_`).
  std::vector<double> dkx_, dky_, dkz_, dk2_, mk0x_, mk0y_, mk0z_, mk1x_, mk1y_, mk1z_;
  long conical_revision_ = -1;
  long metrics_revision_ = -1;
  std::vector<double> scaled_i_, scaled_j_;  // direction-scaled spectral radii (central scheme)
  std::vector<double> scaled_k_;             // 3-D only
};

/// The wall's pressure extrapolated from the first two cells' p0 and p1 (p0 where the
/// extrapolation is not positive).
inline double extrapolated_wall_pressure(double p0, double p1) {
  const double pw = 1.5 * p0 - 0.5 * p1;
  return pw > 0.0 ? pw : p0;
}

/// Wall pressure of the wall face (i, 0, k): extrapolated from the first two cells.
double wall_pressure(const FlowField& field, int i, int k, double gamma);

}  // namespace wr
