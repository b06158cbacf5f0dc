// Time accuracy: forced sinusoidal roll of the delta wing at alpha 20 degrees;
// C_r(t) at dt, dt/2, dt/4 converges at the design order (BDF2: 2).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/helpers.hpp"

namespace wr {
namespace {

std::vector<double> rolling_moment(double dt, double T, FluxScheme scheme) {
  const auto geo = testing::delta();
  const Grid g = Grid::conical(geo, testing::grid(32, 32, 1.5));
  SolverOptions o;
  o.max_iters = 600;
  o.residual_drop = 8.0;
  o.subiterations = 25;
  o.scheme = scheme;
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

class TimeAccuracy : public ::testing::TestWithParam<FluxScheme> {};

TEST_P(TimeAccuracy, ForcedRollConvergesAtSecondOrder) {
  const double T = 0.8, dt = 0.04;
  const FluxScheme sc = GetParam();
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

INSTANTIATE_TEST_SUITE_P(Schemes, TimeAccuracy, ::testing::Values(FluxScheme::central, FluxScheme::upwind),
                         [](const auto& p) { return p.param == FluxScheme::central ? "central" : "upwind"; });

}  // namespace
}  // namespace wr
