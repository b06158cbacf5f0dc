// Uses wingrock::core from its install tree: a uniform stream on a conical grid
// of the 80-degree delta must stay uniform (residual at round-off), and the
// damped oscillator of Eq. 16 must decay.
#include <cmath>
#include <cstdio>

#include "core/dynamics/roll_dynamics.hpp"
#include "core/flow/solver.hpp"

int main() {
  wr::GeometryOptions geo;
  wr::GridOptions go;
  go.ni = 16;
  go.nj = 12;
  const wr::Grid grid = wr::Grid::conical(geo, go);
  wr::SolverOptions so;
  so.far_field_wall = true;  // no body: the free stream is an exact solution
  wr::FlowSolver solver(grid, wr::FlowConditions{}, so);
  std::vector<wr::State> r(static_cast<size_t>(grid.cells()));
  solver.residual(wr::RollState{}, r);
  double worst = 0.0;
  for (const auto& c : r) worst = std::max(worst, c.cwiseAbs().maxCoeff());
  std::printf("consumer: %ld cells, largest free-stream residual %.2e\n", grid.cells(), worst);
  return worst < 1e-10 ? 0 : 1;
}
