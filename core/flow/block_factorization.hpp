// The block form of the factorisation (solver.factorization "block", Beam-Warming):
//
//   (aI + L_i) a^-1 (aI + L_j) a^-1 (aI + L_k) dQ = rhs
//
// solved in three sweeps: i, periodic block-tridiagonal lines (the last unknown
// eliminated); j, block-tridiagonal lines from the wall (its slip Jacobian on the
// diagonal) to the far field; k, the conical layer's pointwise block
// (Factorization).  The flux Jacobians are those of the central flux, with
// implicit dissipation `implicit_dissipation` x lambda/2 on each face.  Lines are
// solved kLanes at a time without pivoting (block_lanes.hpp); a bundle with a
// small pivot is solved again line by line with pivoting where needed.
#pragma once

#include <vector>

#include "core/flow/block_tridiagonal.hpp"
#include "core/flow/factorization.hpp"
#include "core/flow/line_vector.hpp"

namespace wr {

class BlockFactorization final : public Factorization {
 public:
  static constexpr int kLanes = 4;  // lines solved side by side (block_lanes.hpp)

  BlockFactorization(const SolverOptions& options, double gamma) : Factorization(options, gamma) {}

  void solve(const Grid& grid, const FlowField& field, const GridFluxes& gf, const Vec3& omega,
             const std::vector<double>& a, std::vector<State>& rhs, FlowField* add_to) override;

 private:
  // A bundle's cells in the lane layout: primitive state, the line's two faces,
  // a, the spectral radii on the faces, the faces' implicit dissipation.
  struct Prims {
    LineVector<double> rho, u, v, w, H, smx, smy, smz, sgm, spx, spy, spz, sgp, a, rm, rp, lf;
    void resize(int n) {
      for (auto* x :
           {&rho, &u, &v, &w, &H, &smx, &smy, &smz, &sgm, &spx, &spy, &spz, &sgp, &a, &rm, &rp})
        x->resize(static_cast<size_t>(n) * kLanes);
      lf.resize(static_cast<size_t>(n + 1) * kLanes);
    }
  };
  // Per-thread line buffers of the sweeps.
  struct LineBuffers {
    LineVector<Block> lo, di, up;
    LineVector<State> r;
    BlockLineScratch periodic;
    LineVector<double> llo, ldi, lup, lr, lz;  // kLanes lines in the lane layout
    Prims prims;
  };
  std::vector<LineBuffers> buffers_;
};

}  // namespace wr
