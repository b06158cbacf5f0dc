#include "fitting/lag_model.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/types.hpp"

namespace wr::fitting {

namespace {

// phi_k, k = 1..6: the first six regressors of the 12-term model, for any scalar type.
template <class T>
T phi(int k, const T& th, const T& d) {
  switch (k) {
    case 1: return th;
    case 2: return d;
    case 3: return th * th * th;
    case 4: return th * th * d;
    case 5: return th * d * d;
    default: return d * d * d;
  }
}

// One step of tau x' + x = g for g linear between samples (exact): from x at t to t + h.
template <class T>
T lag_step(const T& x, const T& g0, const T& g1, double h, const T& tau) {
  using std::exp;
  const T a = exp(-h / tau);
  const T s = (g1 - g0) / h;
  return g1 - tau * s * (T(1.0) - a) + (x - g0) * a;
}

struct Scales {
  std::vector<double> a, b, f;  // RMS of the regressors (the parameters are value x scale)
  double m = 1.0, c = 1.0, th = 1.0;
};

// The flap's angle, rate and acceleration at row i (zero without flap columns).
double flap_column(const RollHistory& h, int which, size_t i) {
  const std::vector<double>& v = which == 0 ? h.flap : which == 1 ? h.flap_rate : h.flap_acc;
  return v.empty() ? 0.0 : v[i];
}

// Where each parameter block sits in a history's misfit.
struct Layout {
  int m = -1, x0 = -1, l2 = -1, x20 = -1, f = -1, flap = -1, y0 = -1;
  int blocks = 0;
};
Layout layout_of(const LagFitOptions& o) {
  Layout l;
  int n = 2;  // [a scaled], [log tau, b scaled]
  if (o.added_inertia) l.m = n++;
  l.x0 = n++;
  if (o.lag2) {
    l.l2 = n++;  // [log tau2, b2 scaled]
    l.x20 = n++;
  }
  if (!o.flap_terms.empty()) l.f = n++;
  if (o.flap_lag) {
    l.flap = n++;  // [log tau_f, c scaled]
    l.y0 = n++;
  }
  l.blocks = n;
  return l;
}

// The C_r misfit of one history, the states simulated along it.
struct HistoryMisfit {
  const RollHistory* h;
  const LagFitOptions* o;
  const Scales* sc;
  Layout l;
  double weight = 1.0;
  template <class T>
  bool operator()(T const* const* p, T* r) const {
    const T* a = p[0];
    const T* lag = p[1];
    const size_t q = o->lag_terms.size();
    using std::exp;
    const T tau = exp(lag[0]);
    const T m = l.m >= 0 ? p[l.m][0] / sc->m : T(0.0);
    const T x0 = p[l.x0][0];
    auto g_at = [&](size_t i) {
      T g(0.0);
      for (size_t c = 0; c < q; ++c) g += lag[1 + c] / sc->b[c] * phi(o->lag_terms[c], T(h->theta[i]), T(h->rate[i]));
      return g;
    };
    T tau2(1.0), b2(0.0), x2(0.0);
    if (l.l2 >= 0) {
      tau2 = exp(p[l.l2][0]);
      b2 = p[l.l2][1] / sc->th;
      x2 = p[l.x20][0];
    }
    T tau_f(1.0), c_f(0.0), y(0.0);
    if (l.flap >= 0) {
      tau_f = exp(p[l.flap][0]);
      c_f = p[l.flap][1] / sc->c;
      y = p[l.y0][0];
    }
    T x = x0, g_prev = g_at(0);
    for (size_t i = 0; i < h->size(); ++i) {
      if (i > 0) {
        const double dt = h->t[i] - h->t[i - 1];
        if (q > 0) {
          const T g = g_at(i);
          x = lag_step(x, g_prev, g, dt, tau);
          g_prev = g;
        }
        if (l.l2 >= 0) x2 = lag_step(x2, b2 * h->theta[i - 1], b2 * h->theta[i], dt, tau2);
        if (l.flap >= 0) y = lag_step(y, c_f * flap_column(*h, 0, i - 1), c_f * flap_column(*h, 0, i), dt, tau_f);
      }
      const auto reg = regressors(h->theta[i], h->rate[i]);
      T cr(0.0);
      for (size_t c = 0; c < o->terms.size(); ++c) cr += a[c] / sc->a[c] * reg[static_cast<size_t>(o->terms[c] - 1)];
      if (l.f >= 0)
        for (size_t c = 0; c < o->flap_terms.size(); ++c)
          cr += p[l.f][c] / sc->f[c] * flap_column(*h, o->flap_terms[c] - 1, i);
      r[i] = (cr + (q > 0 ? x : T(0.0)) + x2 + y + m * h->acceleration[i] - h->cr[i]) * weight;
    }
    return true;
  }
};

bool moves(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return x != 0.0; });
}

double rms_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

double LagModel::lag_input(double th, double thd) const {
  double g = 0.0;
  for (size_t c = 0; c < lag_terms.size(); ++c) g += b[c] * phi(lag_terms[c], th, thd);
  return g;
}

