#include "core/flow/block_factorization.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/flow/block_lanes.hpp"
#include "core/flow/gas.hpp"

namespace wr {

namespace {
constexpr int W = BlockFactorization::kLanes;

// Scatter of a 5 x 5 block and a 5-vector into lane l of the lane layout.
inline void put(const Block& b, double* dst, int l) {
  for (int r = 0; r < 5; ++r)
    for (int s = 0; s < 5; ++s) dst[(r * 5 + s) * W + l] = b(r, s);
}
inline void put(const State& v, double* dst, int l) {
  for (int r = 0; r < 5; ++r) dst[r * W + l] = v[r];
}
}  // namespace

void BlockFactorization::solve(const Grid& grid_, const FlowField& f, const GridFluxes& gf,
                               const Vec3& omega, const std::vector<double>& a,
                               std::vector<State>& rhs, FlowField* add_to) {
  // (aI + L_i) a^-1 (aI + L_j) a^-1 (aI + L_k) dQ = rhs,  in three sweeps.
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double g = gamma_;
  auto q = [&f](int i, int j, int k) -> const State& { return f.q(i, j, k); };
  auto cell = [&f](int i, int j, int k) { return f.cell(i, j, k); };
  auto gfi = [&](const Vec3& w, int i, int j, int k) { return gf.i(grid_, w, i, j, k); };
  auto gfj = [&](const Vec3& w, int i, int j, int k) { return gf.j(grid_, w, i, j, k); };
  const double eimp = 0.5 * options_.implicit_dissipation;
  const bool three_d = f.kpad() > 0;
  // The j = 0 row of layer k takes the slip wall's Jacobian (a pole's is zero); a
  // cut's, like the verification mode's far-field wall, is an explicit boundary.
  auto wall_row = [&](int k) { return !options_.far_field_wall && grid_.inner(k) != InnerBoundary::cut; };
  auto gfk = [&](const Vec3& w, int i, int j, int k) { return gf.k(grid_, w, i, j, k); };

  auto lam_face = [&](const State& qL, const State& qR, const Vec3& S, double sg) {
    return 0.5 * (gas::spectral_radius(qL, S, sg, g) + gas::spectral_radius(qR, S, sg, g));
  };
  // Row i of the periodic i line (j, k).
  auto row_i = [&](int i, int j, int k, Block& lo, Block& di, Block& up) {
    const State& qc = q(i, j, k);
    const State& qm = q(i - 1, j, k);
    const State& qp = q(i + 1, j, k);
    const Vec3& Sm = grid_.face_i(i, j, k);
    const Vec3& Sp = grid_.face_i(i + 1, j, k);
    const double sgm = gfi(omega, i, j, k);
    const double sgp = gfi(omega, i + 1, j, k);
    const double lm = eimp * lam_face(qm, qc, Sm, sgm), lp = eimp * lam_face(qc, qp, Sp, sgp);
    di = 0.5 * gas::flux_jacobian(qc, Sp - Sm, sgp - sgm, g);
    di.diagonal().array() += a[cell(i, j, k)] + lm + lp;
    lo = -0.5 * gas::flux_jacobian(qm, Sm, sgm, g);
    lo.diagonal().array() -= lm;
    up = 0.5 * gas::flux_jacobian(qp, Sp, sgp, g);
    up.diagonal().array() -= lp;
  };
  // Row j of the j line (i, k), wall (its slip Jacobian) to far field.
  auto row_j = [&](int i, int j, int k, Block& lo, Block& di, Block& up) {
    const State& qc = q(i, j, k);
    const Vec3& Sm = grid_.face_j(i, j, k);
    const Vec3& Sp = grid_.face_j(i, j + 1, k);
    const double sgm = gfj(omega, i, j, k);
    const double sgp = gfj(omega, i, j + 1, k);
    const State& qp = q(i, j + 1, k);
    const double lp = eimp * lam_face(qc, qp, Sp, sgp);
    di = 0.5 * gas::flux_jacobian(qc, Sp, sgp, g);
    di.diagonal().array() += a[cell(i, j, k)] + lp;
    if (j == 0 && wall_row(k)) {
      di -= gas::wall_flux_jacobian(qc, Sm, sgm, g);
      lo.setZero();
    } else {
      const State& qm = q(i, j - 1, k);
      const double lm = eimp * lam_face(qm, qc, Sm, sgm);
      di -= 0.5 * gas::flux_jacobian(qc, Sm, sgm, g);
      di.diagonal().array() += lm;
      lo = -0.5 * gas::flux_jacobian(qm, Sm, sgm, g);
      lo.diagonal().array() -= lm;
    }
    if (j + 1 < nj) {
      up = 0.5 * gas::flux_jacobian(qp, Sp, sgp, g);
      up.diagonal().array() -= lp;
    } else {
      up.setZero();
    }
  };

  // Row k of the 3-D k line (i, j), inflow to exit, with the frame source's Jacobian.
  auto row_k = [&](int i, int j, int k, Block& lo, Block& di, Block& up) {
    const State& qc = q(i, j, k);
    const State& qm = q(i, j, k - 1);
    const State& qp = q(i, j, k + 1);
    const Vec3& Sm = grid_.face_k(i, j, k);
    const Vec3& Sp = grid_.face_k(i, j, k + 1);
    const double sgm = gfk(omega, i, j, k), sgp = gfk(omega, i, j, k + 1);
    const double lm = eimp * lam_face(qm, qc, Sm, sgm), lp = eimp * lam_face(qc, qp, Sp, sgp);
    di = 0.5 * gas::flux_jacobian(qc, Sp - Sm, sgp - sgm, g);
    di.diagonal().array() += a[cell(i, j, k)] + lm + lp;
    const double om = grid_.volume(i, j, k) * omega.x();
    di(2, 3) -= om;
    di(3, 2) += om;
    lo = -0.5 * gas::flux_jacobian(qm, Sm, sgm, g);
    lo.diagonal().array() -= lm;
    up = 0.5 * gas::flux_jacobian(qp, Sp, sgp, g);
    up.diagonal().array() -= lp;
    if (k == 0) lo.setZero();
    if (k + 1 == nk) up.setZero();
  };

  const int nmax = std::max({ni, nj, nk});
  const size_t threads = static_cast<size_t>(omp_get_max_threads());
  if (buffers_.size() < threads || buffers_[0].lo.size() < static_cast<size_t>(nmax)) {
    buffers_.resize(std::max(threads, buffers_.size()));
    for (auto& b : buffers_) {
      b.lo.resize(nmax);
      b.di.resize(nmax);
      b.up.resize(nmax);
      b.r.resize(nmax);
      b.periodic.reserve(nmax);
      const size_t blocks = static_cast<size_t>(nmax) * 25 * W;
      for (auto* v : {&b.llo, &b.ldi, &b.lup, &b.lz}) v->resize(blocks);
      b.lr.resize(static_cast<size_t>(nmax) * 5 * W);
      b.prims.resize(nmax);
    }
  }
  const int bundles_i = (nj * nk + W - 1) / W, bundles_j = (ni * nk + W - 1) / W,
            bundles_k = (ni * nj + W - 1) / W;
  const double g1 = g - 1.0;
#pragma omp parallel
  {
    LineBuffers& buf = buffers_[static_cast<size_t>(omp_get_thread_num())];
    Block *lo = buf.lo.data(), *di = buf.di.data(), *up = buf.up.data();
    State* r = buf.r.data();
    double *llo = buf.llo.data(), *ldi = buf.ldi.data(), *lup = buf.lup.data(), *lr = buf.lr.data(),
           *lz = buf.lz.data();
    Prims& P = buf.prims;
    Block L, D, U;
    // Gathers cell (i, j, k) at position p, lane l: primitive state, the line's
    // two faces of the cell, a, rhs.
    auto gather = [&](int p, int l, int i, int j, int k, const Vec3& Sm, double sgm, const Vec3& Sp,
                      double sgp) {
      const int e = p * W + l;
      const State& qc = q(i, j, k);
      const double ir = 1.0 / qc[0];
      P.rho[e] = qc[0];
      P.u[e] = qc[1] * ir;
      P.v[e] = qc[2] * ir;
      P.w[e] = qc[3] * ir;
      P.H[e] = (qc[4] + gas::pressure(qc, g)) * ir;
      P.smx[e] = Sm[0];
      P.smy[e] = Sm[1];
      P.smz[e] = Sm[2];
      P.sgm[e] = sgm;
      P.spx[e] = Sp[0];
      P.spy[e] = Sp[1];
      P.spz[e] = Sp[2];
      P.sgp[e] = sgp;
      const long c = cell(i, j, k);
      P.a[e] = a[c];
      put(rhs[c], lanes::vec<W>(lr, p), l);
    };
    // The spectral radii of each cell on its two faces.
    auto radii = [&](int n) {
      for (int e0 = 0; e0 < n * W; e0 += W)
#pragma omp simd
        for (int l = 0; l < W; ++l) {
          const int e = e0 + l;
          const double uu = P.u[e], vv = P.v[e], ww = P.w[e];
          const double c = std::sqrt(g1 * (P.H[e] - 0.5 * (uu * uu + vv * vv + ww * ww)));
          const double am =
              std::sqrt(P.smx[e] * P.smx[e] + P.smy[e] * P.smy[e] + P.smz[e] * P.smz[e]);
          const double ap =
              std::sqrt(P.spx[e] * P.spx[e] + P.spy[e] * P.spy[e] + P.spz[e] * P.spz[e]);
          P.rm[e] = std::abs(uu * P.smx[e] + vv * P.smy[e] + ww * P.smz[e] - P.sgm[e]) + c * am;
          P.rp[e] = std::abs(uu * P.spx[e] + vv * P.spy[e] + ww * P.spz[e] - P.sgp[e]) + c * ap;
        }
    };
    // Rows p0 .. n-1 of the line: di from the cell's own faces, up from the next
    // cell on the face above, lo from the previous one on the face below (np, pp:
    // the next and previous positions, wrapped on a periodic line).
    auto build = [&](int p0, int n, bool periodic) {
      const double* lf = P.lf.data();
      for (int p = p0; p < n; ++p) {
        const int o = p * W;
        const int pn = p + 1 < n ? p + 1 : (periodic ? 0 : -1),
                  pp = p > 0 ? p - 1 : (periodic ? n - 1 : -1);
        double *Dg = lanes::blk<W>(ldi, p), *Lo = lanes::blk<W>(llo, p),
               *Up = lanes::blk<W>(lup, p);
#pragma omp simd
        for (int l = 0; l < W; ++l) {
          const int e = o + l;
          lanes::jacobian<W>(P.u[e], P.v[e], P.w[e], P.H[e], P.spx[e] - P.smx[e],
                             P.spy[e] - P.smy[e], P.spz[e] - P.smz[e], P.sgp[e] - P.sgm[e], g, 0.5,
                             P.a[e] + lf[e] + lf[e + W], Dg, l);
        }
        if (pn >= 0) {
#pragma omp simd
          for (int l = 0; l < W; ++l) {
            const int e = o + l, en = pn * W + l;
            lanes::jacobian<W>(P.u[en], P.v[en], P.w[en], P.H[en], P.spx[e], P.spy[e], P.spz[e],
                               P.sgp[e], g, 0.5, -lf[e + W], Up, l);
          }
        }
        if (pp >= 0) {
#pragma omp simd
          for (int l = 0; l < W; ++l) {
            const int e = o + l, ep = pp * W + l;
            lanes::jacobian<W>(P.u[ep], P.v[ep], P.w[ep], P.H[ep], P.smx[e], P.smy[e], P.smz[e],
                               P.sgm[e], g, -0.5, -lf[e], Lo, l);
          }
        }
      }
    };
    // After a bundle's lane solve: rhs = a x on its lines (x alone after the last
    // sweep, `scaled` false; cell_of(line, p) gives a position's (i, j, k)); when a
    // pivot was small, the lines again one by one on the pivoting path (row(i, j, k,
    // lo, di, up) their rows; the rhs is still untouched).
    auto finish = [&](int first, int lanes, int n, bool solved, auto cell_of, auto row,
                      auto solve_line, bool scaled = true) {
      for (int l = 0; l < lanes; ++l) {
        if (solved) {
          for (int p = 0; p < n; ++p) {
            const auto [i, j, k] = cell_of(first + l, p);
            const long c = cell(i, j, k);
            const double s = scaled ? a[c] : 1.0;
            for (int e = 0; e < 5; ++e) rhs[c][e] = s * lanes::vec<W>(lr, p)[e * W + l];
          }
          continue;
        }
        for (int p = 0; p < n; ++p) {
          const auto [i, j, k] = cell_of(first + l, p);
          row(i, j, k, lo[p], di[p], up[p]);
          r[p] = rhs[cell(i, j, k)];
        }
        solve_line(n);
        for (int p = 0; p < n; ++p) {
          const auto [i, j, k] = cell_of(first + l, p);
          rhs[cell(i, j, k)] = (scaled ? a[cell(i, j, k)] : 1.0) * r[p];
        }
      }
    };
    // Sweep i: periodic lines of constant (j, k), W of them a bundle.
#pragma omp for schedule(static)
    for (int bi = 0; bi < bundles_i; ++bi) {
      const int first = bi * W, lanes = std::min(W, nj * nk - first);
      for (int i = 0; i < ni; ++i)
        for (int l = 0; l < W; ++l) {
          const int line = first + std::min(l, lanes - 1), j = line % nj, k = line / nj;
          gather(i, l, i, j, k, grid_.face_i(i, j, k), gfi(omega, i, j, k),
                 grid_.face_i(i + 1, j, k), gfi(omega, i + 1, j, k));
        }
      radii(ni);
      double* lf = P.lf.data();
      for (int fc = 0; fc <= ni; ++fc)
#pragma omp simd
        for (int l = 0; l < W; ++l) {
          const int below = (fc == 0 ? ni - 1 : fc - 1) * W + l,
                    above = (fc == ni ? 0 : fc) * W + l;
          lf[fc * W + l] = eimp * 0.5 * (P.rp[below] + P.rm[above]);
        }
      build(0, ni, true);
      finish(
          first, lanes, ni, lanes::solve_periodic_block_tridiagonal<W>(ni, llo, ldi, lup, lr, lz),
          [&](int line, int i) {
            return std::array<int, 3>{i, line % nj, line / nj};
          },
          row_i, [&](int n) { solve_periodic_block_tridiagonal(n, lo, di, up, r, buf.periodic); });
    }
    // Sweep j: lines of constant (i, k), wall to far field.
#pragma omp for schedule(static)
    for (int bj = 0; bj < bundles_j; ++bj) {
      const int first = bj * W, lanes = std::min(W, ni * nk - first);
      for (int j = 0; j < nj; ++j)
        for (int l = 0; l < W; ++l) {
          const int line = first + std::min(l, lanes - 1), i = line % ni, k = line / ni;
          gather(j, l, i, j, k, grid_.face_j(i, j, k), gfj(omega, i, j, k),
                 grid_.face_j(i, j + 1, k), gfj(omega, i, j + 1, k));
        }
      radii(nj);
      double* lf = P.lf.data();
      for (int fc = 1; fc < nj; ++fc)
#pragma omp simd
        for (int l = 0; l < W; ++l)
          lf[fc * W + l] = eimp * 0.5 * (P.rp[(fc - 1) * W + l] + P.rm[fc * W + l]);
      for (int l = 0; l < W; ++l) {
        // The far-field face (and the wall face in verification mode) with its ghost.
        const int line = first + std::min(l, lanes - 1), i = line % ni, k = line / ni;
        lf[nj * W + l] =
            eimp * 0.5 *
            (P.rp[(nj - 1) * W + l] +
             gas::spectral_radius(q(i, nj, k), grid_.face_j(i, nj, k), gfj(omega, i, nj, k), g));
        lf[l] = !wall_row(k) ? eimp * 0.5 *
                                   (gas::spectral_radius(q(i, -1, k), grid_.face_j(i, 0, k),
                                                         gfj(omega, i, 0, k), g) +
                                    P.rm[l])
                             : 0.0;
      }
      // The wall rows: the slip Jacobian of the wall face, no dissipation there.
      bool all_wall = true, any_wall = false;
      for (int l = 0; l < W; ++l) {
        const bool w = wall_row((first + std::min(l, lanes - 1)) / ni);
        all_wall = all_wall && w;
        any_wall = any_wall || w;
      }
      build(all_wall ? 1 : 0, nj, false);
      if (any_wall)
        for (int l = 0; l < W; ++l) {
          const int line = first + std::min(l, lanes - 1), i = line % ni, k = line / ni;
          if (!wall_row(k)) continue;
          row_j(i, 0, k, L, D, U);
          put(D, lanes::blk<W>(ldi, 0), l);
          put(U, lanes::blk<W>(lup, 0), l);
        }
      finish(
          first, lanes, nj, lanes::solve_block_tridiagonal<W>(nj, llo, ldi, lup, lr),
          [&](int line, int j) {
            return std::array<int, 3>{line % ni, j, line / ni};
          },
          row_j, [&](int n) { solve_block_tridiagonal(n, lo, di, up, r); });
    }
    if (!three_d) {
      solve_conical_layer(grid_, f, gf, omega, a, rhs);
    } else {
      // Sweep k (3-D): lines of constant (i, j), inflow to exit, with the frame
      // source's Jacobian on the diagonal blocks.
#pragma omp for schedule(static)
      for (int bk = 0; bk < bundles_k; ++bk) {
        const int first = bk * W, lanes = std::min(W, ni * nj - first);
        for (int k = 0; k < nk; ++k)
          for (int l = 0; l < W; ++l) {
            const int line = first + std::min(l, lanes - 1), i = line % ni, j = line / ni;
            gather(k, l, i, j, k, grid_.face_k(i, j, k), gfk(omega, i, j, k), grid_.face_k(i, j, k + 1),
                   gfk(omega, i, j, k + 1));
          }
        radii(nk);
        double* lf = P.lf.data();
        for (int fc = 1; fc < nk; ++fc)
#pragma omp simd
          for (int l = 0; l < W; ++l)
            lf[fc * W + l] = eimp * 0.5 * (P.rp[(fc - 1) * W + l] + P.rm[fc * W + l]);
        for (int l = 0; l < W; ++l) {
          const int line = first + std::min(l, lanes - 1), i = line % ni, j = line / ni;
          lf[l] = eimp * 0.5 *
                  (gas::spectral_radius(q(i, j, -1), grid_.face_k(i, j, 0), gfk(omega, i, j, 0), g) + P.rm[l]);
          lf[nk * W + l] =
              eimp * 0.5 *
              (P.rp[(nk - 1) * W + l] +
               gas::spectral_radius(q(i, j, nk), grid_.face_k(i, j, nk), gfk(omega, i, j, nk), g));
        }
        build(0, nk, false);
        for (int p = 0; p < nk; ++p) {
          double* Dg = lanes::blk<W>(ldi, p);
          for (int l = 0; l < W; ++l) {
            const int line = first + std::min(l, lanes - 1), i = line % ni, j = line / ni;
            const double om = grid_.volume(i, j, p) * omega.x();
            Dg[(2 * 5 + 3) * W + l] -= om;
            Dg[(3 * 5 + 2) * W + l] += om;
          }
        }
        finish(
            first, lanes, nk, lanes::solve_block_tridiagonal<W>(nk, llo, ldi, lup, lr),
            [&](int line, int k) {
              return std::array<int, 3>{line % ni, line / ni, k};
            },
            row_k, [&](int n) { solve_block_tridiagonal(n, lo, di, up, r); }, false);
      }
    }
  }
  if (add_to) add_increment(rhs, *add_to);
}

}  // namespace wr
