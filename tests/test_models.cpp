#include <gtest/gtest.h>

#include "fitting/roll_moment_model.hpp"
#include "optim/flap_law.hpp"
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
  for (auto decay : {optim::FlapDecay::none, optim::FlapDecay::decaying, optim::FlapDecay::exponential}) {
    optim::FlapLaw law{decay, deg2rad(-0.5), 6.7, 13.02, 2.0};
    const double t = 14.1, h = 1e-5;
    const auto m = optim::evaluate(law, t);
    const auto mp = optim::evaluate(law, t + h), mm = optim::evaluate(law, t - h);
    EXPECT_NEAR(m.rate, (mp.angle - mm.angle) / (2 * h), 1e-8);
    EXPECT_NEAR(m.acceleration, (mp.rate - mm.rate) / (2 * h), 1e-7);
  }
}

}  // namespace
}  // namespace wr
