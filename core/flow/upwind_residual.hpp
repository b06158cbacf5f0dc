// The residual of the upwind scheme (solver.scheme "upwind"): Roe's approximate
// Riemann solver, with Harten's entropy fix, on the face states of a MUSCL
// reconstruction of the primitive variables (rho, u, v, w, p) along each index
// line, limited by solver.limiter ("van-albada", "minmod", or "none": first
// order).  On a moving face the Roe matrix is the fixed one shifted by the grid's
// normal speed.  A reconstruction that gives a non-positive density or pressure
// falls back to the cell values (first order at that face).  The common parts
// (wall, conical faces, frame source) are Residual's.
#pragma once

#include "core/flow/residual.hpp"

namespace wr {

class UpwindResidual : public Residual {
 public:
  UpwindResidual(const FlowField& layout, const SolverOptions& options, double gamma);
  void evaluate(const Grid& grid, const FlowField& field, const GridFluxes& gf, const Vec3& omega,
                std::vector<State>& R) override;

 private:
  std::vector<State> w_;  // primitive variables per padded cell
};

/// Roe's flux through a face (area vector S, grid flux sg) between the states qL, qR.
State roe_flux(const State& qL, const State& qR, const Vec3& S, double sg, double gamma);

/// The limited slope of one cell from its backward and forward differences.
double limited_slope(double back, double fwd, Limiter limiter);

}  // namespace wr
