// The rolling-moment model with the flow's state (fitting/lag_model.hpp): its
// frequency response and eigenvalues against closed forms, and its parameters
// recovered from synthetic forced-roll histories whose moment is computed in
// closed form (not by the fit's own discretisation): exactly without noise, and
// within their standard errors with noise.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include <Eigen/Dense>

#include "core/types.hpp"
#include "fitting/lag_model.hpp"

namespace wr::fitting {
namespace {

LagModel known() {
  LagModel m;
  m.a[0] = -0.04;  // a1 th
  m.a[1] = 0.010;  // a2 th'
  m.a[2] = 0.08;   // a3 th^3
  m.lag_terms = {1, 3};
  m.b = {0.02, -0.05};  // b1 th + b3 th^3: the lag's strength falls with amplitude
  m.tau = 0.6;
  return m;
}

// theta = A sin(w t) from t = 0, the state from x0: C_r in closed form.
RollHistory forced(const LagModel& m, double A, double w, double t_end, double dt, double x0, double noise = 0.0,
                   unsigned seed = 1) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  RollHistory h;
  const std::complex<double> iw(0.0, w);
  // g = b1 th + b3 th^3, th^3 = A^3 (3 sin w t - sin 3 w t) / 4: the steady state of each
  // harmonic through 1 / (1 + i w tau), and the transient from x0.
  auto lag = [&](double f) { return 1.0 / (1.0 + std::complex<double>(0.0, f) * m.tau); };
  const std::complex<double> mi(0.0, -1.0);  // sin = Re(-i e^{i .})
  auto steady = [&](double t) {
    const std::complex<double> e1 = std::exp(iw * t), e3 = std::exp(3.0 * iw * t);
    const double A3 = A * A * A;
    return (m.b[0] * A * lag(w) * mi * e1 + m.b[1] * A3 / 4.0 * (3.0 * lag(w) * mi * e1 - lag(3.0 * w) * mi * e3)).real();
  };
  const double xs0 = steady(0.0);
  for (double t = 0.0; t <= t_end + 1e-12; t += dt) {
    const double th = A * std::sin(w * t), thd = A * w * std::cos(w * t), thdd = -A * w * w * std::sin(w * t);
    const double xs = steady(t);
    const double x = xs + (x0 - xs0) * std::exp(-t / m.tau);
    h.t.push_back(t);
    h.theta.push_back(th);
    h.rate.push_back(thd);
    h.acceleration.push_back(thdd);
    h.cr.push_back(evaluate(m.a, th, thd) + x + (noise > 0.0 ? noise * nd(gen) : 0.0));
    h.cn.push_back(0.0);
    h.subiteration_drop.push_back(0.0);
  }
  return h;
}

LagFitOptions options() {
  LagFitOptions o;
  o.terms = {1, 2, 3};
  o.lag_terms = {1, 3};
  return o;
}

TEST(LagModel, ResponseIsTheFirstOrderLagOfTheForcedRollDerivatives) {
  const LagModel m = known();
  for (double w : {0.5, 1.0, 2.0, 6.0}) {
    const std::complex<double> H = m.response(w);
    // The measured form: Cr_thetadot(w) = a2 - b1 tau / (1 + (w tau)^2), Cr_theta = a1 + b1 / (1 + (w tau)^2).
    const double den = 1.0 + w * w * m.tau * m.tau;
    const double in_phase = m.a[0] + m.b[0] / den;
    const double damping = m.a[1] - m.b[0] * m.tau / den;
    EXPECT_NEAR(H.real(), in_phase, 1e-15) << w;
    EXPECT_NEAR(H.imag() / w, damping, 1e-15) << w;
  }
}

TEST(LagModel, EigenvaluesSolveTheCharacteristicPolynomial) {
  const LagModel m = known();
  const double I = 0.02, L = 0.005, K = 0.1;
  const auto ev = linear_eigenvalues(m, I, L, K);
  ASSERT_EQ(ev.size(), 3u);
  // det(s) = (I s^2 + (L - a2) s + (K - a1)) (tau s + 1) - (b1 + b2 s).
  for (const auto& s : ev) {
    const std::complex<double> d = (I * s * s + (L - m.a[1]) * s + (K - m.a[0])) * (m.tau * s + 1.0) - m.b[0];
    EXPECT_LT(std::abs(d), 1e-12) << s;
  }
  LagModel quasi = m;
  quasi.lag_terms.clear();
  EXPECT_EQ(linear_eigenvalues(quasi, I, L, K).size(), 2u);
}

TEST(LagModel, RecoversItsParametersFromForcedRunsAtSeveralFrequencies) {
  const LagModel m = known();
  std::vector<RollHistory> hs;
  std::vector<HistoryKind> kinds;
  int n = 0;
  for (double w : {0.7, 1.5, 3.0})
    for (double A : {deg2rad(4.0), deg2rad(25.0)}) {
      hs.push_back(forced(m, A, w, 4.0 * 2.0 * kPi / w, 0.004, 0.003 * (++n)));
      kinds.push_back(HistoryKind::forced);
    }
  const LagFitResult r = fit_lag(hs, kinds, options());
  EXPECT_NEAR(r.model.tau, m.tau, 2e-4 * m.tau);
  for (int k : {0, 1, 2}) EXPECT_NEAR(r.model.a[k], m.a[k], 2e-4 * std::abs(m.a[k])) << "a" << k + 1;
  for (int k : {0, 1}) EXPECT_NEAR(r.model.b[k], m.b[k], 2e-4 * std::abs(m.b[k])) << "b" << 2 * k + 1;
  for (size_t k = 0; k < hs.size(); ++k) EXPECT_NEAR(r.x0[k], 0.003 * static_cast<double>(k + 1), 1e-6);
  EXPECT_GT(r.r2, 1.0 - 1e-8);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

TEST(LagModel, RecoversItsParametersWithNoiseWithinTheirStandardErrors) {
  const LagModel m = known();
  std::vector<RollHistory> hs;
  std::vector<HistoryKind> kinds;
  unsigned seed = 3;
  for (double w : {0.7, 1.5, 3.0}) {
    hs.push_back(forced(m, deg2rad(20.0), w, 3.0 * 2.0 * kPi / w, 0.01, 0.0, 2e-4, seed++));
    kinds.push_back(HistoryKind::forced);
  }
  const LagFitResult r = fit_lag(hs, kinds, options());
  EXPECT_NEAR(r.rms, 2e-4, 2e-5);
  auto within = [](double got, double want, double se, const char* what) {
    EXPECT_GT(se, 0.0) << what;
    EXPECT_LT(std::abs(got - want), 4.0 * se) << what << ": " << got << " against " << want << " +- " << se;
  };
  within(r.model.tau, m.tau, r.tau_std_error, "tau");
  within(r.model.a[0], m.a[0], r.a_std_error[0], "a1");
  within(r.model.a[1], m.a[1], r.a_std_error[1], "a2");
  within(r.model.b[0], m.b[0], r.b_std_error[0], "b1");
  within(r.model.b[1], m.b[1], r.b_std_error[1], "b3");
}

TEST(LagModel, WithoutLagTermsItIsTheQuasiSteadyLeastSquaresFit) {
  LagModel m = known();
  m.lag_terms.clear();
  m.b.clear();
  std::vector<RollHistory> hs = {forced(known(), deg2rad(15.0), 1.0, 20.0, 0.01, 0.0)};
  LagFitOptions o = options();
  o.lag_terms.clear();
  const LagFitResult r = fit_lag(hs, {HistoryKind::forced}, o);
  // The reference: the same least-squares problem solved directly (QR).
  Eigen::MatrixXd X(static_cast<Eigen::Index>(hs[0].size()), 3);
  Eigen::VectorXd y(X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const auto reg = regressors(hs[0].theta[static_cast<size_t>(i)], hs[0].rate[static_cast<size_t>(i)]);
    for (int c = 0; c < 3; ++c) X(i, c) = reg[static_cast<size_t>(c)];
    y(i) = hs[0].cr[static_cast<size_t>(i)];
  }
  const Eigen::VectorXd e = X.colPivHouseholderQr().solve(y);
  for (int k : {0, 1, 2}) EXPECT_NEAR(r.model.a[k], e(k), 1e-9 * (std::abs(e(k)) + 1e-3)) << "a" << k + 1;
}

TEST(LagModel, WarnsWhatOneLargeFreeHistoryCannotTell) {
  const LagModel m = known();
  LagFitOptions o = options();
  o.added_inertia = true;
  const LagFitResult r = fit_lag({forced(m, deg2rad(20.0), 1.6, 30.0, 0.01, 0.0)}, {HistoryKind::free}, o);
  auto has = [&](const char* s) {
    for (const auto& w : r.warnings)
      if (w.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("cannot separate added inertia from the lag"));
  EXPECT_TRUE(has("says nothing about small amplitudes"));
}

TEST(LagModel, RefusesBadOptionsAndData) {
  LagFitOptions o = options();
  o.lag_terms = {7};
  EXPECT_THROW(fit_lag({forced(known(), 0.2, 1.0, 10.0, 0.01, 0.0)}, {HistoryKind::forced}, o), InputError);
  o.lag_terms = {1, 2};  // th' through the lag duplicates th: refused, with the reason
  try {
    fit_lag({forced(known(), 0.2, 1.0, 10.0, 0.01, 0.0)}, {HistoryKind::forced}, o);
    ADD_FAILURE() << "th' accepted as a lag term";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("duplicates a direct term"), std::string::npos) << e.what();
  }
  RollHistory tiny = forced(known(), 0.2, 1.0, 0.05, 0.01, 0.0);
  EXPECT_THROW(fit_lag({tiny}, {HistoryKind::forced}, options()), InputError);
}

}  // namespace
}  // namespace wr::fitting

