// Roll dynamics alone: RK4 against the exact damped oscillator.
#include <gtest/gtest.h>

#include <cmath>

#include "core/dynamics/flow_mode.hpp"
#include "core/dynamics/forced_roll.hpp"
#include "core/dynamics/roll_dynamics.hpp"

namespace wr {
namespace {

// Underdamped I th'' + l th' + k th = C (constant), th(0) = th0, th'(0) = 0.
double exact(const RollDynamics& d, double C, double th0, double t) {
  const double s = C / d.stiffness;  // static deflection
  const double z = d.damping / (2 * d.inertia), w0 = std::sqrt(d.stiffness / d.inertia);
  const double wd = std::sqrt(w0 * w0 - z * z);
  const double A = th0 - s;
  return s + A * std::exp(-z * t) * (std::cos(wd * t) + z / wd * std::sin(wd * t));
}

double error_at(const RollDynamics& d, double dt, double T) {
  RollMotion m{0.3, 0.0, 0.0};
  const double C = 0.05;
  const int n = static_cast<int>(std::lround(T / dt));
  for (int s = 0; s < n; ++s) m = rk4_step(d, m, s * dt, dt, [&](double) { return C; });
  return std::abs(m.theta - exact(d, C, 0.3, T));
}

TEST(RollDynamics, RungeKuttaIsFourthOrderOnTheDampedOscillator) {
  const RollDynamics d{0.02, 0.2, 0.74};  // the paper's conical case
  const double e1 = error_at(d, 0.01, 2.0), e2 = error_at(d, 0.005, 2.0), e3 = error_at(d, 0.0025, 2.0);
  const double p1 = std::log2(e1 / e2), p2 = std::log2(e2 / e3);
  std::printf("errors %.3e %.3e %.3e, orders %.2f %.2f\n", e1, e2, e3, p1, p2);
  EXPECT_NEAR(p1, 4.0, 0.3);
  EXPECT_NEAR(p2, 4.0, 0.3);
}

TEST(RollDynamics, UndampedEnergyDriftIsSmallAndFallsWithTheStep) {
  const RollDynamics d{0.02, 0.0, 0.74};
  auto drift = [&](double dt) {
    RollMotion m{0.5, 0.0, 0.0};
    auto energy = [&](const RollMotion& x) { return 0.5 * d.inertia * x.rate * x.rate + 0.5 * d.stiffness * x.theta * x.theta; };
    const double e0 = energy(m);
    for (int s = 0; s < static_cast<int>(40.0 / dt); ++s) m = rk4_step(d, m, s * dt, dt, [](double) { return 0.0; });
    return std::abs(energy(m) / e0 - 1.0);
  };
  const double a = drift(0.0025), b = drift(0.00125);
  std::printf("relative energy drift over t = 40: %.3e (dt 0.0025), %.3e (dt 0.00125)\n", a, b);
  EXPECT_LT(a, 1e-5);
  // RK4 on the harmonic oscillator: |g|^2 = 1 - (w h)^6 / 72 per step, so the drift over
  // a fixed time falls as h^5.
  EXPECT_NEAR(std::log2(a / b), 5.0, 0.3);
}

}  // namespace
}  // namespace wr

// Forced-roll derivatives recovered from analytic moment histories.

