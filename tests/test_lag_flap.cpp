// The lag model's second roll state and the flap's own lag (fitting/lag_model.hpp):
// parameters recovered from synthetic forced-roll and forced-flap histories whose
// moment is computed in closed form (not by the fit's own discretisation); the linear
// loop with the states (fitting/closed_loop.hpp) against its characteristic
// equation; and the reduced march with the states (fitting/reduced_flap.hpp) growing
// and decaying at the rates the eigenvalues give.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "core/types.hpp"
#include "fitting/closed_loop.hpp"
#include "fitting/lag_model.hpp"
#include "fitting/reduced_flap.hpp"

namespace wr::fitting {
namespace {

using cd = std::complex<double>;

// The steady response of a first-order lag tau z' + z = K A sin(w t), and the
// transient from z(0) = z0: closed form.
double lagged_sine(double K, double A, double w, double tau, double t, double z0) {
  const cd iw(0.0, w), mi(0.0, -1.0);
  auto steady = [&](double s) { return (K * A * mi * std::exp(iw * s) / (1.0 + iw * tau)).real(); };
  return steady(t) + (z0 - steady(0.0)) * std::exp(-t / tau);
}

LagModel wing_and_flap() {
  LagModel m;
  m.a[0] = -0.05;
  m.a[1] = 0.02;
  m.lag_terms = {1};
  m.b = {0.03};
  m.tau = 0.6;
  m.lag2 = true;
  m.b2 = -0.02;
  m.tau2 = 0.15;
  m.f = {-0.03, 0.004, 0.0005};
  m.flap_lag = true;
  m.flap_gain = -0.015;
  m.flap_tau = 0.5;
  return m;
}

// Forced roll (flap still) or forced flap (wing still) at amplitude A and frequency w.
RollHistory forced(const LagModel& m, bool flap, double A, double w, double dt, double t_end) {
  RollHistory h;
  h.enable_flaps();
  for (double t = 0.0; t <= t_end + 1e-12; t += dt) {
    RollHistory::Row r;
    r.t = t;
    const double s = A * std::sin(w * t), c = A * w * std::cos(w * t), a = -A * w * w * std::sin(w * t);
    double cr = 0.0;
    if (flap) {
      r.flap = s, r.flap_rate = c, r.flap_acc = a;
      cr = m.f[0] * s + m.f[1] * c + m.f[2] * a + lagged_sine(m.flap_gain, A, w, m.flap_tau, t, 0.0);
    } else {
      r.theta = s, r.rate = c, r.acceleration = a;
      cr = evaluate(m.a, s, c) + lagged_sine(m.b[0], A, w, m.tau, t, 0.0) + lagged_sine(m.b2, A, w, m.tau2, t, 0.0);
    }
    r.cr = cr;
    h.append(r);
  }
  return h;
}

TEST(LagFlap, TwoRollLagsAndTheFlapLagRecoveredFromForcedRuns) {
  const LagModel m = wing_and_flap();
  std::vector<RollHistory> hs;
  std::vector<HistoryKind> kinds;
  for (double w : {0.5, 1.5, 4.0, 10.0}) {
    hs.push_back(forced(m, false, deg2rad(3.0), w, 0.002, 3.0 * 2.0 * kPi / w));
    kinds.push_back(HistoryKind::forced);
    hs.push_back(forced(m, true, deg2rad(3.0), w, 0.002, 3.0 * 2.0 * kPi / w));
    kinds.push_back(HistoryKind::other);
  }
  LagFitOptions o;
  o.terms = {1, 2};
  o.lag_terms = {1};
  o.lag2 = true;
  o.flap_terms = {1, 2, 3};
  o.flap_lag = true;
  const LagFitResult r = fit_lag(hs, kinds, o);
  const LagModel& g = r.model;
  // The lags are interchangeable: the slower one is tau.
  const bool swapped = g.tau2 > g.tau;
  const double tau = swapped ? g.tau2 : g.tau, tau2 = swapped ? g.tau : g.tau2;
  const double b1 = swapped ? g.b2 : g.b[0], b2 = swapped ? g.b[0] : g.b2;
  EXPECT_NEAR(tau, m.tau, 1e-3 * m.tau);
  EXPECT_NEAR(tau2, m.tau2, 1e-3 * m.tau2);
  EXPECT_NEAR(b1, m.b[0], 1e-3 * std::abs(m.b[0]));
  EXPECT_NEAR(b2, m.b2, 1e-3 * std::abs(m.b2));
  for (int k : {0, 1}) EXPECT_NEAR(g.a[k], m.a[k], 1e-3 * std::abs(m.a[k])) << "a" << k + 1;
  for (int k : {0, 1, 2}) EXPECT_NEAR(g.f[k], m.f[k], 1e-3 * std::abs(m.f[k])) << "f" << k + 1;
  EXPECT_NEAR(g.flap_tau, m.flap_tau, 1e-3 * m.flap_tau);
  EXPECT_NEAR(g.flap_gain, m.flap_gain, 1e-3 * std::abs(m.flap_gain));
  EXPECT_GT(r.r2, 1.0 - 1e-8);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  // The frequency responses follow.
  for (double w : {0.3, 2.0, 7.0}) {
    EXPECT_LT(std::abs(g.response(w) - m.response(w)), 1e-4 * std::abs(m.response(w))) << w;
    EXPECT_LT(std::abs(g.flap_response(w) - m.flap_response(w)), 1e-3 * std::abs(m.flap_response(w))) << w;
  }
}

TEST(LagFlap, FlapTermsNeedAHistoryThatMovesTheFlaps) {
  const LagModel m = wing_and_flap();
  LagFitOptions o;
  o.terms = {1, 2};
  o.lag_terms = {1};
  o.flap_lag = true;
  const RollHistory roll = forced(m, false, deg2rad(3.0), 1.0, 0.01, 12.0);
  EXPECT_THROW(fit_lag({roll, roll}, {HistoryKind::forced, HistoryKind::forced}, o), InputError);
  o.flap_lag = false;
  o.flap_terms = {4};
  EXPECT_THROW(o.validate(), InputError);
}

TEST(LagFlap, IdenticalLagsAreReportedAsOne) {
  // The data hold one lag only: the second is not identified, and the fit says so.
  LagModel m = wing_and_flap();
  m.lag2 = false;
  m.b2 = 0.0;
  m.f = {};
  m.flap_lag = false;
  std::vector<RollHistory> hs;
  for (double w : {0.5, 1.5, 4.0}) hs.push_back(forced(m, false, deg2rad(3.0), w, 0.005, 3.0 * 2.0 * kPi / w));
  LagFitOptions o;
  o.terms = {1, 2};
  o.lag_terms = {1};
  o.lag2 = true;
  const LagFitResult r = fit_lag(hs, std::vector<HistoryKind>(hs.size(), HistoryKind::forced), o);
  const bool said = std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
    return w.find("same time constant") != std::string::npos || w.find("second lag is not identified") != std::string::npos;
  });
  EXPECT_TRUE(said) << (r.warnings.empty() ? std::string("no warning") : r.warnings.front());
}

