// The finite-volume Euler solver in the rolling body frame.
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
// conical similarity in k.
#pragma once

#include <functional>
#include <vector>

#include "core/flow/block_tridiagonal.hpp"
#include "core/flow/freestream.hpp"
#include "core/grid/deformation.hpp"
#include "core/grid/grid.hpp"

namespace wr {

struct SolverOptions {
  bool steady = true;
  int max_iters = 3000;            // steady iterations
  double cfl = 20.0;               // local pseudo-time CFL
  double k2 = 0.5;                 // 2nd-difference dissipation (shock)
  double k4 = 0.02;                // 4th-difference dissipation (background)
  double implicit_dissipation = 1.0;  // multiplies lambda/2 in the implicit operator
  double martinelli_exponent = 0.5;   // spectral-radius scaling by direction
  int cfl_ramp = 50;               // steady: iterations to ramp the CFL from 1
  int subiterations = 6;           // pseudo-time iterations per physical step
  double residual_drop = 10.0;     // steady: stop after this many orders
  bool far_field_wall = false;     // verification: replace the wall by far field
  void validate() const;
};

/// Loads on the body (the wing from the apex to x = 1 in conical mode).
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

struct SteadyReport {
  int iterations = 0;
  double residual_first = 0.0, residual_last = 0.0;
  double drop() const;  // orders of magnitude
  std::vector<double> history;
};

class FlowSolver {
 public:
  FlowSolver(const Grid& grid, const FlowConditions& flow, const SolverOptions& options);

  const Grid& grid() const { return grid_; }
  const FlowConditions& flow() const { return flow_; }
  const SolverOptions& options() const { return options_; }

  void set_uniform(const State& q);
  /// Adds a small antisymmetric (in y) disturbance of the crossflow, relative size eps.
  void perturb_antisymmetric(double eps);

  State& q(int i, int j, int k) { return q_[idx(i, j, k)]; }
  const State& q(int i, int j, int k) const { return q_[idx(i, j, k)]; }

  /// Finite-volume residual  R = sum of outward face fluxes - V * source, per cell
  /// (so dQ/dt = -R / V).  Fills the ghost cells first.
  void residual(const RollState& s, std::vector<State>& R);

  /// One implicit pseudo-time iteration; returns the RMS density residual R/V.
  double steady_iteration(const RollState& s);
  /// Iterates to options.residual_drop orders or max_iters.  The callback gets
  /// (iteration, residual) and may be empty.
  SteadyReport solve_steady(const RollState& s, const std::function<void(int, double)>& progress = {});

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
  bool grid_moving() const { return moving_; }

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
    return {q_, qn_, qnm1_, have_history_, steps_, moving_, vol_now_prev_, vol_n_, vol_nm1_,
            sweep_prev_.i, sweep_prev_.j, sweep_prev_.k};
  }
  /// Throws std::invalid_argument when the sizes do not fit this grid.
  void restore(const Snapshot& s);
  void reset_time_history() { have_history_ = false; }
  long steps_taken() const { return steps_; }

  Loads loads(const RollState& s, const ReferenceValues& ref) const;
  std::vector<WallPoint> surface_cp() const;
  double pressure(int i, int j, int k) const { return gas::pressure(q(i, j, k), flow_.gamma); }

  /// Throws DivergenceError if any cell has NaN or non-positive density or pressure.
  void check_physical(long step, double residual) const;

 private:
  long idx(int i, int j, int k) const { return (i + 2) + NI_ * ((j + 2) + NJ_ * static_cast<long>(k)); }
  long cell(int i, int j, int k) const { return i + grid_.ni() * (j + static_cast<long>(grid_.nj()) * k); }
  void fill_ghosts(const RollState& s);
  State mirror(const State& q, const Vec3& S, double sg) const;
  State far_field_state(const State& qi, const Vec3& S, double sg, const State& qinf) const;
  double wall_pressure(int i, int k) const;
  void implicit_solve(const RollState& s, const std::vector<double>& a, std::vector<State>& rhs);
  void local_time_steps(const RollState& s, std::vector<double>& dtau);

  // Grid flux of a face: rigid rotation of the frame plus deformation.
  double gfi(const Vec3& w, int i, int j, int k) const {
    return w.dot(grid_.moment_i(i, j, k)) + (moving_ && !gi_.empty() ? gi_[cell(grid_.wrap(i), j, k)] : 0.0);
  }
  double gfj(const Vec3& w, int i, int j, int k) const {
    return w.dot(grid_.moment_j(i, j, k)) +
           (moving_ && !gj_.empty() ? gj_[grid_.wrap(i) + grid_.ni() * (j + (grid_.nj() + 1L) * k)] : 0.0);
  }
  double gfk(const Vec3& w, int i, int j, int k) const {
    return w.dot(grid_.moment_k(i, j, k)) +
           (moving_ && !gk_.empty() ? gk_[grid_.wrap(i) + grid_.ni() * (j + static_cast<long>(grid_.nj()) * k)] : 0.0);
  }

  Grid grid_;
  FlowConditions flow_;
  SolverOptions options_;
  int NI_, NJ_;
  std::vector<State> q_;  // padded: 2 ghost layers in i and j
  std::vector<double> p_, lam_i_, lam_j_;  // padded, per cell
  std::vector<State> qn_, qnm1_;           // time levels (interior cells)
  bool have_history_ = false;
  long steps_ = 0;
  double cfl_now_ = 1.0;
  std::vector<State> R_, dq_;
  std::vector<double> dtau_, diag_;
  bool moving_ = false;
  std::vector<double> vol_now_prev_, vol_n_, vol_nm1_;  // volumes of levels n (pending), n, n-1
  SweptVolumes sweep_now_, sweep_prev_;
  std::vector<Vec3> prev_points_;  // move_grid's level-n points (storage reused)
  std::vector<double> gi_, gj_, gk_;
  // Per-thread line buffers of the implicit sweeps, allocated once per thread count.
  struct LineBuffers {
    std::vector<Block> lo, di, up;
    std::vector<State> r;
    BlockLineScratch periodic;
  };
  std::vector<LineBuffers> line_buffers_;
};

}  // namespace wr
