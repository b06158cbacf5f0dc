#include "studies/study.hpp"

#include "studies/study_files.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace wr::study {

void Study::validate() const {
  if (mode != "conical" && mode != "3d")
    throw InputError("case.mode", "\"" + mode + "\" is not a mode: use \"conical\" or \"3d\"");
  SimulationOptions::validate();
  const double t_end = solver.steady ? 0.0 : time.t_end;
  for (double tc : output.checkpoints)
    if (!(tc > 0.0 && tc <= t_end))
      throw InputError("output.checkpoints", "time " + std::to_string(tc) + " lies outside the run (0, t_end]");
  for (double ts : output.snapshots)
    if (!(ts >= 0.0 && ts <= t_end))
      throw InputError("output.snapshots", "time " + std::to_string(ts) + " lies outside the run [0, t_end]");
  if (output.extreme_snapshots_after >= 0.0 && output.extreme_snapshots_after > t_end)
    throw InputError("output.extreme_snapshots_after", "lies past time.t_end");
  for (double x : output.stations)
    if (!(x > 0.0 && x <= 1.0))
      throw InputError("output.stations", "station " + std::to_string(x) + " lies off the wing (0, 1] (root chords)");
  if (!(output.progress_every_s > 0.0 && output.progress_every_s <= 1e6))
    throw InputError("output.progress_every_s", "must lie in (0, 1e6] seconds, got " + std::to_string(output.progress_every_s));
  if (output.checkpoint_every_steps < 0)
    throw InputError("output.checkpoint_every_steps", "must be >= 0, got " + std::to_string(output.checkpoint_every_steps));
  if (!(output.checkpoint_every_s >= 0.0 && output.checkpoint_every_s < 1e8))
    throw InputError("output.checkpoint_every_s", "must lie in [0, 1e8) seconds, got " + std::to_string(output.checkpoint_every_s));
}

Schedule Study::schedule() const {
  Schedule s;
  s.checkpoints = output.checkpoints;
  s.snapshots = output.snapshots;
  s.checkpoint_every_steps = output.checkpoint_every_steps;
  s.checkpoint_every_s = output.checkpoint_every_s;
  return s;
}

