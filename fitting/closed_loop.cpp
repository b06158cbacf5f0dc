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

// E x' = M x (+ e4 v): states theta, theta', z, d, d' and, with a delay, the Pade states.
// closed: the actuator's command is the controller's (delayed) output; else v is free.
void descriptor(const FlapReducedModel& m, const FeedbackGains& g, bool closed, Mat& E, Mat& M) {
  const double Ie = m.props.composite_inertia(), A = m.props.coupling();
  const bool pade = closed && g.delay > 0.0;
  const int n = pade ? 7 : 5;
  E = Mat::Zero(n, n);
  M = Mat::Zero(n, n);
  const double k = m.roll.stiffness, lambda = m.roll.damping;
  E(0, 0) = 1.0, M(0, 1) = 1.0;                             // theta' = omega
  E(1, 1) = Ie, E(1, 4) = -(m.f[2] - A);                    // the wing (Eq. 15 linearised)
  M(1, 0) = m.a[0] - k, M(1, 1) = m.a[1] - lambda, M(1, 3) = m.f[0], M(1, 4) = m.f[1];
  E(2, 2) = 1.0, M(2, 0) = 1.0;                             // z' = theta
  E(3, 3) = 1.0, M(3, 4) = 1.0;                             // d' = eta
  M(4, 3) = -1.0, M(4, 4) = -g.lag;                         // 0 = v - d - lag eta
  if (!closed) return;
  // v = u(t - delay), u = -(Kp theta + Kd omega + Ki z); the (2,2) Pade approximant
  // e^{-sT} = 1 - (12/T) s / (s^2 + (6/T) s + 12/T^2).
  const double c[3] = {-g.kp, -g.kd, -g.ki};
  for (int j = 0; j < 3; ++j) M(4, j) += c[j];
  if (pade) {
    const double T = g.delay;
    M(4, 6) += -12.0 / T;
    E(5, 5) = 1.0, M(5, 6) = 1.0;
    E(6, 6) = 1.0, M(6, 5) = -12.0 / (T * T), M(6, 6) = -6.0 / T;
    for (int j = 0; j < 3; ++j) M(6, j) += c[j];
  }
  if (g.ki == 0.0) {  // without the integral, z is not a state of the loop (its eigenvalue 0 is spurious)
    auto drop = [](Mat& X) {
      Mat Y(X.rows() - 1, X.cols() - 1);
      const Eigen::Index r = X.rows();
      Y.topLeftCorner(2, 2) = X.topLeftCorner(2, 2);
      Y.topRightCorner(2, r - 3) = X.topRightCorner(2, r - 3);
      Y.bottomLeftCorner(r - 3, 2) = X.bottomLeftCorner(r - 3, 2);
      Y.bottomRightCorner(r - 3, r - 3) = X.bottomRightCorner(r - 3, r - 3);
      X = Y;
    };
    drop(E);
    drop(M);
  }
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
  descriptor(m, g, false, E, M);
  const cd iw(0.0, w);
  const CMat K = iw * E.cast<cd>() - M.cast<cd>();
  const Eigen::Index n = E.rows();  // 5 states, or 4 without the integral
  Eigen::VectorXcd b = Eigen::VectorXcd::Zero(n);
  b(n - 1) = 1.0;  // the actuator's row
  const Eigen::VectorXcd x = K.fullPivLu().solve(b);
  const cd u = -(g.kp * x(0) + g.kd * x(1) + (n == 5 ? g.ki * x(2) : cd(0.0)));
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
