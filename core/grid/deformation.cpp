#include "core/grid/deformation.hpp"

#include <algorithm>
#include <cmath>

namespace wr {

void DeformationOptions::validate() const {
  if (!(hinge_fraction > 0.0 && hinge_fraction < 1.0))
    throw InputError("flaps.hinge_fraction", "must lie in (0, 1), got " + std::to_string(hinge_fraction));
  if (!(mesh_reynolds > 0.0 && mesh_reynolds < 1e6))
    throw InputError("flaps.mesh_reynolds", "must lie in (0, 1e6), got " + std::to_string(mesh_reynolds));
  if (!(pressure_coefficient >= 0.0 && pressure_coefficient < 1.0))
    throw InputError("flaps.nd_pressure", "must lie in [0, 1), got " + std::to_string(pressure_coefficient));
  if (!(tolerance > 0.0 && tolerance < 0.1))
    throw InputError("flaps.nd_tolerance", "must lie in (0, 0.1), got " + std::to_string(tolerance));
  if (max_iterations < 1 || max_iterations > 10000)
    throw InputError("flaps.nd_iterations", "must lie in [1, 10000], got " + std::to_string(max_iterations));
}

namespace {

}  // namespace

FlapDeformer::FlapDeformer(const Grid& base, double semi_span, double mach, const DeformationOptions& options)
    : geometry_((options.validate(), base), semi_span, options.hinge_fraction), smoother_(base, mach, options) {}

DeformationReport FlapDeformer::advance(double theta21, double dt) {
  theta21_ = theta21;
  geometry_.wall_displacement(theta21, wall_dy_, wall_dz_);
  return smoother_.advance(wall_dy_, wall_dz_, dt);
}

DeformationReport FlapDeformer::settle(double th, double dt, int steps) {
  DeformationReport r;
  for (int s = 0; s < steps; ++s) r = advance(th, dt);
  return r;
}

void FlapDeformer::restore(const Snapshot& s) {
  smoother_.restore(s);
  theta21_ = s.theta21;
}

GridQuality grid_quality(const Grid& g, const Grid& g0) {
  GridQuality q;
  q.min_volume_ratio = 1e300;
  auto skew = [](const Grid& gr, int i, int j) {
    const Vec3 ei = gr.point(i + 1, j, 0) - gr.point(i, j, 0);
    const Vec3 ej = gr.point(i, j + 1, 0) - gr.point(i, j, 0);
    return std::abs(ei.dot(ej)) / (ei.norm() * ej.norm());
  };
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) {
      q.min_volume_ratio = std::min(q.min_volume_ratio, g.volume(i, j, 0) / g0.volume(i, j, 0));
      q.worst_skew_change = std::max(q.worst_skew_change, skew(g, i, j) - skew(g0, i, j));
    }
  return q;
}

}  // namespace wr
