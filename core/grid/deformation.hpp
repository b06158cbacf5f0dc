// Leading-edge flaps on a deforming conical grid (the paper's Eqs. 12-13): the
// flaps' wall geometry (core/grid/flap_geometry.hpp) sets the wall to the flap
// angle, the Navier-displacement smoother (core/grid/nd_smoother.hpp) carries the
// displacement into the interior.  The pressure term is optional (set_pressure):
// Eq. 12's -grad p scaled by a coefficient, in first-order form; the paper's
// integrated form, -int grad p dt with its resetting constant C0, is not
// specified well enough to reproduce.
#pragma once

#include <vector>

#include "core/grid/flap_geometry.hpp"
#include "core/grid/grid.hpp"
#include "core/grid/nd_smoother.hpp"
#include "core/grid/swept_volumes.hpp"

namespace wr {

class FlapDeformer {
 public:
  /// `base` must be a conical O-grid; `semi_span` its section's half-span at x = 1.
  FlapDeformer(const Grid& base, double semi_span, double mach, const DeformationOptions& options);

  /// The ND equations' pressure term (NavierDisplacementSmoother::set_pressure).
  void set_pressure(const std::vector<double>& pressure_at_points) { smoother_.set_pressure(pressure_at_points); }
  /// Sets the wall to flap angle theta21 and advances the interior over dt.
  DeformationReport advance(double theta21, double dt);
  /// A displacement converged for a quasi-static deflection, by many steps.
  DeformationReport settle(double theta21, double dt, int steps);

  /// Deformed points in the Grid's layout.
  std::vector<Vec3> points() const { return smoother_.points(); }
  /// Largest displacement magnitude at the section (conical units) on point row j.
  double max_displacement(int j) const { return smoother_.max_displacement(j); }
  const std::vector<double>& uy() const { return smoother_.uy(); }
  const std::vector<double>& uz() const { return smoother_.uz(); }
  double theta21() const { return theta21_; }
  const FlapGeometry& geometry() const { return geometry_; }
  using Snapshot = NavierDisplacementSmoother::Snapshot;  // theta21 included
  Snapshot snapshot() const {
    Snapshot s = smoother_.snapshot();
    s.theta21 = theta21_;
    return s;
  }
  /// Throws std::invalid_argument when the sizes do not fit.
  void restore(const Snapshot& s);

 private:
  FlapGeometry geometry_;
  NavierDisplacementSmoother smoother_;
  double theta21_ = 0.0;
  std::vector<double> wall_dy_, wall_dz_;
};

/// Grid quality of a deformed grid against its undeformed version.
struct GridQuality {
  double min_volume_ratio = 1.0;  // min over cells of V / V_undeformed
  double worst_skew_change = 0.0; // max over cells of |cos(angle_ij)| - |cos(angle_ij)_undeformed|
};
GridQuality grid_quality(const Grid& deformed, const Grid& undeformed);

}  // namespace wr
