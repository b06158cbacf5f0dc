// Model identification: coefficients recovered from synthetic histories.
#include <gtest/gtest.h>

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
