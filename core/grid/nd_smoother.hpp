// The Navier-displacement (ND) smoother of a deforming conical grid (the
// paper's Eqs. 12-13, design in docs/theory.md): given the wall's displacement,
// the interior follows the linearised ND equations for the section displacement u,
//   du/dt = (M / Re_m) [ lap u + grad(div u) / 3 ]  (- c grad p, optional),
// backward Euler over each flow step: the Laplacian implicit, solved exactly by a
// sparse LU of the constant operator (Eigen), the grad-div coupling lagged and
// iterated to the tolerance (relative to the largest displacement).  (The paper
// integrates by ADI; ADI subiterations stall on the stiff cells at the sharp
// edges, where both grid spacings are tiny: the residual fell from 2.8e-2 to
// 2.6e-2 in 40 iterations.)  u = 0 at the far field, periodic seam.  The
// Laplacian uses the physical spacing of the undeformed grid along each grid
// line (the O-grid is near-orthogonal).  The displacement is conical: the
// section at x is displaced by x u.
#pragma once

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <vector>

#include "core/grid/grid.hpp"

namespace wr {

struct DeformationOptions {
  double hinge_fraction = 0.76;
  double mesh_reynolds = 14.0;  // Re_m: the diffusivity is M / Re_m
  int max_iterations = 60;      // grad-div iterations per step
  double tolerance = 1e-3;      // on the max-norm residual, relative to the largest displacement
  double pressure_coefficient = 0.0;  // c of the pressure term -c grad p (0: off)
  void validate() const;
};

struct DeformationReport {
  int iterations = 0;
  double residual_first = 0.0, residual_last = 0.0;  // max norm
};

class NavierDisplacementSmoother {
 public:
  /// `base` must be a conical O-grid (its undeformed section is the reference).
  NavierDisplacementSmoother(const Grid& base, double mach, const DeformationOptions& options);

  /// The pressure term of the ND equations (Eq. 12's -grad p, scaled by the option
  /// pressure_coefficient c): du/dt = (M / Re_m) [lap u + grad div u / 3] - c grad p,
  /// with p the flow's pressure at the section's points (pid layout, the current flow
  /// before each step).  Steady, it displaces the grid to the bounded solution of
  /// (M / Re_m) L u = c grad p (u fixed at the wall and the far field).
  void set_pressure(const std::vector<double>& pressure_at_points);
  /// Sets the wall row to the displacement (wall_dy, wall_dz) per wall point i
  /// (conical units) and advances the interior over dt (backward Euler).
  DeformationReport advance(const std::vector<double>& wall_dy, const std::vector<double>& wall_dz, double dt);

  /// Deformed points in the Grid's layout.
  std::vector<Vec3> points() const;
  /// Largest displacement magnitude at the section (conical units).
  double max_displacement(int j) const;
  const std::vector<double>& uy() const { return uy_; }
  const std::vector<double>& uz() const { return uz_; }
  /// The whole state between steps (checkpoints).
  struct Snapshot {
    double theta21 = 0.0;
    std::vector<double> uy, uz, uy_prev, uz_prev;
    bool have_prev = false;
  };
  Snapshot snapshot() const { return {0.0, uy_, uz_, uy_prev_, uz_prev_, have_prev_}; }
  /// Throws std::invalid_argument when the sizes do not fit.
  void restore(const Snapshot& s);

 private:
  long pid(int i, int j) const { return ((i % ni_) + ni_) % ni_ + static_cast<long>(ni_) * j; }
  void operator_apply(const std::vector<double>& y, const std::vector<double>& z, std::vector<double>& ly,
                      std::vector<double>& lz) const;

  const Grid& base_;
  int ni_, nj_;  // points around, point rows (nj cells + 1)
  void factor(double a);

  double kappa_;
  double grad_div_ = 1.0;
  mutable std::vector<double> gdy_, gdz_;  // grad(div u) / 3 of the last operator_apply
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu_;
  double factored_a_ = -1.0;
  DeformationOptions opt_;
  std::vector<double> y0_, z0_;            // undeformed section points
  std::vector<double> m_yy_, m_ye_, m_zy_, m_ze_;  // chain-rule factors (d/dy, d/dz from d/dxi, d/deta)
  std::vector<double> src_y_, src_z_;      // -c grad p (empty: no pressure term)
  std::vector<double> ci_m_, ci_p_, cj_m_, cj_p_;  // Laplacian coefficients per point
  std::vector<double> uy_, uz_;            // displacement
  std::vector<double> uy_prev_, uz_prev_;  // one step earlier (initial guess)
  bool have_prev_ = false;
};

}  // namespace wr
