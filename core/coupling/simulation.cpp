#include "core/coupling/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "core/flow/analysis.hpp"
#include "core/theory/theory.hpp"

namespace wr {

// ---------------------------------------------------------------------------
// Options.

void MotionOptions::validate() const {
  if (kind == MotionKind::forced_roll) {
    if (!(std::abs(amplitude_deg) <= 90.0))
      throw InputError("motion.amplitude_deg",
                       "must lie in [-90, 90], got " + std::to_string(amplitude_deg));
    if (!(frequency > 0.0 && frequency < 100.0))
      throw InputError("motion.frequency",
                       "must lie in (0, 100), got " + std::to_string(frequency));
  }
  if (!(std::abs(roll_rate) < 10.0))
    throw InputError("motion.roll_rate_deg",
                     "must lie in (-573, 573) degrees per unit time (10 rad), got " +
                         std::to_string(rad2deg(roll_rate)));
  if (!(std::abs(theta_deg) <= 180.0))
    throw InputError("motion.theta_deg",
                     "must lie in [-180, 180], got " + std::to_string(theta_deg));
  if (analysis.skip_cycles < 0 || analysis.skip_cycles > 10000)
    throw InputError("motion.skip_cycles",
                     "must lie in [0, 10000], got " + std::to_string(analysis.skip_cycles));
  if (analysis.use_cycles < 0 || analysis.use_cycles > 10000)
    throw InputError("motion.fit_cycles",
                     "must lie in [0, 10000] (0: all), got " + std::to_string(analysis.use_cycles));
}

RollState MotionOptions::at(double t, double* acc) const {
  RollState s;
  double a = 0.0;
  switch (kind) {
    case MotionKind::fixed:
      s.theta = deg2rad(theta_deg);
      break;
    case MotionKind::roll_rate:
      s.theta = deg2rad(theta_deg) + roll_rate * t;
      s.rate = roll_rate;
      break;
    case MotionKind::forced_roll: {
      const double A = deg2rad(amplitude_deg), w = frequency;
      s.theta = deg2rad(theta_deg) + A * std::sin(w * t);
      s.rate = A * w * std::cos(w * t);
      a = -A * w * w * std::sin(w * t);
      break;
    }
    case MotionKind::free_roll:  // the dynamics decide
      break;
  }
  if (acc) *acc = a;
  return s;
}

void DynamicsOptions::validate() const {
  roll.validate();
  if (!(std::abs(theta0_deg) <= 90.0))
    throw InputError("dynamics.theta0_deg",
                     "must lie in [-90, 90], got " + std::to_string(theta0_deg));
  if (!(std::abs(theta_dot0_deg) <= 1000.0))
    throw InputError("dynamics.theta_dot0_deg",
                     "must lie in [-1000, 1000], got " + std::to_string(theta_dot0_deg));
}

void TimeOptions::validate(bool steady) const {
  if (steady) return;
  if (!(dt > 0.0 && dt < 1.0))
    throw InputError("time.dt", "must lie in (0, 1), got " + std::to_string(dt));
  if (!(t_end > 0.0 && t_end < 1e5))
    throw InputError("time.t_end", "must lie in (0, 1e5), got " + std::to_string(t_end));
  if (t_end < dt) throw InputError("time.t_end", "is shorter than one step dt");
}

void FlapOptions::validate(double t_end) const {
  if (!enabled) return;
  deformation.validate();
  if (!(std::abs(law.amplitude) <= deg2rad(30.0)))
    throw InputError("flaps.amplitude_deg",
                     "must lie in [-30, 30], got " + std::to_string(rad2deg(law.amplitude)));
  if (!(law.frequency >= 0.0 && law.frequency < 200.0))
    throw InputError("flaps.frequency",
                     "must lie in [0, 200), got " + std::to_string(law.frequency));
  if (!(law.t0 >= 0.0)) throw InputError("flaps.t0", "must be >= 0, got " + std::to_string(law.t0));
  if (trigger_after >= t_end)
    throw InputError("flaps.trigger_after", "lies past time.t_end = " + std::to_string(t_end));
  if (trigger_after < 0.0 && law.t0 >= t_end)
    throw InputError("flaps.t0", "t0 = " + std::to_string(law.t0) +
                                     " lies past time.t_end = " + std::to_string(t_end));
  if (law.decay == FlapDecay::exponential && !(law.tau > 0.0))
    throw InputError("flaps.tau",
                     "must be positive for the exponential law, got " + std::to_string(law.tau));
  if (!(law.rate >= 0.0 && law.rate < 1e3))
    throw InputError("flaps.decay_rate", "must lie in [0, 1000), got " + std::to_string(law.rate));
  if (mass_set) mass.validate();
  if (feedback) {
    gains.validate();
    if (trigger_after >= 0.0)
      throw InputError(
          "flaps.trigger_after",
          "the C_r trigger starts the open-loop laws; the feedback law starts at flaps.t0");
  }
}

void SimulationOptions::validate() const {
  geometry.validate();
  flow.validate();
  grid.validate();
  solver.validate();
  motion.validate();
  if (motion.kind == MotionKind::free_roll) {
    dynamics.validate();
    if (solver.steady)
      throw InputError("solver.steady", "must be false for motion.kind = \"free-roll\"");
  }
  time.validate(solver.steady);
  stability.validate();
  for (double a : continuation_alpha_deg)
    if (!(a > -60.0 && a < 60.0))
      throw InputError("solver.continuation_alpha_deg",
                       "incidence " + std::to_string(a) + " lies outside (-60, 60)");
  if (continuation_alpha_deg.size() > 50)
    throw InputError("solver.continuation_alpha_deg",
                     "at most 50 stages, got " + std::to_string(continuation_alpha_deg.size()));
  if (solver.impose_symmetry && perturbation != 0.0)
    throw InputError("solver.impose_symmetry",
                     "cannot hold a flow seeded by solver.perturbation symmetric");
  if (time_method == TimeMethod::harmonic_balance) {
    harmonic_balance.validate();
    if (solver.steady)
      throw InputError("solver.time_method",
                       "harmonic balance solves a periodic motion: it needs solver.steady = false");
    if (motion.kind == MotionKind::free_roll) {
      // A free wing with flaps: the closed loop's cycle, the flaps following the roll.
      if (flaps.enabled && !flaps.feedback)
        throw InputError("flaps.law",
                         "harmonic balance of a free wing takes the feedback law only (an "
                         "open-loop law has a frequency of its own, so the response is not "
                         "periodic in the cycle's)");
      if (flaps.enabled && flaps.model != FlapModel::linear)
        throw InputError("flaps.model",
                         "harmonic balance of a free wing with flaps takes the linear Eq. 15 "
                         "(model = \"linear\")");
      if (flaps.enabled && cycle_harmonics_in_flow)
        throw InputError("dynamics.cycle_harmonics_in_flow",
                         "the flaps follow the roll's first harmonic: the roll's higher "
                         "harmonics stay out of the flow with flaps");
      if (!(cycle_amplitude_deg >= 0.0 && cycle_amplitude_deg < 90.0))
        throw InputError("dynamics.cycle_amplitude_deg",
                         "harmonic balance of a free wing: the cycle's amplitude in (0, 90) "
                         "degrees, or 0 for the cycle "
                         "of the study's dynamics.damping");
      if (!(cycle_amplitude_guess_deg > 0.0 && cycle_amplitude_guess_deg < 90.0))
        throw InputError("dynamics.cycle_amplitude_guess_deg", "must lie in (0, 90) degrees");
      if (!(cycle_frequency_guess >= 0.0 && cycle_frequency_guess < 1000.0))
        throw InputError("dynamics.cycle_frequency_guess", "must lie in [0, 1000)");
    } else if (flaps.enabled) {
      // The flaps' sine is the periodic motion, on the held wing.
      if (motion.kind != MotionKind::fixed)
        throw InputError(
            "motion.kind",
            "harmonic balance with flaps: the wing held (\"fixed\"), the flaps' sine the motion");
      if (flaps.feedback)
        throw InputError(
            "flaps.law",
            "harmonic balance needs a prescribed periodic flap motion, not the feedback law");
      if (flaps.law.decay != FlapDecay::none)
        throw InputError("flaps.law",
                         "harmonic balance needs a periodic flap motion: law = \"sine\" (a "
                         "decaying law is not periodic)");
      if (!(flaps.law.frequency > 0.0))
        throw InputError("flaps.frequency", "harmonic balance needs a flap frequency > 0");
      if (flaps.trigger_after >= 0.0)
        throw InputError(
            "flaps.trigger_after",
            "harmonic balance has no start to trigger: the flaps move throughout the period");
    } else if (motion.kind != MotionKind::forced_roll) {
      throw InputError("solver.time_method",
                       "harmonic balance needs a periodic motion: motion.kind = \"forced-roll\", "
                       "or \"free-roll\" "
                       "with dynamics.cycle_amplitude_deg");
    } else if (!(motion.frequency > 0.0)) {
      throw InputError("motion.frequency", "harmonic balance needs a frequency > 0");
    } else if (solver.impose_symmetry && motion.theta_deg != 0.0) {
      throw InputError(
          "solver.impose_symmetry",
          "a half-wave symmetric periodic flow needs the roll about zero (motion.theta_deg = 0)");
    }
  }
  if (stability.modes > 0 && !solver.steady)
    throw InputError("stability.modes", "analyses a steady flow: it needs solver.steady = true");
  if (!(reference.area > 0.0))
    throw InputError("reference.area", "must be positive, got " + std::to_string(reference.area));
  if (!(reference.length > 0.0))
    throw InputError("reference.length",
                     "must be positive, got " + std::to_string(reference.length));
  const double t_end = solver.steady ? 0.0 : time.t_end;
  if (disturbance.t >= 0.0) {
    if (motion.kind != MotionKind::free_roll)
      throw InputError("disturbance.t", "a disturbance needs motion.kind = \"free-roll\"");
    if (disturbance.t > t_end) throw InputError("disturbance.t", "lies past time.t_end");
  }
  if (flaps.enabled) {
    if (grid.mode == GridMode::three_d)
      throw InputError(
          "flaps.enabled",
          "flaps are not supported in 3-D (case.mode = \"3d\"); they move conical grids only");
    if (solver.steady)
      throw InputError("flaps.enabled", "flaps need a time-accurate study (solver.steady = false)");
    if (motion.kind != MotionKind::free_roll && motion.kind != MotionKind::fixed)
      throw InputError("flaps.enabled", "flaps go with motion.kind = \"free-roll\" or \"fixed\"");
    if (geometry.body != Body::delta)
      throw InputError("flaps.enabled", "flaps need geometry.body = \"delta\"");
    if (flaps.feedback && motion.kind != MotionKind::free_roll)
      throw InputError("flaps.law",
                       "the feedback law measures the roll: it needs motion.kind = \"free-roll\"");
    flaps.validate(time.t_end);
    if (flaps.mass_set && motion.kind == MotionKind::free_roll) {
      // Eq. 15 with the flaps still must be Eq. 16: its composite inertia is the wing's.
      const double composite = flaps.mass.composite_inertia();
      if (!(std::abs(composite - dynamics.roll.inertia) <= 1e-6 * dynamics.roll.inertia))
        throw InputError("flaps.ixx1",
                         "the flaps' mass gives Eq. 15 a composite inertia of " +
                             std::to_string(composite) +
                             ", not dynamics.inertia = " + std::to_string(dynamics.roll.inertia) +
                             " (ixx1 + 2 ixx2 - m2 l2^2 / 2 - m2 l1 l2 must equal it)");
    }
  }
  if (!(std::abs(perturbation) < 0.1))
    throw InputError("solver.perturbation",
                     "must lie in (-0.1, 0.1), got " + std::to_string(perturbation));
  if (!(std::abs(march_seed) < 0.1))
    throw InputError("solver.march_seed",
                     "must lie in (-0.1, 0.1), got " + std::to_string(march_seed));
  if (march_seed != 0.0 && solver.steady)
    throw InputError("solver.march_seed", "seeds a time-accurate run: needs solver.steady = false");
}

WingFlapProperties SimulationOptions::flap_mass() const {
  return flaps.mass_set
             ? flaps.mass
             : WingFlapProperties::uniform_plate(dynamics.roll.inertia, geometry.semi_span(),
                                                 flaps.deformation.hinge_fraction);
}

// ---------------------------------------------------------------------------
// The simulation.

namespace {

// The flow's pressure at the section's grid points (the average of the cells
// around each point; wrap-around in i), in the deformer's layout i + ni j.
std::vector<double> point_pressure(const FlowSolver& solver) {
  const int ni = solver.grid().ni(), nj = solver.grid().nj();
  std::vector<double> p(static_cast<size_t>(ni) * static_cast<size_t>(nj + 1), 0.0);
  for (int j = 0; j <= nj; ++j)
    for (int i = 0; i < ni; ++i) {
      double sum = 0.0;
      int n = 0;
      for (int jc : {j - 1, j})
        for (int ic : {i - 1, i}) {
          if (jc < 0 || jc >= nj) continue;
          sum += solver.pressure((ic + ni) % ni, jc, 0);
          ++n;
        }
      p[static_cast<size_t>(i) + static_cast<size_t>(ni) * static_cast<size_t>(j)] = sum / n;
    }
  return p;
}

long step_of(double t, double dt) {
  return std::lround(t / dt);
}

// The flaps join the march after its start (a fresh run's first row is that of
// the wing alone: with the flaps at rest Eq. 15 is Eq. 16).
void attach_flaps(CoupledMarch& march, const SimulationOptions& o, const WingFlapProperties& mass,
                  FlowSolver& solver, FlapDeformer& deformer, DeformationReport& last) {
  march.set_flaps(o.flaps.law, mass, o.flaps.model,
                  [&o, &solver, &deformer, &last](double, const FlapMotion& f) {
                    if (o.flaps.deformation.pressure_coefficient > 0.0)
                      deformer.set_pressure(point_pressure(solver));
                    last = deformer.advance(f.angle, o.time.dt);
                    solver.move_grid(deformer.points());
                  });
  if (o.flaps.feedback) march.set_flap_feedback(FlapFeedback(o.flaps.gains, o.time.dt));
  if (o.flaps.trigger_after >= 0.0) march.set_flap_trigger(o.flaps.trigger_after);
}

}  // namespace

CoupledSimulation::CoupledSimulation(const SimulationOptions& options)
    : options_(options), base_(Grid::make(options.geometry, options.grid)) {
  build();
}

CoupledSimulation::CoupledSimulation(const SimulationOptions& options,
                                     const std::filesystem::path& checkpoint)
    : options_(options), base_(Grid::make(options.geometry, options.grid)) {
  if (options.solver.steady)
    throw InputError("--restart", "needs a time-accurate study (solver.steady = false)");
  build();
  restore(read_checkpoint(checkpoint, base_));
}

CoupledSimulation::CoupledSimulation(const SimulationOptions& options, const Checkpoint& checkpoint)
    : options_(options), base_(Grid::make(options.geometry, options.grid)) {
  if (options.solver.steady)
    throw InputError("--restart", "needs a time-accurate study (solver.steady = false)");
  build();
  if (checkpoint.ni != base_.ni() || checkpoint.nj != base_.nj() || checkpoint.nk != base_.nk() ||
      checkpoint.grid_signature != base_signature_)
    throw CheckpointError("the checkpoint was written on a different grid");
  restore(checkpoint);
}

void CoupledSimulation::restore(const Checkpoint& c) {
  if (c.flaps && !options_.flaps.enabled)
    throw InputError("--restart",
                     "the checkpoint has moving flaps; the study has none (flaps.enabled)");
  solver_->restore(c.flow);
  march_->restore(c.march);
  history_ = c.history;
  if (options_.flaps.enabled) {
    history_.enable_flaps();
    solver_->begin_grid_motion();
    attach_flaps(*march_, options_, flap_mass_, *solver_, *deformer_, last_nd_);
    if (c.flaps) {
      // Continue a controlled run: the deformed grid, the deformation, the law's start.
      solver_->restore_grid(c.points);
      deformer_->restore(c.deformation);
      march_->restore(c.march);
    }
  }
  continued_ = true;
  started_ = true;
  first_step_ = march_->state().step;
}

CoupledSimulation::~CoupledSimulation() = default;

void CoupledSimulation::build() {
  options_.validate();
  t_built_ = std::chrono::steady_clock::now();
  governor_ = std::make_unique<ThreadGovernor>();
  last_periodic_ = t_built_;
  base_signature_ = grid_signature(base_);
  solver_ = std::make_unique<FlowSolver>(base_, options_.flow, options_.solver);
  const SimulationOptions& o = options_;
  if (o.flaps.enabled) {
    flap_mass_ = o.flap_mass();
    // Before any step: the largest deflection must not fold the grid (the flap
    // swung out over a quarter period).
    FlapDeformer probe(base_, o.geometry.semi_span(), o.flow.mach, o.flaps.deformation);
    const int ramp = 200;
    const double probe_angle =
        o.flaps.feedback ? std::min(o.flaps.gains.max_angle, deg2rad(30.0)) : o.flaps.law.amplitude;
    for (int n = 1; n <= ramp; ++n)
      probe.advance(probe_angle * std::sin(0.5 * kPi * n / ramp), o.time.dt);
    Grid trial = base_;
    try {
      trial.move_points(probe.points());
    } catch (const std::runtime_error& e) {
      throw InputError(o.flaps.feedback ? "flaps.max_angle_deg" : "flaps.amplitude_deg",
                       "a deflection of " + std::to_string(rad2deg(probe_angle)) +
                           " degrees folds the grid (" + e.what() + ")");
    }
    deformer_ = std::make_unique<FlapDeformer>(base_, o.geometry.semi_span(), o.flow.mach,
                                               o.flaps.deformation);
    history_.enable_flaps();
  }
  if (o.solver.steady) return;
  march_ = std::make_unique<CoupledMarch>(*solver_, o.reference, o.time.dt);
  if (o.motion.kind == MotionKind::free_roll)
    march_->set_free_roll(o.dynamics.roll, o.dynamics.coupling);
  else
    march_->set_prescribed([m = o.motion](double t) {
      double acc = 0.0;
      const RollState s = m.at(t, &acc);
      return RollMotion{s.theta, s.rate, acc};
    });
}

const SteadyReport& CoupledSimulation::start() {
  if (started_) return steady_;
  started_ = true;
  const SimulationOptions& o = options_;
  const bool free_roll = o.motion.kind == MotionKind::free_roll;
  const RollMotion body0{deg2rad(o.dynamics.theta0_deg), deg2rad(o.dynamics.theta_dot0_deg), 0.0};
  // The steady start holds the wing still at its initial angle (released at t = 0).
  RollState s0 = free_roll ? RollState{body0.theta, 0.0} : o.motion.at(0.0);
  if (o.motion.steady_start_at_rest) s0.rate = 0.0;
  // A half-wave symmetric periodic flow starts from the symmetric steady flow: the level
  // wing at rest (held symmetric, the one steady problem that is).
  if (o.time_method == SimulationOptions::TimeMethod::harmonic_balance && o.solver.impose_symmetry)
    s0 = RollState{};
  if (o.continuation_alpha_deg.empty()) {
    solver_->set_uniform(o.flow.state(s0.theta));
  } else {
    // The continuation: each stage converged from the last (the first from its free stream).
    FlowConditions f = o.flow;
    f.alpha_deg = o.continuation_alpha_deg.front();
    solver_->set_flow(f);
    solver_->set_uniform(f.state(s0.theta));
    for (double a : o.continuation_alpha_deg) {
      f.alpha_deg = a;
      solver_->set_flow(f);
      governor_->begin();
      SteadyReport rep = solver_->solve_steady(s0, [&](int it, double r) {
        governor_->end();
        governor_->begin();
        if (observers_.steady_iteration) observers_.steady_iteration(it + 1, o.solver.max_iters, r);
      });
      governor_->end();
      continuation_.emplace_back(a, std::move(rep));
    }
    solver_->set_flow(o.flow);
  }
  if (o.perturbation != 0.0) solver_->perturb_antisymmetric(o.perturbation);
  governor_->begin();
  steady_ = solver_->solve_steady(s0, [&](int it, double r) {
    governor_->end();
    governor_->begin();
    if (observers_.steady_iteration) observers_.steady_iteration(it + 1, o.solver.max_iters, r);
    if (o.solver.steady) {
      const Loads L = solver_->loads(s0, o.reference);
      steady_cn_.push_back(L.CN);
      steady_cr_.push_back(L.Cr);
    }
  });
  governor_->end();
  if (!steady_.backoffs.empty()) {
    std::ostringstream os;
    os << "the steady iteration backed off " << steady_.backoffs.size()
       << " time(s) (first at iteration " << steady_.backoffs.front().iteration << ": "
       << steady_.backoffs.front().reason << "); it ramped to CFL " << steady_.final_cfl << " over "
       << steady_.backoffs.back().ramp << " iterations and went on";
    warnings_.push_back(
        os.str());  // reported with the summary (a failing run ends on its error alone)
  }
  const double asym0 = analysis::wall_asymmetry(*solver_);
  start_symmetric_ = asym0 < 1e-6;
  if (free_roll && !o.solver.steady) {
    const Loads L0 = solver_->loads(s0, o.reference);
    start_cr_ = L0.Cr;
    if (asym0 < 1e-6 && body0.theta == 0.0 && body0.rate == 0.0) {
      char line[300];
      std::snprintf(line, sizeof line,
                    "the steady flow at theta = 0 is symmetric (C_r = %.2e) and the wing starts at "
                    "rest: nothing "
                    "will set it rolling; set dynamics.theta0_deg or theta_dot0_deg",
                    L0.Cr);
      warnings_.emplace_back(line);
      if (observers_.warning) observers_.warning(line);
    }
  }
  if (o.solver.steady) {
    if (o.stability.modes > 0) {
      // The least-stable modes of the converged flow (each operation a linearised march).
      const int expected =
          o.stability.krylov_size() + 2 * o.stability.modes;  // and the pairs' residuals
      governor_->begin();
      stability_ = flow_stability(*solver_, s0, o.stability, [&](int n) {
        governor_->end();
        governor_->begin();
        if (observers_.stability_operation) observers_.stability_operation(n, expected);
      });
      governor_->end();
      if (!stability_->converged) {
        std::ostringstream os;
        os << "the stability analysis did not converge in " << stability_->restarts << " restarts ("
           << stability_->operations
           << " linearised marches): the modes given are the last Ritz estimates";
        warnings_.push_back(os.str());
      }
    }
    return steady_;
  }
  // The flow's own mode: a disturbance of the converged flow, released at t = 0.
  if (o.march_seed != 0.0) solver_->perturb_antisymmetric(o.march_seed);
  march_->start(body0);
  record_row();
  if (o.flaps.enabled) {
    solver_->begin_grid_motion();
    attach_flaps(*march_, o, flap_mass_, *solver_, *deformer_, last_nd_);
  }
  first_step_ = march_->state().step;
  return steady_;
}

void CoupledSimulation::record_row() {
  const MarchState& m = march_->state();
  history_.append({m.t, m.body.theta, m.body.rate, m.body.acceleration, m.cr, m.cn, m.last_drop,
                   m.flap.angle, m.flap.rate, m.flap.acceleration});
}

void CoupledSimulation::advance() {
  start();
  if (!march_) throw std::logic_error("advance: a steady study has no time march");
  const SimulationOptions& o = options_;
  const long m = march_->state().step + 1;
  if (o.disturbance.t >= 0.0 && m - 1 == step_of(o.disturbance.t, o.time.dt))
    march_->disturb(deg2rad(o.disturbance.theta_deg), deg2rad(o.disturbance.theta_dot_deg));
  governor_->begin();
  march_->advance();
  governor_->end();
  record_row();
  const MarchState& ms = march_->state();
  if (o.flaps.enabled) {
    flap_effort_ += ms.flap.angle * ms.flap.angle * o.time.dt;
    flap_max_ = std::max(flap_max_, std::abs(ms.flap.angle));
    nd_worst_ = std::max(nd_worst_, last_nd_.residual_last);
  }
}

namespace {

// A periodic moment's first harmonics against the motion A sin(w (t - t0)) from the
// instances' values `cr` (exact Fourier coefficients), as the march's harmonic fit gives
// them: Cr_theta = c1 / A, Cr_thetadot = c2 / (A w), energy pi A c2.
ForcedRollDerivatives instance_derivatives(const HarmonicBalance& hb, const std::vector<double>& cr,
                                           double A, double w, double t0, bool ok) {
  const int n = hb.instances();
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;
  for (int m = 0; m < n; ++m) {
    const double ph = w * (hb.time(m) - t0), c = cr[static_cast<size_t>(m)];
    c0 += c / n;
    c1 += 2.0 * c * std::sin(ph) / n;
    c2 += 2.0 * c * std::cos(ph) / n;
  }
  ForcedRollDerivatives d;
  d.ok = ok;
  d.cycles_used = 1;
  d.t_end = 2.0 * kPi / w;
  d.Cr_mean = c0;
  d.Cr_theta = A != 0.0 ? c1 / A : 0.0;
  d.Cr_thetadot = A != 0.0 ? c2 / (A * w) : 0.0;
  d.energy_per_cycle = kPi * A * c2;
  d.cycle_change = 0.0;  // a periodic solution: every cycle is the same
  d.cycle_thetadot = {d.Cr_thetadot};
  return d;
}

}  // namespace

RunStatus CoupledSimulation::run_harmonic_balance(const std::atomic<bool>* stop) {
  const SimulationOptions& o = options_;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  const bool free = o.motion.kind == MotionKind::free_roll;
  bool interrupted = false;
  int total_iterations = 0, solves = 0, breakdowns = 0;
  std::vector<double> cr, cn;
  MotionOptions motion = o.motion;
  // Flaps: each instance's grid is the march's own for the periodic deflection
  // theta21(t) of period T: the ND equations marched at about the study's dt (a whole
  // number of steps between instances, at most 8) from the undeformed grid through
  // three periods, the last one sampled at the instances (the deformation lags the wall
  // by its diffusion; its transient has gone where the displacement is not negligible:
  // docs/validation.md section 32).  The held wing's flaps follow their sine
  // A sin(k (t - t0)) over the whole period (no start); a free wing's follow the
  // feedback law's periodic response to the cycle's roll (Im(G(w) A e^{i w t}) unless
  // the angle limit clips the command).
  std::function<std::vector<Vec3>(double)> flap_points;
  std::vector<std::vector<Vec3>> instance_points;
  auto deform_instances = [&](const std::function<double(double)>& deflection, double T) {
    // The instances: 2K + 1, or held half-wave symmetric 2K + 2 (the second half's grids
    // then the first half's mirror images, set by HarmonicBalance).
    const int N = 2 * o.harmonic_balance.harmonics + (o.solver.impose_symmetry ? 2 : 1);
    // The ND steps between instances: the study's dt, but at most 8 (the deformation
    // follows the wall nearly at once: 8 steps move the flaps' derivatives by 0.03 % and
    // a free cycle by 2e-5 against the study's dt, docs/validation.md section 32, and
    // the march through three periods was most of a flow solve's cost).
    const int per = std::clamp(static_cast<int>(std::ceil(T / N / o.time.dt)), 1, 8);
    const double h = T / (N * per);
    FlapDeformer deformer(base_, o.geometry.semi_span(), o.flow.mach, o.flaps.deformation);
    const int periods = 3;
    instance_points.assign(static_cast<size_t>(N), {});
    for (long s = 1; s <= static_cast<long>(periods) * N * per; ++s) {
      const double t = static_cast<double>(s) * h;
      deformer.advance(deflection(t), h);
      const long in_last = s - static_cast<long>(periods - 1) * N * per;  // the last period's step
      if (in_last >= 0 && in_last % per == 0 && in_last / per < N)
        instance_points[static_cast<size_t>(in_last / per)] = deformer.points();
      if (s == static_cast<long>(periods) * N * per)
        instance_points[0] = deformer.points();  // t = 3T is t = 0
    }
    flap_points = [&instance_points, T, N](double t) {
      const long m = std::lround(t / T * N);
      return instance_points[static_cast<size_t>(((m % N) + N) % N)];
    };
  };
  if (o.flaps.enabled && !free) {
    const FlapLaw& law = o.flaps.law;
    deform_instances(
        [&law](double t) { return law.amplitude * std::sin(law.frequency * (t - law.t0)); },
        2.0 * kPi / law.frequency);
  }
  // A free wing's feedback flaps: the law's periodic response to the roll's first
  // harmonic (its angle limit clipping the command, its rate limit the flap:
  // FeedbackGains::periodic_response),
  // F_n, and the flaps' inertial reaction in Eq. 15, -A_c theta21'' = A_c w^2 theta21 at
  // the first harmonic, which adds A_c w^2 Re G to the balance's Cr_theta and A_c w Im G
  // to its Cr_thetadot, G = F_1 / A (the describing function of the clipped law).
  const bool feedback = free && o.flaps.enabled;
  const double coupling = feedback ? o.flap_mass().coupling() : 0.0;
  constexpr int kFlapHarmonics = 127;
  std::complex<double> flap_G(0.0, 0.0);
  std::vector<std::complex<double>> flap_F;
  double cold_first = 0.0, cold_goal = 0.0, cold_A = 0.0;
  // A flow solve whose instance grids fold (a std::runtime_error of the grid) ends the run
  // as a bad input naming `key`; interruptions, divergence and input errors pass.
  auto folds_as_input_error = [](const std::function<void()>& solve, const char* key,
                                 const std::string& what) {
    try {
      solve();
    } catch (const Interrupted&) {
      throw;
    } catch (const DivergenceError&) {
      throw;
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw InputError(key, what + " folds the grid (" + e.what() + ")");
    }
  };
  // The periodic flow of the roll theta = A sin(w t) (the forced motion, or the free
  // wing's cycle being sought): its instances, loads and first harmonics.
  auto periodic = [&](double A, double w) {
    motion.kind = MotionKind::forced_roll;
    motion.amplitude_deg = rad2deg(A);
    motion.frequency = w;
    if (free) motion.theta_deg = 0.0;
    // A free cycle's later flow solves start from the last periodic flow (the same phases
    // at a nearby amplitude and frequency), to the residual the first one reached.
    std::unique_ptr<HarmonicBalance> previous = std::move(hb_);
    const bool warm = previous && o.harmonic_balance.warm_start && cold_goal > 0.0;
    HarmonicBalanceOptions ho = o.harmonic_balance;
    if (warm) {
      // The cold solve's residual, scaled by the amplitude below the cold one's: the
      // moment's first harmonic is A times the derivatives, so their scatter from an
      // unconverged flow grows as 1 / A (near onset the cycle's amplitude is then lost in
      // it; docs/validation.md section 32, "Near onset").
      ho.residual_target =
          cold_goal * (free && cold_A > 0.0 && A > 0.0 ? std::min(1.0, A / cold_A) : 1.0);
      ho.cfl_ramp = std::min(ho.cfl_ramp, 10);
    }
    // A free cycle's roll carries its higher harmonics into the flow: those the last
    // flow's moment drives at this (A, w) (add_roll_harmonics), so that at convergence the
    // instances move as the cycle reported and the roll equation holds at every resolved
    // harmonic with the flow's response to them (dynamics.cycle_harmonics_in_flow).
    std::function<RollState(double)> roll = [&motion](double t) { return motion.at(t); };
    if (free && o.cycle_harmonics_in_flow && !cr.empty()) {
      FreeCycle shape;
      shape.amplitude = A;
      shape.frequency = w;
      const double lambda = o.cycle_amplitude_deg > 0.0 && hb_derivatives_
                                ? hb_derivatives_->Cr_thetadot
                                : o.dynamics.roll.damping;
      add_roll_harmonics(shape, cr, o.dynamics.roll.inertia, lambda, o.dynamics.roll.stiffness,
                         start_symmetric_.value_or(false));
      roll = [shape](double t) { return cycle_roll(shape, t); };
    }
    if (feedback) {
      // The law's response with its limits (FeedbackGains::periodic_response).
      flap_F = o.flaps.gains.periodic_response(A, w, kFlapHarmonics);
      flap_G = flap_F[1] / A;
      const std::vector<std::complex<double>>& F = flap_F;
      deform_instances([&F, w](double t) { return periodic_flap(F, w, t).angle; }, 2.0 * kPi / w);
    }
    hb_ = std::make_unique<HarmonicBalance>(solver_->grid(), o.flow, o.solver, *solver_, roll, w,
                                            ho, flap_points);
    if (warm) hb_->start_from(*previous);
    previous.reset();
    governor_->begin();
    ++solves;
    double r0 = 0.0;
    hb_report_ = hb_->solve(
        [&](int it, double r) {
          if (it == 0) r0 = r;
          if (!observers_.harmonic_balance_iteration) return;
          const double reached =
              r0 > 0.0 && r > 0.0 ? std::log10(r0 / r) / o.harmonic_balance.residual_drop : 0.0;
          observers_.harmonic_balance_iteration(solves, it + 1, std::clamp(reached, 0.0, 1.0), r);
        },
        stop, &interrupted);
    governor_->end();
    if (warm) {
      hb_report_->residual_first = cold_first;  // the drop from the cold start
    } else {
      cold_first = hb_report_->residual_first;
      cold_A = A;
      cold_goal = hb_report_->residual_first * std::pow(10.0, -o.harmonic_balance.residual_drop);
    }
    total_iterations += hb_report_->iterations;
    breakdowns += hb_report_->anderson_breakdowns;
    const int n = hb_->instances();
    cr.assign(static_cast<size_t>(n), 0.0);
    cn.assign(static_cast<size_t>(n), 0.0);
    for (int m = 0; m < n; ++m) {
      const Loads L = hb_->solver(m).loads(hb_->frame(m), o.reference);
      cr[static_cast<size_t>(m)] = L.Cr;
      cn[static_cast<size_t>(m)] = L.CN;
    }
    const ForcedRollDerivatives d = instance_derivatives(*hb_, cr, A, w, 0.0, !interrupted);
    hb_derivatives_ = d;
    if (interrupted) throw Interrupted("harmonic balance interrupted");
    if (feedback)
      return std::make_pair(d.Cr_theta + coupling * w * w * flap_G.real(),
                            d.Cr_thetadot + coupling * w * flap_G.imag());
    return std::make_pair(d.Cr_theta, d.Cr_thetadot);
  };
  try {
    if (free) {
      const double I = o.dynamics.roll.inertia, k = o.dynamics.roll.stiffness;
      const double w0 = o.cycle_frequency_guess > 0.0 ? o.cycle_frequency_guess
                        : k > 0.0                     ? std::sqrt(k / I)
                                                      : 1.5;
      auto cycle = [&] {
        hb_cycle_ =
            o.cycle_amplitude_deg > 0.0
                ? free_cycle_at_amplitude(periodic, I, k, deg2rad(o.cycle_amplitude_deg), w0)
                : free_cycle_at_damping(periodic, I, k, o.dynamics.roll.damping,
                                        deg2rad(o.cycle_amplitude_guess_deg), w0);
      };
      if (feedback)
        folds_as_input_error(cycle, "flaps.max_angle_deg", "an iterate's flap deflection");
      else
        cycle();
      if (feedback) {
        // The law's response on the cycle found (the last flow solve's).
        flap_F = o.flaps.gains.periodic_response(hb_cycle_->amplitude, hb_cycle_->frequency,
                                                 kFlapHarmonics);
        flap_G = flap_F[1] / hb_cycle_->amplitude;
        hb_flap_series_ = flap_F;
      }
    } else if (o.flaps.enabled) {
      folds_as_input_error([&] { periodic(0.0, o.flaps.law.frequency); }, "flaps.amplitude_deg",
                           "a deflection of " + std::to_string(rad2deg(o.flaps.law.amplitude)) +
                               " degrees");
      // The flaps' derivatives from the instances' moment against theta21.
      hb_flap_derivatives_ = instance_derivatives(
          *hb_, cr, o.flaps.law.amplitude, o.flaps.law.frequency, o.flaps.law.t0, !interrupted);
      hb_derivatives_.reset();
    } else {
      periodic(deg2rad(o.motion.amplitude_deg), o.motion.frequency);
    }
  } catch (const Interrupted&) {
    interrupted = true;
  }
  march_wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  march_cpu_s_ += static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  marched_ = true;
  if (hb_report_) hb_report_->iterations = total_iterations;
  if (breakdowns > 0) {
    const std::string line =
        "harmonic balance: Anderson acceleration broke down (a combination not physical) in " +
        std::to_string(breakdowns) + " of " + std::to_string(solves) +
        " flow solve(s); the plain iteration finished them";
    warnings_.push_back(line);
    if (observers_.warning) observers_.warning(line);
  }
  // A free cycle's roll with its higher harmonics (first order, from the last flow's
  // moment at the instances, which is that of the cycle found).
  // A mirror-symmetric steady start (and flaps, if any, held half-wave symmetric) makes
  // the cycle half-wave symmetric: its even harmonics are aliases, left out.  Clipped feedback
  // flaps carry harmonics of their own, whose inertial reaction drives the roll's too.
  if (hb_cycle_ && !cr.empty())
    add_roll_harmonics(*hb_cycle_, cr, o.dynamics.roll.inertia, hb_cycle_->damping,
                       o.dynamics.roll.stiffness, start_symmetric_.value_or(false),
                       feedback ? &flap_F : nullptr, coupling);
  // One period reconstructed from the instances.
  history_ = RollHistory{};
  if (o.flaps.enabled) history_.enable_flaps();
  if (hb_ && !cr.empty()) {
    const double w = hb_->omega(), T = 2.0 * kPi / w;
    // Feedback flaps: enough samples to resolve the clipped law's harmonics (so that the
    // period's sums over the samples hold no aliases of them).
    const int samples =
        std::max({8 * hb_->instances(), 64, feedback && hb_cycle_ ? 4 * (kFlapHarmonics + 1) : 0});
    for (int s = 0; s <= samples; ++s) {
      const double t = T * s / samples;
      double acc = 0.0;
      const RollState st = hb_cycle_ ? cycle_roll(*hb_cycle_, t, &acc) : motion.at(t, &acc);
      FlapMotion f{0.0, 0.0, 0.0};
      if (feedback && hb_cycle_) {
        // The flaps' periodic response (their first harmonic Im(G A e^{i w t}) unless the
        // angle limit clips the command).
        f = periodic_flap(flap_F, w, t);
      } else if (o.flaps.enabled) {
        const FlapLaw& law = o.flaps.law;
        const double ph = law.frequency * (t - law.t0);
        f = {law.amplitude * std::sin(ph), law.amplitude * law.frequency * std::cos(ph),
             -law.amplitude * law.frequency * law.frequency * std::sin(ph)};
      }
      history_.append({t, st.theta, st.rate, acc, trigonometric_interpolate(cr, w, t),
                       trigonometric_interpolate(cn, w, t), hb_report_->drop(), f.angle, f.rate,
                       f.acceleration});
    }
  }
  if (interrupted) {
    if (observers_.checkpoint) observers_.checkpoint(*this, CheckpointReason::interrupted, 0.0);
    return RunStatus::interrupted;
  }
  return RunStatus::finished;
}

RunStatus CoupledSimulation::run_until(double t, const std::atomic<bool>* stop) {
  start();
  if (options_.solver.steady) return RunStatus::finished;
  if (options_.time_method == SimulationOptions::TimeMethod::harmonic_balance)
    return hb_ ? RunStatus::finished : run_harmonic_balance(stop);
  const double dt = options_.time.dt;
  const long n = std::min(step_of(t, dt), step_of(options_.time.t_end, dt));
  const auto t_march = std::chrono::steady_clock::now();
  const std::clock_t cpu_march = std::clock();
  auto account = [&] {
    march_wall_s_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_march).count();
    // CPU time of the march (all threads): steadier than wall time on a shared machine.
    march_cpu_s_ += static_cast<double>(std::clock() - cpu_march) / CLOCKS_PER_SEC;
    marched_ = true;
  };
  for (long m = march_->state().step + 1; m <= n; ++m) {
    advance();
    const double tm = march_->state().t;
    if (observers_.step) observers_.step(m, n, march_->state());
    if (observers_.checkpoint)
      for (double tc : schedule_.checkpoints)
        if (step_of(tc, dt) == m) observers_.checkpoint(*this, CheckpointReason::scheduled, tm);
    if (observers_.snapshot)
      for (double ts : schedule_.snapshots)
        if (step_of(ts, dt) == m) observers_.snapshot(*this, tm);
    if (observers_.checkpoint &&
        (schedule_.checkpoint_every_steps > 0 || schedule_.checkpoint_every_s > 0.0)) {
      const auto now = std::chrono::steady_clock::now();
      const bool by_steps = schedule_.checkpoint_every_steps > 0 &&
                            (m - first_step_) % schedule_.checkpoint_every_steps == 0;
      const bool by_time = schedule_.checkpoint_every_s > 0.0 &&
                           std::chrono::duration<double>(now - last_periodic_).count() >=
                               schedule_.checkpoint_every_s;
      if (by_steps || by_time) {
        observers_.checkpoint(*this, CheckpointReason::periodic, tm);
        last_periodic_ = std::chrono::steady_clock::now();
      }
    }
    if (stop && stop->load()) {
      account();
      if (observers_.checkpoint) observers_.checkpoint(*this, CheckpointReason::interrupted, tm);
      return RunStatus::interrupted;
    }
  }
  account();
  if (observers_.checkpoint)
    observers_.checkpoint(*this, CheckpointReason::final, march_->state().t);
  return RunStatus::finished;
}

