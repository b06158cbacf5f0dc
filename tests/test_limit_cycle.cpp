// Limit-cycle analysis on histories whose answer is known.
#include <gtest/gtest.h>

#include <cmath>

#include "core/dynamics/limit_cycle.hpp"
#include "core/types.hpp"

namespace wr {
namespace {

// theta = m + A(t) sin(w t), A growing to A_inf: the settled figures are exact.
TEST(LimitCycle, RecoversAmplitudePeriodAndMeanOfASaturatingOscillation) {
  const double w = 1.78, Ainf = 40.0, m = -0.5, tau = 4.0;
  std::vector<double> t, th;
  for (int i = 0; i <= 16000; ++i) {
    const double tt = i * 0.0025;
    t.push_back(tt);
    th.push_back(m + Ainf * std::tanh(tt / tau) * std::sin(w * tt));
  }
  const LimitCycle lc = analyse_limit_cycle(t, th);
  ASSERT_TRUE(lc.limit_cycle);
  EXPECT_NEAR(lc.period, 2 * kPi / w, 1e-4);
  EXPECT_NEAR(lc.frequency, w, 1e-4);
  EXPECT_NEAR(lc.amplitude, Ainf, 1e-3);
  EXPECT_NEAR(lc.theta_max, m + Ainf, 1e-3);
  EXPECT_NEAR(lc.theta_min, m - Ainf, 1e-3);
  EXPECT_NEAR(lc.theta_mean, m, 1e-3);
  // tanh(t/4) is within 0.5 % cycle to cycle once 1 - tanh < ~0.3 %: t ~ 13-16.
  EXPECT_GT(lc.t_limit_cycle, 8.0);
  EXPECT_LT(lc.t_limit_cycle, 20.0);
}

TEST(LimitCycle, DecayingOscillationIsNoLimitCycle) {
  std::vector<double> t, th;
  for (int i = 0; i <= 8000; ++i) {
    const double tt = i * 0.005;
    t.push_back(tt);
    th.push_back(10.0 * std::exp(-0.1 * tt) * std::cos(3.0 * tt));
  }
  const LimitCycle lc = analyse_limit_cycle(t, th);
  EXPECT_FALSE(lc.limit_cycle);
  EXPECT_GT(lc.cycles, 10);
  EXPECT_NEAR(lc.period, 2 * kPi / 3.0, 1e-3);
  EXPECT_NEAR(lc.growth_rate, -0.1, 2e-3);  // the envelope's rate
}

TEST(LimitCycle, GrowingOscillationIsNoLimitCycleUntilItSaturates) {
  // A slowly growing oscillation (cycle-to-cycle growth 1.1 %, above the 0.5 %
  // tolerance) is not a limit cycle ...
  std::vector<double> t, th;
  for (int i = 0; i <= 8000; ++i) {
    const double tt = i * 0.005;
    t.push_back(tt);
    th.push_back(2.0 * std::exp(0.005 * tt) * std::sin(3.0 * tt));
  }
  EXPECT_FALSE(analyse_limit_cycle(t, th).limit_cycle);
  // ... and the same signal saturating (a logistic envelope) becomes one once the
  // growth per cycle falls below the tolerance.
  t.clear();
  th.clear();
  for (int i = 0; i <= 16000; ++i) {
    const double tt = i * 0.005;
    const double envelope = 20.0 / (1.0 + 9.0 * std::exp(-0.3 * tt));
    t.push_back(tt);
    th.push_back(envelope * std::sin(3.0 * tt));
  }
  const LimitCycle lc = analyse_limit_cycle(t, th);
  EXPECT_TRUE(lc.limit_cycle);
  EXPECT_NEAR(lc.amplitude, 20.0, 0.05);
  EXPECT_GT(lc.t_limit_cycle, 10.0);  // not before the envelope has flattened
}

TEST(LimitCycle, RoundOffWigglesAfterADecayAreNotCycles) {
  std::vector<double> t, th;
  for (int i = 0; i <= 4000; ++i) {
    const double tt = i * 0.005;
    t.push_back(tt);
    const double decayed = 5.0 * std::exp(-2.0 * tt) * std::cos(6.0 * tt);
    th.push_back(decayed + 1e-14 * std::sin(90.0 * tt));  // dies into noise at 1e-14
  }
  const LimitCycle lc = analyse_limit_cycle(t, th);
  EXPECT_FALSE(lc.limit_cycle);
  EXPECT_NEAR(lc.period, 2 * kPi / 6.0, 0.05);
}

TEST(LimitCycle, TooShortOrMonotoneHistoryGivesNothing) {
  const LimitCycle a = analyse_limit_cycle({0, 1, 2}, {0, 1, 2});
  EXPECT_FALSE(a.limit_cycle);
  std::vector<double> t, th;
  for (int i = 0; i < 100; ++i) {
    t.push_back(i);
    th.push_back(i * 0.1);
  }
  EXPECT_EQ(analyse_limit_cycle(t, th).cycles, 0);
}

}  // namespace
}  // namespace wr
