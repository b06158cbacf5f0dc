// Block-tridiagonal line solves on W lines at once (lanes), for the block form
// of the factorisation: the same systems as block_tridiagonal.hpp,
//
//   lower[c] x[c-1] + diag[c] x[c] + upper[c] x[c+1] = rhs[c],
//
// plain or periodic, with every 5 x 5 operation done lane by lane so that it
// vectorises across the lines without shuffles.  Layout: block c, entry (r, s),
// lane l at (c * 25 + r * 5 + s) * W + l; vector c, entry r, lane l at
// (c * 5 + r) * W + l.  No pivoting: the implicit operator's diagonal blocks are
// diagonally dominant; a pivot small against its row in any lane makes the solve
// return false, and the caller then solves those lines by the pivoting path.
// Overwrites rhs with the solution, diag and upper with their factors; the
// periodic form also uses z (n blocks) as scratch.
#pragma once

#include <cmath>
#include <cstring>

namespace wr::lanes {

template <int W>
inline double* blk(double* a, int c) {
  return a + static_cast<long>(c) * 25 * W;
}
template <int W>
inline double* vec(double* a, int c) {
  return a + static_cast<long>(c) * 5 * W;
}

/// Two doubles of one entry of two lines, as one vector (GCC's and Clang's vector
/// extension; the compiler keeps it in a register).  The 5 x 5 kernels below run
/// over a bundle's lanes a pair at a time (W even).
typedef double Pair __attribute__((vector_size(16)));
inline Pair load(const double* p) {
  Pair v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(double* p, Pair v) {
  std::memcpy(p, &v, sizeof v);
}

/// C -= A B (5 x 5 blocks).  Each entry of C is accumulated in registers over k,
/// ascending (the operations and order of a row-by-row update in place).
template <int W>
inline void mm_sub(const double* __restrict A, const double* __restrict B, double* __restrict C) {
  static_assert(W % 2 == 0);
  for (int h = 0; h < W; h += 2)
#pragma GCC unroll 5
    for (int r = 0; r < 5; ++r) {
      Pair a[5];
#pragma GCC unroll 5
      for (int k = 0; k < 5; ++k) a[k] = load(A + (r * 5 + k) * W + h);
#pragma GCC unroll 5
      for (int s = 0; s < 5; ++s) {
        Pair acc = load(C + (r * 5 + s) * W + h);
#pragma GCC unroll 5
        for (int k = 0; k < 5; ++k) acc -= a[k] * load(B + (k * 5 + s) * W + h);
        store(C + (r * 5 + s) * W + h, acc);
      }
    }
}

/// y -= A x.
template <int W>
inline void mv_sub(const double* __restrict A, const double* __restrict x, double* __restrict y) {
  static_assert(W % 2 == 0);
  for (int h = 0; h < W; h += 2) {
    Pair xv[5];
#pragma GCC unroll 5
    for (int k = 0; k < 5; ++k) xv[k] = load(x + k * W + h);
#pragma GCC unroll 5
    for (int r = 0; r < 5; ++r) {
      Pair acc = load(y + r * W + h);
#pragma GCC unroll 5
      for (int k = 0; k < 5; ++k) acc -= load(A + (r * 5 + k) * W + h) * xv[k];
      store(y + r * W + h, acc);
    }
  }
}

/// In-place LU without pivoting; the diagonal holds the pivots' inverses.  False
/// when a pivot is small against its row (1e-10) in some lane.
template <int W>
inline bool lu(double* __restrict D) {
  bool ok = true;
  for (int k = 0; k < 5; ++k) {
    double* dkk = D + (k * 5 + k) * W;
    for (int l = 0; l < W; ++l) {
      double row = 0.0;
      for (int s = 0; s < 5; ++s) {
        const double v = std::abs(D[(k * 5 + s) * W + l]);
        row = v > row ? v : row;
      }
      ok = ok && std::abs(dkk[l]) > 1e-10 * row;
    }
#pragma omp simd
    for (int l = 0; l < W; ++l) dkk[l] = 1.0 / dkk[l];
    for (int r = k + 1; r < 5; ++r) {
      double* drk = D + (r * 5 + k) * W;
#pragma omp simd
      for (int l = 0; l < W; ++l) drk[l] *= dkk[l];
      for (int s = k + 1; s < 5; ++s) {
        double* drs = D + (r * 5 + s) * W;
        const double* dks = D + (k * 5 + s) * W;
#pragma omp simd
        for (int l = 0; l < W; ++l) drs[l] -= drk[l] * dks[l];
      }
    }
  }
  return ok;
}

/// x = D^-1 x for `cols` columns of x (a block: cols 5, stride 5; a vector: 1, 1).
/// A column is held in registers through both substitutions (the operations and
/// order of updating it in place).
template <int W, int Cols>
inline void lu_solve(const double* __restrict LU, double* __restrict X) {
  static_assert(W % 2 == 0);
  for (int h = 0; h < W; h += 2)
#pragma GCC unroll 5
    for (int col = 0; col < Cols; ++col) {
      Pair x[5];
#pragma GCC unroll 5
      for (int r = 0; r < 5; ++r) x[r] = load(X + (r * Cols + col) * W + h);
#pragma GCC unroll 5
      for (int r = 1; r < 5; ++r)
#pragma GCC unroll 5
        for (int s = 0; s < r; ++s) x[r] -= load(LU + (r * 5 + s) * W + h) * x[s];
#pragma GCC unroll 5
      for (int r = 4; r >= 0; --r) {
#pragma GCC unroll 5
        for (int s = r + 1; s < 5; ++s) x[r] -= load(LU + (r * 5 + s) * W + h) * x[s];
        x[r] *= load(LU + (r * 5 + r) * W + h);
      }
#pragma GCC unroll 5
      for (int r = 0; r < 5; ++r) store(X + (r * Cols + col) * W + h, x[r]);
    }
}

/// Plain block Thomas on W lanes.
template <int W>
inline bool solve_block_tridiagonal(int n, double* lo, double* di, double* up, double* rhs) {
  bool ok = true;
  for (int c = 0; c < n; ++c) {
    if (c > 0) {
      mm_sub<W>(blk<W>(lo, c), blk<W>(up, c - 1), blk<W>(di, c));
      mv_sub<W>(blk<W>(lo, c), vec<W>(rhs, c - 1), vec<W>(rhs, c));
    }
    ok = lu<W>(blk<W>(di, c)) && ok;
    if (c + 1 < n) lu_solve<W, 5>(blk<W>(di, c), blk<W>(up, c));
    lu_solve<W, 1>(blk<W>(di, c), vec<W>(rhs, c));
  }
  for (int c = n - 2; c >= 0; --c) mv_sub<W>(blk<W>(up, c), vec<W>(rhs, c + 1), vec<W>(rhs, c));
  return ok;
}

/// Periodic: the last unknown s = x[n-1] eliminated, x = y - Z s (as the one-line form).
template <int W>
inline bool solve_periodic_block_tridiagonal(int n, double* lo, double* di, double* up, double* rhs,
                                             double* z) {
  const int m = n - 1;
  bool ok = true;
  for (long e = 0; e < static_cast<long>(m) * 25 * W; ++e) z[e] = 0.0;
  for (int e = 0; e < 25 * W; ++e) {
    blk<W>(z, 0)[e] = lo[e];
    blk<W>(z, m - 1)[e] += blk<W>(up, m - 1)[e];
  }
  for (int c = 0; c < m; ++c) {
    if (c > 0) {
      mm_sub<W>(blk<W>(lo, c), blk<W>(up, c - 1), blk<W>(di, c));
      mv_sub<W>(blk<W>(lo, c), vec<W>(rhs, c - 1), vec<W>(rhs, c));
      mm_sub<W>(blk<W>(lo, c), blk<W>(z, c - 1), blk<W>(z, c));
    }
    ok = lu<W>(blk<W>(di, c)) && ok;
    if (c + 1 < m) lu_solve<W, 5>(blk<W>(di, c), blk<W>(up, c));
    lu_solve<W, 1>(blk<W>(di, c), vec<W>(rhs, c));
    lu_solve<W, 5>(blk<W>(di, c), blk<W>(z, c));
  }
  for (int c = m - 2; c >= 0; --c) {
    mv_sub<W>(blk<W>(up, c), vec<W>(rhs, c + 1), vec<W>(rhs, c));
    mm_sub<W>(blk<W>(up, c), blk<W>(z, c + 1), blk<W>(z, c));
  }
  // Last row: lower[m] x[m-1] + diag[m] s + upper[m] x[0] = rhs[m].
  double* Ms = blk<W>(di, m);
  double* rs = vec<W>(rhs, m);
  mm_sub<W>(blk<W>(lo, m), blk<W>(z, m - 1), Ms);
  mm_sub<W>(blk<W>(up, m), blk<W>(z, 0), Ms);
  mv_sub<W>(blk<W>(lo, m), vec<W>(rhs, m - 1), rs);
  mv_sub<W>(blk<W>(up, m), vec<W>(rhs, 0), rs);
  ok = lu<W>(Ms) && ok;
  lu_solve<W, 1>(Ms, rs);
  for (int c = 0; c < m; ++c) mv_sub<W>(blk<W>(z, c), rs, vec<W>(rhs, c));
  return ok;
}

/// Writes scale x dF/dQ(q, S, sg) + add I into lane l of the block at `out`: the
/// generalised Euler Jacobian of gas::flux_jacobian, from the primitive state
/// (rho, u, v, w, H), for a lane loop to vectorise.
template <int W>
inline void jacobian(double u, double v, double w, double H, double Sx, double Sy, double Sz,
                     double sg, double gamma, double scale, double add, double* __restrict out,
                     int l) {
  const double g1 = gamma - 1.0;
  const double th = u * Sx + v * Sy + w * Sz;
  const double phi2 = 0.5 * g1 * (u * u + v * v + w * w);
  const double uu[3] = {u, v, w}, S[3] = {Sx, Sy, Sz};
  auto at = [&](int r, int c) -> double& { return out[(r * 5 + c) * W + l]; };
  at(0, 0) = add - scale * sg;
  for (int c = 0; c < 3; ++c) at(0, 1 + c) = scale * S[c];
  at(0, 4) = 0.0;
  for (int r = 0; r < 3; ++r) {
    at(1 + r, 0) = scale * (S[r] * phi2 - uu[r] * th);
    for (int c = 0; c < 3; ++c) at(1 + r, 1 + c) = scale * (S[c] * uu[r] - g1 * S[r] * uu[c]);
    at(1 + r, 1 + r) += scale * (th - sg) + add;
    at(1 + r, 4) = scale * g1 * S[r];
  }
  at(4, 0) = scale * th * (phi2 - H);
  for (int c = 0; c < 3; ++c) at(4, 1 + c) = scale * (S[c] * H - g1 * uu[c] * th);
  at(4, 4) = scale * (gamma * th - sg) + add;
}

}  // namespace wr::lanes
