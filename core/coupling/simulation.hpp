// A coupled simulation: the flow, the roll of the body, the flaps and the grid
// they deform, built from typed options and marched in time.
//
//   CoupledSimulation sim(options);            // or (options, checkpoint) to continue
//   sim.set_observers({...});                  // progress, snapshots, checkpoints
//   RunStatus s = sim.run_until(t_end, &stop); // steady start first, then the march
//   const RollHistory& h = sim.history();      // typed columns (core/io/history.hpp)
//   RunSummary r = sim.summary();              // loads, limit cycle, costs
//
// A steady study (solver.steady) is the steady start alone.  The start of a
// time-accurate run converges the flow with the body held at its initial angle
// (free roll releases it at t = 0).  The simulation does no I/O of its own:
// observers receive the moments at which a caller may write snapshots or
// checkpoints (`checkpoint()` gives the whole state).  Options are validated once,
// at construction (InputError naming the key); a diverging flow throws
// DivergenceError with the step.
#pragma once

#include <atomic>
#include <chrono>
#include <complex>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/coupling/checkpoint.hpp"
#include "core/coupling/march.hpp"
#include "core/dynamics/flow_mode.hpp"
#include "core/dynamics/forced_roll.hpp"
#include "core/dynamics/limit_cycle.hpp"
#include "core/flow/analysis.hpp"
#include "core/flow/harmonic_balance.hpp"
#include "core/flow/stability.hpp"
#include "core/flow/thread_governor.hpp"
#include "core/io/history.hpp"

