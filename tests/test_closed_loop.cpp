// Linear analysis of the feedback loop (fitting/closed_loop.hpp): closed-loop
// eigenvalues against the characteristic polynomial of analytic plants, the loop
// gain and its margins against a plant with known margins, and the margins'
// meaning checked by the eigenvalues themselves.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>

#include "core/types.hpp"
#include "fitting/closed_loop.hpp"

using namespace wr;
using namespace wr::fitting;
using cd = std::complex<double>;

namespace {

// A plant without flap inertia: theta'' = (a1 - k) theta + (a2 - lambda) theta' + f1 d.
FlapReducedModel plant(double a1, double a2, double f1) {
  FlapReducedModel m;
  m.roll = RollDynamics{1.0, 0.0, 0.0};
  m.aero.a[0] = a1;
  m.aero.a[1] = a2;
  m.aero.f[0] = f1;
  m.props = WingFlapProperties{1.0, 0.0, 0.0, 0.0, 0.0};
  return m;
}

// Roots of a polynomial (coefficients highest power first) by the companion matrix.
std::vector<cd> roots(std::vector<double> c) {
  const int n = static_cast<int>(c.size()) - 1;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) C(0, j) = -c[static_cast<size_t>(j + 1)] / c[0];
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(C);
  std::vector<cd> r;
  for (int i = 0; i < n; ++i) r.push_back(es.eigenvalues()(i));
  return r;
}

void expect_same_set(std::vector<cd> a, std::vector<cd> b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (const cd& x : a) {
    auto it = std::min_element(b.begin(), b.end(), [&](const cd& p, const cd& q) { return std::abs(p - x) < std::abs(q - x); });
    EXPECT_LT(std::abs(*it - x), tol) << x << " vs " << *it;
    b.erase(it);
  }
}

}  // namespace

TEST(ClosedLoop, EigenvaluesOfPdWithoutLagAreTheQuadraticsRoots) {
  // theta'' = -4 theta + 0.4 theta' - 1.5 d, d = -(Kp theta + Kd theta'):
  // s^2 - (0.4 + 1.5 Kd) s + (4 - 1.5 Kp) = 0.
  const FlapReducedModel m = plant(-4.0, 0.4, -1.5);
  FeedbackGains g;
  g.kp = 0.8;
  g.kd = -1.2;
  const auto ev = closed_loop_eigenvalues(m, g);
  expect_same_set(ev, roots({1.0, -(0.4 + 1.5 * g.kd), 4.0 - 1.5 * g.kp}), 1e-9);
  // Uncontrolled: growing at 0.2 (the damping's sign).
  const auto open = closed_loop_eigenvalues(m, FeedbackGains{});
  ASSERT_EQ(open.size(), 2u);
  EXPECT_NEAR(open[0].real(), 0.2, 1e-9);
}

TEST(ClosedLoop, LagIntegralAndFlapRateTermsMatchTheCharacteristicPolynomial) {
  // With an actuator lag tau d' = u - d, Ki, the flap-rate term f2 and the
  // flap's inertial coupling A (here f3 - A = -c): multiply out
  // s (tau s + 1)(Ie s^2 - b s - a) + (f1 + f2 s - c s^2) (Kp s + Kd s^2 + Ki) = 0.
  FlapReducedModel m = plant(-3.0, 0.3, -1.0);
  m.aero.f[1] = -0.2;
  m.aero.f[2] = -0.05;  // f3
  // Flap inertia: A = 2 ixx2 - m2 l2^2 / 2 - m2 l1 l2 with ixx2 = 0.1, m2 = 0: A = 0.2.
  m.props = WingFlapProperties{0.8, 0.1, 0.0, 0.0, 0.0};
  const double Ie = 0.8 + 0.2, A = 0.2, c = -(m.aero.f[2] - A);
  FeedbackGains g;
  g.kp = 0.5, g.kd = -0.7, g.ki = 0.2, g.lag = 0.3;
  const double a = -3.0, b = 0.3, tau = g.lag, f1 = -1.0, f2 = -0.2;
  // s (tau s + 1)(Ie s^2 - b s - a) = tau Ie s^4 + (Ie - tau b) s^3 + (-b - tau a) s^2 - a s
  // (f1 + f2 s - c s^2)(Kd s^2 + Kp s + Ki)
  std::vector<double> p = {tau * Ie, Ie - tau * b, -b - tau * a, -a, 0.0};
  const double q1[3] = {-c, f2, f1}, q2[3] = {g.kd, g.kp, g.ki};  // s^2, s, 1
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p[static_cast<size_t>(i + j)] += q1[i] * q2[j];
  expect_same_set(closed_loop_eigenvalues(m, g), roots(p), 1e-8);
}

