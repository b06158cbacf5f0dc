#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/flow/block_lanes.hpp"
#include "core/flow/block_tridiagonal.hpp"
#include "core/flow/gas.hpp"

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

// W lines side by side in the lane layout, each against its own dense solve.
template <int W>
void check_lanes(int n, bool periodic) {
  std::vector<System> sys;
  for (int l = 0; l < W; ++l) sys.push_back(random_system(n, 300u + 17u * l + n + (periodic ? 1u : 0u)));
  std::vector<double> lo(n * 25 * W), di(n * 25 * W), up(n * 25 * W), z(n * 25 * W), r(n * 5 * W);
  for (int c = 0; c < n; ++c)
    for (int l = 0; l < W; ++l) {
      for (int a = 0; a < 5; ++a) {
        for (int b = 0; b < 5; ++b) {
          lo[(c * 25 + a * 5 + b) * W + l] = sys[l].lo[c](a, b);
          di[(c * 25 + a * 5 + b) * W + l] = sys[l].di[c](a, b);
          up[(c * 25 + a * 5 + b) * W + l] = sys[l].up[c](a, b);
        }
        r[(c * 5 + a) * W + l] = sys[l].rhs[c][a];
      }
    }
  const bool ok = periodic ? lanes::solve_periodic_block_tridiagonal<W>(n, lo.data(), di.data(), up.data(), r.data(),
                                                                        z.data())
                           : lanes::solve_block_tridiagonal<W>(n, lo.data(), di.data(), up.data(), r.data());
  EXPECT_TRUE(ok);
  for (int l = 0; l < W; ++l) {
    std::vector<State> x(n);
    for (int c = 0; c < n; ++c)
      for (int a = 0; a < 5; ++a) x[c][a] = r[(c * 5 + a) * W + l];
    const Eigen::VectorXd res = dense(sys[l], periodic) * stack(x) - stack(sys[l].rhs);
    EXPECT_LT(res.norm(), 1e-12) << "lane " << l << " n " << n << " periodic " << periodic;
  }
}

TEST(BlockTridiagonal, LanesSolveTheirOwnSystems) {
  for (const bool periodic : {false, true})
    for (const int n : {3, 8, 64}) check_lanes<4>(n, periodic);
}

// A zero pivot is reported, so that the caller can take the pivoting path.
TEST(BlockTridiagonal, LaneLuReportsASmallPivot) {
  constexpr int W = 4;
  std::vector<double> D(25 * W, 0.0);
  for (int l = 0; l < W; ++l)
    for (int a = 0; a < 5; ++a) D[(a * 5 + a) * W + l] = 2.0;
  std::vector<double> good = D;
  EXPECT_TRUE(lanes::lu<W>(good.data()));
  D[(0 * 5 + 0) * W + 2] = 0.0;  // lane 2: a zero first pivot, a nonzero row
  D[(0 * 5 + 1) * W + 2] = 1.0;
  EXPECT_FALSE(lanes::lu<W>(D.data()));
}

// The lane Jacobian against gas::flux_jacobian, with a scale and a diagonal shift.
TEST(BlockTridiagonal, LaneJacobianMatchesTheFluxJacobian) {
  constexpr int W = 4;
  const double g = 1.4;
  const State q = gas::conservative(1.2, Vec3(0.9, -0.3, 0.4), 0.8, g);
  const Vec3 S(0.3, -0.5, 0.7);
  const double sg = 0.12, scale = -0.5, add = 2.5;
  std::vector<double> out(25 * W, 0.0);
  const Vec3 u = q.segment<3>(1) / q[0];
  const double H = (q[4] + gas::pressure(q, g)) / q[0];
  lanes::jacobian<W>(u.x(), u.y(), u.z(), H, S.x(), S.y(), S.z(), sg, g, scale, add, out.data(), 1);
  Block want = scale * gas::flux_jacobian(q, S, sg, g);
  want.diagonal().array() += add;
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 5; ++b) EXPECT_NEAR(out[(a * 5 + b) * W + 1], want(a, b), 1e-14) << a << "," << b;
}

}  // namespace
}  // namespace wr
