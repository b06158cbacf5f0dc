#include "studies/run.hpp"

#include <signal.h>
#include <toml++/toml.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <iomanip>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "core/coupling/checkpoint.hpp"
#include "core/coupling/march.hpp"
#include "core/coupling/simulation.hpp"
#include "core/dynamics/limit_cycle.hpp"
#include "core/flow/analysis.hpp"
#include "core/io/history.hpp"
#include "core/io/output.hpp"
#include "core/theory/theory.hpp"
#include "studies/plots.hpp"
#include "studies/progress.hpp"
#include "studies/provenance.hpp"
#include "studies/result_folder.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace wr::study {

namespace {

// A run restarted from DIR/checkpoints/F into DIR: the scheduled checkpoints and the
// snapshots at or before the restart time are the same run's, so the new DIR keeps them.
void carry_earlier_outputs(const fs::path& out, const fs::path& ckdir, double t, double dt) {
  std::error_code ec;
  auto time_of = [](const std::string& name, const char* head) -> double {
    if (name.rfind(head, 0) != 0) return -1.0;
    char* end = nullptr;
    const double v = std::strtod(name.c_str() + std::strlen(head), &end);
    return end && end != name.c_str() + std::strlen(head) ? v : -1.0;
  };
  auto carry = [&](const fs::path& from, const fs::path& to) {
    fs::create_directories(to.parent_path(), ec);
    fs::create_hard_link(from, to, ec);
    if (ec) fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  };
  for (const auto& e : fs::directory_iterator(out / "checkpoints", ec)) {
    const double tc = time_of(e.path().filename().string(), "t");
    if (tc >= 0.0 && tc <= t + 0.5 * dt) carry(e.path(), ckdir / e.path().filename());
  }
  for (const auto& e : fs::directory_iterator(out, ec)) {
    const double ts = time_of(e.path().filename().string(), "snapshot_t");
    if (ts >= 0.0 && ts <= t + 0.5 * dt && e.is_regular_file())
      carry(e.path(), ckdir.parent_path() / e.path().filename());
  }
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << std::scientific << v;
  return os.str();
}

// "t13.0200" etc. (built in a stream: GCC 12 warns falsely on short string concatenations).
std::string time_tag(const char* head, double t, const char* tail) {
  std::ostringstream os;
  os << head << std::fixed << std::setprecision(4) << t << tail;
  return os.str();
}

// "x0.54" etc.: the tag of a 3-D station in file names.
std::string station_tag(double x) {
  std::ostringstream os;
  os << 'x' << std::fixed << std::setprecision(2) << x << '_';
  return os.str();
}

// A field's outputs in `dir`; its plots drawn now, or with `plots` given added to that
// batch as one script (the instances of a periodic flow, drawn together at the end).
void write_field_outputs(const Study& st, const FlowSolver& solver, const RollState& rs,
                         const fs::path& dir, const std::string& prefix,
                         PlotBatch* plots = nullptr) {
  std::string scripts;
  auto draw = [&](const std::string& script) { scripts.append("reset\n").append(script); };
  const double w = 1.6 * st.geometry.semi_span() + 0.02;
  const double vs = 0.15 * w / st.flow.mach;
  std::string title = st.name;
  if (!prefix.empty())
    title.append(" ").append(prefix.back() == '_' ? prefix.substr(0, prefix.size() - 1) : prefix);
  if (solver.grid().is_conical()) {
    io::write_atomic(dir / (prefix + "surface_cp.csv"), io::surface_cp_csv(solver.surface_cp()));
    if (st.output.vtk)
      io::write_atomic(dir / (prefix + "crossflow.vtk"), io::vtk_crossflow(solver, rs));
    io::write_atomic(dir / (prefix + "crossflow.dat"), io::crossflow_table(solver, rs));
    if (st.output.plots) {
      draw(surface_cp_script(title, prefix));
      draw(crossflow_script(title, w, vs, prefix));
    }
  } else {
    // 3-D: the whole field, and surface Cp and the crossflow plane at each station
    // (the wall layer spanning it; coordinates y / x, z / x there).
    if (st.output.vtk) io::write_atomic(dir / (prefix + "field.vtk"), io::vtk_field(solver, rs));
    for (double x : st.output.stations) {
      const int k = solver.grid().layer_at(x);
      const std::string px = prefix + station_tag(x);
      std::ostringstream where;
      where << "x = " << std::setprecision(3)
            << 0.5 * (solver.grid().point(0, 0, k).x() + solver.grid().point(0, 0, k + 1).x());
      io::write_atomic(dir / (px + "surface_cp.csv"), io::surface_cp_csv(solver.surface_cp(k)));
      io::write_atomic(dir / (px + "crossflow.dat"), io::crossflow_table(solver, rs, k));
      if (st.output.vtk)
        io::write_atomic(dir / (px + "crossflow.vtk"), io::vtk_crossflow(solver, rs, k));
      if (st.output.plots) {
        draw(surface_cp_script(title, px, where.str()));
        // The crossflow speeds scale with the section: the vectors with 1 / x.
        draw(crossflow_script(title, w, vs, px, where.str()));
      }
    }
  }
  if (scripts.empty()) return;
  if (plots)
    plots->add(std::move(scripts));
  else
    gnuplot(dir, scripts);
}

// The stability analysis's modes: mode<N>_crossflow.dat (and .png) at the wing's
// section (conical) or at each station (3-D).
void write_mode_outputs(const Study& st, const FlowSolver& solver, const FlowStability& fs,
                        const fs::path& dir) {
  const double w = 1.6 * st.geometry.semi_span() + 0.02;
  for (size_t m = 0; m < fs.modes.size(); ++m) {
    const FlowEigenmode& e = fs.modes[m];
    std::ostringstream what;
    what << "mode " << m + 1 << ", growth rate " << std::setprecision(4) << e.growth_rate
         << ", frequency " << e.frequency;
    std::vector<std::pair<int, std::string>> layers;
    if (solver.grid().is_conical())
      layers.emplace_back(0, "mode" + std::to_string(m + 1) + "_crossflow");
    else
      for (double x : st.output.stations)
        layers.emplace_back(solver.grid().layer_at(x),
                            station_tag(x) + "mode" + std::to_string(m + 1) + "_crossflow");
    for (const auto& [k, file] : layers) {
      io::write_atomic(dir / (file + ".dat"), io::mode_crossflow_table(solver, e.shape, k));
      if (st.output.plots) gnuplot(dir, mode_script(st.name, w, file, what.str()));
    }
  }
}

// A summary key that applies to some runs only.
template <class T>
void put(json& sum, const char* key, const std::optional<T>& v) {
  if (v) sum[key] = *v;
}

void put_limit_cycle(json& sum, const LimitCycle& lc) {
  sum["limit_cycle"] = lc.limit_cycle;
  sum["t_limit_cycle"] = lc.t_limit_cycle;
  sum["theta_max_deg"] = lc.theta_max;
  sum["theta_min_deg"] = lc.theta_min;
  sum["theta_mean_deg"] = lc.theta_mean;
  sum["amplitude_deg"] = lc.amplitude;
  sum["period"] = lc.period;
  sum["frequency"] = lc.frequency;
  sum["cycles"] = lc.cycles;
  sum["growth_rate"] = lc.growth_rate;
}

const char* coupling_name(Coupling c) {
  return c == Coupling::paper ? "paper" : "subiterated";
}

// The case as run: what decides the flow and the motion (the whole resolved study is
// study.toml beside the summary).
json case_record(const Study& st) {
  const char* body = st.geometry.body == Body::cone ? "cone" : "delta";
  const char* kinds[] = {"fixed", "roll-rate", "forced-roll", "free-roll"};
  json c;
  c["flow"] = {{"mach", st.flow.mach}, {"alpha_deg", st.flow.alpha_deg}, {"gamma", st.flow.gamma}};
  c["geometry"] = {
      {"body", body},
      {"sweep_deg", st.geometry.sweep_deg},
      {"thickness_ratio", st.geometry.thickness_ratio},
      {"section",
       st.geometry.section == Section::bevelled_plate ? "bevelled-plate" : "sharpened-ellipse"},
      {"bevel_width", st.geometry.bevel_width},
      {"cone_half_angle_deg", st.geometry.cone_half_angle_deg}};
  c["motion"] = {{"kind", kinds[static_cast<int>(st.motion.kind)]},
                 {"theta_deg", st.motion.theta_deg},
                 {"roll_rate_deg", rad2deg(st.motion.roll_rate)},
                 {"amplitude_deg", st.motion.amplitude_deg},
                 {"frequency", st.motion.frequency}};
  c["time"] = {{"dt", st.time.dt},
               {"t_end", st.solver.steady ? 0.0 : st.time.t_end},
               {"method", st.time_method == SimulationOptions::TimeMethod::harmonic_balance
                              ? "harmonic-balance"
                              : "bdf2"}};
  if (st.time_method == SimulationOptions::TimeMethod::harmonic_balance)
    c["time"]["harmonics"] = st.harmonic_balance.harmonics;
  if (!st.continuation_alpha_deg.empty()) c["continuation_alpha_deg"] = st.continuation_alpha_deg;
  return c;
}

json summary_object(const Study& st, const RunSummary& r) {
  json sum;
  sum["study"] = st.name;
  sum["program"] = program_record();
  sum["case"] = case_record(st);
  sum["cells"] = r.cells;
  sum["grid"] = {{"ni", st.grid.ni},
                 {"nj", st.grid.nj},
                 {"nk", st.grid.nk},
                 {"smallest_volume", r.grid_smallest_volume},
                 {"volume_ratio", r.grid_volume_ratio},
                 {"worst_skew", r.grid_worst_skew}};
  sum["mode"] = st.mode;
  sum["reference_area"] = st.reference.area;
  sum["reference_length"] = st.reference.length;
  put(sum, "residual_drop", r.residual_drop);
  put(sum, "iterations", r.iterations);
  if (r.residual_drop) {
    json b = json::array();
    for (const auto& e : r.steady_backoffs)
      b.push_back({{"iteration", e.iteration},
                   {"restart_from", e.restart_from},
                   {"cfl", e.cfl},
                   {"ramp", e.ramp},
                   {"reason", e.reason}});
    sum["steady_backoffs"] = b;
    sum["steady_final_cfl"] = r.steady_final_cfl;
  }
  put(sum, "steady_start_symmetric", r.steady_start_symmetric);
  put(sum, "steady_start_Cr", r.steady_start_Cr);
  if (st.motion.kind == MotionKind::free_roll)
    sum["dynamics"] = {{"inertia", st.dynamics.roll.inertia},
                       {"damping", st.dynamics.roll.damping},
                       {"stiffness", st.dynamics.roll.stiffness},
                       {"coupling", coupling_name(st.dynamics.coupling)}};
  if (st.flaps.enabled && !st.solver.steady) {
    const WingFlapProperties m = st.flap_mass();
    sum["flap_mass"] = {
        {"ixx1", m.ixx1}, {"ixx2", m.ixx2}, {"m2", m.m2}, {"l1", m.l1}, {"l2", m.l2}};
  }
  // What the flow solver did, so that runs of a sweep or a comparison can be told apart.
  sum["solver"] = {
      {"scheme", st.solver.scheme == FluxScheme::upwind ? "upwind" : "central"},
      {"factorization",
       st.solver.factorization == FactorizationKind::diagonal ? "diagonal" : "block"},
      {"sweep_precision",
       st.solver.sweep_precision == SweepPrecision::single_precision ? "single" : "double"},
      {"cfl", st.solver.effective_cfl()},
      {"subiterations", st.solver.steady ? 0 : st.solver.subiterations}};
  put(sum, "march_wall_s", r.march_wall_s);
  put(sum, "harmonic_balance_drop", r.harmonic_balance_drop);
  put(sum, "harmonic_balance_iterations", r.harmonic_balance_iterations);
  put(sum, "harmonic_balance_instances", r.harmonic_balance_instances);
  put(sum, "march_cpu_s", r.march_cpu_s);
  if (r.limit_cycle) put_limit_cycle(sum, *r.limit_cycle);
  if (r.harmonic_balance_cycle) {
    // A free wing's cycle by harmonic balance: the time-marched cycle's keys, and the
    // bearing damping that sustains it.
    const FreeCycle& c = *r.harmonic_balance_cycle;
    sum["limit_cycle"] = c.converged;
    // amplitude_deg is the roll's first harmonic (the cycle sought); with its higher
    // harmonics (first order) the peak amplitude, as a march measures it.
    sum["amplitude_deg"] = rad2deg(c.amplitude);
    sum["amplitude_peak_deg"] = rad2deg(c.peak_amplitude);
    std::vector<double> harmonics_deg;
    for (double a : c.harmonic_amplitudes) harmonics_deg.push_back(rad2deg(a));
    sum["roll_harmonics_deg"] = harmonics_deg;
    sum["theta_max_deg"] = rad2deg(c.peak_amplitude > 0.0 ? c.theta_max : c.amplitude);
    sum["theta_min_deg"] = rad2deg(c.peak_amplitude > 0.0 ? c.theta_min : -c.amplitude);
    sum["theta_mean_deg"] = 0.0;
    sum["frequency"] = c.frequency;
    sum["period"] = 2.0 * kPi / c.frequency;
    sum["cycle_damping"] = c.damping;
    sum["cycle_evaluations"] = c.evaluations;
    sum["cycle_frequencies"] = c.frequencies;
    std::vector<double> amplitudes_deg;
    for (double a : c.amplitudes) amplitudes_deg.push_back(rad2deg(a));
    sum["cycle_amplitudes_deg"] = amplitudes_deg;
  }
  put(sum, "theta_final_deg", r.theta_final_deg);
  if (r.flow_mode && r.flow_mode->ok) {
    const FlowMode& m = *r.flow_mode;
    sum["mode_growth_rate"] = m.growth_rate;
    sum["mode_frequency"] = m.frequency;
    sum["mode_oscillatory"] = m.oscillatory;
    sum["mode_fit_rms"] = m.fit_rms;
  }
  if (r.stability) {
    const FlowStability& fs = *r.stability;
    json modes = json::array();
    for (const FlowEigenmode& m : fs.modes)
      modes.push_back({{"growth_rate", m.growth_rate},
                       {"frequency", m.frequency},
                       {"multiplier", {m.multiplier.real(), m.multiplier.imag()}},
                       {"residual", m.residual},
                       {"antisymmetry", m.antisymmetry}});
    const char* sym = st.stability.symmetry == ModeSymmetry::antisymmetric ? "antisymmetric"
                      : st.stability.symmetry == ModeSymmetry::symmetric   ? "symmetric"
                                                                           : "all";
    sum["stability"] = {{"symmetry", sym},
                        {"horizon", st.stability.horizon},
                        {"dt", st.stability.horizon / fs.steps_per_operation},
                        {"steps_per_operation", fs.steps_per_operation},
                        {"operations", fs.operations},
                        {"restarts", fs.restarts},
                        {"converged", fs.converged},
                        {"base_drift", fs.base_drift},
                        {"modes", modes}};
    if (!fs.modes.empty()) {
      sum["stability_growth_rate"] = fs.modes.front().growth_rate;
      sum["stability_frequency"] = fs.modes.front().frequency;
      sum["stability_residual"] = fs.modes.front().residual;
    }
  }
  if (r.forced_roll) {
    const ForcedRollDerivatives& d = *r.forced_roll;
    if (d.ok) {
      sum["Cr_theta"] = d.Cr_theta;
      sum["Cr_thetadot"] = d.Cr_thetadot;
      sum["Cr_mean"] = d.Cr_mean;
      sum["energy_per_cycle"] = d.energy_per_cycle;
      sum["cycle_change"] = std::isfinite(d.cycle_change) ? json(d.cycle_change) : json(nullptr);
      sum["forced_roll_window"] = {d.t_start, d.t_end};
      sum["cycle_Cr_thetadot"] = d.cycle_thetadot;
    }
    sum["cycles_used"] = d.cycles_used;
  }
  if (r.flap_derivatives && r.flap_derivatives->ok) {
    // The held wing's flaps: the moment against theta21 = A sin(k (t - t0)).
    const ForcedRollDerivatives& d = *r.flap_derivatives;
    sum["flap_derivatives"] = {
        {"Cr_delta", d.Cr_theta},
        {"Cr_deltadot", d.Cr_thetadot},
        {"Cr_mean", d.Cr_mean},
        {"cycles_used", d.cycles_used},
        {"cycle_change", std::isfinite(d.cycle_change) ? json(d.cycle_change) : json(nullptr)},
        {"window", {d.t_start, d.t_end}}};
  }
  put(sum, "flap_effort", r.flap_effort);
  put(sum, "flap_t0", r.flap_t0);
  put(sum, "flap_max_deg", r.flap_max_deg);
  put(sum, "nd_residual_max", r.nd_residual_max);
  put(sum, "grid_min_volume_ratio", r.grid_min_volume_ratio);
  {
    const ThreadStats& t = r.threads;
    double load[3] = {0.0, 0.0, 0.0};
    const bool have_load = ::getloadavg(load, 3) == 3;
    sum["threads"] = {{"max", t.max_threads},
                      {"adaptive", t.adaptive},
                      {"steps_on_one", t.units_single},
                      {"steps_on_max", t.units_team},
                      {"switches", t.switches},
                      {"median_step_s_one", t.median_single_s},
                      {"median_step_s_max", t.median_team_s}};
    if (have_load) sum["load_average"] = {load[0], load[1], load[2]};
  }
  sum["steps"] = r.steps;
  sum["wall_s"] = r.wall_s;
  sum["cell_steps_per_s"] = r.cell_steps_per_s;
  sum["CN"] = r.CN;
  sum["Cr"] = r.Cr;
  sum["CY"] = r.CY;
  sum["wall_cp_asymmetry"] = r.wall_cp_asymmetry;
  sum["symmetric"] = r.wall_cp_asymmetry < 1e-6;
  sum["flow_asymmetry"] = r.flow_asymmetry;
  if (r.vortices) {
    // The primary vortices: the cell of least pressure above the wing on each side
    // (y / x, z / x) and its suction -Cp (the core's strength as the pressure shows it).
    auto core = [](const analysis::VortexCore& c) {
      return json{{"y", c.y}, {"z", c.z}, {"suction", -c.cp}};
    };
    sum["vortex_left"] = core(r.vortices->left);
    sum["vortex_right"] = core(r.vortices->right);
  }
  put(sum, "cone_surface_cp", r.cone_surface_cp);
  put(sum, "shock_angle_deg", r.shock_angle_deg);
  if (r.tm_surface_cp)
    sum["taylor_maccoll"] = {{"surface_cp", *r.tm_surface_cp},
                             {"shock_angle_deg", *r.tm_shock_angle_deg}};
  sum["outer_pressure_deviation"] = r.outer_pressure_deviation;
  sum["shock_at_far_field"] = r.shock_at_far_field;
  sum["warnings"] = r.warnings;
  return sum;
}

}  // namespace