Study parse(TomlReader& r, const std::string& name, bool tune_allowed) {
  Study s;
  s.name = name;
  r.text("case.mode", s.mode);
  if (s.mode == "3d") {
    // The paper's 3-D grid: 48 x 32 x 32 points, a hemisphere-cylinder of radius 2.
    s.grid.mode = GridMode::three_d;
    s.grid.ni = 48;
    s.grid.nj = 32;
    s.grid.nk = 32;
    s.grid.outer_radius = 2.0;
  }
  r.choice("geometry.body", s.geometry.body, {{"delta", Body::delta}, {"cone", Body::cone}});
  r.number("geometry.sweep_deg", s.geometry.sweep_deg);
  r.number("geometry.thickness_ratio", s.geometry.thickness_ratio);
  r.choice("geometry.section", s.geometry.section,
           {{"sharpened-ellipse", Section::sharpened_ellipse}, {"bevelled-plate", Section::bevelled_plate}});
  r.number("geometry.bevel_width", s.geometry.bevel_width);
  r.number("geometry.cone_half_angle_deg", s.geometry.cone_half_angle_deg);
  r.number("flow.mach", s.flow.mach);
  r.number("flow.alpha_deg", s.flow.alpha_deg);
  r.number("flow.gamma", s.flow.gamma);
  r.integer("grid.ni", s.grid.ni);
  r.integer("grid.nj", s.grid.nj);
  r.integer("grid.nk", s.grid.nk);
  r.number("grid.outer_radius", s.grid.outer_radius);
  r.number("grid.stretching", s.grid.stretching);
  r.number("grid.leeward_clustering", s.grid.leeward_clustering);
  r.number("grid.edge_clustering", s.grid.edge_clustering);
  r.number("grid.axial_step", s.grid.axial_step);
  r.integer("grid.upstream_cells", s.grid.upstream_cells);
  r.integer("grid.wake_cells", s.grid.wake_cells);
  r.number("grid.exit_distance", s.grid.exit_distance);
  r.boolean("solver.steady", s.solver.steady);
  r.integer("solver.max_iters", s.solver.max_iters);
  r.number("solver.cfl", s.solver.cfl);
  r.number("solver.k2", s.solver.k2);
  r.number("solver.k4", s.solver.k4);
  r.integer("solver.subiterations", s.solver.subiterations);
  r.integer("solver.cfl_ramp", s.solver.cfl_ramp);
  r.number("solver.residual_drop", s.solver.residual_drop);
  r.number("solver.implicit_dissipation", s.solver.implicit_dissipation);
  r.number("solver.martinelli_exponent", s.solver.martinelli_exponent);
  // "jst" names the central scheme by its dissipation (Jameson-Schmidt-Turkel).
  r.choice("solver.scheme", s.solver.scheme,
           {{"central", FluxScheme::central}, {"jst", FluxScheme::central}, {"upwind", FluxScheme::upwind}});
  r.choice("solver.factorization", s.solver.factorization,
           {{"block", FactorizationKind::block}, {"diagonal", FactorizationKind::diagonal}});
  r.choice(
      "solver.sweep_precision", s.solver.sweep_precision,
      {{"double", SweepPrecision::double_precision}, {"single", SweepPrecision::single_precision}});
  r.choice("solver.limiter", s.solver.limiter,
           {{"van-albada", Limiter::van_albada}, {"minmod", Limiter::minmod}, {"none", Limiter::none}});
  r.boolean("solver.impose_symmetry", s.solver.impose_symmetry);
  r.choice("solver.time_method", s.time_method,
           {{"bdf2", SimulationOptions::TimeMethod::bdf2}, {"harmonic-balance", SimulationOptions::TimeMethod::harmonic_balance}});
  r.integer("solver.harmonics", s.harmonic_balance.harmonics, 1, 50);
  r.integer("solver.harmonic_balance_iters", s.harmonic_balance.max_iters, 1, 10000000);
  r.number("solver.harmonic_balance_drop", s.harmonic_balance.residual_drop);
  r.number("solver.harmonic_balance_cfl", s.harmonic_balance.cfl);
  r.integer("solver.harmonic_balance_anderson", s.harmonic_balance.anderson, 0, 50);
  r.boolean("solver.harmonic_balance_warm_start", s.harmonic_balance.warm_start);
  r.number("dynamics.cycle_amplitude_deg", s.cycle_amplitude_deg);
  r.number("dynamics.cycle_frequency_guess", s.cycle_frequency_guess);
  r.number("dynamics.cycle_amplitude_guess_deg", s.cycle_amplitude_guess_deg);
  r.boolean("dynamics.cycle_harmonics_in_flow", s.cycle_harmonics_in_flow);
  r.number("solver.perturbation", s.perturbation);
  r.number("solver.march_seed", s.march_seed);
  r.numbers("solver.continuation_alpha_deg", s.continuation_alpha_deg, 0, "[38.0, 40.0]");
  // The same stages as a range: from continuation_from_deg towards flow.alpha_deg in
  // steps of at most continuation_step_deg (none when the start is at or past it).
  double from = 0.0, step = 1.0;
  const bool have_from = r.number("solver.continuation_from_deg", from, false);
  r.number("solver.continuation_step_deg", step, have_from);
  if (have_from) {
    if (!s.continuation_alpha_deg.empty())
      throw InputError("solver.continuation_from_deg", "conflicts with solver.continuation_alpha_deg: give one of them");
    if (!(step > 0.0 && step <= 30.0))
      throw InputError("solver.continuation_step_deg", "must lie in (0, 30], got " + std::to_string(step));
    const double gap = s.flow.alpha_deg - from;
    const int n = gap > 0.0 ? static_cast<int>(std::ceil(gap / step - 1e-9)) : 0;
    for (int m = 0; m < n; ++m) s.continuation_alpha_deg.push_back(from + gap * m / n);
  }
  r.integer("stability.modes", s.stability.modes);
  r.number("stability.horizon", s.stability.horizon);
  r.number("stability.dt", s.stability.dt);
  r.integer("stability.krylov", s.stability.krylov);
  r.integer("stability.max_restarts", s.stability.max_restarts);
  r.number("stability.tolerance", s.stability.tolerance);
  r.number("stability.epsilon", s.stability.epsilon);
  r.choice("stability.symmetry", s.stability.symmetry,
           {{"antisymmetric", ModeSymmetry::antisymmetric}, {"symmetric", ModeSymmetry::symmetric}, {"all", ModeSymmetry::all}});
  r.choice("motion.kind", s.motion.kind,
           {{"fixed", MotionKind::fixed},
            {"roll-rate", MotionKind::roll_rate},
            {"forced-roll", MotionKind::forced_roll},
            {"free-roll", MotionKind::free_roll}});
  r.number("motion.theta_deg", s.motion.theta_deg);
  // The roll rate in degrees per unit time; the older motion.roll_rate (rad per unit
  // time) is still read, with a note, for this release.
  if (r.has("motion.roll_rate")) {
    if (r.has("motion.roll_rate_deg"))
      throw InputError("motion.roll_rate", "give motion.roll_rate_deg (degrees per unit time) alone");
    r.number("motion.roll_rate", s.motion.roll_rate);
    s.notes.push_back("motion.roll_rate (rad per unit time) is now motion.roll_rate_deg (degrees per unit time); "
                      "the old name is read for this release");
  } else {
    double rate_deg = rad2deg(s.motion.roll_rate);
    if (r.number("motion.roll_rate_deg", rate_deg)) s.motion.roll_rate = deg2rad(rate_deg);
  }
  r.number("motion.amplitude_deg", s.motion.amplitude_deg);
  r.number("motion.frequency", s.motion.frequency);
  r.integer("motion.skip_cycles", s.motion.analysis.skip_cycles);
  r.integer("motion.fit_cycles", s.motion.analysis.use_cycles);
  r.boolean("motion.steady_start_at_rest", s.motion.steady_start_at_rest);
  r.number("dynamics.inertia", s.dynamics.roll.inertia);
  r.number("dynamics.damping", s.dynamics.roll.damping);
  r.number("dynamics.stiffness", s.dynamics.roll.stiffness);
  r.number("dynamics.theta0_deg", s.dynamics.theta0_deg);
  r.number("dynamics.theta_dot0_deg", s.dynamics.theta_dot0_deg);
  r.choice("dynamics.coupling", s.dynamics.coupling,
           {{"paper", Coupling::paper}, {"subiterated", Coupling::subiterated}});
  r.number("time.dt", s.time.dt);
  r.number("time.t_end", s.time.t_end);
  double cycles = 0.0;
  if (r.number("time.cycles", cycles, false)) {
    r.forget_default("time.t_end");
    // Forced roll: the run's length in periods of the motion (sweeps over frequency).
    if (s.motion.kind != MotionKind::forced_roll)
      throw InputError("time.cycles", "needs motion.kind = \"forced-roll\" (use time.t_end otherwise)");
    if (!(cycles > 0.0 && cycles <= 1000.0)) throw InputError("time.cycles", "must lie in (0, 1000], got " + std::to_string(cycles));
    if (!(s.motion.frequency > 0.0)) throw InputError("motion.frequency", "must be positive with time.cycles");
    s.time.t_end = cycles * 2.0 * kPi / s.motion.frequency;
  }
  double steps_per_cycle = 0.0;
  if (r.number("time.steps_per_cycle", steps_per_cycle, false)) {
    // Forced roll: the step as a fraction of the period, so that a sweep over frequency
    // resolves every cycle alike and a slow cycle costs no more steps than a fast one.
    if (s.motion.kind != MotionKind::forced_roll)
      throw InputError("time.steps_per_cycle", "needs motion.kind = \"forced-roll\" (use time.dt otherwise)");
    if (r.has("time.dt")) throw InputError("time.steps_per_cycle", "conflicts with time.dt: give one of them");
    r.forget_default("time.dt");
    if (!(steps_per_cycle >= 8.0 && steps_per_cycle <= 1.0e6))
      throw InputError("time.steps_per_cycle", "must lie in [8, 1e6], got " + std::to_string(steps_per_cycle));
    if (!(s.motion.frequency > 0.0)) throw InputError("motion.frequency", "must be positive with time.steps_per_cycle");
    s.time.dt = 2.0 * kPi / (s.motion.frequency * steps_per_cycle);
  }
  s.reference_area_set = r.number("reference.area", s.reference.area);
  r.number("reference.length", s.reference.length);
  r.boolean("flaps.enabled", s.flaps.enabled);
  r.number("flaps.hinge_fraction", s.flaps.deformation.hinge_fraction);
  r.number("flaps.mesh_reynolds", s.flaps.deformation.mesh_reynolds);
  r.number("flaps.nd_tolerance", s.flaps.deformation.tolerance);
  r.integer("flaps.nd_iterations", s.flaps.deformation.max_iterations);
  r.number("flaps.nd_pressure", s.flaps.deformation.pressure_coefficient);
  {
    enum class Law { sine, decaying, exponential, feedback };
    Law law = Law::sine;
    r.choice("flaps.law", law,
             {{"sine", Law::sine}, {"decaying", Law::decaying}, {"exponential", Law::exponential},
              {"feedback", Law::feedback}});
    s.flaps.feedback = law == Law::feedback;
    s.flaps.law.decay = law == Law::decaying ? FlapDecay::decaying
                        : law == Law::exponential ? FlapDecay::exponential
                                                  : FlapDecay::none;
    FeedbackGains& g = s.flaps.gains;
    const bool any = r.number("flaps.kp", g.kp) | r.number("flaps.kd", g.kd) | r.number("flaps.ki", g.ki) |
                     r.number("flaps.delay", g.delay) | r.number("flaps.lag", g.lag);
    double max_angle_deg = 0.0, max_rate_deg = 0.0;
    const bool limits =
        r.number("flaps.max_angle_deg", max_angle_deg, false) | r.number("flaps.max_rate_deg", max_rate_deg, false);
    if (r.has("flaps.max_angle_deg")) g.max_angle = deg2rad(max_angle_deg);
    if (r.has("flaps.max_rate_deg")) g.max_rate = deg2rad(max_rate_deg);
    if ((any || limits) && !s.flaps.feedback)
      throw InputError(r.has("flaps.kp") ? "flaps.kp" : "flaps.law",
                       "gains, delay, lag and limits belong to flaps.law = \"feedback\"");
    if (!s.flaps.feedback)
      for (const char* k : {"flaps.kp", "flaps.kd", "flaps.ki", "flaps.delay", "flaps.lag"}) r.forget_default(k);
  }
  double amp_deg = 0.0;
  r.number("flaps.amplitude_deg", amp_deg);
  s.flaps.law.amplitude = deg2rad(amp_deg);
  r.number("flaps.frequency", s.flaps.law.frequency);
  r.number("flaps.t0", s.flaps.law.t0);
  s.flaps.gains.t0 = s.flaps.law.t0;  // the feedback law acts from flaps.t0 too
  r.number("flaps.tau", s.flaps.law.tau);
  r.number("flaps.decay_rate", s.flaps.law.rate);
  r.number("flaps.trigger_after", s.flaps.trigger_after);
  r.choice("flaps.model", s.flaps.model, {{"linear", FlapModel::linear}, {"nonlinear", FlapModel::nonlinear}});
  for (const char* k : {"ixx1", "ixx2", "m2", "l1", "l2"})
    if (r.has(std::string("flaps.") + k)) s.flaps.mass_set = true;
  r.number("flaps.ixx1", s.flaps.mass.ixx1);
  r.number("flaps.ixx2", s.flaps.mass.ixx2);
  r.number("flaps.m2", s.flaps.mass.m2);
  r.number("flaps.l1", s.flaps.mass.l1);
  r.number("flaps.l2", s.flaps.mass.l2);
  if (!s.flaps.mass_set)  // the uniform plate's, derived from the wing: no defaults to record
    for (const char* k : {"ixx1", "ixx2", "m2", "l1", "l2"}) r.forget_default(std::string("flaps.") + k);
  r.number("disturbance.t", s.disturbance.t);
  r.number("disturbance.theta_deg", s.disturbance.theta_deg);
  r.number("disturbance.theta_dot_deg", s.disturbance.theta_dot_deg);
  r.numbers("output.checkpoints", s.output.checkpoints, 0, "[13.02, 23.7]");
  r.numbers("output.snapshots", s.output.snapshots, 0, "[13.02, 23.7]");
  int every = 0;
  if (r.integer("output.checkpoint_every_steps", every, 0, 100000000)) s.output.checkpoint_every_steps = every;
  // Wall-time durations are in seconds; the older checkpoint_every_minutes is still read.
  if (r.has("output.checkpoint_every_minutes")) {
    if (r.has("output.checkpoint_every_s"))
      throw InputError("output.checkpoint_every_minutes", "give output.checkpoint_every_s (seconds) alone");
    double minutes = 0.0;
    r.number("output.checkpoint_every_minutes", minutes);
    s.output.checkpoint_every_s = 60.0 * minutes;
    s.notes.push_back("output.checkpoint_every_minutes is now output.checkpoint_every_s (seconds); "
                      "the old name is read for this release");
  } else {
    r.number("output.checkpoint_every_s", s.output.checkpoint_every_s);
  }
  r.boolean("output.plots", s.output.plots);
  r.boolean("output.vtk", s.output.vtk);
  if (r.numbers("output.stations", s.output.stations, 0, "[0.54, 0.63, 0.79]") && s.output.stations.empty())
    throw InputError("output.stations", "expected at least one station, e.g. [0.54, 0.63, 0.79]");
  r.number("output.extreme_snapshots_after", s.output.extreme_snapshots_after);
  r.number("output.progress_every_s", s.output.progress_every_s);
  int vortex_every = static_cast<int>(s.output.vortex_every);
  if (r.integer("output.vortex_every", vortex_every, 0, 100000000)) s.output.vortex_every = vortex_every;
  r.reject_unknown(tune_allowed ? std::set<std::string>{"tune"} : std::set<std::string>{});
  if (!s.reference_area_set) {
    s.reference.area = s.geometry.planform_area();
    r.record_value("reference.area", s.reference.area);
  }
  // Output times past the run's end are dropped (a shortened run keeps its outputs).
  {
    const double t_end = s.solver.steady ? 0.0 : s.time.t_end;
    auto drop = [&](std::vector<double>& times, const char* key) {
      std::vector<double> kept;
      std::ostringstream dropped;
      for (double t : times) {
        if (t > t_end) dropped << (dropped.tellp() > 0 ? ", " : "") << t;
        else kept.push_back(t);
      }
      if (kept.size() == times.size()) return;
      std::ostringstream os;
      os << key << ": " << dropped.str() << " past time.t_end = " << t_end << " dropped";
      s.notes.push_back(os.str());
      times = kept;
    };
    drop(s.output.checkpoints, "output.checkpoints");
    drop(s.output.snapshots, "output.snapshots");
  }
  s.resolved = r.resolved();
  s.asked = r.asked();
  s.validate();
  return s;
}

Study parse(const std::string& text, const std::string& name, const std::vector<std::string>& overrides) {
  TomlReader r(text, name);
  for (const auto& ov : overrides) r.set(ov);
  return parse(r, name);
}

std::string read_text(const std::filesystem::path& file, const char* what) {
  std::ifstream in(file);
  if (!in || std::filesystem::is_directory(file))
    throw InputError(file.string(), std::string("cannot open the ") + what + ": " +
                                        (std::filesystem::is_directory(file) ? "Is a directory" : std::strerror(errno)));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Study load(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return parse(read_study(file), file.stem().string(), overrides);
}

}  // namespace wr::study
