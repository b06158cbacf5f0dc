// The block form of the factorisation (solver.factorization "block", Beam-Warming):
//
//   (aI + L_i) a^-1 (aI + L_j) a^-1 (aI + L_k) dQ = rhs
//
// solved in three sweeps: i, periodic block-tridiagonal lines (the last unknown
// eliminated); j, block-tridiagonal lines from the wall (its slip Jacobian on the
// diagonal) to the far field; k, the conical layer's pointwise block
// (Factorization).  The flux Jacobians are those of the central flux, with
// implicit dissipation `implicit_dissipation` x lambda/2 on each face.
#pragma once

#include <vector>

#include "core/flow/block_tridiagonal.hpp"
#include "core/flow/factorization.hpp"

namespace wr {

class BlockFactorization final : public Factorization {
 public:
  BlockFactorization(const SolverOptions& options, double gamma) : Factorization(options, gamma) {}

  void solve(const Grid& grid, const FlowField& field, const GridFluxes& gf, const Vec3& omega,
             const std::vector<double>& a, std::vector<State>& rhs) override;

 private:
  // Per-thread line buffers of the sweeps.
  struct LineBuffers {
    std::vector<Block> lo, di, up;
    std::vector<State> r;
    BlockLineScratch periodic;
  };
  std::vector<LineBuffers> buffers_;
};

}  // namespace wr