std::string summary_json(const Study& st, const RunSummary& r) {
  return summary_object(st, r).dump(2) + "\n";
}

std::string run(const Study& st, const RunOptions& ro) {
  st.validate();
  // The simulation, and a restart's checkpoint, are checked before anything is written.
  std::unique_ptr<CoupledSimulation> sim =
      ro.restart.empty() ? std::make_unique<CoupledSimulation>(st)
                         : std::make_unique<CoupledSimulation>(st, ro.restart);
  const auto wall0 = std::chrono::steady_clock::now();
  // The run's pieces: those before the checkpoint it continues, then this one.
  std::vector<RunPiece> pieces = ro.pieces;
  const double t_piece = sim->time();
  const long step_piece = sim->step();
  auto this_piece = [&] {
    RunPiece p;
    p.t_start = t_piece;
    p.t_end = sim->time();
    p.steps = sim->step() - step_piece;
    p.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return p;
  };
  // Results go to a work folder, DIR.partial, that replaces DIR whole when the run
  // has finished; a run restarted from a checkpoint in DIR.partial works on in it.
  const fs::path out_abs = fs::absolute(ro.out_dir).lexically_normal();
  const bool in_partial = !ro.restart.empty() &&
                          ResultFolder::run_folder_of_checkpoint(ro.restart) == out_abs &&
                          fs::absolute(ro.restart).lexically_normal().parent_path().parent_path() ==
                              ResultFolder::partial_of(out_abs);
  ResultFolder stage(ro.out_dir, ResultFolder::Kind::run, in_partial, ro.replace_partial);
  const fs::path ckdir = stage.dir() / "checkpoints";
  if (!ro.restart.empty() && !in_partial &&
      ResultFolder::run_folder_of_checkpoint(ro.restart) == out_abs)
    carry_earlier_outputs(out_abs, ckdir, sim->time(), st.time.dt);
  io::write_atomic(stage.dir() / "study.toml", "# the resolved study of this run (wingrock run " +
                                                   (stage.out() / "study.toml").string() +
                                                   " runs it again)\n" + st.resolved);
  // SIGINT or SIGTERM in a time-accurate run (steady start included) stops at the
  // next step with a checkpoint and the history so far.
  std::optional<InterruptGuard> guard;
  if (!st.solver.steady) guard.emplace();
  std::optional<Progress> bar;
  SimulationObservers obs;
  obs.steady_iteration = [&](int it, int max, double r) {
    if (ro.progress) ro.progress("steady", it, max, 0.0, 0.0);
    if (ro.quiet) return;
    if (!bar) bar.emplace(st.name + " steady", max, st.output.progress_every_s);
    bar->update(it, "res " + fmt(r));
  };
  // Harmonic balance: one bar a periodic flow, its share the residual drop reached.
  int bar_solve = 0;
  obs.harmonic_balance_iteration = [&](int solve, int it, double reached, double r) {
    if (ro.progress) ro.progress("harmonic-balance", it, st.harmonic_balance.max_iters, 0.0, 0.0);
    if (ro.quiet) return;
    if (solve != bar_solve) {
      bar.reset();
      bar_solve = solve;
      bar.emplace(st.name + " harmonic balance, flow solve " + std::to_string(solve), 1000,
                  st.output.progress_every_s);
    }
    bar->update(std::lround(1000.0 * reached),
                "iteration " + std::to_string(it) + " res " + fmt(r));
  };
  bool marching = false;
  // 3-D time-accurate runs: the primary vortices' cores at the stations, every
  // output.vortex_every steps (vortex.csv; Fig. 14's loops against the roll angle).
  // (Not by harmonic balance: it has no time steps; each instance's field is written.)
  const bool track_vortices = st.grid.mode == GridMode::three_d && !st.solver.steady &&
                              st.output.vortex_every > 0 &&
                              st.time_method != SimulationOptions::TimeMethod::harmonic_balance;
  std::ostringstream vortex_rows;
  vortex_rows.precision(9);
  std::vector<int> vortex_layers;
  if (track_vortices) {
    vortex_rows << "t,theta_deg";
    for (double x : st.output.stations) {
      vortex_layers.push_back(sim->solver().grid().layer_at(x));
      const std::string tag = station_tag(x);
      for (const char* side : {"left", "right"})
        for (const char* what : {"cp_min", "y", "z"})
          vortex_rows << ',' << tag << side << '_' << what;
    }
    vortex_rows << '\n';
  }
  // Snapshots at the roll's extremes (theta' changing sign) from output.extreme_snapshots_after on.
  double last_rate = 0.0;
  bool have_rate = false;
  std::vector<std::pair<double, std::string>> series;  // 3-D snapshots' fields, for ParaView
  auto field_snapshot = [&](const CoupledSimulation& s, double t, const std::string& prefix) {
    write_field_outputs(st, s.solver(), s.frame(), stage.dir(), prefix);
    if (!s.solver().grid().is_conical() && st.output.vtk) {
      series.emplace_back(t, prefix + "field.vtk");
      io::write_atomic(stage.dir() / "snapshots.pvd", io::pvd(series));
    }
  };
  obs.step = [&](long m, long n, const MarchState& ms) {
    if (st.output.extreme_snapshots_after >= 0.0 && ms.t >= st.output.extreme_snapshots_after) {
      if (have_rate && (ms.body.rate > 0.0) != (last_rate > 0.0)) {
        std::ostringstream tag;
        tag << std::fixed << std::setprecision(2) << rad2deg(ms.body.theta);
        field_snapshot(*sim, ms.t, time_tag("extreme_t", ms.t, "_theta") + tag.str() + "_");
      }
      last_rate = ms.body.rate;
      have_rate = true;
    }
    if (track_vortices && ms.step % st.output.vortex_every == 0) {
      vortex_rows << ms.t << ',' << rad2deg(ms.body.theta);
      for (int k : vortex_layers) {
        const analysis::VortexPair v = analysis::vortex_cores(sim->solver(), k);
        for (const analysis::VortexCore& c : {v.left, v.right})
          vortex_rows << ',' << c.cp << ',' << c.y << ',' << c.z;
      }
      vortex_rows << '\n';
    }
    if (ro.progress) ro.progress("unsteady", m, n, ms.t, rad2deg(ms.body.theta));
    if (ro.quiet) return;
    if (!marching) {
      marching = true;
      bar.reset();
      bar.emplace(st.name + " unsteady", n, st.output.progress_every_s);
    }
    bar->update(m, "t " + fmt(ms.t) + " theta " + fmt(rad2deg(ms.body.theta)) + " deg");
  };
  std::set<std::string> printed;  // warnings shown as they arose
  obs.stability_operation = [&](int n, int expected) {
    if (ro.progress) ro.progress("stability", n, expected, 0.0, 0.0);
    if (ro.quiet) return;
    if (!marching) {
      marching = true;
      bar.reset();
      bar.emplace(st.name + " stability", expected, st.output.progress_every_s);
    }
    bar->update(std::min(n, expected), "linearised march " + std::to_string(n));
  };
  obs.warning = [&printed, &ro](const std::string& line) {
    if (!ro.quiet) std::fprintf(stderr, "wingrock: note: %s\n", line.c_str());
    printed.insert(line);
  };
  obs.snapshot = [&](const CoupledSimulation& s, double t) {
    field_snapshot(s, t, time_tag("snapshot_t", t, "_"));
  };
  obs.checkpoint = [&](const CoupledSimulation& s, CheckpointReason why, double t) {
    // Each checkpoint carries its study, its run folder and the run's pieces so far.
    Checkpoint c = s.checkpoint();
    c.provenance.study_name = st.name;
    c.provenance.study = st.resolved;
    c.provenance.run_folder = out_abs.string();
    c.provenance.pieces = pieces;
    c.provenance.pieces.push_back(this_piece());
    switch (why) {
      case CheckpointReason::scheduled:
        write_checkpoint(ckdir / time_tag("t", t, ".ckpt"), c);
        break;
      case CheckpointReason::periodic:
        write_checkpoint(ckdir / "periodic.ckpt", c);
        break;
      case CheckpointReason::interrupted:
        write_checkpoint(ckdir / "interrupted.ckpt", c);
        break;
      case CheckpointReason::final:
        write_checkpoint(ckdir / "final.ckpt", c);
        break;
    }
  };
  sim->set_observers(obs);
  sim->set_schedule(st.schedule());
  RunStatus status = RunStatus::finished;
  try {
    status = sim->run(InterruptGuard::flag());
  } catch (const DivergenceError& e) {
    // What was computed stays in DIR.partial, apart from any finished result in DIR.
    bar.reset();
    const bool history = !st.solver.steady && sim->history().size() > 1;
    if (history) io::write_atomic(stage.dir() / "history.csv", history_csv(sim->history()));
    std::string where =
        history ? "; the history to there is in " + stage.dir().string() : std::string();
    if (fs::exists(ro.out_dir))
      where +=
          (history ? " (" : "; ") + ro.out_dir.string() + " is untouched" + (history ? ")" : "");
    throw DivergenceError(std::string(e.what()) + where, e.step(), e.residual());
  }
  if (status == RunStatus::interrupted) {
    bar.reset();
    io::write_atomic(stage.dir() / "history.csv", history_csv(sim->history()));
    if (track_vortices) io::write_atomic(stage.dir() / "vortex.csv", vortex_rows.str());
    const fs::path ck = fs::absolute(ckdir / "interrupted.ckpt");
    throw Interrupted(
        std::string(InterruptGuard::signal_number() == SIGTERM ? "terminated" : "interrupted") +
        " at t = " + std::to_string(sim->time()) + " (step " + std::to_string(sim->step()) +
        "); the partial history and the checkpoint are in " + stage.dir().string() +
        (fs::exists(ro.out_dir) ? " (" + ro.out_dir.string() + " is untouched)" : "") +
        "; continue with: " + command_name() + " run --restart " + ck.string());
  }
  bar.reset();
  const RunSummary r = sim->summary();
  for (const std::string& w : r.warnings)
    if (!printed.count(w) && !ro.quiet) std::fprintf(stderr, "wingrock: warning: %s\n", w.c_str());
  if (st.solver.steady)
    io::write_atomic(
        stage.dir() / "history.csv",
        convergence_csv(sim->steady_report().history, sim->steady_cn(), sim->steady_cr()));
  else
    io::write_atomic(stage.dir() / "history.csv", history_csv(sim->history()));
  // The run's plots are drawn together at the end, by a gnuplot a core.
  PlotBatch plots(stage.dir());
  write_field_outputs(st, sim->solver(), sim->frame(), stage.dir(), "", &plots);
  // Harmonic balance: each instance's field (instanceN_crossflow.vtk, ..._surface_cp.csv,
  // and their plots), at t_n = n T / N; the plain files are the steady start's.
  // Their plots are most of a short run's outputs: a gnuplot a plot cost about half the
  // run of a 2-degree forced roll's harmonic balance, one gnuplot for all of them a third.
  if (const HarmonicBalance* hb = sim->harmonic_balance())
    for (int n = 0; n < hb->instances(); ++n)
      write_field_outputs(st, hb->solver(n), hb->frame(n), stage.dir(),
                          "instance" + std::to_string(n) + "_", &plots);
  if (r.stability) write_mode_outputs(st, sim->solver(), *r.stability, stage.dir());
  if (track_vortices) {
    io::write_atomic(stage.dir() / "vortex.csv", vortex_rows.str());
    if (st.output.plots) {
      // The loops over the last cycle (of the limit cycle, if one was found).
      const double span = r.limit_cycle && r.limit_cycle->limit_cycle && r.limit_cycle->period > 0.0
                              ? 1.05 * r.limit_cycle->period
                              : 4.0;
      std::vector<std::string> tags;
      for (double x : st.output.stations) tags.push_back(station_tag(x));
      plots.add(vortex_script(st.name, tags, sim->time() - span));
    }
  }
  if (st.output.plots) {
    if (st.solver.steady) {
      plots.add(residual_script(st.name));
    } else {
      plots.add(time_history_script(st.name, sim->history().has_flaps()));
      plots.add(phase_plane_script(st.name));
      if (r.limit_cycle && r.limit_cycle->limit_cycle && r.limit_cycle->period > 0.0) {
        // The last whole cycle, from a downward zero crossing of theta (the paper's point 1).
        const RollHistory& h = sim->history();
        double t1 = -1.0;
        for (size_t n = h.size(); n-- > 1;)
          if (h.theta[n - 1] > 0.0 && h.theta[n] <= 0.0 && h.t[n] <= h.t.back() - 0.02) {
            t1 = h.t[n];
            break;
          }
        if (t1 > h.t.front() + r.limit_cycle->period)
          plots.add(cycle_script(st.name, t1 - r.limit_cycle->period, t1));
      }
      if (r.forced_roll && r.forced_roll->ok)
        plots.add(cr_loop_script(st.name, r.forced_roll->t_start, r.forced_roll->t_end,
                                 r.forced_roll->Cr_theta, r.forced_roll->Cr_thetadot,
                                 r.forced_roll->Cr_mean, st.motion.theta_deg));
    }
  }
  plots.draw();
  json sum = summary_object(st, r);
  if (!sim->continuation().empty()) {
    json stages = json::array();
    for (const auto& [a, rep] : sim->continuation())
      stages.push_back(
          {{"alpha_deg", a}, {"iterations", rep.iterations}, {"residual_drop", rep.drop()}});
    sum["continuation"] = stages;
  }
  // A restarted run summarises the whole run: the steps and wall time of all pieces.
  pieces.push_back(this_piece());
  if (!st.solver.steady) {
    long steps = 0;
    double wall = 0.0;
    json list = json::array();
    for (const RunPiece& p : pieces) {
      steps += p.steps;
      wall += p.wall_s;
      list.push_back(
          {{"t_start", p.t_start}, {"t_end", p.t_end}, {"steps", p.steps}, {"wall_s", p.wall_s}});
    }
    sum["steps"] = steps;
    sum["wall_s"] = wall;
    sum["pieces"] = list;
  }
  if (!st.notes.empty()) sum["notes"] = st.notes;
  const std::string text = sum.dump(2) + "\n";
  io::write_atomic(stage.dir() / "summary.json", text);
  // The interrupt checkpoint of an earlier piece is stale once the run has finished.
  std::error_code ec;
  fs::remove(ckdir / "interrupted.ckpt", ec);
  stage.commit();
  return text;
}