namespace wr {

enum class MotionKind { fixed, roll_rate, forced_roll, free_roll };

/// Prescribed motions (fixed, roll-rate, forced-roll); free roll leaves it to the dynamics.
struct MotionOptions {
  MotionKind kind = MotionKind::fixed;
  double theta_deg = 0.0;              // fixed roll angle (and the offset of the others)
  double roll_rate = 0.0;              // rad per unit time (roll-rate)
  double amplitude_deg = 0.0;          // forced-roll: theta = theta_deg + A sin(frequency t)
  double frequency = 0.0;              // rad per unit time
  ForcedRollAnalysisOptions analysis;  // forced roll: the cycles the derivatives come from
  // The steady start holds the motion's state at t = 0 (a steady roll at the initial
  // rate), or, with steady_start_at_rest, the wing at rest at that angle: the rate
  // then starts impulsively with the march (the skipped cycles absorb it).  At rest
  // converges where a fast initial roll does not (large amplitudes).
  bool steady_start_at_rest = false;
  void validate() const;
  /// Prescribed roll state and acceleration at time t.
  RollState at(double t, double* acceleration = nullptr) const;
};

/// Free-to-roll dynamics (Eq. 16) and its coupling with the flow.
struct DynamicsOptions {
  RollDynamics roll;
  double theta0_deg = 0.0;
  double theta_dot0_deg = 0.0;  // degrees per unit time
  Coupling coupling = Coupling::paper;
  void validate() const;
};

struct TimeOptions {
  double dt = 0.0025;
  double t_end = 1.0;
  void validate(bool steady) const;
};

/// Leading-edge flaps (Eqs. 12-15).
struct FlapOptions {
  bool enabled = false;
  DeformationOptions deformation;  // hinge_fraction, mesh_reynolds, ND tolerance and iterations
  FlapLaw law;                     // amplitude (rad), frequency, t0, tau, decay
  bool feedback = false;  // flaps.law = "feedback": the flap follows the roll (gains below)
  FeedbackGains gains;
  FlapModel model = FlapModel::linear;
  double trigger_after = -1.0;  // >= 0: start at the first C_r sign change after this time
  bool mass_set = false;
  WingFlapProperties mass;  // settable; else the uniform plate
  void validate(double t_end) const;
};

/// A kick of the free-rolling body at time t (Fig. 5's check of stability).
struct DisturbanceOptions {
  double t = -1.0;  // < 0: none
  double theta_deg = 0.0;
  double theta_dot_deg = 0.0;
};

struct SimulationOptions {
  GeometryOptions geometry;
  FlowConditions flow;
  GridOptions grid;
  SolverOptions solver;
  MotionOptions motion;
  DynamicsOptions dynamics;
  TimeOptions time;
  ReferenceValues reference;
  double perturbation = 0.0;  // antisymmetric seed of the initial field
  double march_seed = 0.0;    // antisymmetric seed added to the converged steady flow at t = 0
  /// A continuation start: the steady flow converged at each of these incidences in
  /// turn (from the free stream at the first), each the start of the next, then at
  /// flow.alpha_deg (the perturbation, if any, added before that last one).
  std::vector<double> continuation_alpha_deg;
  DisturbanceOptions disturbance;
  FlapOptions flaps;
  FlowStabilityOptions stability;  // steady studies: the least-stable modes of the converged flow
  /// How a time-accurate run of a periodic motion is solved: marched in time (BDF2,
  /// dual time), or its periodic state directly by harmonic balance (forced roll).
  enum class TimeMethod { bdf2, harmonic_balance } time_method = TimeMethod::bdf2;
  HarmonicBalanceOptions harmonic_balance;
  /// Harmonic balance of a free wing: the limit cycle of this amplitude (the roll
  /// theta = A sin(w t)), its frequency w and the bearing damping lambda that sustains
  /// it found (the study's dynamics.damping is not used); see free_cycle_at_amplitude.
  double cycle_amplitude_deg = 0.0;
  /// 0: the cycle of the study's damping (dynamics.damping) instead, its amplitude and
  /// frequency found from cycle_amplitude_guess_deg; see free_cycle_at_damping.
  double cycle_amplitude_guess_deg = 10.0;
  double cycle_frequency_guess = 0.0;  // 0: sqrt(k / I), or 1.5 without a spring
  /// The free cycle's higher roll harmonics fed back into the flow's motion (each flow
  /// solve moves with those the last one's moment drives), so that the roll equation and
  /// the flow balance at every resolved harmonic; false (the default): the flow moves
  /// with the first harmonic alone and the higher ones follow from its moment (first
  /// order: they change the cycle by less than the truncation in K and cost flow solves,
  /// docs/validation.md section 32).
  bool cycle_harmonics_in_flow = false;
  /// Throws InputError naming the key and the value.
  void validate() const;
  /// The flap mass properties in use (the given ones or the uniform plate).
  WingFlapProperties flap_mass() const;
};

/// When observers hear of snapshots and checkpoints (times land on the nearest step).
struct Schedule {
  std::vector<double> checkpoints;  // times
  std::vector<double> snapshots;    // times
  long checkpoint_every_steps = 0;  // > 0: a periodic checkpoint every so many steps
  double checkpoint_every_s = 0.0;  // > 0: ... or after so many seconds of wall time
};

enum class CheckpointReason { scheduled, periodic, interrupted, final };

struct SimulationObservers {
  /// Steady start: (iteration from 1, the iteration limit, residual).
  std::function<void(int, int, double)> steady_iteration;
  /// Harmonic balance: (flow solve from 1, iteration from 1, the fraction of the
  /// residual drop sought reached so far (0-1), residual).
  std::function<void(int, int, double, double)> harmonic_balance_iteration;
  /// After each physical step: (step, last step of the run, state).
  std::function<void(long, long, const MarchState&)> step;
  /// At a snapshot time, with the simulation at that step.
  std::function<void(const class CoupledSimulation&, double t)> snapshot;
  /// At a checkpoint moment; `checkpoint()` gives the state to write.
  std::function<void(const class CoupledSimulation&, CheckpointReason, double t)> checkpoint;
  /// Stability analysis: after each linearised march (count so far, expected count).
  std::function<void(int, int)> stability_operation;
  /// A warning line (also kept in the summary).
  std::function<void(const std::string&)> warning;
};

enum class RunStatus { finished, interrupted };

/// What a run measured (summary.json in the CLI).  Optional parts apply to some
/// runs only.
struct RunSummary {
  long cells = 0;
  // Grid quality: the smallest cell volume, over the largest, and the worst skew
  // (largest |cos| between a cell's index directions).
  double grid_smallest_volume = 0.0, grid_volume_ratio = 0.0, grid_worst_skew = 0.0;
  long steps = 0;  // steady iterations, or physical steps of this run
  double wall_s = 0.0;
  double cell_steps_per_s = 0.0;                       // cells x steps x subiterations / wall
  std::optional<double> residual_drop;                 // steady start (orders)
  std::vector<SteadyReport::Backoff> steady_backoffs;  // what the steady iteration did to recover
  double steady_final_cfl = 0.0;
  std::optional<int> iterations;
  std::optional<bool> steady_start_symmetric;
  std::optional<double> steady_start_Cr;  // free roll
  std::optional<double> march_wall_s, march_cpu_s;
  std::optional<LimitCycle> limit_cycle;  // time-accurate runs (theta in degrees)
  std::optional<double> theta_final_deg;
  std::optional<ForcedRollDerivatives> forced_roll;  // forced-roll runs
  /// The held wing with its flaps' sine theta21 = A sin(k (t - t0)): the moment's first
  /// harmonics against theta21 (Cr_theta, Cr_thetadot read per rad of theta21 and of its
  /// rate), as forced roll has them against theta.
  std::optional<ForcedRollDerivatives> flap_derivatives;
  // Harmonic-balance runs: the periodic solve's residual drop (orders), iterations, instances.
  std::optional<double> harmonic_balance_drop;
  std::optional<int> harmonic_balance_iterations, harmonic_balance_instances;
  std::optional<FreeCycle> harmonic_balance_cycle;  // a free wing's cycle at a given amplitude
  std::optional<FlowMode> flow_mode;
  std::optional<FlowStability> stability;  // steady runs with stability.modes > 0  // a fixed wing
                                           // in time: C_r's relaxation after t_end / 4
  // Flaps.
  std::optional<double> flap_effort, flap_t0, flap_max_deg, nd_residual_max, grid_min_volume_ratio;
  // Loads at the end.
  double CN = 0.0, Cr = 0.0, CY = 0.0;
  double wall_cp_asymmetry = 0.0;
  double flow_asymmetry = 0.0;                   // analysis::field_asymmetry at the end
  std::optional<analysis::VortexPair> vortices;  // conical: the primary vortices' cores at the end
  // Circular cone at zero incidence: measured and Taylor-Maccoll.
  std::optional<double> cone_surface_cp, shock_angle_deg, tm_surface_cp, tm_shock_angle_deg;
  /// The far field: max |p - p_inf| / q over the outermost cells (a shock that meets
  /// the boundary gives 0.1 or more) and whether a shock reaches it.
  double outer_pressure_deviation = 0.0;
  bool shock_at_far_field = false;
  std::vector<std::string> warnings;  // one line each
  ThreadStats threads;                // the team the run used (core/flow/thread_governor.hpp)
};

class CoupledSimulation {
 public:
  /// A fresh run.  Validates the options; builds the grid, the solver and the flaps.
  explicit CoupledSimulation(const SimulationOptions& options);
  /// A run continued from a checkpoint (read and checked against this run's grid:
  /// CheckpointError).  The checkpoint's history rows become this run's first rows.
  CoupledSimulation(const SimulationOptions& options, const std::filesystem::path& checkpoint);
  /// The same from a checkpoint in memory (checked against this run's grid).
  CoupledSimulation(const SimulationOptions& options, const Checkpoint& checkpoint);
  ~CoupledSimulation();
  CoupledSimulation(const CoupledSimulation&) = delete;
  CoupledSimulation& operator=(const CoupledSimulation&) = delete;

