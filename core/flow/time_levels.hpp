// The time levels of the implicit iteration.
//
// Steady: local pseudo-time steps, dtau = CFL V / (lambda_i + lambda_j + lambda_k)
// per cell (the CFL is ramped by the caller).
// Time-accurate: BDF2 (BDF1 on the first step) in dual time.  Each physical step
// keeps the levels n and n-1; every pseudo-time subiteration solves for
//   R(Q) + (c0 V^{n+1} Q - ... ) / dt = 0
// with a = V / dtau + c0 V / dt on the diagonal.  On a deforming grid the cell
// volumes of the three levels enter, and the faces' grid fluxes are built from
// their swept volumes so that c0 V^{n+1} + c1 V^n + c2 V^{n-1} = dt sum_f g_f
// exactly (the geometric conservation law of the BDF scheme).
#pragma once

#include <vector>

#include "core/flow/field.hpp"
#include "core/flow/residual.hpp"
#include "core/grid/swept_volumes.hpp"

namespace wr {

/// dtau per interior cell from the residual's spectral radii (its last evaluate()).
void local_time_steps(const Grid& grid, const FlowField& field, const Residual& residual,
                      double cfl, std::vector<double>& dtau);
/// The same for the cells of row (j, k) alone, for a loop over rows that needs them.
void local_time_steps_row(const Grid& grid, const FlowField& field, const Residual& residual,
                          double cfl, int j, int k, std::vector<double>& dtau);

class DualTime {
 public:
  /// Starts a physical step: shifts the levels (the first step starts BDF1) and,
  /// on a deforming grid, sets the volumes of the levels and the grid fluxes `gf`.
  void begin_step(const Grid& grid, const FlowField& field, double dt, GridFluxes& gf);
  /// The unsteady residual R + (c0 V Q + c1 V^n Q^n + c2 V^{n-1} Q^{n-1}) / dt
  /// into dq (negated), the local time steps at `cfl` into dtau (from the residual's
  /// spectral radii, row by row in the same loop) and the diagonal a into diag;
  /// returns the RMS density residual.
  double assemble(const Grid& grid, const FlowField& field, const Residual& residual,
                  const std::vector<State>& R, double cfl, std::vector<double>& dtau, double dt,
                  std::vector<double>& diag, std::vector<State>& dq,
                  std::vector<double>& row_sums) const;
  /// Ends the step: level n+1 is reached (its volumes become level n's).
  void end_step(const Grid& grid, GridFluxes& gf);

  /// A deforming grid from now on (volumes of the current grid for every level).
  void begin_grid_motion(const Grid& grid);
  bool moving() const { return moving_; }
  /// The faces' swept volumes of the coming step (filled by the grid's move).
  SweptVolumes& pending_sweep() { return sweep_now_; }

  bool have_history = false;
  std::vector<State> qn, qnm1;  // interior cells
  // Deforming grid: volumes of levels n (pending), n, n-1; the last step's sweeps.
  std::vector<double> vol_pending, vol_n, vol_nm1;
  SweptVolumes sweep_prev;
  void set_moving(bool m) { moving_ = m; }
  void clear_pending() { sweep_now_.clear(); }

 private:
  bool moving_ = false;
  bool bdf2_ = false;
  SweptVolumes sweep_now_;
};

}  // namespace wr
