// The diagonal form of the factorisation (solver.factorization "diagonal",
// Pulliam and Chaussee 1981).  In each sweep the flux Jacobian of a cell is
// replaced by its characteristic decomposition T diag(lambda) T^-1 in the
// cell's mean face normal of that direction (characteristics.hpp), with T taken
// constant along the line:
//
//   aI + L_i  ~  T_i (aI + Lambda_i) T_i^-1,
//
// so a sweep is: w = T^-1 rhs per cell; a scalar tridiagonal line solve for each
// wave (the three waves of speed U share one matrix; U + c|S| and U - c|S| one
// each); rhs = a T w.  The implicit dissipation is the block form's:
// `implicit_dissipation` x lambda/2 on each face, lambda the mean of the two
// cells' spectral radii; the wall cell takes its own spectral radius in place of
// the slip Jacobian.  The central difference's own diagonal term (the flux
// Jacobian of the cell's S_+ - S_-) is left out, as in the finite-difference
// form: kept, projected on the line's normal, it stalled the steady iteration.
//
// The conical layer (one cell in k) is a pointwise step diagonalised in the
// normal of its k faces' difference, fused with the j sweep; the frame source's
// Jacobian (a rotation of the momentum, not diagonal in any wave basis) is left
// explicit there.
//
// Lines are solved kLanes at a time (adjacent lines side by side in memory,
// structure of arrays), so that the transforms and the recurrences vectorise
// across lines; a short last bundle repeats its last line in the idle lanes.  The
// three wave systems are built on the fly and solved in one pass; the geometry is
// read in place (the i lines' from a copy in their bundles' layout); a sweep hands
// a T w on as a primitive increment, so that a cell's transforms between sweeps skip
// the conservative form.  The bundles' traffic bounds the cost: few arrays per bundle.
//
// Real is the sweeps' arithmetic (solver.sweep_precision): double, or float (the
// bundles, the directions' cell means and the waves' recurrences; the state, the
// residual and the increment's sum into the field stay double).  The operator only
// preconditions, so a converged steady state or dual-time step is the residual's in
// either; what single precision changes is how far 3 subiterations get.
#pragma once

#include <vector>

#include "core/flow/factorization.hpp"
#include "core/flow/line_vector.hpp"

namespace wr {

template <class Real>
class DiagonalFactorization final : public Factorization {
 public:
  static constexpr int kLanes = 8;

  DiagonalFactorization(const SolverOptions& options, double gamma)
      : Factorization(options, gamma) {}

  void solve(const Grid& grid, const FlowField& field, const GridFluxes& gf, const Vec3& omega,
             const std::vector<double>& a, std::vector<State>& rhs, FlowField* add_to) override;

 private:
  // Per-thread buffers of a bundle of lines: element (p, lane) at p * kLanes + lane
  // (on cache lines of their own: line_vector.hpp).
  struct Bundle {
    using Lanes = LineVector<Real>;
    Lanes rho, u, v, w, c, nx, ny, nz;  // the transforms' frame per cell
    Lanes lam, cs, a;                   // U, c |S| (n + 1), a
    Lanes w0, w1, w2, w3, w4;           // characteristic increments
    Lanes lm;                           // face dissipation below p (n + 1)
    // The three wave systems' scratch (before them: a generic gather's S, |S|, 1 / |S|
    // and grid flux).
    Lanes cp0, cp1, cp2, z0, z1, z2;
    Lanes ir, ic;                     // 1 / rho and 1 / c (from to_waves)
    Lanes kx, ky, kz, ksg, kar, kia;  // conical layer: dS_k, its grid flux, |dS_k|
    void resize(int n);
  };
  /// W lanes' direction data: S, |S|, 1 / |S| and grid flux.
  struct Geometry {
    const Real *sx, *sy, *sz, *area, *ia, *sg;
  };
  /// Transforms the gathered rhs (in w0..w4) of position p to waves: a conservative
  /// increment, or with `Primitive` the last sweep's primitive one.
  template <bool Primitive>
  void to_waves(Bundle& b, int p, const Geometry& gm) const;
  /// The faces' implicit dissipation lm (n + 1 faces) from the positions' spectral
  /// radii, which to_waves leaves in lm one position up.
  static void face_dissipation(Bundle& b, int n, bool periodic, Real eimp);
  /// What solve_bundle leaves in rhs: a T w as a primitive increment (for the next
  /// sweep), the conical layer's step on a T w (conservative), or T w (the 3-D k sweep).
  enum { kPrimitiveOut = 0, kConicalStep = 1, kLastOut = 2 };
  /// Solves the three wave systems of a gathered bundle and writes rhs as `mode` says
  /// for the lanes below `lanes`: lane l's position p is cell lc[l] + p step.
  /// With `run` the lanes are consecutive cells (the conical layer's data read in place).
  /// Given `add_to` (the last sweep), the result is added to its cell lp[l] + p pstep
  /// (padded) instead.
  void solve_bundle(Bundle& b, int n, bool periodic, int lanes, int mode, const long* lc, long step,
                    bool run, std::vector<State>& rhs, FlowField* add_to = nullptr,
                    const long* lp = nullptr, long pstep = 0) const;

  /// A direction's cell-mean face vectors S, |S| and 1 / |S| per interior cell (for
  /// the conical layer: the k faces' difference dS_k), the grid fluxes of its faces'
  /// rotation (omega . face moment) and of the cells (per solve).  The i direction
  /// keeps S, |S| and 1 / |S| in ib_ alone (di_ has its faces and cells' grid fluxes).
  struct Direction {
    std::vector<Real> sx, sy, sz, area, ia;  // per cell
    std::vector<double> mx, my, mz, g;       // per face: moment, grid flux
    std::vector<Real> sg;                    // per cell
  };
  void cache_geometry(const Grid& grid);

  std::vector<Bundle> bundles_;
  Direction di_, dj_, dk_;  // i, j, k (3-D: the mean k face; conical: dS_k)
  Direction ib_;            // the i lines' S, |S|, 1 / |S| and grid flux, in their bundles' layout
  long geometry_revision_ = -1;
};

}  // namespace wr