  void set_observers(SimulationObservers o) { observers_ = std::move(o); }
  void set_schedule(Schedule s) { schedule_ = std::move(s); }

  /// The steady start (a fresh run; nothing for a continued one).  Idempotent.
  const SteadyReport& start();
  /// One physical step of dt (start() first if needed).
  void advance();
  /// Steps until t (time.t_end at most) or until `stop` is set (then the observers
  /// hear of an `interrupted` checkpoint and the run returns `interrupted`).
  RunStatus run_until(double t, const std::atomic<bool>* stop = nullptr);
  RunStatus run(const std::atomic<bool>* stop = nullptr) {
    return run_until(options_.time.t_end, stop);
  }

  const SimulationOptions& options() const { return options_; }
  const FlowSolver& solver() const { return *solver_; }
  const Grid& grid() const { return solver_->grid(); }
  RollState frame() const;
  double time() const;
  long step() const;
  bool continued() const { return continued_; }
  const RollHistory& history() const { return history_; }
  /// Steady runs: the convergence history (residual, C_N, C_r per iteration).
  const SteadyReport& steady_report() const { return steady_; }
  /// The continuation's stages before the last (incidence, what the iteration did).
  const std::vector<std::pair<double, SteadyReport>>& continuation() const { return continuation_; }
  const std::vector<double>& steady_cn() const { return steady_cn_; }
  const std::vector<double>& steady_cr() const { return steady_cr_; }
  /// The whole state now (restart bit for bit).
  Checkpoint checkpoint() const;
  RunSummary summary() const;
  /// Harmonic-balance runs: the instances (after run()), else nullptr.
  const HarmonicBalance* harmonic_balance() const { return hb_.get(); }
  const std::optional<HarmonicBalanceReport>& harmonic_balance_report() const { return hb_report_; }

