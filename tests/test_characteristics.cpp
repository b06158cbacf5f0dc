// The diagonal form's pieces: the characteristic decomposition of the flux
// Jacobian, and the scalar (periodic) tridiagonal solves, against dense algebra.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/flow/characteristics.hpp"
#include "core/flow/gas.hpp"
#include "core/flow/scalar_tridiagonal.hpp"

namespace wr {
namespace {

constexpr double kGamma = 1.4;

// T diag(lambda) T^-1 r for the frame of q and S, sg.
State apply_decomposition(const State& q, const Vec3& S, double sg, const State& r) {
  const double rho = q[0];
  const Vec3 u = q.segment<3>(1) / rho;
  const double c = gas::sound_speed(q, kGamma);
  const Vec3 n = S.normalized();
  double w[5];
  characteristics::to_waves(rho, u.x(), u.y(), u.z(), c, n.x(), n.y(), n.z(), kGamma - 1.0, r[0], r[1], r[2],
                            r[3], r[4], w[0], w[1], w[2], w[3], w[4]);
  const double U = u.dot(S) - sg, cs = c * S.norm();
  const double lam[5] = {U, U, U, U + cs, U - cs};
  for (int k = 0; k < 5; ++k) w[k] *= lam[k];
  State out;
  characteristics::from_waves(rho, u.x(), u.y(), u.z(), c, n.x(), n.y(), n.z(), kGamma - 1.0, w[0], w[1], w[2],
                              w[3], w[4], out[0], out[1], out[2], out[3], out[4]);
  return out;
}

TEST(Characteristics, DecompositionReproducesTheFluxJacobian) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const State q = gas::conservative(0.5 + std::abs(u(gen)), Vec3(2 * u(gen), u(gen), u(gen)),
                                      0.3 + std::abs(u(gen)), kGamma);
    const Vec3 S(u(gen), u(gen), u(gen));
    const double sg = 0.3 * u(gen);
    const Block A = gas::flux_jacobian(q, S, sg, kGamma);
    for (int col = 0; col < 5; ++col) {
      const State e = State::Unit(col);
      const State got = apply_decomposition(q, S, sg, e);
      EXPECT_LT((got - A * e).norm(), 1e-12 * (1.0 + A.norm()))
          << "trial " << trial << " column " << col;
    }
  }
}

TEST(Characteristics, TransformsAreInverse) {
  const State q = gas::conservative(1.3, Vec3(0.8, -0.2, 0.5), 0.9, kGamma);
  const Vec3 n = Vec3(0.3, -0.7, 0.2).normalized();
  const Vec3 uq = q.segment<3>(1) / q[0];
  const double c = gas::sound_speed(q, kGamma), g1 = kGamma - 1.0;
  const State r = (State() << 0.1, -0.4, 0.25, 0.7, -1.1).finished();
  double w[5], back[5];
  characteristics::to_waves(q[0], uq.x(), uq.y(), uq.z(), c, n.x(), n.y(), n.z(), g1, r[0], r[1], r[2], r[3],
                            r[4], w[0], w[1], w[2], w[3], w[4]);
  characteristics::from_waves(q[0], uq.x(), uq.y(), uq.z(), c, n.x(), n.y(), n.z(), g1, w[0], w[1], w[2], w[3],
                              w[4], back[0], back[1], back[2], back[3], back[4]);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(back[k], r[k], 1e-14);
}

// The halves on their own: conservative <-> primitive and primitive <-> waves are
// inverse pairs, and the primitive increment is the linearised one (d p from the gas).
TEST(Characteristics, PrimitiveHalvesAreInverseAndLinearise) {
  const double rho = 1.3, c = 0.9;
  const Vec3 u(0.8, -0.2, 0.5), n = Vec3(0.3, -0.7, 0.2).normalized();
  const double g1 = kGamma - 1.0, ir = 1.0 / rho, ic = 1.0 / c;
  const double d[5] = {0.1, -0.4, 0.25, 0.7, -1.1};
  double r[5], back[5], w[5], dd[5];
  characteristics::to_conservative(rho, u.x(), u.y(), u.z(), 1.0 / g1, d[0], d[1], d[2], d[3], d[4],
                                   r[0], r[1], r[2], r[3], r[4]);
  characteristics::to_primitive(ir, u.x(), u.y(), u.z(), g1, r[0], r[1], r[2], r[3], r[4],
                                back[0], back[1], back[2], back[3], back[4]);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(back[k], d[k], 1e-14) << k;
  characteristics::primitive_to_waves(rho, ir, ic, n.x(), n.y(), n.z(), d[0], d[1], d[2], d[3],
                                      d[4], w[0], w[1], w[2], w[3], w[4]);
  characteristics::waves_to_primitive(rho, ir, c, ic, n.x(), n.y(), n.z(), w[0], w[1], w[2], w[3],
                                      w[4], dd[0], dd[1], dd[2], dd[3], dd[4]);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(dd[k], d[k], 1e-14) << k;
  // d p of a small conservative step, against the gas's pressure difference.
  const double p0 = rho * c * c / kGamma;
  const State q = gas::conservative(rho, u, p0, kGamma);
  const double h = 1e-7;
  const State qh = q + h * Eigen::Map<const State>(r);
  EXPECT_NEAR((gas::pressure(qh, kGamma) - gas::pressure(q, kGamma)) / h, d[4], 1e-6);
}

