#include "core/flow/factorization.hpp"

#include <algorithm>

#include "core/flow/block_factorization.hpp"
#include "core/flow/block_lanes.hpp"
#include "core/flow/block_tridiagonal.hpp"
#include "core/flow/diagonal_factorization.hpp"
#include "core/flow/gas.hpp"

namespace wr {

std::unique_ptr<Factorization> Factorization::make(const SolverOptions& options, double gamma) {
  if (options.factorization == FactorizationKind::diagonal) {
    if (options.sweep_precision == SweepPrecision::single_precision)
      return std::make_unique<DiagonalFactorization<float>>(options, gamma);
    return std::make_unique<DiagonalFactorization<double>>(options, gamma);
  }
  return std::make_unique<BlockFactorization>(options, gamma);
}

void Factorization::add_increment(const std::vector<State>& dq, FlowField& f) {
  const int ni = f.ni(), nj = f.nj(), nk = f.nk();
#pragma omp parallel for schedule(static)
  for (int row = 0; row < nj * nk; ++row) {
    const int j = row % nj, k = row / nj;
    for (int i = 0; i < ni; ++i) f.q(i, j, k) += dq[static_cast<size_t>(f.cell(i, j, k))];
  }
}

void Factorization::solve_conical_layer(const Grid& grid, const FlowField& f, const GridFluxes& gf,
                                        const Vec3& omega, const std::vector<double>& a,
                                        std::vector<State>& rhs) const {
  // W cells at a time in the lane layout (block_lanes.hpp); a cell group with a
  // small pivot is solved again cell by cell with pivoting where needed.
  constexpr int W = 4;
  const int ni = grid.ni(), nj = grid.nj(), nk = grid.nk();
  const long n = static_cast<long>(ni) * nj * nk;
  const int groups = static_cast<int>((n + W - 1) / W);
  const double g = gamma_;
  auto solve_one = [&](int i, int j, int k) {
    const State& qc = f.q(i, j, k);
    const Vec3 dS = grid.face_k(i, j, k + 1) - grid.face_k(i, j, k);
    const double dsg = gf.k(grid, omega, i, j, k + 1) - gf.k(grid, omega, i, j, k);
    Block D = gas::flux_jacobian(qc, dS, dsg, g);
    const double V = grid.volume(i, j, k);
    // Frame source Jacobian: V [omega x] on the momentum rows.
    D(2, 3) -= V * omega.x();
    D(3, 2) += V * omega.x();
    const long c = f.cell(i, j, k);
    D.diagonal().array() += a[c];
    BlockFactor lu;
    lu.factor(D);
    lu.solve(rhs[c]);
  };
#pragma omp for schedule(static)
  for (int grp = 0; grp < groups; ++grp) {
    alignas(64) double D[25 * W], x[5 * W];
    double u[W], v[W], w[W], H[W], Sx[W], Sy[W], Sz[W], sg[W], ad[W], om[W];
    int ci[W], cj[W], ck[W];
    const long first = static_cast<long>(grp) * W;
    const int lanes_used = static_cast<int>(std::min<long>(W, n - first));
    for (int l = 0; l < W; ++l) {
      const long c = first + std::min(l, lanes_used - 1);  // interior index i + ni (j + nj k)
      const int i = static_cast<int>(c % ni), j = static_cast<int>((c / ni) % nj),
                k = static_cast<int>(c / (static_cast<long>(ni) * nj));
      ci[l] = i;
      cj[l] = j;
      ck[l] = k;
      const State& qc = f.q(i, j, k);
      const double ir = 1.0 / qc[0];
      u[l] = qc[1] * ir;
      v[l] = qc[2] * ir;
      w[l] = qc[3] * ir;
      H[l] = (qc[4] + gas::pressure(qc, g)) * ir;
      const Vec3 dS = grid.face_k(i, j, k + 1) - grid.face_k(i, j, k);
      Sx[l] = dS[0];
      Sy[l] = dS[1];
      Sz[l] = dS[2];
      sg[l] = gf.k(grid, omega, i, j, k + 1) - gf.k(grid, omega, i, j, k);
      ad[l] = a[c];
      om[l] = grid.volume(i, j, k) * omega.x();
      for (int e = 0; e < 5; ++e) x[e * W + l] = rhs[c][e];
    }
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      lanes::jacobian<W>(u[l], v[l], w[l], H[l], Sx[l], Sy[l], Sz[l], sg[l], g, 1.0, ad[l], D, l);
      D[(2 * 5 + 3) * W + l] -= om[l];
      D[(3 * 5 + 2) * W + l] += om[l];
    }
    if (lanes::lu<W>(D)) {
      lanes::lu_solve<W, 1>(D, x);
      for (int l = 0; l < lanes_used; ++l) {
        State& r = rhs[first + l];
        for (int e = 0; e < 5; ++e) r[e] = x[e * W + l];
      }
    } else {
      for (int l = 0; l < lanes_used; ++l) solve_one(ci[l], cj[l], ck[l]);
    }
  }
}

}  // namespace wr