// The plant of Eq. 15 with flaps of inertial coupling A and the lag model's states.
FlapReducedModel plant() {
  FlapReducedModel p;
  p.aero = wing_and_flap();
  p.aero.added_inertia = 0.001;
  p.roll = RollDynamics{0.02, 0.001, 0.01};
  // ixx1, ixx2, m2, l1, l2: A = 2 ixx2 - m2 l2^2 / 2 - m2 l1 l2.
  p.props = WingFlapProperties{0.019, 0.0006, 0.05, 0.13, 0.04};
  return p;
}

TEST(LagFlap, ClosedLoopEigenvaluesWithTheStatesSolveTheCharacteristicEquation) {
  const FlapReducedModel p = plant();
  const LagModel& a = p.aero;
  FeedbackGains g;
  g.kp = 0.8;
  g.kd = -2.7;
  g.lag = 0.2;
  const auto ev = closed_loop_eigenvalues(p, g);
  // theta, theta', d (d' is the actuator's algebraic row) and the three states: 6 finite eigenvalues.
  ASSERT_EQ(ev.size(), 6u);
  const double Ie = p.props.composite_inertia(), A = p.props.coupling();
  for (const cd& s : ev) {
    const cd G = -(g.kp + g.kd * s) / (1.0 + g.lag * s);  // d = G theta
    const cd wing = (Ie - a.added_inertia) * s * s - (a.a[0] - p.roll.stiffness) - (a.a[1] - p.roll.damping) * s -
                    a.b[0] / (1.0 + a.tau * s) - a.b2 / (1.0 + a.tau2 * s);
    const cd flap = a.f[0] + a.f[1] * s + (a.f[2] - A) * s * s + a.flap_gain / (1.0 + a.flap_tau * s);
    const cd D = (wing - flap * G) * (1.0 + a.tau * s) * (1.0 + a.tau2 * s) * (1.0 + a.flap_tau * s) * (1.0 + g.lag * s);
    EXPECT_LT(std::abs(D), 1e-9 * (1.0 + std::abs(s) * std::abs(s) * std::abs(s))) << s;
  }
  // Open loop: the wing's own eigenvalues, as linear_eigenvalues gives them with the
  // flaps' reaction still (d = 0).
  const auto open = closed_loop_eigenvalues(p, FeedbackGains{});
  const auto wing = linear_eigenvalues(a, Ie, p.roll.damping, p.roll.stiffness);
  for (const cd& s : wing) {
    const auto it = std::min_element(open.begin(), open.end(), [&](const cd& x, const cd& y) {
      return std::abs(x - s) < std::abs(y - s);
    });
    EXPECT_LT(std::abs(*it - s), 1e-9 * (1.0 + std::abs(s))) << s;
  }
}

