// The 3-D mode: the hemisphere-cylinder grid of crossflow O-grids, and the solver
// on it (free-stream preservation at rest and rolling, the slit's conservation,
// the axis and the wake).
#include <gtest/gtest.h>

#include <cmath>

#include "core/theory/theory.hpp"
#include "tests/helpers.hpp"

namespace wr {
namespace {

using testing::grid3d;

TEST(Grid3D, CellsAreClosedAndTheBoundariesAreWhereTheyShouldBe) {
  const Grid g = Grid::three_d(testing::delta(), grid3d(24, 16, 20, 3, 4));
  EXPECT_FALSE(g.is_conical());
  EXPECT_EQ(g.nk(), 19);
  // Closed cells (areas and moments), relative to the cell's largest face.
  double worst_s = 0.0, worst_m = 0.0;
  for (int k = 0; k < g.nk(); ++k)
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i) {
        const Vec3 s = g.face_i(i + 1, j, k) - g.face_i(i, j, k) + g.face_j(i, j + 1, k) - g.face_j(i, j, k) +
                       g.face_k(i, j, k + 1) - g.face_k(i, j, k);
        const Vec3 m = g.moment_i(i + 1, j, k) - g.moment_i(i, j, k) + g.moment_j(i, j + 1, k) -
                       g.moment_j(i, j, k) + g.moment_k(i, j, k + 1) - g.moment_k(i, j, k);
        const double scale = std::max({g.face_i(i, j, k).norm(), g.face_j(i, j + 1, k).norm(),
                                       g.face_k(i, j, k + 1).norm(), g.face_k(i, j, k).norm()});
        worst_s = std::max(worst_s, s.norm() / scale);
        worst_m = std::max(worst_m, m.norm() / (scale * (1.0 + g.centroid(i, j, k).norm())));
      }
  EXPECT_LT(worst_s, 1e-12);
  EXPECT_LT(worst_m, 1e-12);
  // The layers: 3 on the axis, 12 on the wing plus the bevel, 3 cuts.
  for (int k = 0; k < 3; ++k) EXPECT_EQ(g.inner(k), InnerBoundary::pole) << k;
  for (int k = 3; k < 16; ++k) EXPECT_EQ(g.inner(k), InnerBoundary::wall) << k;
  for (int k = 16; k < 19; ++k) EXPECT_EQ(g.inner(k), InnerBoundary::cut) << k;
  EXPECT_DOUBLE_EQ(g.point(0, 0, 3).x(), 0.0);   // the apex
  EXPECT_DOUBLE_EQ(g.point(0, 0, 15).x(), 1.0);  // the trailing edge
  EXPECT_DOUBLE_EQ(g.point(0, 0, 0).x(), -1.0);  // the nose of the hemisphere
  EXPECT_DOUBLE_EQ(g.point(0, 0, 19).x(), 3.0);  // the exit plane
  // The far field: on the hemisphere, then the cylinder, radius 2.
  for (int k = 0; k <= 19; ++k) {
    const Vec3& p = g.point(5, g.nj(), k);
    const double r = p.x() < 1.0 ? (p - Vec3(1.0, 0.0, 0.0)).norm() : std::hypot(p.y(), p.z());
    EXPECT_NEAR(r, 2.0, 1e-12) << k;
  }
  // The pole's faces have no area; the slit's faces pair exactly, opposite.
  for (int i = 0; i < g.ni(); ++i) {
    EXPECT_EQ(g.face_j(i, 0, 1).norm(), 0.0);
    for (int k = 16; k < 19; ++k) {
      const int p = g.partner(i, k);
      EXPECT_EQ(g.partner(p, k), i);
      EXPECT_EQ((g.face_j(i, 0, k) + g.face_j(p, 0, k)).norm(), 0.0) << i << " " << k;
      EXPECT_GT(g.face_j(i, 0, k).norm(), 0.0);
    }
  }
  EXPECT_GT(g.smallest_volume(), 0.0);
  EXPECT_LT(g.worst_skew(), 0.99);
  // Wing layers: the section scales with x (the semi-span tan 10 deg x).
  const int k = g.layer_at(0.5);
  EXPECT_EQ(g.inner(k), InnerBoundary::wall);
  const double x = g.point(0, 0, k).x();
  EXPECT_NEAR(g.point(0, 0, k).y(), std::tan(deg2rad(10.0)) * x, 1e-12);
}

TEST(Grid3D, BadOptionsAreRefusedByKey) {
  auto expect_key = [](GridOptions o, const std::string& key) {
    try {
      (void)Grid::three_d(testing::delta(), o);
      ADD_FAILURE() << "accepted, expected " << key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  };
  auto o = grid3d(24, 16, 20, 3, 4);
  o.nk = 8;  // 7 cells, 4 + 3 off the wing
  expect_key(o, "grid.nk");
  o = grid3d(24, 16, 20, 3, 4);
  o.outer_radius = 1.0;
  expect_key(o, "grid.outer_radius");
  o = grid3d(24, 16, 20, 3, 4);
  o.leeward_clustering = 0.3;
  expect_key(o, "grid.leeward_clustering");
  o = grid3d(24, 16, 20, -1, 4);
  expect_key(o, "grid.upstream_cells");
}

// The residual of a uniform free stream is only the frame term V rho omega x u.
double max_relative_residual(FlowSolver& s, const RollState& rs) {
  const Grid& g = s.grid();
  std::vector<State> R(g.cells());
  s.residual(rs, R);
  const State q = s.flow().state(rs.theta);
  double worst = 0.0;
  for (int k = 0; k < g.nk(); ++k)
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i) {
        State r = R[i + g.ni() * (j + static_cast<long>(g.nj()) * k)];
        r.segment<3>(1) -= g.volume(i, j, k) * rs.omega().cross(Vec3(q.segment<3>(1)));
        const double scale = q.norm() * s.flow().mach *
                             std::max({g.face_i(i, j, k).norm(), g.face_j(i, j + 1, k).norm(),
                                       g.face_k(i, j, k + 1).norm()});
        worst = std::max(worst, r.norm() / scale);
      }
  return worst;
}

TEST(FreeStream3D, ResidualVanishesAtRestAndRolling) {
  const Grid g = Grid::three_d(testing::delta(), grid3d(24, 16, 20, 3, 4));
  SolverOptions o;
  o.far_field_wall = true;
  FlowSolver s(g, testing::flow(0.3, 30.0), o);
  for (RollState rs : {RollState{0.0, 0.0}, RollState{0.3, 0.0}, RollState{0.0, 0.8},
                       RollState{deg2rad(-12.0), -1.7}}) {
    s.set_uniform(s.flow().state(rs.theta));
    EXPECT_LT(max_relative_residual(s, rs), 1e-12) << "theta " << rs.theta << " rate " << rs.rate;
  }
}

// With the wall a wall (and the axis and the slit as they are), 60 steady iterations
// of each factorisation from the free stream at alpha 10 stay physical and lower the
// residual: the third sweep and the inner boundaries steer the iteration, not away.
TEST(FreeStream3D, SteadyIterationsStayPhysicalForBothForms) {
  const Grid g = Grid::three_d(testing::delta(), grid3d(16, 12, 16, 2, 3));
  for (const FactorizationKind form : {FactorizationKind::block, FactorizationKind::diagonal}) {
    SolverOptions o;
    o.factorization = form;
    o.cfl = 5.0;
    FlowSolver s(g, testing::flow(0.3, 10.0), o);
    const RollState rs{0.0, 0.0};
    double first = 0.0, last = 0.0;
    for (int it = 0; it < 60; ++it) {
      last = s.steady_iteration(rs);
      if (it == 0) first = last;
    }
    EXPECT_TRUE(s.non_physical_cell().empty()) << s.non_physical_cell();
    EXPECT_LT(last, first) << "form " << static_cast<int>(form);
  }
}

// A circular cone at M 2 and zero incidence, solved in 3-D from its tip: downstream
// of the tip the flow is conical, and the surface pressure at x = 0.8 must be the
// Taylor-Maccoll value, as the conical path's is on the same section.
TEST(Cone3D, MatchesTaylorMaccollAndTheConicalPath) {
  const auto tm = theory::taylor_maccoll(2.0, deg2rad(10.0));
  ASSERT_TRUE(tm.ok);
  GridOptions o = grid3d(32, 33, 34, 2, 0);  // the exit plane at the base (supersonic outflow)
  o.outer_radius = 1.2;
  o.stretching = 1.0;
  const Grid g = Grid::three_d(testing::cone(10.0), o);
  SolverOptions so;
  so.max_iters = 1500;
  so.residual_drop = 6.0;
  so.cfl = 10.0;
  FlowSolver s(g, testing::flow(2.0, 0.0), so);
  const auto rep = s.solve_steady({});
  EXPECT_GT(rep.drop(), 5.9);
  const int k = g.layer_at(0.8);
  const double cp3 = analysis::mean_surface_cp(s, k);
  // The conical path on the same section: 32 x 33 points, outer radius 1.2 x tan.
  GridOptions oc = testing::grid(32, 33, 1.0, 1.0);
  const Grid gc = Grid::conical(testing::cone(10.0), oc);
  FlowSolver sc(gc, testing::flow(2.0, 0.0), so);
  const auto repc = sc.solve_steady({});
  const double cpc = analysis::mean_surface_cp(sc);
  std::printf("cone M 2, 10 deg: 3-D Cp %.6f at x = %.3f, conical %.6f, Taylor-Maccoll %.6f; %d and %d iterations\n", cp3,
              g.centroid(0, 0, k).x(), cpc, tm.surface_cp, rep.iterations, repc.iterations);
  EXPECT_NEAR(cp3 / tm.surface_cp, 1.0, 0.03);
  EXPECT_NEAR(cp3 / cpc, 1.0, 0.005);
  // Axisymmetric: no normal force, no rolling moment.
  const Loads L = s.loads({}, ReferenceValues{1.0, 1.0});
  EXPECT_NEAR(L.CN, 0.0, 1e-10);
  EXPECT_NEAR(L.Cr, 0.0, 1e-10);
}

}  // namespace
}  // namespace wr
