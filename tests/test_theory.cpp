#include <gtest/gtest.h>

#include "core/theory/theory.hpp"
#include "core/types.hpp"

namespace wr {
namespace {

// The Taylor-Maccoll solution tends to the Mach wave as the cone vanishes, and
// its shock is weaker than the wedge's of the same angle (3-D relief).
TEST(Theory, TaylorMaccollLimitsAndOrdering) {
  const auto thin = theory::taylor_maccoll(2.0, deg2rad(0.5));
  ASSERT_TRUE(thin.ok);
  EXPECT_NEAR(thin.shock_angle, std::asin(0.5), deg2rad(0.3));
  const auto c = theory::taylor_maccoll(2.0, deg2rad(10.0));
  ASSERT_TRUE(c.ok);
  // A wedge of 10 degrees at M 2 has a 39.3-degree shock: solve it by bisection here.
  double lo = std::asin(0.5), hi = deg2rad(64.0);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (theory::oblique_shock_deflection(2.0, mid, 1.4) < deg2rad(10.0) ? lo : hi) = mid;
  }
  EXPECT_LT(c.shock_angle, lo);
  EXPECT_GT(c.shock_angle, std::asin(0.5));
  EXPECT_GT(c.surface_cp, 0.0);
  EXPECT_FALSE(theory::taylor_maccoll(1.2, deg2rad(35.0)).ok);  // detached
}

TEST(Theory, StewartSlopeTendsToSlenderWingTheory) {
  // Mach 1: beta = 0, E(1) = 1, slope = 2 pi tan(eps) = pi AR / 2.
  const double eps = deg2rad(10.0);
  EXPECT_NEAR(theory::delta_wing_lift_slope(1.0, eps), 2 * kPi * std::tan(eps), 1e-12);
  // Sonic leading edge: beta tan(eps) = 1, E(0) = pi/2, slope = 4 tan(eps).
  const double msonic = std::sqrt(1.0 + 1.0 / (std::tan(eps) * std::tan(eps)));
  EXPECT_NEAR(theory::delta_wing_lift_slope(msonic * (1 - 1e-12), eps), 4 * std::tan(eps), 1e-5);
  EXPECT_TRUE(std::isnan(theory::delta_wing_lift_slope(msonic * 1.01, eps)));
}

}  // namespace
}  // namespace wr
