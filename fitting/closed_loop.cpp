#include "fitting/closed_loop.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/types.hpp"

namespace wr::fitting {

namespace {

using Mat = Eigen::MatrixXd;
using CMat = Eigen::MatrixXcd;
using cd = std::complex<double>;

// E x' = M x (+ e_act v): states theta, theta', z (with the integral), d, d', the Pade
// states (with a delay, closed loop) and the lag model's x and y.  closed: the
// actuator's command is the controller's (delayed) output; else v is free.
struct Index {
  int th = 0, om = 1, z = -1, d = -1, eta = -1, p1 = -1, p2 = -1, x = -1, x2 = -1, y = -1, n = 0;
};
Index descriptor(const FlapReducedModel& m, const FeedbackGains& g, bool closed, Mat& E, Mat& M) {
  const double Ie = m.props.composite_inertia(), A = m.props.coupling();
  const LagModel& a = m.aero;
  Index ix;
  int n = 2;
  if (g.ki != 0.0) ix.z = n++;  // without the integral z is not a state (its eigenvalue 0 is spurious)
  ix.d = n++;
  ix.eta = n++;
  if (closed && g.delay > 0.0) {
    ix.p1 = n++;
    ix.p2 = n++;
  }
  if (a.has_state()) ix.x = n++;
  if (a.lag2) ix.x2 = n++;
  if (a.flap_lag) ix.y = n++;
  ix.n = n;
  E = Mat::Zero(n, n);
  M = Mat::Zero(n, n);
  const double k = m.roll.stiffness, lambda = m.roll.damping;
  E(ix.th, ix.th) = 1.0, M(ix.th, ix.om) = 1.0;                             // theta' = omega
  E(ix.om, ix.om) = Ie - a.added_inertia, E(ix.om, ix.eta) = -(a.f[2] - A);  // the wing (Eq. 15 linearised)
  M(ix.om, ix.th) = a.a[0] - k, M(ix.om, ix.om) = a.a[1] - lambda, M(ix.om, ix.d) = a.f[0], M(ix.om, ix.eta) = a.f[1];
  if (ix.z >= 0) E(ix.z, ix.z) = 1.0, M(ix.z, ix.th) = 1.0;  // z' = theta
  E(ix.d, ix.d) = 1.0, M(ix.d, ix.eta) = 1.0;                  // d' = eta
  M(ix.eta, ix.d) = -1.0, M(ix.eta, ix.eta) = -g.lag;          // 0 = v - d - lag eta
  if (ix.x >= 0) {  // tau x' = b1 theta - x (the lag's input linearised at theta = 0)
    double b1 = 0.0;
    for (size_t c = 0; c < a.lag_terms.size(); ++c)
      if (a.lag_terms[c] == 1) b1 = a.b[c];
    E(ix.x, ix.x) = a.tau, M(ix.x, ix.th) = b1, M(ix.x, ix.x) = -1.0, M(ix.om, ix.x) = 1.0;
  }
  if (ix.x2 >= 0) E(ix.x2, ix.x2) = a.tau2, M(ix.x2, ix.th) = a.b2, M(ix.x2, ix.x2) = -1.0, M(ix.om, ix.x2) = 1.0;
  if (ix.y >= 0) E(ix.y, ix.y) = a.flap_tau, M(ix.y, ix.d) = a.flap_gain, M(ix.y, ix.y) = -1.0, M(ix.om, ix.y) = 1.0;
  if (!closed) return ix;
  // v = u(t - delay), u = -(Kp theta + Kd omega + Ki z); the (2,2) Pade approximant
  // e^{-sT} = 1 - (12/T) s / (s^2 + (6/T) s + 12/T^2).
  auto add_control = [&](int row) {
    M(row, ix.th) += -g.kp;
    M(row, ix.om) += -g.kd;
    if (ix.z >= 0) M(row, ix.z) += -g.ki;
  };
  add_control(ix.eta);
  if (ix.p1 >= 0) {
    const double T = g.delay;
    M(ix.eta, ix.p2) += -12.0 / T;
    E(ix.p1, ix.p1) = 1.0, M(ix.p1, ix.p2) = 1.0;
    E(ix.p2, ix.p2) = 1.0, M(ix.p2, ix.p1) = -12.0 / (T * T), M(ix.p2, ix.p2) = -6.0 / T;
    add_control(ix.p2);
  }
  return ix;
}

FeedbackGains scaled(FeedbackGains g, double s) {
  g.kp *= s;
  g.kd *= s;
  g.ki *= s;
  return g;
}

double growth(const FlapReducedModel& m, const FeedbackGains& g) {
  const auto ev = closed_loop_eigenvalues(m, g);
  return ev.empty() ? -std::numeric_limits<double>::infinity() : ev.front().real();
}

constexpr double kStableTol = 1e-9;

}  // namespace

std::vector<std::complex<double>> closed_loop_eigenvalues(const FlapReducedModel& m, const FeedbackGains& g) {
  Mat E, M;
  descriptor(m, g, true, E, M);
  Eigen::GeneralizedEigenSolver<Mat> ges(M, E);  // M x = s E x
  std::vector<cd> out;
  const auto alphas = ges.alphas();
  const auto betas = ges.betas();
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff() / std::max(1e-300, E.cwiseAbs().maxCoeff()));
  for (Eigen::Index i = 0; i < alphas.size(); ++i) {
    const double b = betas(i);
    if (std::abs(b) <= 1e-12 * std::abs(alphas(i)) || std::abs(b) < 1e-300) continue;  // infinite
    const cd s = alphas(i) / b;
    if (std::abs(s) > 1e10 * scale) continue;
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const cd& a, const cd& b) {
    return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
  });
  return out;
}