struct Tri {
  std::vector<double> lo, di, up, r1, r2;
};

Tri random_tri(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tri t;
  for (int i = 0; i < n; ++i) {
    t.lo.push_back(u(gen));
    t.up.push_back(u(gen));
    t.di.push_back(3.0 + u(gen));
    t.r1.push_back(u(gen));
    t.r2.push_back(u(gen));
  }
  return t;
}

Eigen::MatrixXd dense(const Tri& t, bool periodic) {
  const int n = static_cast<int>(t.di.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    M(i, i) = t.di[i];
    if (i > 0)
      M(i, i - 1) = t.lo[i];
    else if (periodic)
      M(0, n - 1) = t.lo[0];
    if (i + 1 < n)
      M(i, i + 1) = t.up[i];
    else if (periodic)
      M(i, 0) = t.up[i];
  }
  return M;
}

// W systems side by side (lanes), each against its own dense solve.
template <int W>
void check_lanes(bool periodic, int n) {
  std::vector<Tri> sys;
  for (int l = 0; l < W; ++l)
    sys.push_back(random_tri(n, static_cast<unsigned>(1000 + 31 * l + n + periodic)));
  std::vector<double> lo(n * W), di(n * W), up(n * W), r1(n * W), r2(n * W), cp(n * W), z(n * W);
  for (int c = 0; c < n; ++c)
    for (int l = 0; l < W; ++l) {
      lo[c * W + l] = sys[l].lo[c];
      di[c * W + l] = sys[l].di[c];
      up[c * W + l] = sys[l].up[c];
      r1[c * W + l] = sys[l].r1[c];
      r2[c * W + l] = sys[l].r2[c];
    }
  if (periodic)
    solve_periodic_tridiagonal<2, W>(n, lo.data(), di.data(), up.data(), {r1.data(), r2.data()},
                                     cp.data(), z.data());
  else
    solve_tridiagonal<2, W>(n, lo.data(), di.data(), up.data(), {r1.data(), r2.data()}, cp.data());
  for (int l = 0; l < W; ++l) {
    const Eigen::MatrixXd M = dense(sys[l], periodic);
    Eigen::VectorXd x1(n), x2(n);
    for (int c = 0; c < n; ++c) {
      x1[c] = r1[c * W + l];
      x2[c] = r2[c * W + l];
    }
    const Eigen::Map<const Eigen::VectorXd> b1(sys[l].r1.data(), n), b2(sys[l].r2.data(), n);
    EXPECT_LT((M * x1 - b1).norm(), 1e-13)
        << "lane " << l << " n " << n << " periodic " << periodic;
    EXPECT_LT((M * x2 - b2).norm(), 1e-13)
        << "lane " << l << " n " << n << " periodic " << periodic;
  }
}

TEST(ScalarTridiagonal, LanesSolveTheirOwnSystems) {
  for (const bool periodic : {false, true})
    for (const int n : {3, 17, 64}) {
      check_lanes<4>(periodic, n);
      check_lanes<8>(periodic, n);
    }
}

