// The implicit iteration allocates nothing once warmed up: its work arrays are
// sized on the first call (global operator new counted in this executable only).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "tests/helpers.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// The replacement pair is malloc/free; GCC's check of matching new and delete does
// not see that the two replace each other.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace wr {
namespace {

class Allocation : public ::testing::TestWithParam<FactorizationKind> {};

TEST(AllocationCounter, CountsAnAllocation) {
  const long before = g_allocations.load();
  const std::vector<double> v(100, 1.0);
  EXPECT_GT(g_allocations.load() - before, 0);
  EXPECT_EQ(v.size(), 100u);
}

TEST_P(Allocation, SteadyIterationsAndTimeStepsAllocateNothing) {
  const Grid grid = Grid::conical(testing::delta(), testing::grid(32, 24, 1.5));
  SolverOptions o;
  o.factorization = GetParam();
  o.subiterations = 3;
  FlowSolver s(grid, testing::flow(1.4, 30.0), o);
  const RollState rs{0.05, 0.3};
  for (int it = 0; it < 3; ++it) s.steady_iteration(rs);
  long before = g_allocations.load();
  for (int it = 0; it < 5; ++it) s.steady_iteration(rs);
  EXPECT_EQ(g_allocations.load() - before, 0) << "steady iterations";
  const auto frame = [&](int) { return rs; };
  for (int n = 0; n < 3; ++n) s.unsteady_step(0.01, frame);
  before = g_allocations.load();
  for (int n = 0; n < 5; ++n) s.unsteady_step(0.01, frame);
  EXPECT_EQ(g_allocations.load() - before, 0) << "time steps";
}

INSTANTIATE_TEST_SUITE_P(Forms, Allocation,
                         ::testing::Values(FactorizationKind::block, FactorizationKind::diagonal),
                         [](const auto& p) {
                           return p.param == FactorizationKind::block ? "block" : "diagonal";
                         });

}  // namespace
}  // namespace wr