 private:
  RunStatus run_harmonic_balance(const std::atomic<bool>* stop);
  void build();
  void restore(const Checkpoint& c);
  void record_row();

  SimulationOptions options_;
  Grid base_;  // the undeformed grid (checkpoint signature, grid quality, the flaps' reference)
  std::uint64_t base_signature_ = 0;
  std::unique_ptr<FlowSolver> solver_;
  std::unique_ptr<FlapDeformer> deformer_;
  std::unique_ptr<CoupledMarch> march_;
  WingFlapProperties flap_mass_;
  SimulationObservers observers_;
  Schedule schedule_;
  RollHistory history_;
  SteadyReport steady_;
  std::vector<std::pair<double, SteadyReport>> continuation_;
  std::vector<double> steady_cn_, steady_cr_;
  bool started_ = false, continued_ = false;
  std::optional<bool> start_symmetric_;
  std::optional<double> start_cr_;
  std::optional<FlowStability> stability_;
  std::vector<std::string> warnings_;
  long first_step_ = 0;
  // Costs and flap measures of this run.
  std::chrono::steady_clock::time_point t_built_;
  double march_wall_s_ = 0.0, march_cpu_s_ = 0.0;
  bool marched_ = false;
  double flap_effort_ = 0.0, flap_max_ = 0.0, nd_worst_ = 0.0;
  DeformationReport last_nd_;
  std::chrono::steady_clock::time_point last_periodic_;
  std::unique_ptr<ThreadGovernor> governor_;  // the team of each step (mutable: summary() reads it)
  std::unique_ptr<HarmonicBalance> hb_;
  std::optional<HarmonicBalanceReport> hb_report_;
  std::optional<ForcedRollDerivatives> hb_derivatives_, hb_flap_derivatives_;
  std::optional<FreeCycle> hb_cycle_;
  /// A free wing's feedback flaps on the cycle found: theta21's harmonics F_n, theta21 =
  /// sum Im(F_n e^{i n w t}) (FeedbackGains::periodic_response).
  std::optional<std::vector<std::complex<double>>> hb_flap_series_;
};

}  // namespace wr
