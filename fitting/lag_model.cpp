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
  std::vector<double> a, b;  // RMS of the regressors (the parameters are value x scale)
  double m = 1.0;
};

// The C_r misfit of one history; parameters: [a scaled], [log tau, b scaled], [m scaled]?, [x0].
struct HistoryMisfit {
  const RollHistory* h;
  const LagFitOptions* o;
  const Scales* sc;
  template <class T>
  bool operator()(T const* const* p, T* r) const {
    const T* a = p[0];
    const T* lag = p[1];
    const size_t q = o->lag_terms.size();
    using std::exp;
    const T tau = exp(lag[0]);
    const T m = o->added_inertia ? p[2][0] / sc->m : T(0.0);
    const T x0 = p[o->added_inertia ? 3 : 2][0];
    auto g_at = [&](size_t i) {
      T g(0.0);
      for (size_t c = 0; c < q; ++c) g += lag[1 + c] / sc->b[c] * phi(o->lag_terms[c], T(h->theta[i]), T(h->rate[i]));
      return g;
    };
    T x = x0, g_prev = g_at(0);
    for (size_t i = 0; i < h->size(); ++i) {
      if (i > 0) {
        const T g = g_at(i);
        x = lag_step(x, g_prev, g, h->t[i] - h->t[i - 1], tau);
        g_prev = g;
      }
      const auto reg = regressors(h->theta[i], h->rate[i]);
      T cr(0.0);
      for (size_t c = 0; c < o->terms.size(); ++c) cr += a[c] / sc->a[c] * reg[static_cast<size_t>(o->terms[c] - 1)];
      r[i] = cr + x + m * h->acceleration[i] - h->cr[i];
    }
    return true;
  }
};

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

std::vector<double> LagModel::cr_along(const RollHistory& h, double x0) const {
  std::vector<double> cr(h.size());
  double x = x0, g_prev = h.size() ? lag_input(h.theta[0], h.rate[0]) : 0.0;
  for (size_t i = 0; i < h.size(); ++i) {
    if (i > 0 && has_state()) {
      const double g = lag_input(h.theta[i], h.rate[i]);
      x = lag_step(x, g_prev, g, h.t[i] - h.t[i - 1], tau);
      g_prev = g;
    }
    cr[i] = evaluate(a, h.theta[i], h.rate[i]) + (has_state() ? x : 0.0) + added_inertia * h.acceleration[i];
  }
  return cr;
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
  return H;
}

std::vector<std::complex<double>> linear_eigenvalues(const LagModel& m, double inertia, double damping,
                                                     double stiffness) {
  // (I - m) th'' = (a1 - K) th + (a2 - L) th' + x;  tau x' = b1 th + b2 th' - x.
  double b1 = 0.0, b2 = 0.0;
  for (size_t c = 0; c < m.lag_terms.size(); ++c) {
    if (m.lag_terms[c] == 1) b1 = m.b[c];
    if (m.lag_terms[c] == 2) b2 = m.b[c];
  }
  const double Ie = inertia - m.added_inertia;
  if (!(Ie > 0.0)) throw InputError("model", "the added inertia is not smaller than the wing's: no dynamics");
  const int n = m.has_state() ? 3 : 2;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  A(0, 1) = 1.0;
  A(1, 0) = (m.a[0] - stiffness) / Ie;
  A(1, 1) = (m.a[1] - damping) / Ie;
  if (n == 3) {
    A(1, 2) = 1.0 / Ie;
    A(2, 0) = b1 / m.tau;
    A(2, 1) = b2 / m.tau;
    A(2, 2) = -1.0 / m.tau;
  }
  const Eigen::VectorXcd ev = A.eigenvalues();
  std::vector<std::complex<double>> out(ev.data(), ev.data() + ev.size());
  std::sort(out.begin(), out.end(), [](auto x, auto y) { return x.real() > y.real(); });
  return out;
}

StateTrajectory lag_simulate(const LagModel& m, double I, double L, double K, double th0, double thd0, double x0,
                             double t_end, double dt_out) {
  const double Ie = I - m.added_inertia;
  if (!(Ie > 0.0)) throw InputError("model", "the added inertia is not smaller than the wing's: no dynamics");
  auto f = [&](double, const double* y, double* yd) {
    const double th = y[0], om = y[1], x = m.has_state() ? y[2] : 0.0;
    yd[0] = om;
    yd[1] = (evaluate(m.a, th, om) + x - L * om - K * th) / Ie;
    if (m.has_state()) yd[2] = (m.lag_input(th, om) - x) / m.tau;
  };
  OdeOptions o;
  o.divergence_bound = 3.0;
  std::vector<double> y0 = {th0, thd0};
  if (m.has_state()) y0.push_back(x0);
  return integrate_states(f, y0, t_end, dt_out, o);
}

