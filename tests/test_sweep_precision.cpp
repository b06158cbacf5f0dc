// The diagonal form's sweeps in single precision (solver.sweep_precision): one
// factored solve of the same right-hand side agrees with the double one to float
// rounding, and a converged steady state is the residual's, not the operator's
// (the same state to the convergence level in either precision).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/helpers.hpp"

namespace wr {
namespace {

SolverOptions diagonal(SweepPrecision p) {
  SolverOptions o;
  o.factorization = FactorizationKind::diagonal;
  o.sweep_precision = p;
  o.cfl = 5.0;
  return o;
}

// dQ of one factored solve of -R at the state `q` (set into a solver of precision p).
std::vector<State> increment(const Grid& g, const FlowConditions& flow, SweepPrecision p,
                             const std::vector<State>& q, const RollState& rs) {
  FlowSolver s(g, flow, diagonal(p));
  s.set_interior_state(q);
  std::vector<State> r(static_cast<size_t>(g.cells()));
  s.residual(rs, r);
  for (State& x : r) x = -x;
  s.factored_solve(rs, r);
  return r;
}

// The largest difference of two fields over the largest value of the first.
double relative_gap(const std::vector<State>& a, const std::vector<State>& b) {
  double gap = 0.0, scale = 0.0;
  for (size_t n = 0; n < a.size(); ++n) {
    gap = std::max(gap, (a[n] - b[n]).cwiseAbs().maxCoeff());
    scale = std::max(scale, a[n].cwiseAbs().maxCoeff());
  }
  return gap / scale;
}

// A developing flow (20 double iterations from the free stream), rolling, on the
// conical layer and on a small 3-D grid: the single-precision solve is the double one
// to float rounding through a few line solves (float's epsilon is 6e-8), and it is
// not the double one (the factory picked the float sweeps).
TEST(SweepPrecision, OneSolveAgreesWithDoubleToFloatRounding) {
  const FlowConditions conical_flow = testing::flow(1.4, 35.0), flow3d = testing::flow(0.3, 20.0);
  const Grid conical = Grid::make(testing::delta(), testing::grid(32, 24, 6.0));
  const Grid three_d = Grid::three_d(testing::delta(), testing::grid3d(16, 10, 13, 2, 3));
  for (const auto* g : {&conical, &three_d}) {
    const FlowConditions& flow = g == &conical ? conical_flow : flow3d;
    FlowSolver s(*g, flow, diagonal(SweepPrecision::double_precision));
    for (int it = 0; it < 20; ++it) s.steady_iteration(RollState{0.0, 0.0});
    std::vector<State> q;
    s.interior_state(q);
    const RollState rs{0.05, 0.3};
    const std::vector<State> d = increment(*g, flow, SweepPrecision::double_precision, q, rs);
    const std::vector<State> f = increment(*g, flow, SweepPrecision::single_precision, q, rs);
    const double gap = relative_gap(d, f);
    std::printf("%s: single against double, largest difference %.2e of the largest increment\n",
                g == &conical ? "conical" : "3-D", gap);
    EXPECT_LT(gap, 1e-5);
    EXPECT_GT(gap, 0.0);
  }
}

// Converged 10 orders, the steady conical flow is the same state in either precision to
// the level it converged to: the operator only steers the iteration.
TEST(SweepPrecision, ConvergedSteadyStateIsTheSameInEitherPrecision) {
  const Grid g = Grid::make(testing::delta(), testing::grid(32, 24, 6.0));
  std::vector<State> q[2];
  int iterations[2] = {0, 0};
  for (int m = 0; m < 2; ++m) {
    SolverOptions o =
        diagonal(m == 0 ? SweepPrecision::double_precision : SweepPrecision::single_precision);
    o.residual_drop = 10.0;
    o.max_iters = 20000;
    FlowSolver s(g, testing::flow(1.4, 35.0), o);
    const SteadyReport rep = s.solve_steady(RollState{0.0, 0.0});
    ASSERT_GE(rep.drop(), 10.0) << "precision " << m;
    iterations[m] = rep.iterations;
    s.interior_state(q[m]);
  }
  const double gap = relative_gap(q[0], q[1]);
  std::printf(
      "iterations: double %d, single %d; largest state difference %.2e of the largest state\n",
      iterations[0], iterations[1], gap);
  EXPECT_LT(gap, 1e-10);
}

}  // namespace
}  // namespace wr
