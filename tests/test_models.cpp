#include <gtest/gtest.h>

#include "fitting/roll_moment_model.hpp"
#include "core/dynamics/flap_law.hpp"
#include "core/types.hpp"

namespace wr {
namespace {

TEST(RollMomentModel, SplitSumsToTheModel) {
  fitting::Coefficients a;
  for (int n = 0; n < 12; ++n) a[n] = 0.1 * (n + 1) * (n % 2 ? -1 : 1);
  for (double th : {-0.6, 0.1, 0.7})
    for (double d : {-1.3, 0.0, 0.4}) {
      const auto s = fitting::split(a, th, d);
      EXPECT_NEAR(s.restoring + s.damping, fitting::evaluate(a, th, d), 1e-14);
    }
}

TEST(FlapLaw, DerivativesMatchFiniteDifferences) {
  for (auto decay : {FlapDecay::none, FlapDecay::decaying, FlapDecay::exponential}) {
    FlapLaw law{decay, deg2rad(-0.5), 6.7, 13.02, 2.0, 0.7};  // decaying rate r = 0.7
    const double t = 14.1, h = 1e-5;
    const auto m = evaluate(law, t);
    const auto mp = evaluate(law, t + h), mm = evaluate(law, t - h);
    EXPECT_NEAR(m.rate, (mp.angle - mm.angle) / (2 * h), 1e-8);
    EXPECT_NEAR(m.acceleration, (mp.rate - mm.rate) / (2 * h), 1e-7);
  }
}

// Eq. 14 reduces to Eq. 15 as the angles go to zero: the difference of the two
// accelerations falls as the square of the angle scale.
TEST(WingFlap, NonlinearEquationReducesToTheLinearOne) {
  const auto p = WingFlapProperties::uniform_plate(0.02, std::tan(deg2rad(10.0)), 0.76);
  double prev = 0.0;
  for (double e : {1e-1, 1e-2, 1e-3}) {
    const FlapMotion f{0.5 * e, 6.7 * e, -40.0 * e};
    const double lin = wing_flap_acceleration(p, FlapModel::linear, 0.2, 0.74, e, 3.0 * e, 0.01 * e, f);
    const double non = wing_flap_acceleration(p, FlapModel::nonlinear, 0.2, 0.74, e, 3.0 * e, 0.01 * e, f);
    const double rel = std::abs(non - lin) / std::abs(lin);
    if (prev > 0.0) {
      EXPECT_NEAR(std::log10(prev / rel), 2.0, 0.1);
    }
    prev = rel;
  }
  EXPECT_LT(prev, 1e-5);
}

TEST(WingFlap, UniformPlateGivesTheCompositeInertiaWithFlapsStill) {
  const auto p = WingFlapProperties::uniform_plate(0.02, std::tan(deg2rad(10.0)), 0.76);
  EXPECT_NO_THROW(p.validate());
  // With theta21 = 0 and no flap motion Eq. 15 is Eq. 16 with I = 0.02.
  const double acc = wing_flap_acceleration(p, FlapModel::linear, 0.2, 0.74, 0.1, 0.3, 0.05, FlapMotion{0, 0, 0});
  EXPECT_NEAR(acc, (0.05 - 0.2 * 0.3 - 0.74 * 0.1) / 0.02, 1e-12);
  EXPECT_GT(p.ixx2, 0.0);
  EXPECT_GT(p.m2, 0.0);
}

}  // namespace
}  // namespace wr
