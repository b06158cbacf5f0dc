#pragma once

#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "core/flow/analysis.hpp"
#include "core/flow/solver.hpp"
#include "core/grid/grid.hpp"

namespace wr::testing {

inline GeometryOptions delta(double thickness = 0.05) {
  GeometryOptions g;
  g.body = Body::delta;
  g.thickness_ratio = thickness;
  return g;
}

inline GeometryOptions cone(double half_angle_deg) {
  GeometryOptions g;
  g.body = Body::cone;
  g.cone_half_angle_deg = half_angle_deg;
  return g;
}

inline GridOptions grid(int ni, int nj, double outer, double stretching = 3.5) {
  GridOptions o;
  o.ni = ni;
  o.nj = nj;
  o.outer_radius = outer;
  o.stretching = stretching;
  return o;
}

/// A 3-D grid (the hemisphere-cylinder of crossflow O-grids) of radius two chords:
/// `upstream` cells ahead of the apex, `wake` behind the trailing edge.
inline GridOptions grid3d(int ni, int nj, int nk, int upstream, int wake) {
  GridOptions o;
  o.mode = GridMode::three_d;
  o.ni = ni;
  o.nj = nj;
  o.nk = nk;
  o.outer_radius = 2.0;
  o.upstream_cells = upstream;
  o.wake_cells = wake;
  return o;
}

inline FlowConditions flow(double mach, double alpha_deg) {
  FlowConditions f;
  f.mach = mach;
  f.alpha_deg = alpha_deg;
  return f;
}

}  // namespace wr::testing

namespace wr::testing {

/// A flux scheme and a factorisation, for tests parameterised over both.
struct Method {
  FluxScheme scheme;
  FactorizationKind form;
};
/// Block and upwind as in CI since the start, and the diagonal form with the central scheme.
inline auto methods() {
  return ::testing::Values(Method{FluxScheme::central, FactorizationKind::block},
                           Method{FluxScheme::upwind, FactorizationKind::block},
                           Method{FluxScheme::central, FactorizationKind::diagonal});
}
/// The name of a method in a parameterised test's name.
inline std::string method_name(const ::testing::TestParamInfo<Method>& p) {
  return std::string(p.param.scheme == FluxScheme::central ? "central" : "upwind") +
         (p.param.form == FactorizationKind::diagonal ? "_diagonal" : "");
}

}  // namespace wr::testing

namespace wr {
/// The scheme's name in parameterised tests' names.
inline void PrintTo(FluxScheme s, std::ostream* os) {
  *os << (s == FluxScheme::central ? "central" : "upwind");
}
}  // namespace wr