std::vector<double> LagModel::cr_along(const RollHistory& h, double x0, double y0, double x20) const {
  std::vector<double> cr(h.size());
  double x = x0, y = y0, x2 = x20, g_prev = h.size() ? lag_input(h.theta[0], h.rate[0]) : 0.0;
  for (size_t i = 0; i < h.size(); ++i) {
    if (i > 0 && has_state()) {
      const double g = lag_input(h.theta[i], h.rate[i]);
      x = lag_step(x, g_prev, g, h.t[i] - h.t[i - 1], tau);
      g_prev = g;
    }
    if (i > 0 && lag2) x2 = lag_step(x2, b2 * h.theta[i - 1], b2 * h.theta[i], h.t[i] - h.t[i - 1], tau2);
    if (i > 0 && flap_lag)
      y = lag_step(y, flap_gain * flap_column(h, 0, i - 1), flap_gain * flap_column(h, 0, i), h.t[i] - h.t[i - 1],
                   flap_tau);
    cr[i] = evaluate(a, h.theta[i], h.rate[i]) + (has_state() ? x : 0.0) + (lag2 ? x2 : 0.0) +
            added_inertia * h.acceleration[i];
    if (has_flap_terms())
      cr[i] += f[0] * flap_column(h, 0, i) + f[1] * flap_column(h, 1, i) + f[2] * flap_column(h, 2, i) +
               (flap_lag ? y : 0.0);
  }
  return cr;
}

LagStates LagModel::states_after(const RollHistory& h) const {
  LagStates s;
  for (size_t i = 1; i < h.size(); ++i) {
    const double dt = h.t[i] - h.t[i - 1];
    if (has_state())
      s.x = lag_step(s.x, lag_input(h.theta[i - 1], h.rate[i - 1]), lag_input(h.theta[i], h.rate[i]), dt, tau);
    if (lag2) s.x2 = lag_step(s.x2, b2 * h.theta[i - 1], b2 * h.theta[i], dt, tau2);
    if (flap_lag)
      s.y = lag_step(s.y, flap_gain * flap_column(h, 0, i - 1), flap_gain * flap_column(h, 0, i), dt, flap_tau);
  }
  return s;
}

std::complex<double> LagModel::flap_response(double w) const {
  const std::complex<double> iw(0.0, w);
  std::complex<double> H = f[0] + iw * f[1] - f[2] * w * w;
  if (flap_lag) H += flap_gain / (1.0 + iw * flap_tau);
  return H;
}

std::complex<double> LagModel::response(double w) const {
  const std::complex<double> iw(0.0, w);
  std::complex<double> H = a[0] + iw * a[1] - added_inertia * w * w;
  if (has_state()) {
    std::complex<double> G = 0.0;  // the linear part of g
    for (size_t c = 0; c < lag_terms.size(); ++c) {
      if (lag_terms[c] == 1) G += b[c];
      if (lag_terms[c] == 2) G += iw * b[c];
    }
    H += G / (1.0 + iw * tau);
  }
  if (lag2) H += b2 / (1.0 + iw * tau2);
  return H;
}

std::vector<std::complex<double>> linear_eigenvalues(const LagModel& m, double inertia, double damping,
                                                     double stiffness) {
  // (I - m) th'' = (a1 - K) th + (a2 - L) th' + x + x2;  tau x' = b1 th - x;  tau2 x2' = b2 th - x2.
  double b1 = 0.0;
  for (size_t c = 0; c < m.lag_terms.size(); ++c)
    if (m.lag_terms[c] == 1) b1 = m.b[c];
  const double Ie = inertia - m.added_inertia;
  if (!(Ie > 0.0)) throw InputError("model", "the added inertia is not smaller than the wing's: no dynamics");
  const int n = 2 + m.wing_states();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  A(0, 1) = 1.0;
  A(1, 0) = (m.a[0] - stiffness) / Ie;
  A(1, 1) = (m.a[1] - damping) / Ie;
  int k = 2;
  if (m.has_state()) {
    A(1, k) = 1.0 / Ie;
    A(k, 0) = b1 / m.tau;
    A(k, k) = -1.0 / m.tau;
    ++k;
  }
  if (m.lag2) {
    A(1, k) = 1.0 / Ie;
    A(k, 0) = m.b2 / m.tau2;
    A(k, k) = -1.0 / m.tau2;
  }
  const Eigen::VectorXcd ev = A.eigenvalues();
  std::vector<std::complex<double>> out(ev.data(), ev.data() + ev.size());
  std::sort(out.begin(), out.end(), [](auto x, auto y) { return x.real() > y.real(); });
  return out;
}

LagHopf lag_hopf(const LagModel& m, double I, double L, double K, bool in_damping, double lo, double hi) {
  auto eig = [&](double p) { return linear_eigenvalues(m, I, in_damping ? p : L, in_damping ? K : p).front(); };
  LagHopf h;
  const int scan = 400;
  for (int i = 0; i < scan; ++i) {
    double a = lo + (hi - lo) * i / scan, b = lo + (hi - lo) * (i + 1) / scan;
    double ga = eig(a).real();
    if ((ga > 0.0) == (eig(b).real() > 0.0)) continue;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (a + b), gm = eig(mid).real();
      if ((gm > 0.0) == (ga > 0.0)) a = mid, ga = gm;
      else b = mid;
    }
    h.found = true;
    h.parameter = 0.5 * (a + b);
    h.frequency = std::abs(eig(h.parameter).imag());
    return h;
  }
  return h;
}

