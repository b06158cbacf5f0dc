// The kernels' results do not depend on the threads: every parallel loop is a static
// schedule over lines or rows whose results depend on their own data only, and the
// residual norm adds per-row partials in row order.  So one and two threads give the
// same bits, steady and time-accurate, for both factorisations and both schemes.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <utility>

#include "core/flow/line_vector.hpp"
#include "core/flow/parallel.hpp"
#include "core/flow/thread_governor.hpp"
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

// The 3-D march splits the cells' layers between the threads, and each thread forms
// the i, j and k faces of its own layers with no barrier between them (the face
// between two threads' layers formed by both): 1, 2 and 3 threads must give the same
// bits.  13 layers: three threads' shares differ in length (5, 4, 4).
std::vector<State> run_3d(FactorizationKind form, int threads,
                          SweepPrecision precision = SweepPrecision::double_precision) {
  omp_set_num_threads(threads);
  const Grid grid = Grid::three_d(testing::delta(), testing::grid3d(16, 10, 13, 2, 3));
  SolverOptions o;
  o.factorization = form;
  o.sweep_precision = precision;
  o.cfl = 5.0;
  o.subiterations = 2;
  FlowSolver s(grid, testing::flow(0.3, 20.0), o);
  for (int it = 0; it < 8; ++it) s.steady_iteration(RollState{0.0, 0.0});
  for (int n = 1; n <= 3; ++n) s.unsteady_step(0.01, RollState{0.002 * n, 0.2});
  std::vector<State> q;
  double moved = 0.0;  // from the free stream it started at
  for (int k = 0; k < grid.nk(); ++k)
    for (int j = 0; j < grid.nj(); ++j)
      for (int i = 0; i < grid.ni(); ++i) {
        q.push_back(s.q(i, j, k));
        moved = std::max(moved, (q.back() - s.flow().state(0.0)).norm());
      }
  EXPECT_GT(moved, 1e-3) << "the march did not move the flow";
  return q;
}

TEST(Threads3D, OneTwoAndThreeThreadsGiveTheSameBits) {
  const int before = omp_get_max_threads();
  // Both forms, and the diagonal form's sweeps in single precision (each line still
  // one thread's).
  const std::pair<FactorizationKind, SweepPrecision> methods[] = {
      {FactorizationKind::diagonal, SweepPrecision::double_precision},
      {FactorizationKind::block, SweepPrecision::double_precision},
      {FactorizationKind::diagonal, SweepPrecision::single_precision}};
  for (const auto& [form, precision] : methods) {
    const std::vector<State> a = run_3d(form, 1, precision), b = run_3d(form, 2, precision),
                             c = run_3d(form, 3, precision);
    ASSERT_EQ(a.size(), b.size());
    size_t differing = 0;
    for (size_t n = 0; n < a.size(); ++n) differing += (a[n] != b[n]) + (a[n] != c[n]);
    EXPECT_EQ(differing, 0u) << "form " << static_cast<int>(form) << ", precision "
                             << static_cast<int>(precision);
  }
  omp_set_num_threads(before);
}

TEST(StaticShare, SplitsTheItemsInOrderWithTheFirstSharesOneLonger) {
  for (int n = 0; n <= 40; ++n)
    for (int nt = 1; nt <= 6; ++nt) {
      int next = 0;
      for (int t = 0; t < nt; ++t) {
        const Share s = static_share(n, nt, t);
        EXPECT_EQ(s.begin, next) << n << " items, " << nt << " threads, thread " << t;
        EXPECT_EQ(s.end - s.begin, n / nt + (t < n % nt ? 1 : 0));
        next = s.end;
      }
      EXPECT_EQ(next, n);
    }
}

}  // namespace
}  // namespace wr