TEST(ClosedLoop, MarginsOfAKnownLoop) {
  // theta'' = -theta' + d (lambda 1, f1 1), rate feedback d = -Kd theta'(t - T):
  // L(s) = Kd e^{-sT} / (s + 1).  With Kd = 2: |L| = 1 at w = sqrt(3), phase
  // -60 deg - w T; phase margin 120 deg - w T; delay margin 2 pi / 3 / sqrt(3) - T.
  FlapReducedModel m = plant(0.0, 0.0, 1.0);
  m.roll.damping = 1.0;
  m.roll.stiffness = 1e-9;  // theta itself is neutral; a tiny spring keeps M regular
  FeedbackGains g;
  g.kd = 2.0;
  g.delay = 0.2;
  const cd L = loop_gain(m, g, std::sqrt(3.0));
  EXPECT_NEAR(std::abs(L), 1.0, 1e-6);
  EXPECT_NEAR(std::arg(L), -kPi / 3.0 - std::sqrt(3.0) * 0.2, 1e-6);
  const LoopMargins r = loop_margins(m, g);
  ASSERT_TRUE(r.has_crossover);
  EXPECT_NEAR(r.crossover_frequency, std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(r.phase_margin_deg, 120.0 - rad2deg(std::sqrt(3.0) * 0.2), 1e-4);
  EXPECT_NEAR(r.delay_margin, 2.0 * kPi / 3.0 / std::sqrt(3.0) - 0.2, 1e-6);
  // The upper gain margin: the phase reaches -180 deg where atan(w) + w T = pi.
  double w = 2.0;
  for (int it = 0; it < 100; ++it) w -= (std::atan(w) + 0.2 * w - kPi) / (1.0 / (1.0 + w * w) + 0.2);
  EXPECT_NEAR(r.gain_high, std::sqrt(1.0 + w * w) / 2.0, 1e-6);
}

TEST(ClosedLoop, MarginsMeanWhatTheySayForTheEigenvalues) {
  // A rocking-type plant (negative damping, stiffness) stabilised by Kp and Kd
  // through a lag and a delay: the closed loop is stable at the gains, unstable
  // just beyond the upper gain margin and just beyond the delay margin (the
  // eigenvalues use the Pade approximant, hence the tolerance of the bracket).
  const FlapReducedModel m = plant(-2.4, 0.1, -1.0);
  FeedbackGains g;
  g.kp = -0.3, g.kd = -1.0, g.lag = 0.1, g.delay = 0.05;
  const LoopMargins r = loop_margins(m, g);
  ASSERT_TRUE(r.stable);
  EXPECT_LT(r.growth_rate, 0.0);
  ASSERT_TRUE(std::isfinite(r.gain_high));
  auto growth_at = [&](FeedbackGains x) { return closed_loop_eigenvalues(m, x).front().real(); };
  FeedbackGains hi = g, hi2 = g;
  hi.kp *= 0.97 * r.gain_high, hi.kd *= 0.97 * r.gain_high;
  hi2.kp *= 1.03 * r.gain_high, hi2.kd *= 1.03 * r.gain_high;
  EXPECT_LT(growth_at(hi), 0.0);
  EXPECT_GT(growth_at(hi2), 0.0);
  ASSERT_TRUE(std::isfinite(r.delay_margin));
  FeedbackGains d1 = g, d2 = g;
  d1.delay += 0.9 * r.delay_margin;
  d2.delay += 1.1 * r.delay_margin;
  EXPECT_LT(growth_at(d1), 0.0);
  EXPECT_GT(growth_at(d2), 0.0);
  // No control: the plant's own growth, 0.05.
  EXPECT_NEAR(closed_loop_eigenvalues(m, FeedbackGains{}).front().real(), 0.05, 1e-9);
}