// The decay (or growth) rate of a response's peaks of |theta| over its second half.
double peak_rate(const FlapResponse& r) {
  std::vector<double> t, a;
  for (size_t i = 1; i + 1 < r.theta.size(); ++i) {
    const double p = std::abs(r.theta[i]);
    if (p > std::abs(r.theta[i - 1]) && p >= std::abs(r.theta[i + 1]) && r.t[i] > 0.5 * r.t.back()) {
      t.push_back(r.t[i]);
      a.push_back(std::log(p));
    }
  }
  if (t.size() < 4) return std::nan("");
  return (a.back() - a.front()) / (t.back() - t.front());
}

TEST(LagFlap, ReducedMarchWithTheStatesFollowsTheEigenvalues) {
  const FlapReducedModel p = plant();
  const RollMotion start{deg2rad(0.01), 0.0, 0.0};
  // Open loop: the flaps still.
  FlapLaw still;
  const auto open = closed_loop_eigenvalues(p, FeedbackGains{});
  const FlapResponse r0 = simulate(p, still, start, 0.0, 20.0, 0.002);  // the model is linear
  ASSERT_FALSE(r0.diverged);
  EXPECT_NEAR(peak_rate(r0), open.front().real(), 0.01 * std::abs(open.front().real()) + 2e-3);
  // Closed loop: the feedback law through its actuator.
  FeedbackGains g;
  g.kp = 0.8;
  g.kd = -0.5;
  g.lag = 0.2;
  const auto closed = closed_loop_eigenvalues(p, g);
  ASSERT_LT(closed.front().real(), 0.0);
  const FlapResponse r1 = simulate(p, FlapFeedback(g, 0.002), start, 0.0, 40.0, 0.002);
  EXPECT_NEAR(peak_rate(r1), closed.front().real(), 0.01 * std::abs(closed.front().real()) + 2e-3);
}

TEST(LagFlap, FloquetMultiplierOfAPlanarCycleIsTheExponentOfTheDivergence) {
  // No state: th'' = (a1 th + a2 th' + a4 th^2 th' - K th) / I, a Van der Pol cycle.  Its
  // one nontrivial multiplier is exp(integral over a period of the divergence
  // (a2 + a4 th^2) / I) (Liouville).
  LagModel m;
  m.a[0] = -0.2;
  m.a[1] = 0.1;
  m.a[3] = -0.1;
  const double I = 1.0, K = 1.0;
  const LagCycle c = lag_free_cycle(m, I, 0.0, K, 0.0, 0.05, 300.0);
  ASSERT_TRUE(c.settled);
  ASSERT_EQ(c.multipliers.size(), 1u);
  const int n = 20000;
  const StateTrajectory tr = lag_simulate_from(m, I, 0.0, K, c.state, c.period, c.period / n);
  double integral = 0.0;
  for (size_t i = 1; i < tr.t.size(); ++i) {
    auto div = [&](size_t k) { return (m.a[1] + m.a[3] * tr.y[k][0] * tr.y[k][0]) / I; };
    integral += 0.5 * (tr.t[i] - tr.t[i - 1]) * (div(i) + div(i - 1));
  }
  EXPECT_NEAR(std::abs(c.multipliers[0]), std::exp(integral), 1e-4);
  EXPECT_LT(c.largest_multiplier(), 1.0);
  // With the lag state the orbit has one more multiplier, and the cycle stays stable.
  LagModel l = m;
  l.lag_terms = {1};
  l.b = {0.02};
  l.tau = 0.5;
  const LagCycle cl = lag_free_cycle(l, I, 0.0, K, 0.0, 0.05, 300.0);
  ASSERT_TRUE(cl.settled);
  EXPECT_EQ(cl.multipliers.size(), 2u);
  EXPECT_LT(cl.largest_multiplier(), 1.0);
}

}  // namespace
}  // namespace wr::fitting
