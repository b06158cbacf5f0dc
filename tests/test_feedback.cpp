// The feedback flap law on an analytic plant, I theta'' + k theta = f1 theta21
// (no flow): closed-loop poles without and with a sensor delay, the angle and
// rate limits, and a restart from the saved state.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <utility>
#include <vector>

#include "core/dynamics/flap_feedback.hpp"
#include "core/dynamics/roll_dynamics.hpp"
#include "core/types.hpp"

namespace wr {
namespace {

constexpr double I = 0.02, k = 0.74, f1 = 0.05;

struct PlantRun {
  std::vector<double> t, theta, flap, flap_rate;
};

PlantRun simulate(const FeedbackGains& g, double dt, double t_end, double theta0 = 0.05) {
  FlapFeedback c(g, dt);
  RollMotion m{theta0, 0.0, 0.0};
  PlantRun r;
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    c.advance(t, m.theta, m.rate);
    m = rk4_step(m, t, dt, [&](double tau, double th, double) { return (f1 * c.within(tau).angle - k * th) / I; });
    r.t.push_back(t + dt);
    r.theta.push_back(m.theta);
    r.flap.push_back(c.state().flap.angle);
    r.flap_rate.push_back(c.state().flap.rate);
  }
  return r;
}

// Decay rate and frequency of a decaying oscillation from its successive maxima.
void measure(const PlantRun& r, double& sigma, double& omega) {
  std::vector<std::pair<double, double>> peaks;
  for (size_t i = 1; i + 1 < r.theta.size(); ++i)
    if (r.theta[i] > r.theta[i - 1] && r.theta[i] >= r.theta[i + 1]) peaks.push_back({r.t[i], r.theta[i]});
  ASSERT_GE(peaks.size(), 3u);
  const auto& a = peaks[1];
  const auto& b = peaks[2];
  omega = 2.0 * kPi / (b.first - a.first);
  sigma = std::log(b.second / a.second) / (b.first - a.first);
}

TEST(FlapFeedback, PdLawGivesTheClosedLoopPoles) {
  FeedbackGains g;
  g.kp = 2.0;
  g.kd = 0.3;
  // I s^2 + f1 Kd s + (k + f1 Kp) = 0
  const double sig = -f1 * g.kd / (2 * I), om = std::sqrt((k + f1 * g.kp) / I - sig * sig);
  double s = 0, w = 0;
  measure(simulate(g, 2e-4, 4.0), s, w);
  std::printf("PD: sigma %.5f (theory %.5f), omega %.5f (theory %.5f)\n", s, sig, w, om);
  EXPECT_NEAR(s / sig, 1.0, 0.01);
  EXPECT_NEAR(w / om, 1.0, 0.002);
}

TEST(FlapFeedback, SensorDelayMovesThePolesAsTheDelayedEquationSays) {
  FeedbackGains g;
  g.kp = 2.0;
  g.kd = 0.3;
  g.delay = 0.05;
  // The dominant root of I s^2 + k + f1 (Kp + Kd s) e^{-s delay} = 0, by Newton from the
  // undelayed pole.
  using C = std::complex<double>;
  C s(-f1 * g.kd / (2 * I), std::sqrt((k + f1 * g.kp) / I));
  for (int it = 0; it < 50; ++it) {
    const C e = std::exp(-s * g.delay);
    const C f = I * s * s + k + f1 * (g.kp + g.kd * s) * e;
    const C df = 2.0 * I * s + f1 * g.kd * e - g.delay * f1 * (g.kp + g.kd * s) * e;
    s -= f / df;
  }
  double sg = 0, w = 0;
  measure(simulate(g, 2e-4, 4.0), sg, w);
  std::printf("delay %.3f: sigma %.5f (theory %.5f), omega %.5f (theory %.5f)\n", g.delay, sg, s.real(), w, s.imag());
  EXPECT_GT(s.real(), -f1 * g.kd / (2 * I));  // the delay costs damping
  EXPECT_NEAR(sg / s.real(), 1.0, 0.03);
  EXPECT_NEAR(w / s.imag(), 1.0, 0.003);
}

TEST(FlapFeedback, AngleAndRateLimitsHold) {
  FeedbackGains g;
  g.kp = 50.0;
  g.kd = 5.0;
  g.max_angle = deg2rad(3.0);
  g.max_rate = deg2rad(20.0);
  g.lag = 0.02;
  const PlantRun r = simulate(g, 1e-3, 2.0, 0.2);
  double amax = 0, rmax = 0;
  for (size_t i = 0; i < r.flap.size(); ++i) {
    amax = std::max(amax, std::abs(r.flap[i]));
    rmax = std::max(rmax, std::abs(r.flap_rate[i]));
  }
  EXPECT_LE(amax, g.max_angle * (1 + 1e-12));
  EXPECT_GT(amax, 0.99 * g.max_angle);  // the command saturates
  EXPECT_LE(rmax, g.max_rate * (1 + 1e-12));
  EXPECT_GT(rmax, 0.99 * g.max_rate);  // and the rate limit acts
}

TEST(FlapFeedback, StillBeforeItsStartAndRestartsBitForBit) {
  FeedbackGains g;
  g.kp = 2.0;
  g.kd = 0.3;
  g.ki = 0.5;
  g.delay = 0.03;
  g.lag = 0.01;
  g.t0 = 0.1;
  const double dt = 1e-3;
  FlapFeedback a(g, dt);
  std::vector<double> th(400), om(400);
  for (int i = 0; i < 400; ++i) {
    th[i] = 0.1 * std::sin(3.0 * i * dt);
    om[i] = 0.3 * std::cos(3.0 * i * dt);
  }
  for (int i = 0; i < 99; ++i) EXPECT_EQ(a.advance(i * dt, th[i], om[i]).angle, 0.0) << i;
  for (int i = 99; i < 200; ++i) a.advance(i * dt, th[i], om[i]);
  const FeedbackState saved = a.state();
  FlapFeedback b(g, dt);
  b.restore(saved);
  for (int i = 200; i < 400; ++i) {
    const FlapMotion x = a.advance(i * dt, th[i], om[i]), y = b.advance(i * dt, th[i], om[i]);
    ASSERT_EQ(x.angle, y.angle);
    ASSERT_EQ(x.rate, y.rate);
  }
}

// The sampled law driven by theta = a sin(w t) settles to the continuous law's response
// G(w) (FeedbackGains::response): the flap's first harmonic over whole periods after the
// lag's transient, a constant allowed (the integral's start leaves one).  The sampled law
// lags the continuous one by about half a step, so the gap is first order in dt.
double response_gap(const FeedbackGains& g, double w, double dt) {
  const double a = 0.1, T = 2.0 * kPi / w;
  const int per = static_cast<int>(std::lround(T / dt));
  const double h = T / per;
  FlapFeedback law(g, h);
  double s1 = 0.0, c1 = 0.0, n = 0.0;
  const int settle = 12, analysed = 4;
  for (int i = 0; i < (settle + analysed) * per; ++i) {
    const double t = i * h;
    law.advance(t, a * std::sin(w * t), a * w * std::cos(w * t));
    if (i >= settle * per) {
      // The flap at t + h (the step's end): the trapezoid sum of its projections.
      const double te = t + h, f = law.state().flap.angle;
      s1 += f * std::sin(w * te);
      c1 += f * std::cos(w * te);
      n += 1.0;
    }
  }
  const std::complex<double> measured(2.0 * s1 / n / a,
                                      2.0 * c1 / n / a);  // Im(G e^{iwt}) = ReG sin + ImG cos
  return std::abs(measured - g.response(w)) / std::abs(g.response(w));
}

TEST(FlapFeedback, SinusoidalRollGivesTheLawsFrequencyResponse) {
  FeedbackGains g;
  g.kp = 0.8;
  g.kd = -1.3;
  g.ki = 0.4;
  g.delay = 0.15;
  g.lag = 0.2;
  for (double w : {0.7, 1.6, 4.0}) {
    const double e1 = response_gap(g, w, 2e-3), e2 = response_gap(g, w, 1e-3);
    std::printf("w %.1f: |G| %.4f, gap %.2e at dt 2e-3, %.2e at 1e-3\n", w, std::abs(g.response(w)),
                e1, e2);
    EXPECT_LT(e1, 0.6 * w * 2e-3) << "w " << w;  // about half a step's lag: w dt / 2
    // First order in the step: halving it halves the gap.
    EXPECT_GT(e1 / e2, 1.6) << "w " << w;
    EXPECT_LT(e1 / e2, 2.4) << "w " << w;
  }
  // The pure gains: Kp alone is -Kp, Kd alone -i w Kd.
  FeedbackGains p;
  p.kp = 0.5;
  EXPECT_NEAR(std::abs(p.response(2.0) + 0.5), 0.0, 1e-15);
  FeedbackGains d;
  d.kd = 0.5;
  EXPECT_NEAR(std::abs(d.response(2.0) - std::complex<double>(0.0, -1.0)), 0.0, 1e-15);
}

// The law's periodic response with its angle limit clipping the command
// (FeedbackGains::periodic_response, what harmonic balance moves the flaps by):
// - proportional alone, no lag: the first harmonic is the classical describing function
//   of the saturation, N(a) = (2 / pi) (asin(L / a) + (L / a) sqrt(1 - (L / a)^2));
// - a command inside the limit: G(w) A alone;
// - with rate gain, delay and lag: the sampled law of the march (FlapFeedback, its
//   clipping and lag as marched) driven by the roll settles to it, the gap first order
//   in the step.
// The march's own sampled law driven by theta = A sin(w t) for 14 periods of steps near
// dt: the largest gap of its flap to the periodic flap F over the last two periods,
// relative to the angle limit, and its largest flap rate there.
std::pair<double, double> marched_gap(const FeedbackGains& g,
                                      const std::vector<std::complex<double>>& F, double A,
                                      double w, double dt) {
  const double T = 2.0 * kPi / w;
  const int per = static_cast<int>(std::lround(T / dt));
  const double h = T / per;
  FlapFeedback law(g, h);
  double worst = 0.0, rate = 0.0;
  for (int i = 0; i < 14 * per; ++i) {
    const double t = i * h;
    law.advance(t, A * std::sin(w * t), A * w * std::cos(w * t));
    if (i >= 12 * per) {
      worst = std::max(worst, std::abs(law.state().flap.angle - periodic_flap(F, w, t + h).angle));
      rate = std::max(rate, std::abs(law.state().flap.rate));
    }
  }
  return {worst / g.max_angle, rate};
}

// The gap at dt 2e-3 below 1 % and halving with dt (first order).
void expect_first_order_gap(const std::function<double(double)>& gap, const char* what) {
  const double e1 = gap(2e-3), e2 = gap(1e-3);
  std::printf("%s: the march's flap within %.2e (dt 2e-3), %.2e (1e-3) of the angle limit\n", what,
              e1, e2);
  EXPECT_LT(e1, 0.01) << what;
  EXPECT_GT(e1 / e2, 1.6) << what;
  EXPECT_LT(e1 / e2, 2.4) << what;
}

TEST(FlapFeedback, TheClippedLawsPeriodicResponseIsTheMarchedOnes) {
  const double A = 0.2, w = 1.6;
  FeedbackGains p;
  p.kp = 1.5;
  for (double ratio : {0.3, 0.6, 0.9}) {
    p.max_angle = ratio * p.kp * A;
    const auto F = p.periodic_response(A, w, 127);
    const double r = ratio;
    const double N = 2.0 / kPi * (std::asin(r) + r * std::sqrt(1.0 - r * r));
    EXPECT_NEAR(F[1].real(), -p.kp * A * N, 1e-6 * p.kp * A) << ratio;
    EXPECT_NEAR(F[1].imag(), 0.0, 1e-12) << ratio;
    EXPECT_NEAR(std::abs(F[2]), 0.0, 1e-12) << ratio;  // half-wave symmetric: no even ones
    EXPECT_GT(std::abs(F[3]), 1e-3 * std::abs(F[1])) << ratio;
  }
  FeedbackGains g;
  g.kp = 0.8;
  g.kd = -1.3;
  g.delay = 0.15;
  g.lag = 0.2;
  const auto linear = g.periodic_response(A, w, 31);
  EXPECT_EQ(linear[1], g.response(w) * A);
  for (size_t n = 2; n < linear.size(); ++n) EXPECT_EQ(linear[n], 0.0);
  const std::complex<double> iw(0.0, w);
  g.max_angle = 0.5 * std::abs((g.kp + iw * g.kd) * A);  // the command clipped at half its peak
  const auto F = g.periodic_response(A, w, 127);
  auto gap = [&](double dt) { return marched_gap(g, F, A, w, dt).first; };
  expect_first_order_gap(gap, "clipped at half the command");
  double peak = 0.0;
  for (int m = 0; m < 4096; ++m)
    peak = std::max(peak, std::abs(periodic_flap(F, w, 2.0 * kPi / w * m / 4096).angle));
  EXPECT_LT(peak, g.max_angle * (1.0 + 1e-3));
}

TEST(FlapFeedback, TheRateLimitedLawsPeriodicResponseIsTheMarchedOnes) {
  const double A = 0.2, w = 1.6, T = 2.0 * kPi / w;
  // Exact: a proportional law with no lag whose flap never catches its command slews at the
  // limit R both ways, a triangle wave of amplitude R T / 4: F_1 = 4 R / (pi w) in size, F_3
  // a ninth of it, no even harmonics.  (It never catches the command while R / (Kp A w) <
  // 1 / sqrt(1 + pi^2 / 4).)
  FeedbackGains p;
  p.kp = 1.5;
  p.max_rate = 0.4 * p.kp * A * w;
  const auto F = p.periodic_response(A, w, 127);
  const double F1 = 4.0 * p.max_rate / (kPi * w);
  std::printf("rate-limited triangle: |F1| %.6f (exact %.6f), |F3| / |F1| %.6f (1/9)\n",
              std::abs(F[1]), F1, std::abs(F[3]) / std::abs(F[1]));
  EXPECT_NEAR(std::abs(F[1]), F1, 1e-3 * F1);
  EXPECT_NEAR(std::abs(F[3]) / std::abs(F[1]), 1.0 / 9.0, 1e-3);
  EXPECT_NEAR(std::abs(F[2]), 0.0, 1e-9 * F1);
  double amax = 0.0;
  for (int m = 0; m < 4096; ++m)
    amax = std::max(amax, std::abs(periodic_flap(F, w, T * m / 4096).angle));
  // The peak of the triangle's series to the 127th harmonic: sum over odd n of 8 a / (pi n)^2.
  double series_peak = 0.0;
  for (int n = 1; n <= 127; n += 2)
    series_peak += 8.0 * (p.max_rate * T / 4.0) / (kPi * kPi * n * n);
  EXPECT_NEAR(amax, series_peak, 2e-4 * series_peak);
  // A rate limit that does not bind leaves the response as it was, bit for bit.
  FeedbackGains loose = p;
  loose.max_rate = 1.01 * p.kp * A * w;
  EXPECT_EQ(loose.periodic_response(A, w, 31)[1], loose.response(w) * A);

  // With rate feedback, delay, lag and the angle limit as well, the march's own sampled
  // law settles to the same periodic flap, first order in its step.
  FeedbackGains g;
  g.kp = 0.8;
  g.kd = -1.3;
  g.delay = 0.15;
  g.lag = 0.05;
  const std::complex<double> iw(0.0, w);
  g.max_angle = 0.7 * std::abs((g.kp + iw * g.kd) * A);
  g.max_rate = 0.5 * w * std::abs(g.response(w) * A);
  const auto G = g.periodic_response(A, w, 127);
  auto gap = [&](double dt) {
    const auto [worst, rate] = marched_gap(g, G, A, w, dt);
    EXPECT_LE(rate, g.max_rate * (1.0 + 1e-12));
    EXPECT_GT(rate, 0.999 * g.max_rate);  // the march's flap slews at the limit
    return worst;
  };
  expect_first_order_gap(gap, "rate-limited at half the flap's rate");
  const FlapMotion peak = periodic_flap_extremes(G, w);
  EXPECT_LT(peak.rate, g.max_rate * 1.02);
  EXPECT_LT(peak.angle, g.max_angle * (1.0 + 1e-3));
}

TEST(FlapFeedback, BadSettingsAreOneLineErrors) {
  FeedbackGains g;
  g.delay = -0.1;
  EXPECT_THROW(g.validate(), InputError);
  g = FeedbackGains{};
  g.max_angle = -0.1;
  EXPECT_THROW(g.validate(), InputError);
  g = FeedbackGains{};
  g.max_rate = 0.0;
  EXPECT_THROW(g.validate(), InputError);
  g = FeedbackGains{};
  g.lag = -1.0;
  EXPECT_THROW(g.validate(), InputError);
}

}  // namespace
}  // namespace wr
