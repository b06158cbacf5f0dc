// Block-tridiagonal line solves for the approximately factored implicit operator.
//
//   lower[c] x[c-1] + diag[c] x[c] + upper[c] x[c+1] = rhs[c],   c = 0 .. n-1
//
// Plain form: lower[0] and upper[n-1] are ignored.  Periodic form: x[-1] = x[n-1]
// and x[n] = x[0] (the wrap-around direction of an O-grid).  Both overwrite rhs
// with the solution and use diag/upper as scratch.  Preconditions: n >= 3, and
// the diagonal blocks are non-singular after elimination (diagonal dominance of
// the implicit operator guarantees it).
#pragma once

#include <cmath>
#include <vector>

#include "core/flow/line_vector.hpp"
#include "core/types.hpp"

namespace wr {

/// In-place LU of a 5 x 5 block without pivoting.  The implicit operator's
/// diagonal blocks (a I + Jacobian terms + lambda/2 dissipation) are strongly
/// diagonally dominant in practice; Eigen's generic PartialPivLU takes its
/// dynamic-size paths at 5 x 5 and dominated the sweep time.  When a pivot is
/// small against its row, the caller falls back to partial pivoting.
struct BlockFactor {
  Block lu;
  Eigen::PartialPivLU<Block> pivoted;
  bool use_pivoted = false;

  void factor(const Block& a) {
    lu = a;
    use_pivoted = false;
    for (int k = 0; k < 5; ++k) {
      const double piv = lu(k, k);
      if (!(std::abs(piv) > 1e-10 * lu.row(k).cwiseAbs().maxCoeff())) {
        pivoted.compute(a);
        use_pivoted = true;
        return;
      }
      const double inv = 1.0 / piv;
      for (int r = k + 1; r < 5; ++r) {
        const double l = lu(r, k) * inv;
        lu(r, k) = l;
        for (int c = k + 1; c < 5; ++c) lu(r, c) -= l * lu(k, c);
      }
    }
  }
  template <int C>
  void solve(Eigen::Matrix<double, 5, C>& x) const {
    if (use_pivoted) {
      x = pivoted.solve(x);
      return;
    }
    for (int col = 0; col < C; ++col) {
      for (int r = 1; r < 5; ++r) {
        double v = x(r, col);
        for (int c = 0; c < r; ++c) v -= lu(r, c) * x(c, col);
        x(r, col) = v;
      }
      for (int r = 4; r >= 0; --r) {
        double v = x(r, col);
        for (int c = r + 1; c < 5; ++c) v -= lu(r, c) * x(c, col);
        x(r, col) = v / lu(r, r);
      }
    }
  }
};

// Per-thread scratch: on lines of its own (line_vector.hpp), not sharing one with
// another thread's buffers.
struct BlockLineScratch {
  LineVector<Block> z_upper, z_lower;  // periodic correction columns
  LineVector<Block> work;
  void reserve(int n) {
    z_upper.resize(n);
    z_lower.resize(n);
    work.resize(n);
  }
};

/// Block Thomas algorithm, non-periodic.
inline void solve_block_tridiagonal(int n, const Block* lower, Block* diag, Block* upper, State* rhs) {
  for (int c = 0; c < n; ++c) {
    if (c > 0) {
      diag[c].noalias() -= lower[c] * upper[c - 1];
      rhs[c].noalias() -= lower[c] * rhs[c - 1];
    }
    BlockFactor lu;
    lu.factor(diag[c]);
    if (c + 1 < n) lu.solve(upper[c]);
    lu.solve(rhs[c]);
  }
  for (int c = n - 2; c >= 0; --c) rhs[c].noalias() -= upper[c] * rhs[c + 1];
}

/// Periodic block-tridiagonal solve: eliminate the last unknown s = x[n-1],
/// x = y - Z s with T y = r and T Z = E for the interior (n-1)-block system,
/// then a 5 x 5 solve for s.
inline void solve_periodic_block_tridiagonal(int n, const Block* lower, Block* diag, Block* upper,
                                             State* rhs, BlockLineScratch& scratch) {
  const int m = n - 1;
  LineVector<Block>& Z = scratch.z_upper;  // Z[c]: 5 x 5 block column for s
  for (int c = 0; c < m; ++c) Z[c].setZero();
  Z[0] = lower[0];
  Z[m - 1] += upper[m - 1];
  // Forward elimination on the interior system with two right-hand sides.
  for (int c = 0; c < m; ++c) {
    if (c > 0) {
      diag[c].noalias() -= lower[c] * upper[c - 1];
      rhs[c].noalias() -= lower[c] * rhs[c - 1];
      Z[c].noalias() -= lower[c] * Z[c - 1];
    }
    BlockFactor lu;
    lu.factor(diag[c]);
    if (c + 1 < m) lu.solve(upper[c]);
    lu.solve(rhs[c]);
    lu.solve(Z[c]);
  }
  for (int c = m - 2; c >= 0; --c) {
    rhs[c].noalias() -= upper[c] * rhs[c + 1];
    Z[c].noalias() -= upper[c] * Z[c + 1];
  }
  // Last row: lower[m] x[m-1] + diag[m] s + upper[m] x[0] = rhs[m].
  const Block Ms = diag[m] - lower[m] * Z[m - 1] - upper[m] * Z[0];
  const State rs = rhs[m] - lower[m] * rhs[m - 1] - upper[m] * rhs[0];
  const State s = Ms.partialPivLu().solve(rs);
  for (int c = 0; c < m; ++c) rhs[c].noalias() -= Z[c] * s;
  rhs[m] = s;
}

}  // namespace wr
