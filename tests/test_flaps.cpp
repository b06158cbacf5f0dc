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
    const Grid before = grid;
    grid.move_points(def.points());
    s.grid_moved(swept_volumes(before, grid));
    s.unsteady_step(dt, RollState{});
  }
  EXPECT_GT(def.max_displacement(0), 1e-3);  // the grid really moved
  const State ref = s.flow().state(0.0);
  double worst = 0.0;
  for (int j = 0; j < grid.nj(); ++j)
    for (int i = 0; i < grid.ni(); ++i) worst = std::max(worst, (s.q(i, j, 0) - ref).norm() / ref.norm());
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
}  // namespace wr
