// Time accuracy: forced sinusoidal roll of the delta wing at alpha 20 degrees;
// C_r(t) at dt, dt/2, dt/4 converges at the design order (BDF2: 2).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/helpers.hpp"

namespace wr {
namespace {

using testing::Method;

std::vector<double> rolling_moment(double dt, double T, Method m_, int subiterations = 25) {
  const auto geo = testing::delta();
  const Grid g = Grid::conical(geo, testing::grid(32, 32, 1.5));
  SolverOptions o;
  o.max_iters = 600;
  o.residual_drop = 8.0;
  o.subiterations = subiterations;
  o.scheme = m_.scheme;
  o.factorization = m_.form;
  FlowSolver s(g, testing::flow(1.4, 20.0), o);
  s.solve_steady({});
  const double A = deg2rad(5.0), w = 4.0;
  std::vector<double> cr;
  const int n = static_cast<int>(std::lround(T / dt));
  const int every = n / 4;
  for (int m = 1; m <= n; ++m) {
    const double t = m * dt;
    // Smooth start: theta = A (1 - cos w t), so rate and acceleration start at 0.
    const RollState rs{A * (1.0 - std::cos(w * t)), A * w * std::sin(w * t)};
    s.unsteady_step(dt, rs);
    if (m % every == 0) cr.push_back(s.loads(rs, ReferenceValues{geo.planform_area(), 1.0}).Cr);
  }
  return cr;
}

class TimeAccuracy : public ::testing::TestWithParam<Method> {};

TEST_P(TimeAccuracy, ForcedRollConvergesAtSecondOrder) {
  const double T = 0.8, dt = 0.04;
  const Method sc = GetParam();
  const auto a = rolling_moment(dt, T, sc), b = rolling_moment(dt / 2, T, sc), c = rolling_moment(dt / 4, T, sc);
  double e1 = 0.0, e2 = 0.0;
  for (size_t n = 0; n < a.size(); ++n) {
    e1 = std::max(e1, std::abs(a[n] - b[n]));
    e2 = std::max(e2, std::abs(b[n] - c[n]));
  }
  const double order = std::log2(e1 / e2);
  std::printf("max |Cr(dt) - Cr(dt/2)| = %.3e, |Cr(dt/2) - Cr(dt/4)| = %.3e, observed order %.2f\n", e1, e2, order);
  EXPECT_GT(order, 1.7);
  EXPECT_LT(order, 2.5);
}

INSTANTIATE_TEST_SUITE_P(Schemes, TimeAccuracy, testing::methods(), testing::method_name);

// Dual time: converged subiterations reach the same physical step whatever the
// operator, so the two forms' histories differ only by what the subiterations
// leave unconverged.  Measured: 3.0e-6 with 25 subiterations, 4.0e-7 with 50,
// 6.2e-8 with 100, against a time error of the step of 2.4e-5.
TEST(TimeAccuracy, DiagonalAndBlockFormsConvergeToTheSameHistory) {
  const double T = 0.8, dt = 0.04;
  const Method block{FluxScheme::central, FactorizationKind::block};
  const Method diagonal{FluxScheme::central, FactorizationKind::diagonal};
  auto max_diff = [](const std::vector<double>& x, const std::vector<double>& y) {
    double d = 0.0;
    for (size_t n = 0; n < x.size(); ++n) d = std::max(d, std::abs(x[n] - y[n]));
    return d;
  };
  const auto b25 = rolling_moment(dt, T, block, 25), d25 = rolling_moment(dt, T, diagonal, 25);
  const auto b100 = rolling_moment(dt, T, block, 100), d100 = rolling_moment(dt, T, diagonal, 100);
  const double err = max_diff(b100, rolling_moment(dt / 2, T, block, 100));
  const double diff25 = max_diff(b25, d25), diff100 = max_diff(b100, d100);
  std::printf("max |Cr(block) - Cr(diagonal)|: %.3e (25 subiterations), %.3e (100); time error of the step %.3e\n",
              diff25, diff100, err);
  EXPECT_LT(diff100, 0.1 * diff25);
  EXPECT_LT(diff100, 0.01 * err);
}

}  // namespace
}  // namespace wr