namespace {

// Every leaf key of a resolved study with its value as TOML text.
std::map<std::string, std::string> flatten(const std::string& resolved) {
  std::map<std::string, std::string> out;
  const toml::table root = toml::parse(resolved);
  std::function<void(const toml::table&, const std::string&)> walk = [&](const toml::table& t,
                                                                         const std::string& at) {
    for (auto&& [k, v] : t) {
      const std::string key = at.empty() ? std::string(k.str()) : at + "." + std::string(k.str());
      if (const toml::table* sub = v.as_table()) {
        walk(*sub, key);
        continue;
      }
      std::ostringstream os;
      v.visit([&os](auto&& x) {
        if constexpr (!toml::is_table<decltype(x)>) os << x;
      });
      out[key] = os.str();
    }
  };
  walk(root, "");
  return out;
}

bool starts_with(const std::string& s, const char* head) {
  return s.rfind(head, 0) == 0;
}

}  // namespace

void check_restart_compatible(const Study& before, const Study& now, double t) {
  const double eps = 0.5 * before.time.dt;
  // Flaps and kicks that act only after t leave the solution to t as it is.
  auto flaps_later = [&](const Study& s) {
    return !s.flaps.enabled || (s.flaps.law.t0 >= t - eps &&
                                (s.flaps.trigger_after < 0.0 || s.flaps.trigger_after >= t - eps));
  };
  auto kick_later = [&](const Study& s) {
    return s.disturbance.t < 0.0 || s.disturbance.t >= t - eps;
  };
  const auto a = flatten(before.resolved), b = flatten(now.resolved);
  std::set<std::string> keys;
  for (const auto& [k, v] : a) keys.insert(k);
  for (const auto& [k, v] : b) keys.insert(k);
  std::ostringstream when;
  when << t;
  for (const std::string& k : keys) {
    const auto ia = a.find(k), ib = b.find(k);
    const std::string va = ia == a.end() ? "(none)" : ia->second,
                      vb = ib == b.end() ? "(none)" : ib->second;
    if (va == vb) continue;
    if (starts_with(k, "output.") || k == "time.t_end" || k == "time.cycles") continue;
    if (starts_with(k, "flaps.") && flaps_later(before) && flaps_later(now)) continue;
    if (starts_with(k, "disturbance.") && kick_later(before) && kick_later(now)) continue;
    throw InputError(
        k,
        "the checkpoint's study has " + va + ", this one " + vb +
            ": a restart continues the solution computed to t = " + when.str() +
            ", so only time.t_end, output.* and flaps or a disturbance acting after it may change; "
            "start a new run for this study");
  }
  if (!(now.time.t_end > t - eps))
    throw InputError("time.t_end", "the run would end at " + std::to_string(now.time.t_end) +
                                       ", before the checkpoint's t = " + when.str());
}

