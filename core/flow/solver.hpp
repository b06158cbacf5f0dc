// The finite-volume Euler solver in the rolling body frame: the driver of the
// method's parts, each a class of its own (siblings can replace them):
//   FlowField, GridFluxes (field.hpp)   the state with ghosts, the faces' grid fluxes
//   Residual (residual, central_residual, upwind_residual)  the flux schemes
//   Factorization (block or diagonal)   the approximately factored implicit sweeps
//   DualTime, local_time_steps          BDF2 dual time, steady local stepping
// and the boundary conditions (slip wall, characteristic far field, periodic
// seam, conical similarity), loads and checks here.
//
// Cell-centred finite volumes on a Grid; central fluxes with Jameson-type
// 2nd/4th-difference dissipation (pressure sensor, direction-scaled spectral
// radii); an implicit approximately factored operator solved in three sweeps
// (i: periodic block-tridiagonal lines, j: block-tridiagonal lines, k: the
// conical layer's pointwise block).  Steady mode marches in local pseudo-time;
// time-accurate mode is BDF2 (BDF1 on the first step) with pseudo-time
// subiterations.
//
// Frame: the conserved velocity is the inertial velocity in body axes; faces move
// with the frame (grid flux omega . m), and the momentum source is -rho omega x u.
// Boundaries: slip wall (j = 0), characteristic far field (j = nj), periodic seam,
// conical similarity in k.  3-D grids: the axis upstream of the apex and the wake's
// slit (j = 0, Grid::inner), characteristic inflow (k = 0) and exit (k = nk).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/flow/factorization.hpp"
#include "core/flow/field.hpp"
#include "core/flow/freestream.hpp"
#include "core/flow/residual.hpp"
#include "core/flow/solver_options.hpp"
#include "core/flow/time_levels.hpp"
#include "core/grid/deformation.hpp"
#include "core/grid/grid.hpp"

namespace wr {

/// Loads on the body (the wing from the apex to x = 1 in conical mode; in 3-D the
/// wall faces of every wall layer).
struct Loads {
  Vec3 force = Vec3::Zero();   // body axes, dimensionless (rho_inf a_inf^2 L^2)
  Vec3 moment = Vec3::Zero();  // about the origin (apex), body axes
  double CN = 0.0;             // normal force coefficient, +z
  double CY = 0.0;             // side force coefficient, +y
  double Cr = 0.0;             // rolling moment coefficient about +x
};

struct WallPoint {
  double y, z;  // conical coordinates y/x, z/x of the wall face centre
  double cp;
};

/// What the steady iteration did.  When an iterate turns non-physical (NaN,
/// negative density or pressure) or its residual jumps above 100 times the first,
/// the iteration goes back to the last good state (kept every 20 iterations) and
/// ramps the CFL again from 1, over twice as many iterations as before; from the
/// third such back-off on, the CFL it ramps to is also halved.  After six it gives
/// up (DivergenceError).
struct SteadyReport {
  int iterations = 0;
  double residual_first = 0.0, residual_last = 0.0;
  double drop() const;          // orders of magnitude
  std::vector<double> history;  // residual of every accepted iteration
  struct Backoff {
    int iteration;     // where the bad iterate came
    int restart_from;  // the iteration of the good state restored
    double cfl, ramp;  // the CFL and ramp length from then on
    std::string reason;
  };
  std::vector<Backoff> backoffs;
  double final_cfl = 0.0;
};

class FlowSolver {
 public:
  FlowSolver(const Grid& grid, const FlowConditions& flow, const SolverOptions& options);

  const Grid& grid() const { return grid_; }
  const FlowConditions& flow() const { return flow_; }
  const SolverOptions& options() const { return options_; }

