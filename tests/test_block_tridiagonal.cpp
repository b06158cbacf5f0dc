#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/flow/block_tridiagonal.hpp"

namespace wr {
namespace {

struct System {
  std::vector<Block> lo, di, up;
  std::vector<State> rhs;
};

System random_system(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rnd = [&] {
    Block b;
    for (int r = 0; r < 5; ++r)
      for (int c = 0; c < 5; ++c) b(r, c) = u(gen);
    return b;
  };
  System s;
  for (int i = 0; i < n; ++i) {
    s.lo.push_back(rnd());
    s.up.push_back(rnd());
    Block d = rnd();
    d.diagonal().array() += 8.0;
    s.di.push_back(d);
    State r;
    for (int c = 0; c < 5; ++c) r[c] = u(gen);
    s.rhs.push_back(r);
  }
  return s;
}

Eigen::MatrixXd dense(const System& s, bool periodic) {
  const int n = static_cast<int>(s.di.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(5 * n, 5 * n);
  for (int i = 0; i < n; ++i) {
    M.block<5, 5>(5 * i, 5 * i) = s.di[i];
    if (i > 0) M.block<5, 5>(5 * i, 5 * (i - 1)) = s.lo[i];
    else if (periodic) M.block<5, 5>(0, 5 * (n - 1)) = s.lo[0];
    if (i + 1 < n) M.block<5, 5>(5 * i, 5 * (i + 1)) = s.up[i];
    else if (periodic) M.block<5, 5>(5 * i, 0) = s.up[i];
  }
  return M;
}

Eigen::VectorXd stack(const std::vector<State>& v) {
  Eigen::VectorXd x(5 * v.size());
  for (size_t i = 0; i < v.size(); ++i) x.segment<5>(5 * i) = v[i];
  return x;
}

TEST(BlockTridiagonal, PlainSolveSatisfiesTheSystem) {
  const System s = random_system(17, 1);
  System w = s;
  solve_block_tridiagonal(17, w.lo.data(), w.di.data(), w.up.data(), w.rhs.data());
  const Eigen::VectorXd res = dense(s, false) * stack(w.rhs) - stack(s.rhs);
  EXPECT_LT(res.norm(), 1e-12);
}

TEST(BlockTridiagonal, PeriodicSolveSatisfiesTheSystem) {
  for (int n : {3, 8, 64}) {
    const System s = random_system(n, 7u + n);
    System w = s;
    BlockLineScratch scratch;
    scratch.reserve(n);
    solve_periodic_block_tridiagonal(n, w.lo.data(), w.di.data(), w.up.data(), w.rhs.data(), scratch);
    const Eigen::VectorXd res = dense(s, true) * stack(w.rhs) - stack(s.rhs);
    EXPECT_LT(res.norm(), 1e-12) << "n = " << n;
  }
}

}  // namespace
}  // namespace wr
