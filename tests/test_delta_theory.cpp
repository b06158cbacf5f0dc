// Thin flat delta wing at small incidence: C_N slope against linear supersonic
// theory for subsonic leading edges (Stewart).  The Euler solution carries a
// small leading-edge vortex even at 1-2 degrees (sharp edges), which adds
// nonlinear lift of order Kv alpha^2 (Polhamus): 8-10 % of C_N at 1-2 degrees.
// So C_N = a alpha + b alpha^2 is fitted through alpha = 1 and 2 degrees and the
// linear coefficient a is compared with the theory.  Tolerance 5 %: the section
// is 2 % thick (linear theory is for a flat plate), the alpha^3 term left in a
// is of order b alpha^2 / a ~ 1 %, and the 64 x 64 grid's error is 1-2 %.
#include <gtest/gtest.h>

#include "core/theory/theory.hpp"
#include "tests/helpers.hpp"

namespace wr {
namespace {

double normal_force(double mach, double alpha_deg, FluxScheme scheme, FactorizationKind form) {
  const auto geo = testing::delta(0.02);
  const Grid g = Grid::conical(geo, testing::grid(64, 64, 1.5));
  SolverOptions o;
  o.max_iters = 2000;
  o.residual_drop = 6.0;
  o.scheme = scheme;
  o.factorization = form;
  FlowSolver s(g, testing::flow(mach, alpha_deg), o);
  s.solve_steady({});
  return s.loads({}, ReferenceValues{geo.planform_area(), 1.0}).CN;
}

void check_slope(double mach, double tolerance, FluxScheme scheme = FluxScheme::central,
                 FactorizationKind form = FactorizationKind::block) {
  const double c1 = normal_force(mach, 1.0, scheme, form), c2 = normal_force(mach, 2.0, scheme, form);
  const double slope = (4.0 * c1 - c2) / (2.0 * deg2rad(1.0));  // linear coefficient a
  const double theory = theory::delta_wing_lift_slope(mach, deg2rad(10.0));
  std::printf("M %.1f: CN(1) %.5f CN(2) %.5f slope %.4f theory %.4f ratio %.4f\n", mach, c1, c2, slope, theory,
              slope / theory);
  EXPECT_NEAR(slope / theory, 1.0, tolerance);
}

TEST(FlatDelta, NormalForceSlopeMatchesLinearTheoryAtMach14) { check_slope(1.4, 0.05); }
TEST(FlatDelta, NormalForceSlopeMatchesLinearTheoryAtMach2) { check_slope(2.0, 0.05); }
TEST(FlatDelta, UpwindSchemeSlopeMatchesLinearTheoryAtMach14) { check_slope(1.4, 0.05, FluxScheme::upwind); }
TEST(FlatDelta, DiagonalFormSlopeMatchesLinearTheoryAtMach14) {
  check_slope(1.4, 0.05, FluxScheme::central, FactorizationKind::diagonal);
}

}  // namespace
}  // namespace wr