  void set_uniform(const State& q);
  /// New free-stream conditions (a continuation in incidence or Mach) for the field
  /// as it is; gamma must not change (std::invalid_argument).
  void set_flow(const FlowConditions& flow);
  /// Replaces the field by its mirror-symmetric part (y -> -y, the y momentum
  /// flipped): the steady iteration with solver.impose_symmetry holds the flow on the
  /// symmetric branch, stable or not.
  void symmetrize();
  /// Adds a small antisymmetric (in y) disturbance of the crossflow, relative size eps.
  void perturb_antisymmetric(double eps);

  State& q(int i, int j, int k) { return field_.q(i, j, k); }
  const State& q(int i, int j, int k) const { return field_.q(i, j, k); }

  /// Finite-volume residual  R = sum of outward face fluxes - V * source, per cell
  /// (so dQ/dt = -R / V; the Residual of solver.scheme).  Fills the ghost cells first.
  void residual(const RollState& s, std::vector<State>& R);

  /// The implicit operator alone (for benchmarks): local pseudo-time steps from the
  /// spectral radii of the last residual(), then the factored solve of `rhs` in place.
  void factored_solve(const RollState& s, std::vector<State>& rhs);

  /// One implicit pseudo-time iteration; returns the RMS density residual R/V.
  double steady_iteration(const RollState& s);
  /// Iterates to options.residual_drop orders or max_iters.  The callback gets
  /// (iteration, residual) and may be empty.
  SteadyReport solve_steady(const RollState& s,
                            const std::function<void(int, double)>& progress = {});

  /// A harmonic-balance instance's pseudo-time iteration (core/flow/harmonic_balance.hpp)
  /// in two halves.  The first: the right-hand side -(R(Q) + V S) into increment(), S
  /// the spectral time derivative of the instances at this one (`source`, per interior
  /// cell in cell order), and V / dtau at the CFL `cfl` into diagonal(); returns the
  /// RMS density residual (R + V S) / V.  The caller then solves the instances' coupled
  /// spectral factor in increment() (and may set a common diagonal); the second half
  /// solves the factored flow operator with diagonal() and adds the increment.
  double harmonic_balance_residual(const RollState& s, const std::vector<State>& source,
                                   double cfl);
  void harmonic_balance_update(const RollState& s);
  std::vector<State>& increment() { return dq_; }
  std::vector<double>& diagonal() { return diag_; }
  /// The interior cells' states in cell order (the instances' spectral source).
  void interior_state(std::vector<State>& out) const;
  /// Sets the interior cells from `in` (cell order, as interior_state gives them).
  void set_interior_state(const std::vector<State>& in);
  /// The same as flat arrays of 5 doubles a cell (cell order): straight into and out of
  /// an outer solver's vector, with no copy between.
  void interior_state(double* out) const;
  void set_interior_state(const double* in);
  /// A harmonic-balance instance on a deforming grid (the flaps): the grid placed at
  /// `points`, its points moving with `velocity` (the spectral derivative of the
  /// instances' points).  The faces' grid fluxes are the rates of their swept volumes
  /// and the cells' dV/dt their sums, which enter the instance's time derivative as
  ///   d(V Q)/dt = V sum_m D_nm Q_m + Q dV/dt,
  /// so that a uniform flow stays uniform to round-off (the geometric conservation law)
  /// whatever the number of instances.  Throws std::runtime_error, leaving the grid as
  /// it was, when a cell would fold; std::invalid_argument on a size mismatch.
  void set_instance_motion(std::vector<Vec3> points, const std::vector<Vec3>& velocity);
  /// Each interior cell's dV/dt of set_instance_motion (cell order; empty: rigid).
  const std::vector<double>& instance_volume_rate() const { return dvdt_; }

  /// Advances one physical step of size dt to time level n+1 with the frame at s_new.
  /// Returns the final subiteration residual relative to the first.
  double unsteady_step(double dt, const RollState& s_new);
  /// The same, with the frame state chosen before each subiteration m (a coupled
  /// body reads the current loads from the solver and returns its new state).
  double unsteady_step(double dt, const std::function<RollState(int)>& frame);

