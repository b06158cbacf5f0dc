// The Hopf finder on models with known bifurcations: a Van der Pol-type
// oscillator (supercritical: a stable cycle of amplitude 2 sqrt(mu) is born) and
// one with a destabilising cubic and a stabilising quintic damping (subcritical:
// an unstable small cycle and a stable large one for mu < 0).
#include <gtest/gtest.h>

#include <cmath>

#include "core/types.hpp"
#include "fitting/hopf.hpp"
#include "fitting/reduced_flap.hpp"

namespace wr::fitting {
namespace {

// theta'' - (mu + c4 theta^2 + c8 theta^4) theta' + theta = 0 as a reduced model
// (a2 = mu, a4 = c4 on th^2 th', a8 = c8 on th^4 th'; I = k = 1, lambda = 0).
ReducedModel oscillator(double mu, double c4, double c8) {
  ReducedModel m;
  m.inertia = 1.0;
  m.stiffness = 1.0;
  m.a[1] = mu;
  m.a[3] = c4;
  m.a[7] = c8;
  return m;
}

TEST(Hopf, VanDerPolTypeIsSupercriticalAtZero) {
  const HopfPoint h = find_hopf([](double mu) { return oscillator(mu, -1.0, 0.0); }, -0.3, 0.5);
  ASSERT_TRUE(h.found);
  EXPECT_NEAR(h.parameter, 0.0, 1e-12);
  EXPECT_NEAR(h.frequency, 1.0, 1e-12);
  EXPECT_NEAR(h.c3, -1.0 / 8.0, 1e-9);  // dA/dt = mu A / 2 - A^3 / 8
  EXPECT_NEAR(h.c5, 0.0, 1e-9);
  EXPECT_TRUE(h.supercritical);
  EXPECT_NEAR(h.growth_slope, 0.5, 1e-6);
  // The cycle born there: amplitude 2 sqrt(mu) for small mu (the Poincare solver).
  const auto lcs = find_limit_cycles(oscillator(0.01, -1.0, 0.0), 0.02, 1.0);
  ASSERT_EQ(lcs.size(), 1u);
  EXPECT_TRUE(lcs[0].stable);
  EXPECT_NEAR(lcs[0].amplitude, 0.2, 0.002);
}

TEST(Hopf, CubicDestabilisingDampingIsSubcritical) {
  const HopfPoint h = find_hopf([](double mu) { return oscillator(mu, 1.0, -1.0); }, -0.4, 0.3);
  ASSERT_TRUE(h.found);
  EXPECT_NEAR(h.parameter, 0.0, 1e-12);
  EXPECT_NEAR(h.c3, 1.0 / 8.0, 1e-9);    // + A^3 / 8
  EXPECT_NEAR(h.c5, -1.0 / 16.0, 1e-9);  // - A^5 / 16
  EXPECT_FALSE(h.supercritical);
  // Below the point, mu = -0.01: mu / 2 + A^2 / 8 - A^4 / 16 = 0 gives an unstable
  // cycle at 0.2020 and a stable one at 1.3996 (to averaging's accuracy).
  const auto lcs = find_limit_cycles(oscillator(-0.01, 1.0, -1.0), 0.05, 2.0);
  ASSERT_EQ(lcs.size(), 2u);
  EXPECT_FALSE(lcs[0].stable);
  EXPECT_NEAR(lcs[0].amplitude, 0.2020, 0.005);
  EXPECT_TRUE(lcs[1].stable);
  EXPECT_NEAR(lcs[1].amplitude, 1.3996, 0.05);
}

TEST(Hopf, DampingFamilyCrossesWhereLambdaEqualsTheAerodynamicDamping) {
  ReducedModel base = oscillator(0.0, -1.0, 0.0);
  base.a[1] = 0.0122;
  base.a[0] = -0.0627;
  base.inertia = 0.02;
  base.stiffness = 0.0;
  const HopfPoint h = find_hopf(
      [&](double lambda) {
        ReducedModel m = base;
        m.damping = lambda;
        return m;
      },
      0.0, 0.05);
  ASSERT_TRUE(h.found);
  EXPECT_NEAR(h.parameter, 0.0122, 1e-12);
  EXPECT_NEAR(h.frequency, std::sqrt(0.0627 / 0.02), 1e-12);
  EXPECT_LT(h.growth_slope, 0.0);  // more damping, slower growth
}

TEST(Hopf, NoCrossingOrASaddleIsNotAHopfPoint) {
  EXPECT_FALSE(find_hopf([](double mu) { return oscillator(mu, -1.0, 0.0); }, 0.1, 0.5).found);
  EXPECT_FALSE(find_hopf(
                   [](double mu) {
                     ReducedModel m = oscillator(mu, -1.0, 0.0);
                     m.stiffness = -1.0;  // theta = 0 a saddle
                     return m;
                   },
                   -0.3, 0.5)
                   .found);
}

}  // namespace
}  // namespace wr::fitting

namespace wr::fitting {
namespace {

// The reduced model with the feedback law: with linear aerodynamics (a1, a2), a
// flap moment f1 theta21 and a massless flap, PD feedback places the poles of
// I s^2 + (lambda - a2 + f1 Kd) s + (k - a1 + f1 Kp) = 0: a rocking wing
// (a2 > lambda) is stabilised at the predicted rate.
TEST(ReducedFeedback, PdLawStabilisesTheRockAtThePredictedRate) {
  FlapReducedModel m;
  m.aero.a[0] = -0.0627;
  m.aero.a[1] = 0.0122;
  m.aero.f[0] = 0.05;
  m.roll.inertia = 0.02;
  m.roll.damping = 0.0;
  m.roll.stiffness = 0.0;
  m.props.ixx1 = 0.02;  // no flap mass: Eq. 15 is I th'' = C_r - lambda th' - k th
  FeedbackGains g;
  g.kd = 0.8;
  const double I = 0.02, c1 = -m.aero.f[0] * g.kd + m.aero.a[1], c0 = 0.0627;
  const double sigma = 0.5 * c1 / I, omega = std::sqrt(c0 / I - sigma * sigma);
  const FlapResponse r = simulate(m, FlapFeedback(g, 1e-3), RollMotion{0.1, 0.0, 0.0}, 0.0, 12.0, 1e-3);
  ASSERT_FALSE(r.diverged);
  std::vector<std::pair<double, double>> peaks;
  for (size_t i = 1; i + 1 < r.theta.size(); ++i)
    if (r.theta[i] > r.theta[i - 1] && r.theta[i] >= r.theta[i + 1]) peaks.push_back({r.t[i], r.theta[i]});
  ASSERT_GE(peaks.size(), 3u);
  const double s = std::log(peaks[2].second / peaks[1].second) / (peaks[2].first - peaks[1].first);
  const double w = 2.0 * kPi / (peaks[2].first - peaks[1].first);
  std::printf("closed loop: sigma %.5f (theory %.5f), omega %.5f (theory %.5f)\n", s, sigma, w, omega);
  EXPECT_LT(s, 0.0);
  EXPECT_NEAR(s / sigma, 1.0, 0.02);
  EXPECT_NEAR(w / omega, 1.0, 0.002);
  // The flap follows -Kd theta' (no limits, no lag, no delay) to the sampling.
  for (size_t i = 10; i < 2000; ++i) EXPECT_NEAR(r.flap[i], -g.kd * r.rate[i - 1], 2e-3 * g.kd * 0.35);
}

}  // namespace
}  // namespace wr::fitting
