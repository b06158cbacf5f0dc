// Moving the far field: the characteristic boundary lets the outer radius be
// small; doubling it must change C_N at alpha 35, M 1.4 by less than 0.5 %.
#include <gtest/gtest.h>

#include "tests/helpers.hpp"

namespace wr {
namespace {

double normal_force(double outer) {
  const auto geo = testing::delta();
  // Same wall spacing and radial resolution near the body: the doubled domain
  // gets more points in j.
  const int nj = outer > 2.0 ? 76 : 64;
  const Grid g = Grid::conical(geo, testing::grid(64, nj, outer, outer > 2.0 ? 4.6 : 3.5));
  SolverOptions o;
  o.max_iters = 1500;
  o.residual_drop = 5.0;  // the symmetric state; see docs/validation.md on its stability
  FlowSolver s(g, testing::flow(1.4, 35.0), o);
  const auto rep = s.solve_steady({});
  EXPECT_GT(rep.drop(), 4.9);
  return s.loads({}, ReferenceValues{geo.planform_area(), 1.0}).CN;
}

TEST(FarField, DoublingTheOuterRadiusChangesNormalForceLittle) {
  const double c1 = normal_force(1.5), c2 = normal_force(3.0);
  std::printf("CN(R = 1.5) = %.6f, CN(R = 3.0) = %.6f, change %.4f %%\n", c1, c2, 100 * (c2 / c1 - 1));
  EXPECT_LT(std::abs(c2 / c1 - 1.0), 0.005);
}

}  // namespace
}  // namespace wr