namespace wr {
namespace {

struct Forced {
  std::vector<double> t, theta, cr;
};

// theta = A sin(w t); C_r = m + a theta + b theta' (+ c theta^3), sampled every dt,
// with a decaying transient e^{-t} in the first cycle.
Forced forced(double A, double w, double m, double a, double b, double c, double t_end, double dt) {
  Forced f;
  for (int n = 0; n * dt <= t_end + 1e-12; ++n) {
    const double t = n * dt, th = A * std::sin(w * t), om = A * w * std::cos(w * t);
    f.t.push_back(t);
    f.theta.push_back(th);
    f.cr.push_back(m + a * th + b * om + c * th * th * th + 0.01 * std::exp(-3.0 * t));
  }
  return f;
}

TEST(ForcedRoll, RecoversTheInPhaseAndOutOfPhaseDerivatives) {
  const double A = deg2rad(2.0), w = 3.0, T = 2 * kPi / w;
  const Forced f = forced(A, w, 1e-3, 0.030, -0.028, 0.0, 5 * T, 0.0025);
  ForcedRollAnalysisOptions o;
  o.skip_cycles = 2;
  const ForcedRollDerivatives d = analyse_forced_roll(f.t, f.cr, f.theta, A, w, o);
  ASSERT_TRUE(d.ok);
  EXPECT_EQ(d.cycles_used, 3);
  EXPECT_NEAR(d.t_start, 2 * T, 1e-12);
  EXPECT_NEAR(d.Cr_theta, 0.030, 1e-5);
  EXPECT_NEAR(d.Cr_thetadot, -0.028, 1e-5);
  EXPECT_NEAR(d.Cr_mean, 1e-3, 1e-6);
  // The work over a cycle of the linear model: pi A^2 w b (negative: damping).
  EXPECT_NEAR(d.energy_per_cycle, kPi * A * A * w * -0.028, 1e-3 * std::abs(kPi * A * A * w * 0.028));
  EXPECT_LT(d.cycle_change, 1e-3);
  ASSERT_EQ(d.cycle_thetadot.size(), 3u);
}

TEST(ForcedRoll, NegativeDampingFeedsTheMotionAndTheTransientShowsInTheCycleChange) {
  const double A = deg2rad(2.0), w = 2.0, T = 2 * kPi / w;
  const Forced f = forced(A, w, 0.0, -0.032, 0.016, 0.0, 4 * T, 0.0025);
  ForcedRollAnalysisOptions o;
  o.skip_cycles = 0;
  o.use_cycles = 2;  // the last two of four
  const ForcedRollDerivatives d = analyse_forced_roll(f.t, f.cr, f.theta, A, w, o);
  EXPECT_EQ(d.cycles_used, 2);
  EXPECT_NEAR(d.Cr_thetadot, 0.016, 1e-5);
  EXPECT_GT(d.energy_per_cycle, 0.0);
  ForcedRollAnalysisOptions all;
  all.skip_cycles = 0;
  const ForcedRollDerivatives first = analyse_forced_roll(f.t, f.cr, f.theta, A, w, all);
  EXPECT_EQ(first.cycles_used, 4);
  // With the transient in the first cycle the first-cycle value differs.
  EXPECT_GT(std::abs(first.cycle_thetadot[0] - 0.016), 1e-3);
}

TEST(ForcedRoll, AtLargeAmplitudeTheEnergyCountsTheNonlinearMoment) {
  // A cubic moment c theta^3 is in phase: it changes Cr_theta (by 3/4 c A^2) but does
  // no work over a cycle.
  const double A = deg2rad(40.0), w = 2.0, T = 2 * kPi / w;
  const Forced f = forced(A, w, 0.0, 0.02, 0.01, 0.05, 3 * T, 0.001);
  const ForcedRollDerivatives d = analyse_forced_roll(f.t, f.cr, f.theta, A, w);
  EXPECT_NEAR(d.Cr_theta, 0.02 + 0.75 * 0.05 * A * A, 1e-5);
  EXPECT_NEAR(d.Cr_thetadot, 0.01, 1e-5);
  EXPECT_NEAR(d.energy_per_cycle, kPi * A * A * w * 0.01, 1e-3 * kPi * A * A * w * 0.01);
}

TEST(ForcedRoll, TooShortAHistoryIsNotAnalysed) {
  const double A = deg2rad(2.0), w = 3.0, T = 2 * kPi / w;
  const Forced f = forced(A, w, 0, 0.03, -0.03, 0, 1.5 * T, 0.0025);
  EXPECT_FALSE(analyse_forced_roll(f.t, f.cr, f.theta, A, w).ok);  // one cycle, and it is skipped
}

}  // namespace
}  // namespace wr

namespace wr {
namespace {

TEST(FlowMode, RecoversTheDecayRateAndFrequencyOfADampedSinusoid) {
  std::vector<double> t, x;
  for (int i = 0; i <= 4800; ++i) {
    const double tt = 0.0025 * i;
    t.push_back(tt);
    x.push_back(2e-4 + 1.9e-3 * std::exp(-1.5 * tt) * std::cos(2.3 * tt + 0.4));
  }
  const FlowMode m = analyse_flow_mode(t, x, 1.0);
  ASSERT_TRUE(m.ok);
  EXPECT_TRUE(m.oscillatory);
  EXPECT_NEAR(m.growth_rate, -1.5, 1e-6);
  EXPECT_NEAR(m.frequency, 2.3, 1e-6);
  EXPECT_LT(m.fit_rms, 1e-8);
}

TEST(FlowMode, ASumOfExponentialsGivesItsSlowerRate) {
  std::vector<double> t, x;
  for (int i = 0; i <= 4000; ++i) {
    const double tt = 0.0025 * i;
    t.push_back(tt);
    x.push_back(1e-3 * std::exp(-0.7 * tt) - 3e-3 * std::exp(-4.0 * tt));
  }
  const FlowMode m = analyse_flow_mode(t, x, 0.0);
  ASSERT_TRUE(m.ok);
  EXPECT_FALSE(m.oscillatory);
  EXPECT_NEAR(m.growth_rate, -0.7, 1e-6);
  EXPECT_EQ(m.frequency, 0.0);
}

}  // namespace
}  // namespace wr