LagCycle lag_free_cycle(const LagModel& m, double I, double L, double K, double th0, double thd0, double t_end) {
  const StateTrajectory tr = lag_simulate(m, I, L, K, th0, thd0, 0.0, t_end, 0.01);
  LagCycle c;
  c.diverged = tr.diverged;
  // Peaks of |th| (th' changing sign) with their times.
  std::vector<double> peak, when;
  for (size_t i = 1; i + 1 < tr.t.size(); ++i) {
    const double a0 = std::abs(tr.y[i - 1][0]), a1 = std::abs(tr.y[i][0]), a2 = std::abs(tr.y[i + 1][0]);
    if (a1 >= a0 && a1 > a2) {
      peak.push_back(a1);
      when.push_back(tr.t[i]);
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
  if (!(tau_min > 0.0 && tau_max > tau_min)) throw InputError("--tau-range", "needs 0 < min < max");
}

LagFitResult fit_lag(const std::vector<RollHistory>& hs, const std::vector<HistoryKind>& kinds,
                     const LagFitOptions& o) {
  o.validate();
  if (hs.empty()) throw InputError("fit", "no histories");
  const size_t p = o.terms.size(), q = o.lag_terms.size();
  const bool state = q > 0;
  size_t N = 0;
  for (const RollHistory& h : hs) {
    if (h.size() < 20) throw InputError("fit", "a history of " + std::to_string(h.size()) + " rows (20 at least)");
    for (size_t i = 1; i < h.size(); ++i)
      if (!(h.t[i] > h.t[i - 1])) throw InputError("fit", "a history whose times do not increase");
    N += h.size();
  }
  const size_t P = p + (state ? 1 + q : 0) + (o.added_inertia ? 1 : 0) + (state ? hs.size() : 0);
  if (N < 2 * P + 5) throw InputError("fit", "too few samples (" + std::to_string(N) + ") for " + std::to_string(P) + " parameters");

  Scales sc;
  sc.a.assign(p, 0.0);
  sc.b.assign(q, 0.0);
  double acc2 = 0.0;
  for (const RollHistory& h : hs)
    for (size_t i = 0; i < h.size(); ++i) {
      const auto r = regressors(h.theta[i], h.rate[i]);
      for (size_t c = 0; c < p; ++c) sc.a[c] += r[static_cast<size_t>(o.terms[c] - 1)] * r[static_cast<size_t>(o.terms[c] - 1)];
      for (size_t c = 0; c < q; ++c) sc.b[c] += r[static_cast<size_t>(o.lag_terms[c] - 1)] * r[static_cast<size_t>(o.lag_terms[c] - 1)];
      acc2 += h.acceleration[i] * h.acceleration[i];
    }
  auto finish_scale = [&](double& s) { s = s > 0.0 ? std::sqrt(s / static_cast<double>(N)) : 1.0; };
  for (double& s : sc.a) finish_scale(s);
  for (double& s : sc.b) finish_scale(s);
  sc.m = acc2 > 0.0 ? std::sqrt(acc2 / static_cast<double>(N)) : 1.0;

  // The start: for each tau of a grid the rest is linear (the state's response to each
  // phi_k, and the decay of each history's x0); the tau of the least residual wins.
  const size_t cols = p + q + (o.added_inertia ? 1 : 0) + (state ? hs.size() : 0);
  auto design = [&](double tau, Eigen::MatrixXd& X, Eigen::VectorXd& y) {
    X.setZero(static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(cols));
    y.resize(static_cast<Eigen::Index>(N));
    Eigen::Index row = 0;
    for (size_t k = 0; k < hs.size(); ++k) {
      const RollHistory& h = hs[k];
      std::vector<double> x(q, 0.0), g_prev(q, 0.0);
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
        if (state) X(row, static_cast<Eigen::Index>(c + k)) = std::exp(-(h.t[i] - h.t[0]) / tau);
        y(row) = h.cr[i];
      }
    }
  };
  double tau0 = 1.0;
  Eigen::VectorXd beta;
  {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    double best = std::numeric_limits<double>::infinity();
    const int grid = state ? 41 : 1;
    for (int n = 0; n < grid; ++n) {
      const double tau = state ? o.tau_min * std::pow(o.tau_max / o.tau_min, n / (grid - 1.0)) : 1.0;
      design(tau, X, y);
      const Eigen::VectorXd bb = X.colPivHouseholderQr().solve(y);
      const double rss = (X * bb - y).squaredNorm();
      if (rss < best) {
        best = rss;
        tau0 = tau;
        beta = bb;
      }
    }
  }

  // Ceres: all parameters together, tau as log tau within its bounds.
  std::vector<double> A(p), L(1 + q), M(1, 0.0), X0(hs.size(), 0.0);
  size_t c = 0;
  for (; c < p; ++c) A[c] = beta(static_cast<Eigen::Index>(c));
  L[0] = std::log(tau0);
  for (size_t l = 0; l < q; ++l, ++c) L[1 + l] = beta(static_cast<Eigen::Index>(c));
  if (o.added_inertia) M[0] = beta(static_cast<Eigen::Index>(c++));
  if (state)
    for (size_t k = 0; k < hs.size(); ++k) X0[k] = beta(static_cast<Eigen::Index>(c + k));
  ceres::Problem problem;
  for (size_t k = 0; k < hs.size(); ++k) {
    auto* f = new ceres::DynamicAutoDiffCostFunction<HistoryMisfit, 8>(new HistoryMisfit{&hs[k], &o, &sc});
    std::vector<double*> blocks;
    f->AddParameterBlock(static_cast<int>(p));
    blocks.push_back(A.data());
    f->AddParameterBlock(static_cast<int>(1 + q));
    blocks.push_back(L.data());
    if (o.added_inertia) {
      f->AddParameterBlock(1);
      blocks.push_back(M.data());
    }
    f->AddParameterBlock(1);
    blocks.push_back(&X0[k]);
    f->SetNumResiduals(static_cast<int>(hs[k].size()));
    problem.AddResidualBlock(f, nullptr, blocks);
    if (!state) problem.SetParameterBlockConstant(&X0[k]);
  }
  if (p == 0) problem.SetParameterBlockConstant(A.data());
  if (state) {
    problem.SetParameterLowerBound(L.data(), 0, std::log(o.tau_min));
    problem.SetParameterUpperBound(L.data(), 0, std::log(o.tau_max));
  } else {
    problem.SetParameterBlockConstant(L.data());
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
  out.x0 = state ? X0 : std::vector<double>(hs.size(), 0.0);
  out.samples = static_cast<int>(N);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.solver_report = summary.BriefReport();

  // Misfit, R^2, standard errors and the condition of the scaled Jacobian.
  double rss = 0.0, mean = 0.0, var = 0.0;
  for (const RollHistory& h : hs)
    for (double v : h.cr) mean += v;
  mean /= static_cast<double>(N);
  for (size_t k = 0; k < hs.size(); ++k) {
    const std::vector<double> cr = m.cr_along(hs[k], out.x0[k]);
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
    if (state)
      for (double& x : X0) order.push_back(&x);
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
    // The free parameters in Ceres' order: the blocks as added, less the constant ones.
    std::vector<double> se(static_cast<size_t>(crs.num_cols));
    for (Eigen::Index j = 0; j < J.cols(); ++j)
      se[static_cast<size_t>(j)] = norms(j) > 0.0 ? std::sqrt(std::max(0.0, C(j, j))) / norms(j) : std::nan("");
    size_t col = 0;
    out.b_std_error.assign(q, std::nan(""));
    for (double* blk : order) {
      const int size = problem.ParameterBlockSize(blk);
      for (int e = 0; e < size; ++e, ++col) {
        const double s_e = se[col];
        if (blk == A.data()) out.a_std_error[static_cast<size_t>(o.terms[static_cast<size_t>(e)] - 1)] = s_e / sc.a[static_cast<size_t>(e)];
        if (blk == L.data()) {
          if (e == 0) out.tau_std_error = m.tau * s_e;  // d tau = tau d log tau
          else out.b_std_error[static_cast<size_t>(e - 1)] = s_e / sc.b[static_cast<size_t>(e - 1)];
        }
        if (blk == M.data()) out.added_inertia_std_error = s_e / sc.m;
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
  for (size_t k = 0; k < p; ++k) {
    const size_t j = static_cast<size_t>(o.terms[k] - 1);
    if (std::abs(out.a_std_error[j]) > std::abs(m.a[j]) && std::isfinite(out.a_std_error[j]))
      out.warnings.push_back("a" + std::to_string(o.terms[k]) + " is not identified (standard error above its value)");
  }
  return out;
}

}  // namespace wr::fitting
