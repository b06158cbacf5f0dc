// Output-error identification against equation error on the same data.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fitting/output_error.hpp"

namespace wr::fitting {
namespace {

ReducedModel truth() {
  ReducedModel m;
  m.stiffness = 1.0;
  m.a[0] = -0.2;
  m.a[1] = 0.1;
  m.a[3] = -0.1;
  return m;
}

// A history of the reduced ODE itself; C_r carries measurement noise.
RollHistory history(double cr_noise) {
  const ReducedModel m = truth();
  const Trajectory tr = integrate(m, 0.3, 0.0, 40.0, 0.02);
  std::mt19937 gen(11);
  std::normal_distribution<double> n01;
  RollHistory h;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    h.t.push_back(tr.t[i]);
    h.theta.push_back(tr.theta[i]);
    h.rate.push_back(tr.rate[i]);
    h.cr.push_back(evaluate(m.a, tr.theta[i], tr.rate[i]) + cr_noise * n01(gen));
  }
  return h;
}

TEST(OutputError, RecoversTheModelThatMadeTheHistory) {
  const RollHistory h = history(0.0);
  FitOptions o;
  o.terms = {1, 2, 4};
  FitResult start = fit_equation_error(h, o);
  start.a[1] *= 1.3;  // start away from the answer
  start.a[3] *= 0.7;
  const OutputErrorResult r = fit_output_error(h, truth(), o, start);
  EXPECT_NEAR(r.fit.a[0], -0.2, 1e-6);
  EXPECT_NEAR(r.fit.a[1], 0.1, 1e-6);
  EXPECT_NEAR(r.fit.a[3], -0.1, 1e-6);
  EXPECT_LT(r.fit.rms, 1e-8);
}

// Noise in the measured moment spoils equation error, not output error (which
// uses theta only): both land within their reported standard errors.
TEST(OutputError, MomentNoiseLeavesOutputErrorUntouched) {
  const RollHistory h = history(0.01);
  FitOptions o;
  o.terms = {1, 2, 4};
  const FitResult ee = fit_equation_error(h, o);
  const OutputErrorResult oe = fit_output_error(h, truth(), o, ee);
  std::printf("a2: truth 0.1, equation error %.6f +- %.6f, output error %.8f\n", ee.a[1], ee.std_error[1], oe.fit.a[1]);
  EXPECT_LT(std::abs(ee.a[1] - 0.1), 3 * ee.std_error[1]);
  EXPECT_NEAR(oe.fit.a[1], 0.1, 1e-6);
  EXPECT_GT(std::abs(ee.a[1] - 0.1), std::abs(oe.fit.a[1] - 0.1));
}

}  // namespace
}  // namespace wr::fitting
