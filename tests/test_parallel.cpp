// The kernels' results do not depend on the threads: every parallel loop is a static
// schedule over lines or rows whose results depend on their own data only, and the
// residual norm adds per-row partials in row order.  So one and two threads give the
// same bits, steady and time-accurate, for both factorisations and both schemes.
#include <gtest/gtest.h>
#include <omp.h>

#include "tests/helpers.hpp"

namespace wr {
namespace {

using testing::Method;

struct Result {
  std::vector<double> residuals;
  std::vector<State> q;
};

Result run(const Method& m, int threads) {
  omp_set_num_threads(threads);
  const Grid grid = Grid::conical(testing::delta(), testing::grid(40, 36, 1.5));
  SolverOptions o;
  o.scheme = m.scheme;
  o.factorization = m.form;
  o.subiterations = 3;
  FlowSolver s(grid, testing::flow(1.4, 30.0), o);
  s.perturb_antisymmetric(0.01);
  Result r;
  const RollState rs{0.05, 0.3};
  for (int it = 0; it < 30; ++it) r.residuals.push_back(s.steady_iteration(rs));
  for (int n = 1; n <= 10; ++n) r.residuals.push_back(s.unsteady_step(0.01, RollState{0.05 + 0.003 * n, 0.3}));
  for (int j = 0; j < grid.nj(); ++j)
    for (int i = 0; i < grid.ni(); ++i) r.q.push_back(s.q(i, j, 0));
  return r;
}

class Threads : public ::testing::TestWithParam<Method> {};

TEST_P(Threads, OneAndTwoThreadsGiveTheSameBits) {
  const int before = omp_get_max_threads();
  const Result a = run(GetParam(), 1), b = run(GetParam(), 2), c = run(GetParam(), 2);
  omp_set_num_threads(before);
  ASSERT_EQ(a.residuals.size(), b.residuals.size());
  for (size_t n = 0; n < a.residuals.size(); ++n) {
    EXPECT_EQ(a.residuals[n], b.residuals[n]) << "iteration " << n;
    EXPECT_EQ(b.residuals[n], c.residuals[n]) << "iteration " << n << ", second two-thread run";
  }
  size_t differing = 0;
  for (size_t n = 0; n < a.q.size(); ++n) differing += (a.q[n] != b.q[n]) + (b.q[n] != c.q[n]);
  EXPECT_EQ(differing, 0u);
}

INSTANTIATE_TEST_SUITE_P(Methods, Threads, testing::methods(), testing::method_name);

}  // namespace
}  // namespace wr