StateTrajectory lag_simulate_from(const LagModel& m, double I, double L, double K, std::vector<double> y0,
                                  double t_end, double dt_out) {
  const double Ie = I - m.added_inertia;
  if (!(Ie > 0.0)) throw InputError("model", "the added inertia is not smaller than the wing's: no dynamics");
  const int ix = m.has_state() ? 2 : -1, ix2 = m.lag2 ? 2 + (m.has_state() ? 1 : 0) : -1;
  if (static_cast<int>(y0.size()) != 2 + m.wing_states()) throw InputError("model", "a start of the wrong size");
  auto f = [&](double, const double* y, double* yd) {
    const double th = y[0], om = y[1], x = ix >= 0 ? y[ix] : 0.0, x2 = ix2 >= 0 ? y[ix2] : 0.0;
    yd[0] = om;
    yd[1] = (evaluate(m.a, th, om) + x + x2 - L * om - K * th) / Ie;
    if (ix >= 0) yd[ix] = (m.lag_input(th, om) - x) / m.tau;
    if (ix2 >= 0) yd[ix2] = (m.b2 * th - x2) / m.tau2;
  };
  OdeOptions o;
  o.divergence_bound = 3.0;
  return integrate_states(f, std::move(y0), t_end, dt_out, o);
}

StateTrajectory lag_simulate(const LagModel& m, double I, double L, double K, double th0, double thd0, double x0,
                             double t_end, double dt_out) {
  std::vector<double> y0 = {th0, thd0};
  if (m.has_state()) y0.push_back(x0);
  if (m.lag2) y0.push_back(0.0);
  return lag_simulate_from(m, I, L, K, std::move(y0), t_end, dt_out);
}

double LagCycle::largest_multiplier() const {
  double r = 0.0;
  for (const auto& z : multipliers) r = std::max(r, std::abs(z));
  return r;
}

