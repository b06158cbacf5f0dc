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

/// The three wave systems of a diagonal-form sweep on W lines, built on the fly and
/// eliminated in one pass: for the wave of speed U + s c|S| (s = 0 for w0, w1, w2,
/// s = +1 for w3, s = -1 for w4),
///
///   lo[c] = -(lam[c-1] + s cs[c-1]) / 2 - lm[c],   up[c] = (lam[c+1] + s cs[c+1]) / 2 - lm[c+1],
///   di[c] = a[c] + lm[c] + lm[c+1],
///
/// lam the lines' U, cs their c|S|, lm the face dissipations (n + 1 faces), a the diagonal.
/// The same matrices and arithmetic as building them and calling solve_tridiagonal (or
/// solve_periodic_tridiagonal: c - 1 and c + 1 wrap) three times, the same bits, without
/// storing lo, di and up.  lam and cs hold n + 1 positions (the last one read, not used,
/// by a plain line); lm n + 1; cp[3] and (periodic) z[3] are scratch of n * W.
template <bool Periodic, int W, class Real>
inline void solve_wave_lines(int n, const Real* __restrict lam, const Real* __restrict cs,
                             const Real* __restrict lm, const Real* __restrict a,
                             const std::array<Real*, 5>& r, const std::array<Real*, 3>& cp,
                             const std::array<Real*, 3>& z) {
  constexpr Real kS[3] = {Real(0), Real(1), Real(-1)};
  Real* __restrict w0 = r[0];
  Real* __restrict w1 = r[1];
  Real* __restrict w2 = r[2];
  Real* __restrict w3 = r[3];
  Real* __restrict w4 = r[4];
  Real* __restrict c0 = cp[0];
  Real* __restrict c1 = cp[1];
  Real* __restrict c2 = cp[2];
  Real* __restrict z0 = z[0];
  Real* __restrict z1 = z[1];
  Real* __restrict z2 = z[2];
  // Periodic: the interior system of rows 0 .. m-1, the last unknown eliminated.
  const int m = Periodic ? n - 1 : n;
  const int last = (n - 1) * W;
  // Row e's coefficients from the lines' data at element b (the neighbour below or above).
  auto lo_at = [&](int b, int e, int s) { return -Real(0.5) * (lam[b] + kS[s] * cs[b]) - lm[e]; };
  auto up_at = [&](int b, int e, int s) {
    return Real(0.5) * (lam[b] + kS[s] * cs[b]) - lm[e + W];
  };
  // Row 0.
#pragma omp simd
  for (int l = 0; l < W; ++l) {
    const Real d = a[l] + lm[l] + lm[l + W];
    const Real i0 = Real(1) / d;
    c0[l] = up_at(l + W, l, 0) * i0;
    c1[l] = up_at(l + W, l, 1) * i0;
    c2[l] = up_at(l + W, l, 2) * i0;
    w0[l] *= i0;
    w1[l] *= i0;
    w2[l] *= i0;
    w3[l] *= i0;
    w4[l] *= i0;
    if constexpr (Periodic) {
      z0[l] = lo_at(last + l, l, 0) * i0;
      z1[l] = lo_at(last + l, l, 1) * i0;
      z2[l] = lo_at(last + l, l, 2) * i0;
    }
  }
  // Rows 1 .. m-1.  A plain line's last row has no upper neighbour: its cp, formed from
  // the element past the line (lam and cs hold n + 1 positions), is never used.
  for (int c = 1; c < m; ++c) {
    const int o = c * W;
    const bool z_up = Periodic && c == m - 1;  // z's start: up[m-1] in row m-1, 0 elsewhere
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      const int e = o + l;
      const Real d = a[e] + lm[e] + lm[e + W];
      const Real l0 = lo_at(e - W, e, 0), l1 = lo_at(e - W, e, 1), l2 = lo_at(e - W, e, 2);
      const Real i0 = Real(1) / (d - l0 * c0[e - W]);
      const Real i1 = Real(1) / (d - l1 * c1[e - W]);
      const Real i2 = Real(1) / (d - l2 * c2[e - W]);
      const Real u0 = up_at(e + W, e, 0), u1 = up_at(e + W, e, 1), u2 = up_at(e + W, e, 2);
      c0[e] = u0 * i0;
      c1[e] = u1 * i1;
      c2[e] = u2 * i2;
      w0[e] = (w0[e] - l0 * w0[e - W]) * i0;
      w1[e] = (w1[e] - l0 * w1[e - W]) * i0;
      w2[e] = (w2[e] - l0 * w2[e - W]) * i0;
      w3[e] = (w3[e] - l1 * w3[e - W]) * i1;
      w4[e] = (w4[e] - l2 * w4[e - W]) * i2;
      if constexpr (Periodic) {
        z0[e] = ((z_up ? u0 : Real(0)) - l0 * z0[e - W]) * i0;
        z1[e] = ((z_up ? u1 : Real(0)) - l1 * z1[e - W]) * i1;
        z2[e] = ((z_up ? u2 : Real(0)) - l2 * z2[e - W]) * i2;
      }
    }
  }
  for (int c = m - 2; c >= 0; --c) {
    const int o = c * W;
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      const int e = o + l;
      w0[e] -= c0[e] * w0[e + W];
      w1[e] -= c0[e] * w1[e + W];
      w2[e] -= c0[e] * w2[e + W];
      w3[e] -= c1[e] * w3[e + W];
      w4[e] -= c2[e] * w4[e + W];
      if constexpr (Periodic) {
        z0[e] -= c0[e] * z0[e + W];
        z1[e] -= c1[e] * z1[e + W];
        z2[e] -= c2[e] * z2[e + W];
      }
    }
  }
  if constexpr (Periodic) {
    // The last unknown of each wave, then x = y - z s.
    const int om = m * W, oml = (m - 1) * W;
    Real s[5][W];
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      const int e = om + l;
      const Real d = a[e] + lm[e] + lm[e + W];
      const Real l0 = lo_at(e - W, e, 0), l1 = lo_at(e - W, e, 1), l2 = lo_at(e - W, e, 2);
      const Real u0 = up_at(l, e, 0), u1 = up_at(l, e, 1), u2 = up_at(l, e, 2);
      const Real m0 = d - l0 * z0[oml + l] - u0 * z0[l];
      const Real m1 = d - l1 * z1[oml + l] - u1 * z1[l];
      const Real m2 = d - l2 * z2[oml + l] - u2 * z2[l];
      s[0][l] = (w0[e] - l0 * w0[oml + l] - u0 * w0[l]) / m0;
      s[1][l] = (w1[e] - l0 * w1[oml + l] - u0 * w1[l]) / m0;
      s[2][l] = (w2[e] - l0 * w2[oml + l] - u0 * w2[l]) / m0;
      s[3][l] = (w3[e] - l1 * w3[oml + l] - u1 * w3[l]) / m1;
      s[4][l] = (w4[e] - l2 * w4[oml + l] - u2 * w4[l]) / m2;
    }
    for (int c = 0; c < m; ++c) {
      const int o = c * W;
#pragma omp simd
      for (int l = 0; l < W; ++l) {
        const int e = o + l;
        w0[e] -= z0[e] * s[0][l];
        w1[e] -= z0[e] * s[1][l];
        w2[e] -= z0[e] * s[2][l];
        w3[e] -= z1[e] * s[3][l];
        w4[e] -= z2[e] * s[4][l];
      }
    }
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      w0[om + l] = s[0][l];
      w1[om + l] = s[1][l];
      w2[om + l] = s[2][l];
      w3[om + l] = s[3][l];
      w4[om + l] = s[4][l];
    }
  }
}

}  // namespace wr