std::complex<double> loop_gain(const FlapReducedModel& m, const FeedbackGains& g, double w) {
  Mat E, M;
  const Index ix = descriptor(m, g, false, E, M);
  const cd iw(0.0, w);
  const CMat K = iw * E.cast<cd>() - M.cast<cd>();
  Eigen::VectorXcd b = Eigen::VectorXcd::Zero(ix.n);
  b(ix.eta) = 1.0;  // the actuator's row
  const Eigen::VectorXcd x = K.fullPivLu().solve(b);
  const cd u = -(g.kp * x(ix.th) + g.kd * x(ix.om) + (ix.z >= 0 ? g.ki * x(ix.z) : cd(0.0)));
  return -std::exp(-iw * g.delay) * u;
}

LoopMargins loop_margins(const FlapReducedModel& m, const FeedbackGains& g, double w_lo, double w_hi) {
  LoopMargins r;
  const auto ev = closed_loop_eigenvalues(m, g);
  if (!ev.empty()) {
    r.growth_rate = ev.front().real();
    r.frequency = std::abs(ev.front().imag());
  }
  r.stable = r.growth_rate < kStableTol;
  // The loop's frequency response on a logarithmic grid; crossings refined by bisection.
  const int n = 4000;
  std::vector<double> w(n + 1);
  std::vector<cd> L(n + 1);
  for (int i = 0; i <= n; ++i) {
    w[i] = w_lo * std::pow(w_hi / w_lo, static_cast<double>(i) / n);
    L[i] = loop_gain(m, g, w[i]);
  }
  auto refine = [&](double a, double b, auto f) {
    double fa = f(a);
    for (int it = 0; it < 80; ++it) {
      const double c = std::sqrt(a * b);
      const double fc = f(c);
      if ((fc < 0.0) == (fa < 0.0)) a = c, fa = fc;
      else b = c;
    }
    return std::sqrt(a * b);
  };
  // Gain multipliers where the Nyquist curve crosses the negative real axis.
  std::vector<double> candidates;
  for (int i = 0; i < n; ++i)
    if ((L[i].imag() < 0.0) != (L[i + 1].imag() < 0.0)) {
      const double wc = refine(w[i], w[i + 1], [&](double x) { return loop_gain(m, g, x).imag(); });
      const cd Lc = loop_gain(m, g, wc);
      if (Lc.real() < 0.0) candidates.push_back(-1.0 / Lc.real());
    }
  // A real eigenvalue through s = 0: g L(0) = -1.
  {
    Mat E, M;
    descriptor(m, g, false, E, M);
    Eigen::FullPivLU<Mat> lu(M);
    if (lu.isInvertible()) {
      const cd L0 = loop_gain(m, g, 0.0);
      if (L0.real() < 0.0 && std::abs(L0.imag()) < 1e-12 * std::abs(L0)) candidates.push_back(-1.0 / L0.real());
    }
  }
  std::sort(candidates.begin(), candidates.end());
  r.gain_low = 0.0;
  r.gain_high = std::numeric_limits<double>::infinity();
  for (double c : candidates) {
    if (c < 1.0) r.gain_low = std::max(r.gain_low, c);
    if (c > 1.0) r.gain_high = std::min(r.gain_high, c);
  }
  // A crossing found in frequency must change stability; where the eigenvalues disagree
  // (a crossing outside [w_lo, w_hi]), trust the eigenvalues' scan.
  if (r.stable && r.gain_low == 0.0 && growth(m, scaled(g, 1e-3)) > kStableTol) {
    double a = 1e-3, b = 1.0;
    for (int it = 0; it < 60; ++it) {
      const double c = std::sqrt(a * b);
      (growth(m, scaled(g, c)) > kStableTol ? a : b) = c;
    }
    r.gain_low = b;
  }
  // Gain crossovers |L| = 1: the phase margin and the delay margin.
  r.phase_margin_deg = std::numeric_limits<double>::infinity();
  r.delay_margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i)
    if ((std::abs(L[i]) < 1.0) != (std::abs(L[i + 1]) < 1.0)) {
      const double wc = refine(w[i], w[i + 1], [&](double x) { return std::abs(loop_gain(m, g, x)) - 1.0; });
      const double ph = std::arg(loop_gain(m, g, wc));  // (-pi, pi]
      double pm = ph + kPi;                             // the extra lag that reaches -1
      pm = std::fmod(pm, 2.0 * kPi);
      if (pm < 0.0) pm += 2.0 * kPi;
      const double pm_signed = pm > kPi ? pm - 2.0 * kPi : pm;
      if (std::abs(rad2deg(pm_signed)) < std::abs(r.phase_margin_deg)) {
        r.phase_margin_deg = rad2deg(pm_signed);
        r.crossover_frequency = wc;
      }
      r.delay_margin = std::min(r.delay_margin, pm / wc);
      r.has_crossover = true;
    }
  if (!r.has_crossover) r.phase_margin_deg = std::numeric_limits<double>::infinity();
  return r;
}

}  // namespace wr::fitting