LagCycle lag_free_cycle(const LagModel& m, double I, double L, double K, double th0, double thd0, double t_end) {
  const StateTrajectory tr = lag_simulate(m, I, L, K, th0, thd0, 0.0, t_end, 0.01);
  LagCycle c;
  c.diverged = tr.diverged;
  // Peaks of |th| (th' changing sign) with their times.
  std::vector<double> peak, when;
  std::vector<size_t> at;
  for (size_t i = 1; i + 1 < tr.t.size(); ++i) {
    const double a0 = std::abs(tr.y[i - 1][0]), a1 = std::abs(tr.y[i][0]), a2 = std::abs(tr.y[i + 1][0]);
    if (a1 >= a0 && a1 > a2) {
      // The peak's time from the parabola through the three samples.
      const double den = a0 - 2.0 * a1 + a2, h = tr.t[i + 1] - tr.t[i];
      peak.push_back(a1);
      when.push_back(tr.t[i] + (den != 0.0 ? 0.5 * h * (a0 - a2) / den : 0.0));
      at.push_back(i);
    }
  }
  if (c.diverged || peak.size() < 8) return c;
  const size_t n = peak.size();
  double lo = peak[n - 1], hi = peak[n - 1];
  for (size_t k = n - 6; k < n; ++k) {
    lo = std::min(lo, peak[k]);
    hi = std::max(hi, peak[k]);
  }
  c.amplitude = 0.0;
  for (size_t k = n - 6; k < n; ++k) c.amplitude += peak[k] / 6.0;
  c.period = 2.0 * (when[n - 1] - when[n - 6]) / 5.0;  // peaks of |th| come twice a period
  c.settled = c.amplitude > 1e-4 && (hi - lo) < 0.005 * c.amplitude;
  for (size_t k = 0; k < n; ++k)
    if (std::abs(peak[k] - c.amplitude) < 0.01 * c.amplitude) {
      c.t_settled = when[k];
      break;
    }
  if (!c.settled) return c;
  // The monodromy matrix of the full state over one period from a sample on the cycle,
  // by central differences; its eigenvalue nearest 1 is the motion along the orbit.
  c.state = tr.y[at[n - 1]];
  const size_t d = c.state.size();
  auto after_period = [&](std::vector<double> y0) {
    const StateTrajectory p = lag_simulate_from(m, I, L, K, std::move(y0), c.period, c.period);
    return p.y.back();
  };
  Eigen::MatrixXd Mo(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(d));
  for (size_t j = 0; j < d; ++j) {
    double scale = 0.0;
    for (const auto& y : tr.y) scale = std::max(scale, std::abs(y[j]));
    const double h = 1e-5 * std::max(scale, 1e-8);
    std::vector<double> yp = c.state, ym = c.state;
    yp[j] += h;
    ym[j] -= h;
    const std::vector<double> fp = after_period(yp), fm = after_period(ym);
    for (size_t i = 0; i < d; ++i) Mo(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = (fp[i] - fm[i]) / (2.0 * h);
  }
  const Eigen::VectorXcd mu = Mo.eigenvalues();
  Eigen::Index trivial = 0;
  for (Eigen::Index k = 1; k < mu.size(); ++k)
    if (std::abs(mu(k) - 1.0) < std::abs(mu(trivial) - 1.0)) trivial = k;
  for (Eigen::Index k = 0; k < mu.size(); ++k)
    if (k != trivial) c.multipliers.push_back(mu(k));
  std::sort(c.multipliers.begin(), c.multipliers.end(), [](auto x, auto y) { return std::abs(x) > std::abs(y); });
  return c;
}

void LagFitOptions::validate() const {
  if (terms.empty() && lag_terms.empty()) throw InputError("--terms", "no terms to fit");
  for (int k : terms)
    if (k < 1 || k > 12) throw InputError("--terms", "a" + std::to_string(k) + " is not one of a1..a12");
  for (int k : lag_terms) {
    if (k < 1 || k > 6)
      throw InputError("--lag-terms", "phi" + std::to_string(k) + " is not one of 1, 3, 5, 6 (th, th^3, th th'^2, th'^3)");
    // th' = d th / dt and th^2 th' = d (th^3 / 3) / dt: through the lag each equals a
    // direct term plus the lag of th (or th^3), so the model would have no unique fit.
    if (k == 2 || k == 4)
      throw InputError("--lag-terms", std::string(k == 2 ? "th'" : "th^2 th'") + " is the rate of " +
                                          (k == 2 ? "th" : "th^3 / 3") +
                                          ": through the lag it duplicates a direct term and the lag of " +
                                          (k == 2 ? "th" : "th^3") + "; use 1, 3, 5 or 6");
  }
  for (int k : flap_terms)
    if (k < 1 || k > 3) throw InputError("--flap-terms", "f" + std::to_string(k) + " is not one of f1..f3");
  if (!(tau_min > 0.0 && tau_max > tau_min)) throw InputError("--tau-range", "needs 0 < min < max");
}

LagFitResult fit_lag(const std::vector<RollHistory>& hs, const std::vector<HistoryKind>& kinds,
                     const LagFitOptions& o) {
  o.validate();
  if (hs.empty()) throw InputError("fit", "no histories");
  const size_t p = o.terms.size(), q = o.lag_terms.size(), nf = o.flap_terms.size();
  const bool state = q > 0, fstate = o.flap_lag;
  const Layout lay = layout_of(o);
  size_t N = 0;
  bool any_flap = false;
  // Which histories start a state of their own: x0 where the wing moves, y0 where the flap does.
  std::vector<bool> free_x0(hs.size()), free_x20(hs.size()), free_y0(hs.size());
  for (size_t k = 0; k < hs.size(); ++k) {
    const RollHistory& h = hs[k];
    if (h.size() < 20) throw InputError("fit", "a history of " + std::to_string(h.size()) + " rows (20 at least)");
    for (size_t i = 1; i < h.size(); ++i)
      if (!(h.t[i] > h.t[i - 1])) throw InputError("fit", "a history whose times do not increase");
    N += h.size();
    free_x0[k] = state && (moves(h.theta) || moves(h.rate));
    free_x20[k] = o.lag2 && (moves(h.theta) || moves(h.rate));
    free_y0[k] = fstate && moves(h.flap);
    any_flap = any_flap || moves(h.flap);
  }
  if ((nf > 0 || fstate) && !any_flap)
    throw InputError("--flap-terms", "no history moves its flaps (theta21 columns): the flap terms cannot be fitted");
  const size_t nx0 = static_cast<size_t>(std::count(free_x0.begin(), free_x0.end(), true));
  const size_t ny0 = static_cast<size_t>(std::count(free_y0.begin(), free_y0.end(), true));
  const size_t nx20 = static_cast<size_t>(std::count(free_x20.begin(), free_x20.end(), true));
  const size_t P = p + (state ? 1 + q : 0) + (o.added_inertia ? 1 : 0) + nx0 + (o.lag2 ? 2 : 0) + nx20 + nf +
                   (fstate ? 2 : 0) + ny0;
  if (N < 2 * P + 5) throw InputError("fit", "too few samples (" + std::to_string(N) + ") for " + std::to_string(P) + " parameters");

  Scales sc;
  sc.a.assign(p, 0.0);
  sc.b.assign(q, 0.0);
  sc.f.assign(nf, 0.0);
  double acc2 = 0.0, d2 = 0.0, th2 = 0.0;
  for (const RollHistory& h : hs)
    for (size_t i = 0; i < h.size(); ++i) {
      const auto r = regressors(h.theta[i], h.rate[i]);
      for (size_t c = 0; c < p; ++c) sc.a[c] += r[static_cast<size_t>(o.terms[c] - 1)] * r[static_cast<size_t>(o.terms[c] - 1)];
      for (size_t c = 0; c < q; ++c) sc.b[c] += r[static_cast<size_t>(o.lag_terms[c] - 1)] * r[static_cast<size_t>(o.lag_terms[c] - 1)];
      for (size_t c = 0; c < nf; ++c) sc.f[c] += std::pow(flap_column(h, o.flap_terms[c] - 1, i), 2);
      acc2 += h.acceleration[i] * h.acceleration[i];
      d2 += std::pow(flap_column(h, 0, i), 2);
      th2 += h.theta[i] * h.theta[i];
    }
  auto finish_scale = [&](double& s) { s = s > 0.0 ? std::sqrt(s / static_cast<double>(N)) : 1.0; };
  for (double& s : sc.a) finish_scale(s);
  for (double& s : sc.b) finish_scale(s);
  for (double& s : sc.f) finish_scale(s);
  finish_scale(acc2);
  finish_scale(d2);
  finish_scale(th2);
  sc.m = acc2;
  sc.c = d2;
  sc.th = th2;

  // Equal weights: each history's misfit divided by its C_r's RMS about its mean
  // (relative to the mean of those), so that small-amplitude runs count as much as large ones.
  std::vector<double> weights(hs.size(), 1.0);
  if (o.equal_weights) {
    double mean_rms = 0.0;
    for (size_t k = 0; k < hs.size(); ++k) {
      double mu = 0.0, v = 0.0;
      for (double c : hs[k].cr) mu += c;
      mu /= static_cast<double>(hs[k].size());
      for (double c : hs[k].cr) v += (c - mu) * (c - mu);
      weights[k] = std::sqrt(v / static_cast<double>(hs[k].size()));
      if (!(weights[k] > 0.0)) throw InputError("fit", "a history whose C_r is constant cannot be weighted by its RMS");
      mean_rms += weights[k] / static_cast<double>(hs.size());
    }
    for (double& w : weights) w = mean_rms / w;
  }

  // The start: for given tau and tau_f the rest is linear (the states' responses to each
  // input, and the decay of each history's x0 and y0); the taus of the least residual
  // win, searched on a grid one after the other.
  const size_t cols = p + q + (o.added_inertia ? 1 : 0) + nx0 + (o.lag2 ? 1 : 0) + nx20 + nf + (fstate ? 1 : 0) + ny0;
  auto design = [&](double tau, double tau2, double tau_f, Eigen::MatrixXd& X, Eigen::VectorXd& y) {
    X.setZero(static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(cols));
    y.resize(static_cast<Eigen::Index>(N));
    Eigen::Index row = 0;
    size_t kx = 0, ky = 0, kx2 = 0;
    const size_t c_x0 = p + q + (o.added_inertia ? 1 : 0), c_2 = c_x0 + nx0, c_x20 = c_2 + (o.lag2 ? 1 : 0),
                 c_f = c_x20 + nx20, c_y0 = c_f + nf + (fstate ? 1 : 0);
    for (size_t k = 0; k < hs.size(); ++k) {
      const RollHistory& h = hs[k];
      std::vector<double> x(q, 0.0), g_prev(q, 0.0);
      double yf = 0.0, x2 = 0.0;
      for (size_t i = 0; i < h.size(); ++i, ++row) {
        const auto r = regressors(h.theta[i], h.rate[i]);
        size_t c = 0;
        for (; c < p; ++c) X(row, static_cast<Eigen::Index>(c)) = r[static_cast<size_t>(o.terms[c] - 1)] / sc.a[c];
        for (size_t l = 0; l < q; ++l, ++c) {
          const double g = r[static_cast<size_t>(o.lag_terms[l] - 1)] / sc.b[l];
          x[l] = i == 0 ? 0.0 : lag_step(x[l], g_prev[l], g, h.t[i] - h.t[i - 1], tau);
          g_prev[l] = g;
          X(row, static_cast<Eigen::Index>(c)) = x[l];
        }
        if (o.added_inertia) X(row, static_cast<Eigen::Index>(c++)) = h.acceleration[i] / sc.m;
        if (free_x0[k]) X(row, static_cast<Eigen::Index>(c_x0 + kx)) = std::exp(-(h.t[i] - h.t[0]) / tau);
        if (o.lag2) {
          if (i > 0) x2 = lag_step(x2, h.theta[i - 1] / sc.th, h.theta[i] / sc.th, h.t[i] - h.t[i - 1], tau2);
          X(row, static_cast<Eigen::Index>(c_2)) = x2;
        }
        if (free_x20[k]) X(row, static_cast<Eigen::Index>(c_x20 + kx2)) = std::exp(-(h.t[i] - h.t[0]) / tau2);
        for (size_t l = 0; l < nf; ++l)
          X(row, static_cast<Eigen::Index>(c_f + l)) = flap_column(h, o.flap_terms[l] - 1, i) / sc.f[l];
        if (fstate) {
          if (i > 0)
            yf = lag_step(yf, flap_column(h, 0, i - 1) / sc.c, flap_column(h, 0, i) / sc.c, h.t[i] - h.t[i - 1], tau_f);
          X(row, static_cast<Eigen::Index>(c_f + nf)) = yf;
        }
        if (free_y0[k]) X(row, static_cast<Eigen::Index>(c_y0 + ky)) = std::exp(-(h.t[i] - h.t[0]) / tau_f);
        y(row) = h.cr[i] * weights[k];
        X.row(row) *= weights[k];
      }
      kx += free_x0[k] ? 1 : 0;
      kx2 += free_x20[k] ? 1 : 0;
      ky += free_y0[k] ? 1 : 0;
    }
  };
  double tau0 = 1.0, tauf0 = 1.0, tau20 = 0.1;
  Eigen::VectorXd beta;
  {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    double best = std::numeric_limits<double>::infinity();
    // which: 0 tau, 1 tau2, 2 tau_f
    auto search = [&](int which) {
      const int grid = 41;
      double* taus[3] = {&tau0, &tau20, &tauf0};
      for (int n = 0; n < grid; ++n) {
        const double t = o.tau_min * std::pow(o.tau_max / o.tau_min, n / (grid - 1.0));
        double trial[3] = {tau0, tau20, tauf0};
        trial[which] = t;
        design(trial[0], trial[1], trial[2], X, y);
        const Eigen::VectorXd bb = X.colPivHouseholderQr().solve(y);
        const double rss = (X * bb - y).squaredNorm();
        if (rss < best) {
          best = rss;
          *taus[which] = t;
          beta = bb;
        }
      }
    };
    design(tau0, tau20, tauf0, X, y);
    beta = X.colPivHouseholderQr().solve(y);
    best = (X * beta - y).squaredNorm();
    for (int pass = 0; pass < (o.lag2 ? 2 : 1); ++pass) {
      if (state) search(0);
      if (o.lag2) search(1);
      if (fstate) search(2);
    }
    if (state && fstate && !o.lag2) search(0);
  }

  // Ceres: all parameters together, the taus as their logarithms within their bounds.
  std::vector<double> A(std::max<size_t>(p, 1), 0.0), L(1 + q), M(1, 0.0), X0(hs.size(), 0.0), F(std::max<size_t>(nf, 1), 0.0),
      FL(2, 0.0), Y0(hs.size(), 0.0), L2(2, 0.0), X20(hs.size(), 0.0);
  {
    size_t c = 0;
    for (; c < p; ++c) A[c] = beta(static_cast<Eigen::Index>(c));
    L[0] = std::log(tau0);
    for (size_t l = 0; l < q; ++l, ++c) L[1 + l] = beta(static_cast<Eigen::Index>(c));
    if (o.added_inertia) M[0] = beta(static_cast<Eigen::Index>(c++));
    for (size_t k = 0; k < hs.size(); ++k)
      if (free_x0[k]) X0[k] = beta(static_cast<Eigen::Index>(c++));
    L2[0] = std::log(tau20);
    if (o.lag2) L2[1] = beta(static_cast<Eigen::Index>(c++));
    for (size_t k = 0; k < hs.size(); ++k)
      if (free_x20[k]) X20[k] = beta(static_cast<Eigen::Index>(c++));
    for (size_t l = 0; l < nf; ++l) F[l] = beta(static_cast<Eigen::Index>(c++));
    FL[0] = std::log(tauf0);
    if (fstate) FL[1] = beta(static_cast<Eigen::Index>(c++));
    for (size_t k = 0; k < hs.size(); ++k)
      if (free_y0[k]) Y0[k] = beta(static_cast<Eigen::Index>(c++));
  }
  ceres::Problem problem;
  for (size_t k = 0; k < hs.size(); ++k) {
    auto* f = new ceres::DynamicAutoDiffCostFunction<HistoryMisfit, 8>(
        new HistoryMisfit{&hs[k], &o, &sc, lay, weights[k]});
    std::vector<double*> blocks;
    f->AddParameterBlock(static_cast<int>(A.size()));
    blocks.push_back(A.data());
    f->AddParameterBlock(static_cast<int>(1 + q));
    blocks.push_back(L.data());
    if (o.added_inertia) {
      f->AddParameterBlock(1);
      blocks.push_back(M.data());
    }
    f->AddParameterBlock(1);
    blocks.push_back(&X0[k]);
    if (o.lag2) {
      f->AddParameterBlock(2);
      blocks.push_back(L2.data());
      f->AddParameterBlock(1);
      blocks.push_back(&X20[k]);
    }
    if (nf > 0) {
      f->AddParameterBlock(static_cast<int>(nf));
      blocks.push_back(F.data());
    }
    if (fstate) {
      f->AddParameterBlock(2);
      blocks.push_back(FL.data());
      f->AddParameterBlock(1);
      blocks.push_back(&Y0[k]);
    }
    f->SetNumResiduals(static_cast<int>(hs[k].size()));
    problem.AddResidualBlock(f, nullptr, blocks);
    if (!free_x0[k]) problem.SetParameterBlockConstant(&X0[k]);
    if (o.lag2 && !free_x20[k]) problem.SetParameterBlockConstant(&X20[k]);
    if (fstate && !free_y0[k]) problem.SetParameterBlockConstant(&Y0[k]);
  }
  if (p == 0) problem.SetParameterBlockConstant(A.data());
  if (state) {
    problem.SetParameterLowerBound(L.data(), 0, std::log(o.tau_min));
    problem.SetParameterUpperBound(L.data(), 0, std::log(o.tau_max));
  } else {
    problem.SetParameterBlockConstant(L.data());
  }
  if (o.lag2) {
    problem.SetParameterLowerBound(L2.data(), 0, std::log(o.tau_min));
    problem.SetParameterUpperBound(L2.data(), 0, std::log(o.tau_max));
  }
  if (fstate) {
    problem.SetParameterLowerBound(FL.data(), 0, std::log(o.tau_min));
    problem.SetParameterUpperBound(FL.data(), 0, std::log(o.tau_max));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  so.gradient_tolerance = 1e-16;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) throw FitError("fit: lag model: Ceres found no usable solution: " + summary.message);

  LagFitResult out;
  LagModel& m = out.model;
  for (size_t k = 0; k < p; ++k) m.a[static_cast<size_t>(o.terms[k] - 1)] = A[k] / sc.a[k];
  m.lag_terms = o.lag_terms;
  m.tau = std::exp(L[0]);
  for (size_t l = 0; l < q; ++l) m.b.push_back(L[1 + l] / sc.b[l]);
  m.added_inertia = o.added_inertia ? M[0] / sc.m : 0.0;
  for (size_t l = 0; l < nf; ++l) m.f[static_cast<size_t>(o.flap_terms[l] - 1)] = F[l] / sc.f[l];
  m.lag2 = o.lag2;
  if (o.lag2) {
    m.tau2 = std::exp(L2[0]);
    m.b2 = L2[1] / sc.th;
  }
  m.flap_lag = fstate;
  if (fstate) {
    m.flap_tau = std::exp(FL[0]);
    m.flap_gain = FL[1] / sc.c;
  }
  out.x0 = state ? X0 : std::vector<double>(hs.size(), 0.0);
  out.y0 = fstate ? Y0 : std::vector<double>(hs.size(), 0.0);
  out.x20 = o.lag2 ? X20 : std::vector<double>(hs.size(), 0.0);
  out.samples = static_cast<int>(N);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.solver_report = summary.BriefReport();

  // Misfit, R^2, standard errors and the condition of the scaled Jacobian.
  double rss = 0.0, mean = 0.0, var = 0.0;
  for (const RollHistory& h : hs)
    for (double v : h.cr) mean += v;
  mean /= static_cast<double>(N);
  for (size_t k = 0; k < hs.size(); ++k) {
    const std::vector<double> cr = m.cr_along(hs[k], out.x0[k], out.y0[k], out.x20[k]);
    std::vector<double> d(cr.size());
    for (size_t i = 0; i < cr.size(); ++i) {
      d[i] = cr[i] - hs[k].cr[i];
      rss += d[i] * d[i];
      var += (hs[k].cr[i] - mean) * (hs[k].cr[i] - mean);
    }
    out.rms_by_history.push_back(rms_of(d));
  }
  out.rms = std::sqrt(rss / static_cast<double>(N));
  out.r2 = var > 0.0 ? 1.0 - rss / var : 0.0;
  {
    // The free blocks in an order of our own (Ceres' own follows the blocks' addresses).
    std::vector<double*> order;
    if (p > 0) order.push_back(A.data());
    if (state) order.push_back(L.data());
    if (o.added_inertia) order.push_back(M.data());
    for (size_t k = 0; k < hs.size(); ++k)
      if (free_x0[k]) order.push_back(&X0[k]);
    if (o.lag2) order.push_back(L2.data());
    for (size_t k = 0; k < hs.size(); ++k)
      if (free_x20[k]) order.push_back(&X20[k]);
    if (nf > 0) order.push_back(F.data());
    if (fstate) order.push_back(FL.data());
    for (size_t k = 0; k < hs.size(); ++k)
      if (free_y0[k]) order.push_back(&Y0[k]);
    ceres::Problem::EvaluateOptions eo;
    eo.parameter_blocks = order;
    ceres::CRSMatrix crs;
    problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r)
      for (int k = crs.rows[static_cast<size_t>(r)]; k < crs.rows[static_cast<size_t>(r) + 1]; ++k)
        J(r, crs.cols[static_cast<size_t>(k)]) = crs.values[static_cast<size_t>(k)];
    // Column-normalised: the condition says how well the data separate the parameters.
    Eigen::VectorXd norms = J.colwise().norm().transpose();
    for (Eigen::Index j = 0; j < J.cols(); ++j)
      if (norms(j) > 0.0) J.col(j) /= norms(j);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
    const auto& s = svd.singularValues();
    out.condition = s.size() && s(s.size() - 1) > 0.0 ? s(0) / s(s.size() - 1) : std::numeric_limits<double>::infinity();
    const double dof = static_cast<double>(N) - static_cast<double>(crs.num_cols);
    const double sigma2 = dof > 0.0 ? rss / dof : 0.0;
    const Eigen::MatrixXd C = (J.transpose() * J).completeOrthogonalDecomposition().pseudoInverse() * sigma2;
    std::vector<double> se(static_cast<size_t>(crs.num_cols));
    for (Eigen::Index j = 0; j < J.cols(); ++j)
      se[static_cast<size_t>(j)] = norms(j) > 0.0 ? std::sqrt(std::max(0.0, C(j, j))) / norms(j) : std::nan("");
    size_t col = 0;
    out.b_std_error.assign(q, std::nan(""));
    for (double* blk : order) {
      const int size = problem.ParameterBlockSize(blk);
      for (int e = 0; e < size; ++e, ++col) {
        const double s_e = se[col];
        const size_t ue = static_cast<size_t>(e);
        if (blk == A.data()) out.a_std_error[static_cast<size_t>(o.terms[ue] - 1)] = s_e / sc.a[ue];
        if (blk == L.data()) {
          if (e == 0) out.tau_std_error = m.tau * s_e;  // d tau = tau d log tau
          else out.b_std_error[ue - 1] = s_e / sc.b[ue - 1];
        }
        if (blk == M.data()) out.added_inertia_std_error = s_e / sc.m;
        if (blk == F.data()) out.f_std_error[static_cast<size_t>(o.flap_terms[ue] - 1)] = s_e / sc.f[ue];
        if (blk == L2.data()) {
          if (e == 0) out.tau2_std_error = m.tau2 * s_e;
          else out.b2_std_error = s_e / sc.th;
        }
        if (blk == FL.data()) {
          if (e == 0) out.flap_tau_std_error = m.flap_tau * s_e;
          else out.flap_gain_std_error = s_e / sc.c;
        }
      }
    }
  }

  // What the data cannot tell.
  const long forced = std::count(kinds.begin(), kinds.end(), HistoryKind::forced);
  if (hs.size() == 1 && o.added_inertia && state)
    out.warnings.push_back("a single history cannot separate added inertia from the lag; add forced runs at other frequencies");
  if (state && forced < 2 && hs.size() < 3)
    out.warnings.push_back("the lag is identified from " + std::to_string(hs.size()) +
                           " history(ies) and fewer than two forced runs: its tau trades against the quasi-steady "
                           "damping; add forced-roll runs at two or more frequencies");
  if (o.lag2 && (m.tau2 <= 1.01 * o.tau_min || m.tau2 >= 0.99 * o.tau_max))
    out.warnings.push_back("tau2 reached its bound (" + std::to_string(m.tau2) + "): the data do not fix a second lag");
  if (fstate && (m.flap_tau <= 1.01 * o.tau_min || m.flap_tau >= 0.99 * o.tau_max))
    out.warnings.push_back("tau_f reached its bound (" + std::to_string(m.flap_tau) + "): the data do not fix the flap's lag");
  if (state && (m.tau <= 1.01 * o.tau_min || m.tau >= 0.99 * o.tau_max))
    out.warnings.push_back("tau reached its bound (" + std::to_string(m.tau) + "): the data do not fix the lag in [" +
                           std::to_string(o.tau_min) + ", " + std::to_string(o.tau_max) + "]");
  double smallest = std::numeric_limits<double>::infinity();
  for (const RollHistory& h : hs) {
    const std::vector<double> peaks = half_cycle_peaks(h);
    if (!peaks.empty()) smallest = std::min(smallest, *std::min_element(peaks.begin(), peaks.end()));
  }
  if (std::isfinite(smallest) && rad2deg(smallest) > 5.0) {
    std::ostringstream os;
    os.precision(3);
    os << "the histories hold no half-cycle below " << rad2deg(smallest)
       << " deg: the model says nothing about small amplitudes (the onset, the growth from rest); add a run that "
          "grows from a small disturbance or forced runs of small amplitude";
    out.warnings.push_back(os.str());
  }
  if (out.condition > 1e8) {
    std::ostringstream os;
    os.precision(3);
    os << "the parameters are nearly dependent (condition " << out.condition << "): drop terms or add runs";
    out.warnings.push_back(os.str());
  }
  auto unidentified = [&](const std::string& name, double value, double se) {
    if (std::isfinite(se) && std::abs(se) > std::abs(value))
      out.warnings.push_back(name + " is not identified (standard error above its value)");
  };
  for (size_t l = 0; l < q; ++l) unidentified("b" + std::to_string(o.lag_terms[l]) + " of the lag", m.b[l], out.b_std_error[l]);
  if (o.lag2) {
    unidentified("b2 of the second lag", m.b2, out.b2_std_error);
    if (state && std::abs(std::log(m.tau2 / m.tau)) < 0.05)
      out.warnings.push_back("the two lags have the same time constant (" + std::to_string(m.tau) + ", " +
                             std::to_string(m.tau2) + "): the data hold one lag; drop --second-lag");
  }
  for (int k : o.flap_terms)
    unidentified("f" + std::to_string(k), m.f[static_cast<size_t>(k - 1)], out.f_std_error[static_cast<size_t>(k - 1)]);
  if (fstate) unidentified("c of the flap's lag", m.flap_gain, out.flap_gain_std_error);
  for (size_t k = 0; k < p; ++k) {
    const size_t j = static_cast<size_t>(o.terms[k] - 1);
    if (std::abs(out.a_std_error[j]) > std::abs(m.a[j]) && std::isfinite(out.a_std_error[j]))
      out.warnings.push_back("a" + std::to_string(o.terms[k]) + " is not identified (standard error above its value)");
  }
  return out;
}

}  // namespace wr::fitting
