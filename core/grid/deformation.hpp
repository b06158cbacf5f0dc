// Leading-edge flaps and the Navier-displacement (ND) grid deformation
// (design.md 3.6, the paper's Eqs. 12-13).
//
// Flap geometry: at every station the hinge lies at `hinge_fraction` of the local
// half-span on the section's mid-plane (z = 0), so in conical coordinates the hinge
// is the point (+-h a, 0).  Both flaps rotate about their hinges by the same
// angle theta21 (rad, right-handed about +x, relative to the wing): the right
// tip moves up and the left tip down for theta21 > 0, an antisymmetric deflection
// that rolls the wing like ailerons.  Wall points outboard of a hinge follow the
// rotation exactly; the rest of the wall stays.
//
// Interior: the linearised ND equations for the section displacement u,
//   du/dt = (M / Re_m) [ lap u + grad(div u) / 3 ],
// backward Euler over each flow step: the Laplacian implicit, solved exactly by a
// sparse LU of the constant operator (Eigen), the grad-div coupling lagged and
// iterated to the tolerance.  (The paper integrates by ADI; ADI subiterations
// stall on the stiff cells at the sharp edges, where both grid spacings are
// tiny: the residual fell from 2.8e-2 to 2.6e-2 in 40 iterations.)  u = wall
// displacement at j = 0, u = 0 at the far field, periodic seam.  The Laplacian
// uses the physical spacing of the undeformed grid along each grid line (the
// O-grid is near-orthogonal).  The displacement is conical: the section at x is
// displaced by x u.  The pressure term is optional (set_pressure): Eq. 12's -grad p
// scaled by a coefficient, in first-order form; the paper's integrated form,
// -int grad p dt with its resetting constant C0, is not specified well enough to
// reproduce.
#pragma once

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <vector>

#include "core/grid/grid.hpp"
#include "core/grid/swept_volumes.hpp"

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

class FlapDeformer {
 public:
  /// `base` must be a conical O-grid; `semi_span` its section's half-span at x = 1.
  FlapDeformer(const Grid& base, double semi_span, double mach, const DeformationOptions& options);

  /// The pressure term of the ND equations (Eq. 12's -grad p, scaled by the option
  /// pressure_coefficient c): du/dt = (M / Re_m) [lap u + grad div u / 3] - c grad p,
  /// with p the flow's pressure at the section's points (pid layout, the current flow
  /// before each step).  Steady, it displaces the grid to the bounded solution of
  /// (M / Re_m) L u = c grad p (u fixed at the wall and the far field).
  void set_pressure(const std::vector<double>& pressure_at_points);
  /// Sets the wall to flap angle theta21 and advances the interior over dt.
  DeformationReport advance(double theta21, double dt);
  /// Sets the wall and solves the steady (dt -> infinity limit is not used): a
  /// displacement converged for a quasi-static deflection, by many steps.
  DeformationReport settle(double theta21, double dt, int steps);

  /// Deformed points in the Grid's layout.
  std::vector<Vec3> points() const;
  /// Largest displacement magnitude at the section (conical units).
  double max_displacement(int j) const;
  const std::vector<double>& uy() const { return uy_; }
  const std::vector<double>& uz() const { return uz_; }
  double theta21() const { return theta21_; }
  /// The whole state between steps (checkpoints).
  struct Snapshot {
    double theta21 = 0.0;
    std::vector<double> uy, uz, uy_prev, uz_prev;
    bool have_prev = false;
  };
  Snapshot snapshot() const { return {theta21_, uy_, uz_, uy_prev_, uz_prev_, have_prev_}; }
  /// Throws std::invalid_argument when the sizes do not fit.
  void restore(const Snapshot& s);

 private:
  long pid(int i, int j) const { return ((i % ni_) + ni_) % ni_ + static_cast<long>(ni_) * j; }
  void wall_displacement(double theta21);
  void operator_apply(const std::vector<double>& y, const std::vector<double>& z, std::vector<double>& ly,
                      std::vector<double>& lz) const;

  const Grid& base_;
  int ni_, nj_;  // points around, point rows (nj cells + 1)
  void factor(double a);

  double a_, hinge_, kappa_;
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
  double theta21_ = 0.0;
};

/// Grid quality of a deformed grid against its undeformed version.
struct GridQuality {
  double min_volume_ratio = 1.0;  // min over cells of V / V_undeformed
  double worst_skew_change = 0.0; // max over cells of |cos(angle_ij)| - |cos(angle_ij)_undeformed|
};
GridQuality grid_quality(const Grid& deformed, const Grid& undeformed);

}  // namespace wr
