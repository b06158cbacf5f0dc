// Scalar tridiagonal line solves for the diagonal form of the factorisation,
// on W lines at once (lanes: element c of lane l at [c * W + l], so that the
// recurrences vectorise across the lines):
//
//   lo[c] x[c-1] + di[c] x[c] + up[c] x[c+1] = r[c],   c = 0 .. n-1,
//
// for NR right-hand sides that share the matrix (the three waves of speed U share
// one).  Plain form: lo[0] and up[n-1] are ignored.  Periodic form: x[-1] = x[n-1]
// and x[n] = x[0].  Both overwrite each r with the solution and use `cp` (and `z`)
// as scratch of n * W; lo, di and up are left as they were.  Preconditions: n >= 3
// and no zero pivot (the implicit operator's diagonal dominance).
#pragma once

#include <array>

namespace wr {

template <int NR, int W = 1>
inline void solve_tridiagonal(int n, const double* __restrict lo, const double* __restrict di,
                              const double* __restrict up, const std::array<double*, NR>& r,
                              double* __restrict cp) {
  for (int l = 0; l < W; ++l) {
    const double inv = 1.0 / di[l];
    cp[l] = up[l] * inv;
    for (int k = 0; k < NR; ++k) r[k][l] *= inv;
  }
  for (int c = 1; c < n; ++c) {
    const int o = c * W, om = o - W;
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      const double inv = 1.0 / (di[o + l] - lo[o + l] * cp[om + l]);
      cp[o + l] = up[o + l] * inv;
      for (int k = 0; k < NR; ++k) r[k][o + l] = (r[k][o + l] - lo[o + l] * r[k][om + l]) * inv;
    }
  }
  for (int c = n - 2; c >= 0; --c) {
    const int o = c * W, op = o + W;
#pragma omp simd
    for (int l = 0; l < W; ++l)
      for (int k = 0; k < NR; ++k) r[k][o + l] -= cp[o + l] * r[k][op + l];
  }
}

/// Periodic: eliminate the last unknown s = x[n-1]; x = y - z s, with y and z the
/// solutions of the interior (n-1)-system for r and for the columns of s.
template <int NR, int W = 1>
inline void solve_periodic_tridiagonal(int n, const double* __restrict lo,
                                       const double* __restrict di, const double* __restrict up,
                                       const std::array<double*, NR>& r, double* __restrict cp,
                                       double* __restrict z) {
  const int m = n - 1;
  for (int c = 0; c < m * W; ++c) z[c] = 0.0;
  for (int l = 0; l < W; ++l) {
    z[l] = lo[l];
    z[(m - 1) * W + l] += up[(m - 1) * W + l];
    const double inv = 1.0 / di[l];
    cp[l] = up[l] * inv;
    z[l] *= inv;
    for (int k = 0; k < NR; ++k) r[k][l] *= inv;
  }
  for (int c = 1; c < m; ++c) {
    const int o = c * W, om = o - W;
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      const double inv = 1.0 / (di[o + l] - lo[o + l] * cp[om + l]);
      cp[o + l] = up[o + l] * inv;
      z[o + l] = (z[o + l] - lo[o + l] * z[om + l]) * inv;
      for (int k = 0; k < NR; ++k) r[k][o + l] = (r[k][o + l] - lo[o + l] * r[k][om + l]) * inv;
    }
  }
  for (int c = m - 2; c >= 0; --c) {
    const int o = c * W, op = o + W;
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      z[o + l] -= cp[o + l] * z[op + l];
      for (int k = 0; k < NR; ++k) r[k][o + l] -= cp[o + l] * r[k][op + l];
    }
  }
  const int om = m * W, oml = (m - 1) * W;
  for (int k = 0; k < NR; ++k) {
    double* __restrict x = r[k];
    double s[W];
    for (int l = 0; l < W; ++l) {
      const double ms = di[om + l] - lo[om + l] * z[oml + l] - up[om + l] * z[l];
      s[l] = (x[om + l] - lo[om + l] * x[oml + l] - up[om + l] * x[l]) / ms;
    }
    for (int c = 0; c < m; ++c) {
      const int o = c * W;
#pragma omp simd
      for (int l = 0; l < W; ++l) x[o + l] -= z[o + l] * s[l];
    }
    for (int l = 0; l < W; ++l) x[om + l] = s[l];
  }
}

}  // namespace wr
