#include "fitting/output_error.hpp"

#include <ceres/ceres.h>

#include <cmath>

#include "core/types.hpp"

namespace wr::fitting {

namespace {

struct ThetaMisfit {
  const RollHistory* h;
  ReducedModel base;
  std::vector<int> terms;
  std::vector<double> scale;
  bool operator()(double const* const* x, double* r) const {
    ReducedModel m = base;
    m.a.fill(0.0);
    for (size_t c = 0; c < terms.size(); ++c) m.a[terms[c] - 1] = x[0][c] / scale[c];
    std::vector<double> th;
    OdeOptions o;
    o.rtol = 1e-10;
    o.atol = 1e-12;
    o.divergence_bound = 10.0;
    const bool ok = integrate_at(m, h->theta[0], h->rate[0], h->t, th, o);
    for (size_t i = 0; i < th.size(); ++i) r[i] = ok ? th[i] - h->theta[i] : 10.0;
    return true;
  }
};

}  // namespace

OutputErrorResult fit_output_error(const RollHistory& h, const ReducedModel& dyn, const FitOptions& opt,
                                   const FitResult& start) {
  opt.validate();
  for (int k : opt.terms)
    if (k > 12) throw InputError("--terms", "the output-error fit takes the twelve wing terms only, not flap term " + std::to_string(k));
  const int p = static_cast<int>(opt.terms.size());
  const int n = static_cast<int>(h.size());
  // The same column scales as the equation-error fit.
  std::vector<double> scale(p);
  for (int c = 0; c < p; ++c) {
    double s2 = 0.0;
    for (int i = 0; i < n; ++i) {
      const double r = regressors(h.theta[i], h.rate[i])[opt.terms[c] - 1];
      s2 += r * r;
    }
    scale[c] = std::sqrt(s2 / n);
  }
  std::vector<double> x(p);
  for (int c = 0; c < p; ++c) x[c] = start.a[opt.terms[c] - 1] * scale[c];

  auto* functor = new ThetaMisfit{&h, dyn, opt.terms, scale};
  {
    std::vector<double> r0(n);
    const double* xp = x.data();
    (*functor)(&xp, r0.data());
    if (r0[n - 1] == 10.0 && n > 1) {
      delete functor;
      throw InputError("fit", "output error: the starting model diverges over the window");
    }
  }
  auto* cost = new ceres::DynamicNumericDiffCostFunction<ThetaMisfit, ceres::CENTRAL>(functor);
  cost->AddParameterBlock(p);
  cost->SetNumResiduals(n);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, x.data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 50;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) throw FitError("fit: output error: Ceres found no usable solution: " + summary.message);

  OutputErrorResult out;
  out.iterations = static_cast<int>(summary.iterations.size());
  FitResult& f = out.fit;
  f.terms = opt.terms;
  f.samples = n;
  f.solver_report = summary.BriefReport();
  const double rss = 2.0 * summary.final_cost;
  double mean = 0.0, var = 0.0;
  for (double v : h.theta) mean += v;
  mean /= n;
  for (double v : h.theta) var += (v - mean) * (v - mean);
  f.rms = std::sqrt(rss / n);
  f.r2 = var > 0.0 ? 1.0 - rss / var : 0.0;
  unscale_with_errors(problem, x, scale, rss, n, f);
  double crss = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = evaluate(f.a, h.theta[i], h.rate[i]) - h.cr[i];
    crss += d * d;
  }
  out.rms_cr = std::sqrt(crss / n);
  return out;
}

}  // namespace wr::fitting
