// The implicit operator in approximately factored form (solver.factorization
// "block": Beam-Warming block tridiagonal):
//
//   (aI + L_i) a^-1 (aI + L_j) a^-1 (aI + L_k) dQ = rhs
//
// solved in three sweeps: i, periodic block-tridiagonal lines (cyclic reduction
// by Sherman-Morrison); j, block-tridiagonal lines from the wall (its slip
// Jacobian on the diagonal) to the far field; k, the conical layer's single cell,
// a pointwise block with the frame-source Jacobian.  The flux Jacobians are those
// of the central flux, with implicit dissipation `implicit_dissipation` x lambda/2
// on each face.  `a` is V / dtau (+ the BDF term) per cell.  A second
// factorisation (the diagonal form) is a sibling class with the same solve().
#pragma once

#include <vector>

#include "core/flow/block_tridiagonal.hpp"
#include "core/flow/field.hpp"
#include "core/flow/solver_options.hpp"

namespace wr {

class BlockFactorization {
 public:
  BlockFactorization(const SolverOptions& options, double gamma) : options_(options), gamma_(gamma) {}

  /// Overwrites `rhs` (interior cells) with dQ.  Allocates only when the thread
  /// count or the line length grows.
  void solve(const Grid& grid, const FlowField& field, const GridFluxes& gf, const Vec3& omega,
             const std::vector<double>& a, std::vector<State>& rhs);

 private:
  SolverOptions options_;
  double gamma_;
  // Per-thread line buffers of the sweeps.
  struct LineBuffers {
    std::vector<Block> lo, di, up;
    std::vector<State> r;
    BlockLineScratch periodic;
  };
  std::vector<LineBuffers> buffers_;
};

}  // namespace wr