RollState CoupledSimulation::frame() const {
  if (march_ && started_) return march_->frame();
  const SimulationOptions& o = options_;
  if (o.motion.kind == MotionKind::free_roll) return RollState{deg2rad(o.dynamics.theta0_deg), 0.0};
  return o.motion.at(0.0);
}

double CoupledSimulation::time() const {
  return march_ ? march_->state().t : 0.0;
}
long CoupledSimulation::step() const {
  return march_ ? march_->state().step : 0;
}

Checkpoint CoupledSimulation::checkpoint() const {
  if (!march_) throw std::logic_error("checkpoint: a steady study has no time march");
  Checkpoint c;
  if (deformer_) {
    c.flaps = true;
    c.points = solver_->grid().points();
    c.deformation = deformer_->snapshot();
  }
  c.march = march_->state();
  c.flow = solver_->snapshot();
  c.ni = base_.ni();
  c.nj = base_.nj();
  c.nk = base_.nk();
  // The signature is that of the undeformed grid, which a restarted study rebuilds.
  c.grid_signature = base_signature_;
  c.history = history_;
  return c;
}

RunSummary CoupledSimulation::summary() const {
  const SimulationOptions& o = options_;
  RunSummary r;
  r.cells = base_.cells();
  r.grid_smallest_volume = base_.smallest_volume();
  r.grid_volume_ratio = base_.min_volume();
  r.grid_worst_skew = base_.worst_skew();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_built_).count();
  if (!continued_) {
    r.steady_backoffs = steady_.backoffs;
    r.steady_final_cfl = steady_.final_cfl;
    r.residual_drop = steady_.drop();
    r.iterations = steady_.iterations;
    r.steady_start_symmetric = start_symmetric_;
    r.steady_start_Cr = start_cr_;
    r.steps = steady_.iterations;
  }
  r.stability = stability_;
  if (march_) {
    r.steps = march_->state().step - first_step_;
    if (marched_) {
      r.march_wall_s = march_wall_s_;
      r.march_cpu_s = march_cpu_s_;
    }
    r.limit_cycle = analyse_limit_cycle(history_.t, history_.theta_deg());
    if (!history_.empty()) r.theta_final_deg = rad2deg(history_.theta.back());
    if (o.motion.kind == MotionKind::fixed && !o.flaps.enabled && !history_.empty())
      r.flow_mode = analyse_flow_mode(history_.t, history_.cr, 0.25 * history_.t.back());
    if (o.motion.kind == MotionKind::forced_roll || hb_derivatives_)
      r.forced_roll = hb_derivatives_ ? *hb_derivatives_
                                      : analyse_forced_roll(history_.t, history_.cr, history_.theta,
                                                            deg2rad(o.motion.amplitude_deg),
                                                            o.motion.frequency, o.motion.analysis);
    if (hb_flap_derivatives_) {
      r.flap_derivatives = hb_flap_derivatives_;
    } else if (o.flaps.enabled && o.motion.kind == MotionKind::fixed && !o.flaps.feedback &&
               o.flaps.law.decay == FlapDecay::none && o.flaps.law.frequency > 0.0 &&
               o.flaps.trigger_after < 0.0 && history_.has_flaps()) {
      // The march: whole cycles of the flaps' sine from t0, as a forced roll's are analysed.
      std::vector<double> t, cr, flap;
      for (size_t m = 0; m < history_.size(); ++m)
        if (history_.t[m] >= o.flaps.law.t0 - 1e-12) {
          t.push_back(history_.t[m] - o.flaps.law.t0);
          cr.push_back(history_.cr[m]);
          flap.push_back(history_.flap[m]);
        }
      if (!t.empty())
        r.flap_derivatives = analyse_forced_roll(t, cr, flap, o.flaps.law.amplitude,
                                                 o.flaps.law.frequency, o.motion.analysis);
    }
    if (hb_report_) {
      r.steps = hb_report_->iterations;
      r.limit_cycle.reset();
      r.harmonic_balance_drop = hb_report_->drop();
      r.harmonic_balance_iterations = hb_report_->iterations;
      r.harmonic_balance_instances = hb_->instances();
      r.harmonic_balance_cycle = hb_cycle_;
    }
    if (o.flaps.enabled) {
      r.flap_effort = flap_effort_;
      r.flap_t0 = march_->flap_start();
      r.flap_max_deg = rad2deg(flap_max_);
      r.nd_residual_max = nd_worst_;
      r.grid_min_volume_ratio = grid_quality(solver_->grid(), base_).min_volume_ratio;
      if (hb_) {
        // The period's instances: their deflections and their grids (a free wing's
        // feedback flaps: the law's periodic response to the cycle's first harmonic,
        // acting throughout the period).
        const double w = hb_->omega();
        if (hb_flap_series_ && hb_cycle_) {
          // The feedback flaps' harmonics: Parseval for the effort.
          double e = 0.0;
          for (const auto& F : *hb_flap_series_) e += 0.5 * std::norm(F) * 2.0 * kPi / w;
          r.flap_effort = e;
          r.flap_max_deg = rad2deg(periodic_flap_extremes(*hb_flap_series_, w).angle);
        } else {
          const double A = std::abs(o.flaps.law.amplitude);
          r.flap_effort = 0.5 * A * A * 2.0 * kPi / w;
          r.flap_max_deg = rad2deg(A);
        }
        r.flap_t0 = hb_flap_series_ ? 0.0 : o.flaps.law.t0;
        double worst = 1.0;
        for (int m = 0; m < hb_->instances(); ++m)
          worst = std::min(worst, grid_quality(hb_->solver(m).grid(), base_).min_volume_ratio);
        r.grid_min_volume_ratio = worst;
      }
    }
  }
  const double sweeps = o.solver.steady ? 1.0 : o.solver.subiterations;
  r.threads = governor_->stats();
  r.cell_steps_per_s =
      static_cast<double>(r.cells) * static_cast<double>(r.steps) * sweeps / r.wall_s;
  const Loads L = solver_->loads(frame(), o.reference);
  r.CN = L.CN;
  r.Cr = L.Cr;
  r.CY = L.CY;
  r.wall_cp_asymmetry = analysis::wall_asymmetry(*solver_);
  r.flow_asymmetry = analysis::field_asymmetry(*solver_);
  if (solver_->grid().is_conical() && o.geometry.body == Body::delta)
    r.vortices = analysis::vortex_cores(*solver_, 0);
  r.warnings = warnings_;
  // A shock at the far field: measured from the outer cells; for a cone at zero
  // incidence also from Taylor-Maccoll against the outer radius.
  r.outer_pressure_deviation = analysis::outer_pressure_deviation(*solver_);
  r.shock_at_far_field = r.outer_pressure_deviation > analysis::kOuterShockDeviation;
  if (o.geometry.body == Body::cone && std::abs(o.flow.alpha_deg) < 1e-12) {
    // 3-D: at the station x = 0.8 (conical similarity holds there for a cone).
    const int k = solver_->grid().layer_at(0.8);
    r.cone_surface_cp = analysis::mean_surface_cp(*solver_, k);
    r.shock_angle_deg = rad2deg(analysis::conical_shock_angle(*solver_, k));
    const auto tm =
        theory::taylor_maccoll(o.flow.mach, deg2rad(o.geometry.cone_half_angle_deg), o.flow.gamma);
    if (tm.ok) {
      r.tm_surface_cp = tm.surface_cp;
      r.tm_shock_angle_deg = rad2deg(tm.shock_angle);
      if (std::tan(tm.shock_angle) >= o.grid.outer_radius) r.shock_at_far_field = true;
    }
  }
  if (r.shock_at_far_field) {
    char line[300];
    std::snprintf(line, sizeof line,
                  "the shock reaches the far field (outer |p - p_inf| / q %.3f%s): the outer "
                  "boundary disturbs the "
                  "solution; increase grid.outer_radius",
                  r.outer_pressure_deviation,
                  r.tm_shock_angle_deg ? (", Taylor-Maccoll shock at radius " +
                                          std::to_string(std::tan(deg2rad(*r.tm_shock_angle_deg))))
                                             .c_str()
                                       : "");
    r.warnings.emplace_back(line);
  }
  return r;
}

}  // namespace wr
