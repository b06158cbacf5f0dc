// The residual of the central scheme (solver.scheme "central"): central fluxes
// plus Jameson-type 2nd/4th-difference dissipation with a pressure sensor, the
// spectral radii scaled by direction (Martinelli), the dissipated vector
// [rho, rho u, rho H] (total enthalpy stays uniform).  The common parts (wall,
// conical faces, frame source) are Residual's.
#pragma once

#include "core/flow/residual.hpp"

namespace wr {

class CentralResidual : public Residual {
 public:
  CentralResidual(const FlowField& layout, const SolverOptions& options, double gamma)
      : Residual(layout, options, gamma) {}
  void evaluate(const Grid& grid, const FlowField& field, const GridFluxes& gf, const Vec3& omega,
                std::vector<State>& R) override;

 private:
  std::vector<std::vector<double>> sensor_;  // per thread: the pressure sensor along a line
};

}  // namespace wr