RestartPlan plan_restart(const fs::path& checkpoint, const fs::path& study_file,
                         const std::vector<std::string>& overrides) {
  const CheckpointInfo info = read_checkpoint_info(checkpoint);
  const CheckpointProvenance& pv = info.provenance;
  RestartPlan plan;
  if (pv.study.empty()) {
    if (study_file.empty())
      throw InputError("--restart", checkpoint.string() + " is an older checkpoint (format " +
                                        std::to_string(info.version) +
                                        ") that does not carry its study: give the study file, " +
                                        command_name() + " run STUDY.toml --restart " +
                                        checkpoint.string());
    plan.study = load(study_file, overrides);
    plan.out_dir = fs::path("runs") / plan.study.name;
    return plan;
  }
  const Study before = parse(pv.study, pv.study_name, {});
  plan.study =
      study_file.empty() ? parse(pv.study, pv.study_name, overrides) : load(study_file, overrides);
  check_restart_compatible(before, plan.study, info.t);
  if (study_file.empty() || plan.study.name == before.name) {
    const fs::path here = ResultFolder::run_folder_of_checkpoint(checkpoint);
    plan.out_dir = !here.empty() ? here : fs::path(pv.run_folder);
  } else {
    plan.out_dir =
        fs::path("runs") / plan.study.name;  // another study continued from this one's state
  }
  plan.pieces = pv.pieces;
  return plan;
}

