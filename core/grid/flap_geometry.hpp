// The leading-edge flaps' wall geometry: at every station the hinge lies at
// `hinge_fraction` of the local half-span on the section's mid-plane (z = 0), so
// in conical coordinates the hinges are the points (+-h s, 0).  Both flaps rotate
// about their hinges by the same angle theta21 (rad, right-handed about +x,
// relative to the wing): the right tip moves up and the left tip down for
// theta21 > 0, an antisymmetric deflection that rolls the wing like ailerons.
// Wall points outboard of a hinge follow the rotation exactly; the rest stays.
#pragma once

#include <vector>

#include "core/grid/grid.hpp"

namespace wr {

class FlapGeometry {
 public:
  /// `base`: the undeformed conical grid; `semi_span`: its half-span at x = 1.
  FlapGeometry(const Grid& base, double semi_span, double hinge_fraction);
  /// The wall points' displacement (conical units, per wall point i) at theta21.
  void wall_displacement(double theta21, std::vector<double>& dy, std::vector<double>& dz) const;
  double hinge() const { return hinge_; }  // conical y of the right hinge

 private:
  double hinge_;
  std::vector<double> y0_, z0_;  // undeformed wall points (conical)
};

}  // namespace wr
