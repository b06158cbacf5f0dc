#include <gtest/gtest.h>

#include "core/grid/grid.hpp"
#include "tests/helpers.hpp"

namespace wr {
namespace {

// A closed cell: outward areas and moments  int r x n dS  sum to zero, which is
// the discrete geometric conservation law for rigid rotation of the frame.
TEST(Grid, CellsAreClosedForAreasAndMoments) {
  const Grid g = Grid::conical(testing::delta(), testing::grid(32, 24, 1.5));
  double worst_s = 0.0, worst_m = 0.0;
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) {
      const Vec3 s = g.face_i(i + 1, j, 0) - g.face_i(i, j, 0) + g.face_j(i, j + 1, 0) - g.face_j(i, j, 0) +
                     g.face_k(i, j, 1) - g.face_k(i, j, 0);
      const Vec3 m = g.moment_i(i + 1, j, 0) - g.moment_i(i, j, 0) + g.moment_j(i, j + 1, 0) -
                     g.moment_j(i, j, 0) + g.moment_k(i, j, 1) - g.moment_k(i, j, 0);
      const double scale = g.face_k(i, j, 0).norm();
      worst_s = std::max(worst_s, s.norm() / scale);
      worst_m = std::max(worst_m, m.norm() / scale);
    }
  EXPECT_LT(worst_s, 1e-12);
  EXPECT_LT(worst_m, 1e-12);
}

TEST(Grid, PlanarQuadMomentIsCentroidCrossArea) {
  // A planar trapezium: int r x n dS = (area centroid) x S exactly.
  const Vec3 p0(0, 0, 0), p1(2, 0, 0), p2(1.5, 1, 0), p3(0.5, 1, 0);
  Vec3 S, m;
  quad_metrics(p0 + Vec3(0, 0, 1), p1 + Vec3(0, 0, 1), p2 + Vec3(0, 0, 1), p3 + Vec3(0, 0, 1), S, m);
  const double area = 0.5 * (2.0 + 1.0) * 1.0;
  const double yc = (1.0 / 3.0) * (2.0 * 1.0 + 2.0) / (2.0 + 1.0);  // trapezium centroid height
  const Vec3 c(1.0, yc, 1.0);
  EXPECT_NEAR(S.z(), area, 1e-14);
  EXPECT_LT((m - c.cross(S)).norm(), 1e-14);
}

TEST(Grid, SectionVolumeMatchesTheAnnulus) {
  // Cone grid between the circle r_c and the outer circle: the layer volume is
  // the frustum annulus, up to polygon (chord) error of the circles.
  const auto geo = testing::cone(10.0);
  auto opt = testing::grid(256, 16, 1.0, 1.0);
  const Grid g = Grid::conical(geo, opt);
  double v = 0.0;
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) v += g.volume(i, j, 0);
  const double rc = std::tan(deg2rad(10.0)), d = opt.axial_step;
  const double frustum = kPi / 3.0 * ((1 + d) * (1 + d) * (1 + d) - 1.0);
  const double exact = frustum * (1.0 - rc * rc);
  const double polygon = std::sin(2 * kPi / 256) / (2 * kPi / 256);
  EXPECT_NEAR(v / exact, polygon, 1e-6);
}

TEST(Grid, RejectsBadOptions) {
  auto o = testing::grid(-4, 64, 1.5);
  EXPECT_THROW(o.validate(), InputError);
  o = testing::grid(64, 64, 0.2);  // inside the wing
  EXPECT_THROW(Grid::conical(testing::delta(), o), InputError);
}

}  // namespace
}  // namespace wr