namespace wr {
namespace {

// The governor's choice from unit times it is told (a team of 2 against one thread).
// `cost(team, unit)` is the time of a unit on that team.
template <class Cost>
ThreadStats govern(int units, Cost cost) {
  ThreadGovernor g(2, true);
  for (int u = 0; u < units; ++u) {
    g.begin();
    EXPECT_EQ(omp_get_max_threads(), g.team());
    g.end(cost(g.team(), u));
  }
  return g.stats();
}

TEST(ThreadGovernor, KeepsTheTeamOnAnIdleMachine) {
  const ThreadStats s = govern(2000, [](int team, int) { return team == 2 ? 0.55 : 1.0; });
  EXPECT_EQ(s.switches, 0);
  // The probes on one thread cost: a few per cent of the units at most.
  EXPECT_GT(s.units_team, 0.97 * 2000);
}

TEST(ThreadGovernor, FallsBackToOneThreadWhenTheTeamIsSlower) {
  // A busy core: the team's units take 2 to 6 times a single thread's.
  const ThreadStats s = govern(2000, [](int team, int u) { return team == 2 ? 2.0 + (u % 5) : 1.0; });
  EXPECT_EQ(s.switches, 1);
  EXPECT_GT(s.units_single, 0.97 * 2000);
}

TEST(ThreadGovernor, FollowsTheLoadWhenItComesAndGoes) {
  // Idle for 1000 units, busy for 1000, idle again.
  auto cost = [](int team, int u) {
    const bool busy = u >= 1000 && u < 2000;
    return team == 2 ? (busy ? 3.0 : 0.55) : 1.0;
  };
  const ThreadStats s = govern(3000, cost);
  EXPECT_EQ(s.switches, 2);
  // Time lost against the best team at every unit: under 10 %.
  ThreadGovernor g(2, true);
  double spent = 0.0, best = 0.0;
  for (int u = 0; u < 3000; ++u) {
    g.begin();
    const double c = cost(g.team(), u);
    g.end(c);
    spent += c;
    best += std::min(cost(1, u), cost(2, u));
  }
  EXPECT_LT(spent, 1.10 * best);
}

TEST(ThreadGovernor, ReturnsToTheTeamThroughItsOutliers) {
  // A VM whose other tenants take a core now and then: one team unit in four 1.9
  // (the team still 0.89 a unit on average against one thread's 1.0), and a burst of
  // load over units 500-600 that sends the run to one thread.  After it, three in four
  // probes of the team hold an outlier in their three counted units; judged by its
  // median, a probe wins the team back at the first try.
  auto cost = [](int team, int u) {
    if (team == 1) return 1.0;
    if (u >= 500 && u < 600) return 3.0;
    return u % 4 == 3 ? 1.9 : 0.55;
  };
  ThreadGovernor g(2, true);
  long team_after = 0;
  for (int u = 0; u < 3000; ++u) {
    g.begin();
    if (u >= 600 && g.team() == 2) ++team_after;
    g.end(cost(g.team(), u));
  }
  EXPECT_GE(g.stats().switches, 2);
  EXPECT_GT(team_after, 0.9 * 2400) << "units on the team after the burst";
}

TEST(ThreadGovernor, OffMeansTheWholeTeamAlways) {
  ThreadGovernor g(2, false);
  for (int u = 0; u < 200; ++u) {
    g.begin();
    EXPECT_EQ(g.team(), 2);
    g.end(u < 100 ? 5.0 : 1.0);
  }
  EXPECT_EQ(g.stats().units_team, 200);
}

// Per-thread scratch shares no cache line with any other allocation: each array
// starts on a 128-byte boundary and owns its storage up to the next one.
TEST(LineVector, SmallArraysNeverShareACacheLine) {
  std::vector<LineVector<double>> rows;
  for (int n : {1, 3, 16, 49, 49, 49, 100, 1}) rows.emplace_back(static_cast<size_t>(n), 1.0);
  std::vector<std::pair<uintptr_t, uintptr_t>> spans;  // [first line, past the last)
  for (const auto& r : rows) {
    const auto at = reinterpret_cast<uintptr_t>(r.data());
    EXPECT_EQ(at % 128, 0u);
    spans.emplace_back(at / 64, (at + r.size() * sizeof(double) + 63) / 64);
  }
  for (size_t a = 0; a < spans.size(); ++a)
    for (size_t b = a + 1; b < spans.size(); ++b)
      EXPECT_TRUE(spans[a].second <= spans[b].first || spans[b].second <= spans[a].first)
          << "arrays " << a << " and " << b << " share a cache line";
}

}  // namespace
}  // namespace wr
