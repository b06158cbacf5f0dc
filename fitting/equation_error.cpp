#include "fitting/equation_error.hpp"

#include <ceres/ceres.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/types.hpp"

namespace wr::fitting {

void FitOptions::validate() const {
  if (terms.empty()) throw InputError("--terms", "no terms chosen");
  std::vector<bool> seen(16, false);
  for (int k : terms) {
    if (k < 1 || k > 15)
      throw InputError("--terms", "a" + std::to_string(k) + " is not one of a1..a12 or the flap terms 13..15");
    if (seen[k]) throw InputError("--terms", "a" + std::to_string(k) + " appears twice");
    seen[k] = true;
  }
  if (!(loss_scale >= 0.0)) throw InputError("--loss-scale", "must be >= 0");
}

namespace {

// One sample: r = x . phi - y, linear in the parameters.
class SampleResidual : public ceres::CostFunction {
 public:
  SampleResidual(std::vector<double> phi, double y) : phi_(std::move(phi)), y_(y) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(phi_.size()));
  }
  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    double s = -y_;
    for (size_t k = 0; k < phi_.size(); ++k) s += x[0][k] * phi_[k];
    r[0] = s;
    if (jac && jac[0])
      for (size_t k = 0; k < phi_.size(); ++k) jac[0][k] = phi_[k];
    return true;
  }

 private:
  std::vector<double> phi_;
  double y_;
};

}  // namespace

void unscale_with_errors(ceres::Problem& problem, std::vector<double>& x, const std::vector<double>& scale,
                         double rss, int n, FitResult& out) {
  const int p = static_cast<int>(x.size());
  ceres::Covariance::Options co;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
  std::vector<double> C(static_cast<size_t>(p) * p, 0.0);
  const bool have = cov.Compute(blocks, &problem) && cov.GetCovarianceBlock(x.data(), x.data(), C.data());
  const double sigma2 = n > p ? rss / (n - p) : 0.0;
  for (int c = 0; c < p; ++c) {
    const int k = out.terms[c] - 1;
    const double se = have ? std::sqrt(std::max(0.0, C[c * p + c] * sigma2)) / scale[c] : std::nan("");
    if (k < 12) {
      out.a[static_cast<size_t>(k)] = x[c] / scale[c];
      out.std_error[static_cast<size_t>(k)] = se;
    } else {
      out.flap[static_cast<size_t>(k - 12)] = x[c] / scale[c];
      out.flap_std_error[static_cast<size_t>(k - 12)] = se;
    }
  }
}