namespace wr::fitting {
namespace {

// Van der Pol through the model's quasi-steady part (no state): th'' + th = a2 th' +
// a4 th^2 th' has, by averaging, the cycle of amplitude 2 sqrt(-a2 / a4) and period
// 2 pi, to O(a2).  A state that follows th with no delay (tau -> 0) adds b1 to a1.
TEST(LagModel, FreeCycleOfTheVanDerPolCaseHasTheAveragedAmplitude) {
  LagModel m;
  m.a[1] = 0.05;
  m.a[3] = -0.05;
  const LagCycle c = lag_free_cycle(m, 1.0, 0.0, 1.0, 0.0, 0.1);
  ASSERT_TRUE(c.settled);
  EXPECT_NEAR(c.amplitude, 2.0, 0.01);
  EXPECT_NEAR(c.period, 2.0 * kPi, 0.01);
  LagModel fast = m;
  fast.lag_terms = {1};
  fast.b = {-0.21};  // a spring of 0.21 more, through a lag of 0.001
  fast.tau = 1e-3;
  const LagCycle d = lag_free_cycle(fast, 1.0, 0.0, 0.79, 0.0, 0.1);
  ASSERT_TRUE(d.settled);
  EXPECT_NEAR(d.amplitude, 2.0, 0.02);
  EXPECT_NEAR(d.period, 2.0 * kPi, 0.02);
}

}  // namespace
}  // namespace wr::fitting
