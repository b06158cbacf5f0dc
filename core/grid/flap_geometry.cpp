#include "core/grid/flap_geometry.hpp"

#include <cmath>
#include <stdexcept>

namespace wr {

FlapGeometry::FlapGeometry(const Grid& base, double semi_span, double hinge_fraction)
    : hinge_(hinge_fraction * semi_span) {
  if (!base.is_conical()) throw std::invalid_argument("FlapGeometry: conical grids only");
  for (int i = 0; i < base.ni(); ++i) {
    const Vec3& p = base.point(i, 0, 0);
    y0_.push_back(p.y() / p.x());
    z0_.push_back(p.z() / p.x());
  }
}

void FlapGeometry::wall_displacement(double th, std::vector<double>& uy, std::vector<double>& uz) const {
  const int ni_ = static_cast<int>(y0_.size());
  uy.assign(y0_.size(), 0.0);
  uz.assign(y0_.size(), 0.0);
  const double cs = std::cos(th), sn = std::sin(th);
  for (int i = 0; i < ni_; ++i) {
    const size_t c = static_cast<size_t>(i);
    const double y = y0_[c], z = z0_[c];
    double dy = 0.0, dz = 0.0;
    if (std::abs(y) > hinge_) {
      const double yh = y > 0 ? hinge_ : -hinge_;
      const double ry = y - yh, rz = z;
      dy = yh + cs * ry - sn * rz - y;
      dz = sn * ry + cs * rz - z;
    }
    uy[c] = dy;
    uz[c] = dz;
  }
}

}  // namespace wr
