// Leading-edge flaps: the deforming grid (Navier-displacement) and its geometric
// conservation law.
#include <gtest/gtest.h>

#include <cmath>

#include "core/grid/deformation.hpp"
#include "tests/helpers.hpp"

namespace wr {
namespace {

// Uniform flow on a grid whose flaps oscillate (wall replaced by far field):
// with the BDF-consistent swept-volume grid fluxes it stays uniform to round-off.
TEST(Flaps, UniformFlowStaysUniformOnTheDeformingGrid) {
  const auto geo = testing::delta();
  Grid grid = Grid::conical(geo, testing::grid(48, 40, 1.5));
  const Grid base = grid;
  SolverOptions o;
  o.far_field_wall = true;
  o.subiterations = 3;
  FlowSolver s(grid, testing::flow(1.4, 35.0), o);
  s.set_uniform(s.flow().state(0.0));
  DeformationOptions d;
  FlapDeformer def(base, geo.semi_span(), 1.4, d);
  s.begin_grid_motion();
  const double dt = 0.01;
  for (int n = 1; n <= 30; ++n) {
    const double th21 = deg2rad(5.0) * std::sin(6.7 * n * dt);
    def.advance(th21, dt);
    s.move_grid(def.points());
    s.unsteady_step(dt, RollState{});
  }
  EXPECT_GT(def.max_displacement(0), 1e-3);  // the grid really moved
  const State ref = s.flow().state(0.0);
  double worst = 0.0;
  for (int j = 0; j < s.grid().nj(); ++j)
    for (int i = 0; i < s.grid().ni(); ++i) worst = std::max(worst, (s.q(i, j, 0) - ref).norm() / ref.norm());
  std::printf("max relative deviation from the uniform state after 30 deforming steps: %.3e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

TEST(Flaps, SweptVolumesAddUpToTheVolumeChange) {
  const auto geo = testing::delta();
  Grid grid = Grid::conical(geo, testing::grid(32, 24, 1.5));
  const Grid base = grid;
  FlapDeformer def(base, geo.semi_span(), 1.4, DeformationOptions{});
  def.settle(deg2rad(8.0), 0.01, 20);
  grid.move_points(def.points());
  const SweptVolumes sw = swept_volumes(base, grid);
  double worst = 0.0;
  const int ni = grid.ni(), nj = grid.nj();
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const double net = sw.i[(i + 1) % ni + ni * j] - sw.i[i + ni * j] + sw.j[i + ni * (j + 1)] - sw.j[i + ni * j] +
                         sw.k[i + ni * (j + nj)] - sw.k[i + ni * j];
      const double dv = grid.volume(i, j, 0) - base.volume(i, j, 0);
      worst = std::max(worst, std::abs(net - dv) / base.volume(i, j, 0));
    }
  EXPECT_LT(worst, 1e-12);
}

// Deflections up to 10 degrees either way (twenty times the paper's 0.5) keep
// every cell positive; the ND iteration converges each step; the displacement
// decays from the flap to the far field.
TEST(Flaps, TenDegreeDeflectionsKeepTheGridValid) {
  const auto geo = testing::delta();
  const Grid base = Grid::conical(geo, testing::grid(64, 64, 1.5));
  for (double deg : {10.0, -10.0}) {
    FlapDeformer def(base, geo.semi_span(), 1.4, DeformationOptions{});
    DeformationReport rep;
    // Swing the flap out over one flap period as the paper's law would.
    const int steps = 200;
    for (int n = 1; n <= steps; ++n) rep = def.advance(deg2rad(deg) * std::sin(0.5 * kPi * n / steps), 0.0025);
    Grid g = base;
    ASSERT_NO_THROW(g.move_points(def.points()));
    const GridQuality q = grid_quality(g, base);
    std::printf("flap %+.0f deg: ND residual %.2e -> %.2e in %d iterations; min volume ratio %.4f, worst skew change "
                "%.4f; displacement wall %.4f, j=8 %.4f, j=32 %.2e, far %.1e\n",
                deg, rep.residual_first, rep.residual_last, rep.iterations, q.min_volume_ratio, q.worst_skew_change,
                def.max_displacement(0), def.max_displacement(8), def.max_displacement(32), def.max_displacement(63));
    EXPECT_GT(q.min_volume_ratio, 0.0);
    EXPECT_LT(rep.residual_last, rep.residual_first);
    EXPECT_LE(rep.residual_last, DeformationOptions{}.tolerance * def.max_displacement(0));
    EXPECT_LT(rep.residual_last, 1e-2 * rep.residual_first);
    double prev = def.max_displacement(0);
    for (int j : {8, 16, 32, 48}) {
      EXPECT_LT(def.max_displacement(j), prev) << "ring " << j;
      prev = def.max_displacement(j);
    }
    EXPECT_EQ(def.max_displacement(63), 0.0);
  }
}

TEST(Flaps, BadHingeFractionIsRejected) {
  DeformationOptions d;
  d.hinge_fraction = 1.2;
  EXPECT_THROW(d.validate(), InputError);
  d.hinge_fraction = 0.0;
  EXPECT_THROW(d.validate(), InputError);
}

}  // namespace
// The ND pressure term -c grad p: off (c = 0) and under a uniform pressure it changes
// nothing; under p = y with the flaps still, the grid relaxes to a bounded steady
// displacement against the gradient (u_y < 0 inside, since (M / Re_m) L u = c grad p
// with u = 0 on both boundaries), the residual converging each step.
TEST(Flaps, PressureTermDisplacesTheGridAgainstTheGradientAndStaysBounded) {
  const auto geo = testing::delta();
  const Grid base = Grid::conical(geo, testing::grid(32, 32, 1.5));
  const int ni = base.ni(), np1 = base.nj() + 1;
  std::vector<double> uniform(static_cast<size_t>(ni * np1), 0.7), ramp(uniform.size());
  for (int j = 0; j < np1; ++j)
    for (int i = 0; i < ni; ++i) {
      const Vec3& p = base.point(i, j, 0);
      ramp[static_cast<size_t>(i + ni * j)] = p.y() / p.x();
    }
  DeformationOptions off, on;
  on.pressure_coefficient = 1e-3;
  FlapDeformer a(base, geo.semi_span(), 1.4, off), b(base, geo.semi_span(), 1.4, on);
  b.set_pressure(uniform);
  for (int n = 0; n < 20; ++n) {
    a.advance(deg2rad(2.0), 0.0025);
    b.advance(deg2rad(2.0), 0.0025);
  }
  for (size_t k = 0; k < a.uy().size(); ++k) EXPECT_NEAR(a.uy()[k], b.uy()[k], 1e-14);
  FlapDeformer c(base, geo.semi_span(), 1.4, on);
  c.set_pressure(ramp);
  double prev_change = 1e300, umin = 0.0;
  DeformationReport rep;
  for (int n = 1; n <= 4000; ++n) {
    const std::vector<double> before = c.uy();
    rep = c.advance(0.0, 0.0025);
    double change = 0.0;
    for (size_t k = 0; k < before.size(); ++k) change = std::max(change, std::abs(c.uy()[k] - before[k]));
    if (n % 1000 == 0) {
      EXPECT_LT(change, prev_change) << "step " << n;  // relaxing to a steady state
      prev_change = change;
    }
  }
  for (double u : c.uy()) umin = std::min(umin, u);
  double umax_z = 0.0;
  for (double u : c.uz()) umax_z = std::max(umax_z, std::abs(u));
  std::printf("pressure term c = 1e-3, p = y: u_y min %.3e, |u_z| max %.3e, last change %.2e, residual %.2e\n", umin,
              umax_z, prev_change, rep.residual_last);
  EXPECT_LT(umin, -1e-6);
  EXPECT_GT(umin, -0.05);  // bounded: a small fraction of the section
  EXPECT_LT(prev_change, 1e-3 * std::abs(umin));
  // The wall and far field stay put.
  for (int i = 0; i < ni; ++i) {
    EXPECT_EQ(c.uy()[static_cast<size_t>(i)], 0.0);
    EXPECT_EQ(c.uy()[static_cast<size_t>(i + ni * (np1 - 1))], 0.0);
  }
}

}  // namespace wr
