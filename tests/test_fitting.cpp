// Model identification: coefficients recovered from synthetic histories.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <random>
#include <sstream>

#include "core/types.hpp"
#include "fitting/equation_error.hpp"

namespace wr::fitting {
namespace {

const Coefficients kTruth = {-0.05686, 0.03254, 0.07334, -0.35970, 1.46810, -0.05,
                             0.02,     -0.4,    0.3,     -0.1,     0.05,    -0.01};

// A roll history rich enough to separate all twelve terms: two incommensurate
// tones under a growing envelope (theta up to ~0.7 rad, theta' up to ~2 rad/s).
RollHistory synthetic(double noise, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  RollHistory h;
  for (int i = 0; i <= 4000; ++i) {
    const double t = 0.005 * i;
    const double e = 0.1 + 0.6 * t / 20.0, de = 0.6 / 20.0;
    const double th = e * (std::sin(1.3 * t) + 0.4 * std::sin(3.1 * t + 0.5));
    const double rd = de * (std::sin(1.3 * t) + 0.4 * std::sin(3.1 * t + 0.5)) +
                      e * (1.3 * std::cos(1.3 * t) + 1.24 * std::cos(3.1 * t + 0.5));
    h.t.push_back(t);
    h.theta.push_back(th);
    h.rate.push_back(rd);
    h.cr.push_back(evaluate(kTruth, th, rd) + noise * n01(gen));
  }
  return h;
}

TEST(EquationError, NoiseFreeHistoryGivesTheCoefficientsBack) {
  const FitResult r = fit_equation_error(synthetic(0.0, 1), FitOptions{});
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(r.a[k], kTruth[k], 1e-8 * std::abs(kTruth[k])) << "a" << k + 1;
  EXPECT_GT(r.r2, 1.0 - 1e-14);
}

TEST(EquationError, NoisyHistoryLandsWithinThreeStandardErrors) {
  const FitResult r = fit_equation_error(synthetic(2e-3, 7), FitOptions{});
  for (int k = 0; k < 12; ++k) {
    ASSERT_TRUE(std::isfinite(r.std_error[k]));
    EXPECT_LT(std::abs(r.a[k] - kTruth[k]), 3.0 * r.std_error[k]) << "a" << k + 1;
  }
  EXPECT_NEAR(r.rms, 2e-3, 2e-4);
}

// Flap terms 13-15 (theta21, theta21', theta21'') beside a five-term wing model,
// with the flap moving independently of the roll.
TEST(EquationError, FlapTermsAreRecovered) {
  Coefficients five{};
  for (int k = 0; k < 5; ++k) five[k] = kTruth[k];
  const FlapCoefficients f = {-0.041, 0.0016, 5e-5};
  RollHistory h = synthetic(0.0, 1);
  for (size_t i = 0; i < h.size(); ++i) {
    const double t = h.t[i], w = 5.3;
    h.flap.push_back(0.03 * std::sin(w * t));
    h.flap_rate.push_back(0.03 * w * std::cos(w * t));
    h.flap_acc.push_back(-0.03 * w * w * std::sin(w * t) + 0.01 * std::sin(0.7 * t));  // not just -w^2 theta21
    h.cr[i] = evaluate(five, h.theta[i], h.rate[i]) + f[0] * h.flap[i] + f[1] * h.flap_rate[i] + f[2] * h.flap_acc[i];
  }
  FitOptions o;
  o.terms = {1, 2, 3, 4, 5, 13, 14, 15};
  const FitResult r = fit_equation_error(h, o);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(r.a[k], five[k], 1e-8 * std::abs(five[k]));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.flap[k], f[k], 1e-8 * std::abs(f[k])) << "f" << k + 1;
  // Flap terms need the flap columns.
  EXPECT_THROW(fit_equation_error(synthetic(0.0, 1), o), InputError);
}

TEST(EquationError, FiveTermSubsetFitsAFiveTermModel) {
  Coefficients five{};
  for (int k = 0; k < 5; ++k) five[k] = kTruth[k];
  RollHistory h = synthetic(0.0, 1);
  for (size_t i = 0; i < h.size(); ++i) h.cr[i] = evaluate(five, h.theta[i], h.rate[i]);
  FitOptions o;
  o.terms = {1, 2, 3, 4, 5};
  const FitResult r = fit_equation_error(h, o);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(r.a[k], five[k], 1e-9 * std::abs(five[k]));
  for (int k = 5; k < 12; ++k) EXPECT_EQ(r.a[k], 0.0);
}

TEST(EquationError, RobustLossIgnoresOutliers) {
  RollHistory h = synthetic(1e-4, 3);
  for (size_t i = 100; i < h.size(); i += 400) h.cr[i] += 0.5;  // wild points
  FitOptions o;
  o.loss = Loss::cauchy;
  o.loss_scale = 1e-3;
  const FitResult r = fit_equation_error(h, o);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(r.a[k], kTruth[k], 0.02 * std::abs(kTruth[k]) + 1e-3) << "a" << k + 1;
}

// A saturated cycle (one amplitude) and a growing one: the first is flagged and
// pointed at the growth of the whole history, the second is not.
RollHistory saturating(double t_end) {
  RollHistory h;
  for (int i = 0; i * 0.01 <= t_end; ++i) {
    const double t = 0.01 * i, w = 1.5;
    const double A = 0.4 / (1.0 + 30.0 * std::exp(-0.6 * t)), dA = 0.6 * A * (1.0 - A / 0.4);
    h.t.push_back(t);
    // A third harmonic, as a nonlinear cycle has (a pure sine cannot be fitted at all).
    h.theta.push_back(A * (std::sin(w * t) + 0.1 * std::sin(3.0 * w * t)));
    h.rate.push_back(dA * (std::sin(w * t) + 0.1 * std::sin(3.0 * w * t)) +
                     A * w * (std::cos(w * t) + 0.3 * std::cos(3.0 * w * t)));
    h.cr.push_back(evaluate(kTruth, h.theta.back(), h.rate.back()));
  }
  return h;
}

TEST(EquationError, WarnsWhenTheWindowHoldsOneAmplitude) {
  const RollHistory all = saturating(40.0);
  const RollHistory cycle = all.window(25.0, 40.0);
  const FitResult rc = fit_equation_error(cycle, FitOptions{});
  const auto wc = fit_warnings(rc, cycle, all);
  ASSERT_GE(wc.size(), 2u);
  EXPECT_NE(wc[0].find("one amplitude"), std::string::npos) << wc[0];
  EXPECT_NE(wc.back().find("--from"), std::string::npos) << wc.back();
  // The saturated cycle (20 degrees) holds no small amplitudes: said too.
  EXPECT_TRUE(std::any_of(wc.begin(), wc.end(), [](const std::string& w) {
    return w.find("says nothing about small amplitudes") != std::string::npos;
  }));
  const FitResult rg = fit_equation_error(all, FitOptions{});
  const auto wg = fit_warnings(rg, all, all);
  EXPECT_TRUE(wg.empty()) << wg.front();
  // Two terms (a1, a2) identify a linear moment from one amplitude: no warning.
  RollHistory linear = cycle;
  for (size_t i = 0; i < linear.size(); ++i) linear.cr[i] = -0.05 * linear.theta[i] + 0.02 * linear.rate[i];
  FitOptions lin;
  lin.terms = {1, 2};
  const FitResult rl = fit_equation_error(linear, lin);
  const auto wl = fit_warnings(rl, linear, all);
  EXPECT_TRUE(wl.empty()) << wl.front();
}

TEST(EquationError, HalfCyclePeaksFollowTheEnvelope) {
  const RollHistory h = saturating(40.0);
  const std::vector<double> p = half_cycle_peaks(h);
  ASSERT_GT(p.size(), 10u);
  EXPECT_LT(p.front(), 0.1);
  EXPECT_NEAR(p.back(), 0.4 * 0.9, 1e-3);  // the peak of sin x + 0.1 sin 3x is 0.9, at x = pi / 2
  for (size_t i = 1; i < p.size(); ++i) EXPECT_GE(p[i], p[i - 1] - 1e-4);  // sampling jitter of a peak
}

TEST(EquationError, NearlyConstantThetaIsReportedIllConditioned) {
  RollHistory h;
  for (int i = 0; i < 500; ++i) {
    h.t.push_back(0.01 * i);
    h.theta.push_back(0.2 + 1e-9 * std::sin(0.1 * i));
    h.rate.push_back(1e-9 * 0.1 * std::cos(0.1 * i) / 0.01);
    h.cr.push_back(0.01);
  }
  try {
    fit_equation_error(h, FitOptions{});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ill-conditioned"), std::string::npos);
  }
}

TEST(History, BadFilesAreClearErrors) {
  auto err = [](const std::string& text) {
    try {
      parse_history(text, "h.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("t,theta_deg,Cr\n0,1,2\n").find("missing column \"theta_dot_deg\""), std::string::npos);
  EXPECT_NE(err("t,theta_deg,theta_dot_deg,Cr\n0,1,2,3\n").find("too few rows"), std::string::npos);
  std::ostringstream os;
  os << "t,theta_deg,theta_dot_deg,Cr\n";
  for (int i = 0; i < 30; ++i) os << i << ",1,2," << (i == 12 ? "nan" : "0.1") << "\n";
  EXPECT_NE(err(os.str()).find("line 14"), std::string::npos);
  RollHistory h = synthetic(0.0, 1);
  EXPECT_THROW(h.window(50.0, 60.0), InputError);
}

}  // namespace
}  // namespace wr::fitting