std::string result_line(const std::string& summary) {
  const json s = json::parse(summary);
  char line[400];
  auto num = [&](const char* k) {
    return s.contains(k) && s[k].is_number() ? s[k].get<double>() : 0.0;
  };
  if (s.contains("cycle_damping")) {
    // A free wing's cycle by harmonic balance.
    const int solves = static_cast<int>(num("cycle_evaluations"));
    // amplitude_deg is the roll's first harmonic; the peak (with the higher harmonics) is
    // what a march reports as its amplitude.
    if (s.value("limit_cycle", false))
      std::snprintf(line, sizeof line,
                    "limit cycle %.2f deg (first harmonic; peak %.2f), period %.4g, damping %.4g "
                    "(harmonic balance, %d flow solves)",
                    num("amplitude_deg"), num("amplitude_peak_deg"), num("period"),
                    num("cycle_damping"), solves);
    else
      std::snprintf(line, sizeof line,
                    "no limit cycle converged in %d flow solves of harmonic balance (last: %.3g "
                    "deg, frequency %.4g, "
                    "damping %.4g)",
                    solves, num("amplitude_deg"), num("frequency"), num("cycle_damping"));
  } else if (s.value("limit_cycle", false)) {
    std::snprintf(line, sizeof line, "limit cycle %.2f deg, period %.4g, from t = %.3g",
                  num("amplitude_deg"), num("period"), num("t_limit_cycle"));
  } else if (s.contains("Cr_thetadot")) {
    std::snprintf(line, sizeof line,
                  "forced roll: Cr_theta %.4g, Cr_thetadot %.4g, energy per cycle %.4g",
                  num("Cr_theta"), num("Cr_thetadot"), num("energy_per_cycle"));
  } else if (s.contains("flap_derivatives") && s["flap_derivatives"].is_object()) {
    const json& f = s["flap_derivatives"];
    std::snprintf(line, sizeof line, "flaps: Cr_delta %.4g, Cr_deltadot %.4g, Cr_mean %.3g",
                  f.value("Cr_delta", 0.0), f.value("Cr_deltadot", 0.0), f.value("Cr_mean", 0.0));
  } else if (s.contains("theta_final_deg")) {
    if (s.contains("growth_rate") && s["growth_rate"].is_number())
      std::snprintf(
          line, sizeof line,
          "no limit cycle; theta %.3g deg at the end, growth rate %.3g of the last cycles",
          num("theta_final_deg"), num("growth_rate"));
    else
      std::snprintf(line, sizeof line, "theta %.3g deg at the end; C_N %.4f, C_r %.3e",
                    num("theta_final_deg"), num("CN"), num("Cr"));
  } else if (s.contains("residual_drop")) {
    std::snprintf(line, sizeof line,
                  "steady flow: residual down %.2f orders in %d iterations; C_N %.4f, C_r %.3e",
                  num("residual_drop"), static_cast<int>(num("iterations")), num("CN"), num("Cr"));
  } else {
    std::snprintf(line, sizeof line, "C_N %.4f, C_r %.3e", num("CN"), num("Cr"));
  }
  return line;
}

}  // namespace wr::study