TEST(ScalarTridiagonal, PlainAndPeriodicSolvesSatisfyTheSystem) {
  for (const bool periodic : {false, true})
    for (const int n : {3, 4, 17, 64}) {
      const Tri t = random_tri(n, static_cast<unsigned>(n) + (periodic ? 100u : 0u));
      Tri w = t;
      std::vector<double> cp(n), z(n);
      if (periodic)
        solve_periodic_tridiagonal<2>(n, w.lo.data(), w.di.data(), w.up.data(),
                                      {w.r1.data(), w.r2.data()}, cp.data(), z.data());
      else
        solve_tridiagonal<2>(n, w.lo.data(), w.di.data(), w.up.data(), {w.r1.data(), w.r2.data()},
                             cp.data());
      const Eigen::MatrixXd M = dense(t, periodic);
      const Eigen::Map<const Eigen::VectorXd> x1(w.r1.data(), n), x2(w.r2.data(), n);
      const Eigen::Map<const Eigen::VectorXd> b1(t.r1.data(), n), b2(t.r2.data(), n);
      EXPECT_LT((M * x1 - b1).norm(), 1e-13) << "n " << n << " periodic " << periodic;
      EXPECT_LT((M * x2 - b2).norm(), 1e-13) << "n " << n << " periodic " << periodic;
    }
}

// The three wave systems of a sweep, built from the lines' U, c|S|, face dissipation
// and diagonal and solved in one pass, against each system built and solved on its own.
template <bool Periodic>
void check_wave_lines(int n) {
  constexpr int W = 8;
  std::mt19937 gen(static_cast<unsigned>(500 + n + 7 * Periodic));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int m = n * W, m1 = m + W;
  std::vector<double> lam(m1), cs(m1), lm(m1), a(m);
  for (int e = 0; e < m; ++e) {
    lam[e] = 2.0 * u(gen);
    cs[e] = 1.0 + std::abs(u(gen));
    a[e] = 2.0 + std::abs(u(gen));
  }
  for (int e = 0; e < m1; ++e) lm[e] = 1.5 + std::abs(u(gen));  // dominant: lm > |lam| + cs
  std::vector<std::vector<double>> r(5, std::vector<double>(m));
  for (auto& x : r)
    for (auto& v : x) v = u(gen);
  std::vector<std::vector<double>> got = r, scratch(6, std::vector<double>(m));
  solve_wave_lines<Periodic, W>(n, lam.data(), cs.data(), lm.data(), a.data(),
                                {got[0].data(), got[1].data(), got[2].data(), got[3].data(),
                                 got[4].data()},
                                {scratch[0].data(), scratch[1].data(), scratch[2].data()},
                                {scratch[3].data(), scratch[4].data(), scratch[5].data()});
  const double speed[5] = {0.0, 0.0, 0.0, 1.0, -1.0};
  for (int k = 0; k < 5; ++k) {
    const double s = speed[k];
    std::vector<double> lo(m), di(m), up(m), x = r[k], cp(m), z(m);
    for (int c = 0; c < n; ++c)
      for (int l = 0; l < W; ++l) {
        const int e = c * W + l, below = c > 0 ? e - W : (n - 1) * W + l,
                  above = c + 1 < n ? e + W : l;
        di[e] = a[e] + lm[e] + lm[e + W];
        lo[e] = (c > 0 || Periodic) ? -0.5 * (lam[below] + s * cs[below]) - lm[e] : 0.0;
        up[e] = (c + 1 < n || Periodic) ? 0.5 * (lam[above] + s * cs[above]) - lm[e + W] : 0.0;
      }
    if (Periodic)
      solve_periodic_tridiagonal<1, W>(n, lo.data(), di.data(), up.data(), {x.data()}, cp.data(),
                                       z.data());
    else
      solve_tridiagonal<1, W>(n, lo.data(), di.data(), up.data(), {x.data()}, cp.data());
    for (int l = 0; l < W; ++l) {
      // Each lane's system, dense: the fused solve satisfies it and equals the plain solve.
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
      Eigen::VectorXd b(n), y(n);
      for (int c = 0; c < n; ++c) {
        const int e = c * W + l;
        M(c, c) = di[e];
        if (c > 0 || Periodic) M(c, (c + n - 1) % n) += lo[e];
        if (c + 1 < n || Periodic) M(c, (c + 1) % n) += up[e];
        b[c] = r[k][e];
        y[c] = got[k][e];
        EXPECT_NEAR(got[k][e], x[e], 1e-14 * (1.0 + std::abs(x[e])))
            << "wave " << k << " lane " << l << " row " << c;
      }
      EXPECT_LT((M * y - b).norm(), 1e-13) << "wave " << k << " lane " << l << " n " << n;
    }
  }
}

TEST(ScalarTridiagonal, WaveLinesSolveTheirThreeSystemsInOnePass) {
  for (const int n : {3, 4, 17, 64}) {
    check_wave_lines<false>(n);
    check_wave_lines<true>(n);
  }
}

}  // namespace
}  // namespace wr