FitResult fit_equation_error(const RollHistory& h, const FitOptions& opt) {
  opt.validate();
  const int p = static_cast<int>(opt.terms.size());
  const int n = static_cast<int>(h.size());
  if (n < 2 * p + 5) throw InputError("fit", "too few samples (" + std::to_string(n) + ") for " + std::to_string(p) + " terms");
  // Regressor matrix and column scales.
  for (int k : opt.terms)
    if (k > 12 && !h.has_flaps())
      throw InputError("--terms", "flap term " + std::to_string(k) + " needs the history's theta21 columns");
  Eigen::MatrixXd X(n, p);
  for (int i = 0; i < n; ++i) {
    const auto r = regressors(h.theta[i], h.rate[i]);
    for (int c = 0; c < p; ++c) {
      const int k = opt.terms[c];
      X(i, c) = k <= 12 ? r[static_cast<size_t>(k - 1)]
                : k == 13 ? h.flap[static_cast<size_t>(i)]
                : k == 14 ? h.flap_rate[static_cast<size_t>(i)]
                          : h.flap_acc[static_cast<size_t>(i)];
    }
  }
  Eigen::VectorXd scale(p);
  for (int c = 0; c < p; ++c) {
    scale[c] = std::sqrt(X.col(c).squaredNorm() / n);
    if (!(scale[c] > 0.0))
      throw InputError("fit", "ill-conditioned: regressor a" + std::to_string(opt.terms[c]) + " is zero over the window");
    X.col(c) /= scale[c];
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(X);
  const double cond = svd.singularValues()(0) / svd.singularValues()(p - 1);
  if (!(cond < opt.max_condition)) {
    std::ostringstream os;
    os << "ill-conditioned: the scaled regressors have condition number " << cond
       << " over the window (theta or theta' too small or too regular to separate the terms); "
          "choose fewer terms or a window with more motion";
    throw InputError("fit", os.str());
  }
  double ymean = 0.0;
  for (double y : h.cr) ymean += y;
  ymean /= n;
  double yvar = 0.0;
  for (double y : h.cr) yvar += (y - ymean) * (y - ymean);

  std::vector<double> x(p, 0.0);
  ceres::Problem problem;
  const double ls = opt.loss_scale > 0.0 ? opt.loss_scale : 1.345 * std::sqrt(yvar / n) / 10.0;
  for (int i = 0; i < n; ++i) {
    std::vector<double> phi(p);
    for (int c = 0; c < p; ++c) phi[c] = X(i, c);
    ceres::LossFunction* loss = nullptr;
    if (opt.loss == Loss::huber) loss = new ceres::HuberLoss(ls);
    if (opt.loss == Loss::cauchy) loss = new ceres::CauchyLoss(ls);
    problem.AddResidualBlock(new SampleResidual(std::move(phi), h.cr[i]), loss, x.data());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 100;
  so.function_tolerance = 1e-16;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-16;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) throw FitError("fit: Ceres found no usable solution: " + summary.message);

  FitResult out;
  out.terms = opt.terms;
  out.samples = n;
  out.condition = cond;
  out.solver_report = summary.BriefReport();
  double rss = 0.0;
  for (int i = 0; i < n; ++i) {
    double f = 0.0;
    for (int c = 0; c < p; ++c) f += X(i, c) * x[c];
    rss += (f - h.cr[i]) * (f - h.cr[i]);
  }
  out.rms = std::sqrt(rss / n);
  out.r2 = yvar > 0.0 ? 1.0 - rss / yvar : 0.0;
  unscale_with_errors(problem, x, std::vector<double>(scale.data(), scale.data() + p), rss, n, out);
  return out;
}

std::vector<double> half_cycle_peaks(const RollHistory& h) {
  std::vector<double> peaks;
  double peak = 0.0;
  bool started = false;  // a half-cycle counts from its first sign change
  for (size_t i = 1; i < h.size(); ++i) {
    const bool crossed = (h.theta[i - 1] < 0.0) != (h.theta[i] < 0.0);
    if (crossed) {
      if (started) peaks.push_back(peak);
      started = true;
      peak = 0.0;
    }
    peak = std::max(peak, std::abs(h.theta[i]));
  }
  return peaks;
}

std::vector<std::string> fit_warnings(const FitResult& r, const RollHistory& window, const RollHistory& full) {
  std::vector<std::string> out;
  int nonlinear = 0;  // terms beyond a1 (theta) and a2 (theta')
  for (int k : r.terms) nonlinear += (k > 2 && k <= 12) ? 1 : 0;
  const std::vector<double> wp = half_cycle_peaks(window);
  bool one_amplitude = false;
  if (nonlinear > 0 && wp.size() >= 2) {
    const auto [lo, hi] = std::minmax_element(wp.begin(), wp.end());
    one_amplitude = *hi < 1.25 * *lo;
    if (one_amplitude) {
      std::ostringstream os;
      os.precision(3);
      os << "the window holds one amplitude only (half-cycle peaks " << *lo * 180.0 / kPi << "-" << *hi * 180.0 / kPi
         << " deg): the nonlinear terms are not separable from the linear ones there";
      out.push_back(os.str());
    }
  }
  // With nonlinear terms, what the model does at small amplitudes (the onset, the
  // stability of theta = 0, the growth from rest) is extrapolated from larger ones.
  if (nonlinear > 0 && !wp.empty()) {
    const double smallest = *std::min_element(wp.begin(), wp.end());
    if (smallest * 180.0 / kPi > 5.0) {
      std::ostringstream os;
      os.precision(3);
      os << "the window holds no half-cycle below " << smallest * 180.0 / kPi
         << " deg: the model says nothing about small amplitudes (the stability of theta = 0, the onset, the growth "
            "from rest); fit a run that grows from a small disturbance";
      out.push_back(os.str());
    }
  }
  int loose = 0, fitted = 0;
  for (int k : r.terms) {
    if (k > 12) continue;
    ++fitted;
    const double a = r.a[static_cast<size_t>(k - 1)], se = r.std_error[static_cast<size_t>(k - 1)];
    if (!(se < std::abs(a))) ++loose;
  }
  if (loose > 0) {
    std::ostringstream os;
    os.precision(3);
    os << loose << " of " << fitted << " coefficients have standard errors at least as large as their values "
       << "(condition number " << r.condition << "): the window does not identify them";
    out.push_back(os.str());
  }
  if ((one_amplitude || loose > 0) && !full.empty()) {
    // A window that includes the growth: from the first half-cycle above 10 % of the
    // largest peak of the whole history to its end.
    const std::vector<double> fp = half_cycle_peaks(full);
    if (!fp.empty()) {
      const double top = *std::max_element(fp.begin(), fp.end());
      double t_from = full.t.front();
      int seen = 0;
      for (size_t i = 1; i < full.size(); ++i)
        if ((full.theta[i - 1] < 0.0) != (full.theta[i] < 0.0)) {
          if (seen < static_cast<int>(fp.size()) && fp[static_cast<size_t>(seen)] > 0.1 * top) {
            t_from = full.t[i];
            break;
          }
          ++seen;
        }
      const double lo = *std::min_element(fp.begin(), fp.end());
      std::ostringstream os;
      os.precision(4);
      if (top > 2.0 * lo)
        os << "a window that includes the growth identifies the model: --from " << t_from << " (amplitudes from "
           << 0.1 * top * 180.0 / kPi << " to " << top * 180.0 / kPi << " deg)";
      else
        os << "the whole history holds one amplitude: fit fewer terms (e.g. --terms a1,a2) or fit a run that grows";
      out.push_back(os.str());
    }
  }
  return out;
}

}  // namespace wr::fitting