  /// Deforming grids.  Call begin_grid_motion() once (before the first moved
  /// step); then, each step, move_grid() to the points of level n+1 before
  /// unsteady_step().  The solver owns its grid: it moves it, rebuilds its
  /// metrics and takes the faces' swept volumes from level n, so that the grid
  /// fluxes keep a uniform flow uniform (GCL).  Throws std::runtime_error,
  /// leaving the grid as it was, when a cell would fold.
  void begin_grid_motion();
  void move_grid(std::vector<Vec3> points);
  /// Places the grid at `points` with no motion (a restart of a deformed grid).
  void restore_grid(std::vector<Vec3> points) { grid_.move_points(std::move(points)); }
  bool grid_moving() const { return time_.moving(); }

  /// Everything the time march needs to continue bit for bit.
  struct Snapshot {
    std::vector<State> q, qn, qnm1;  // padded field; interior time levels
    bool have_history = false;
    long steps = 0;
    // Deforming grid: volumes of levels n and n-1 (and the pending one), and the
    // faces' last swept volumes (for the BDF2 grid fluxes).
    bool moving = false;
    std::vector<double> vol_pending, vol_n, vol_nm1, sweep_i, sweep_j, sweep_k;
  };
  Snapshot snapshot() const {
    return {field_.data(), time_.qn,           time_.qnm1,         time_.have_history,
            steps_,        time_.moving(),     time_.vol_pending,  time_.vol_n,
            time_.vol_nm1, time_.sweep_prev.i, time_.sweep_prev.j, time_.sweep_prev.k};
  }
  /// Throws std::invalid_argument when the sizes do not fit this grid.
  void restore(const Snapshot& s);
  void reset_time_history() { time_.have_history = false; }
  long steps_taken() const { return steps_; }

  Loads loads(const RollState& s, const ReferenceValues& ref) const;
  /// Surface Cp of the wall faces of axial layer k (conical: the layer), in the
  /// conical coordinates y/x, z/x of the face centres.
  std::vector<WallPoint> surface_cp(int k = 0) const;
  double pressure(int i, int j, int k) const { return gas::pressure(q(i, j, k), flow_.gamma); }

  /// Throws DivergenceError if any cell has NaN or non-positive density or pressure.
  void check_physical(long step, double residual) const;
  /// The first cell with NaN or non-positive density or pressure, as text ("" if none).
  std::string non_physical_cell() const;

 private:
  long idx(int i, int j, int k) const { return field_.idx(i, j, k); }
  long cell(int i, int j, int k) const { return field_.cell(i, j, k); }
  void fill_ghosts(const RollState& s);
  double assemble_pseudo_time(const RollState& s, const std::vector<State>* source);
  State mirror(const State& q, const Vec3& S, double sg) const;
  /// The characteristic far-field state of face S (grid flux sg) from the inner cell
  /// qi and the free stream qinf, whose entropy p / rho^gamma is sinf.
  State far_field_state(const State& qi, const Vec3& S, double sg, const State& qinf,
                        double sinf) const;
  double wall_pressure(int i, int k) const { return wr::wall_pressure(field_, i, k, flow_.gamma); }
  double gfj(const Vec3& w, int i, int j, int k) const { return gf_.j(grid_, w, i, j, k); }

  Grid grid_;
  FlowConditions flow_;
  SolverOptions options_;
  FlowField field_;
  GridFluxes gf_;
  std::unique_ptr<Residual> residual_;
  std::unique_ptr<Factorization> factorization_;
  DualTime time_;
  long steps_ = 0;
  double cfl_now_ = 1.0;
  std::vector<State> R_, dq_;  // per interior cell
  std::vector<double> dtau_, diag_;
  std::vector<double> dvdt_;       // a deforming harmonic-balance instance's dV/dt per cell
  std::vector<double> row_sums_;   // ordered_sum's partials
  std::vector<Vec3> prev_points_;  // move_grid's level-n points (storage reused)
};

}  // namespace wr
