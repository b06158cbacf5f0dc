#include "studies/run.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include <memory>
#include <optional>

#include "core/coupling/checkpoint.hpp"
#include "core/coupling/march.hpp"
#include "core/dynamics/limit_cycle.hpp"
#include "core/flow/analysis.hpp"
#include "core/io/output.hpp"
#include "core/theory/theory.hpp"
#include "studies/plots.hpp"
#include "studies/progress.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace wr::study {

namespace {

std::atomic<bool> g_interrupt{false};
extern "C" void on_sigint(int) { g_interrupt.store(true); }

// Installs the SIGINT handler for the lifetime of a time march.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupt.store(false);
    previous_ = std::signal(SIGINT, on_sigint);
  }
  ~InterruptGuard() { std::signal(SIGINT, previous_); }

 private:
  void (*previous_)(int);
};

class Staging {
 public:
  explicit Staging(const fs::path& out) : out_(out) {
    fs::create_directories(out_);
    dir_ = out_ / (".staging-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Staging() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& dir() const { return dir_; }
  void commit() {
    for (const auto& e : fs::directory_iterator(dir_)) {
      const fs::path target = out_ / e.path().filename();
      if (fs::is_directory(target)) fs::remove_all(target);
      fs::rename(e.path(), target);
    }
  }

 private:
  fs::path out_, dir_;
};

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

void write_field_outputs(const Study& st, const FlowSolver& solver, const RollState& rs, const fs::path& dir,
                         const std::string& prefix) {
  io::write_atomic(dir / (prefix + "surface_cp.csv"), io::surface_cp_csv(solver.surface_cp()));
  if (st.output.vtk) io::write_atomic(dir / (prefix + "crossflow.vtk"), io::vtk_crossflow(solver, rs));
  io::write_atomic(dir / (prefix + "crossflow.dat"), io::crossflow_table(solver, rs));
  if (st.output.plots) {
    const double w = 1.6 * st.geometry.semi_span() + 0.02;
    const double vs = 0.15 * w / st.flow.mach;
    std::string title = st.name;
    if (!prefix.empty()) title.append(" ").append(prefix);
    gnuplot(dir, surface_cp_script(title, prefix));
    gnuplot(dir, crossflow_script(title, w, vs, prefix));
  }
}

// One history row: t, theta_deg, theta_dot_deg, theta_ddot_deg, Cr, Cn, subiteration_drop.
void history_row(std::ostringstream& os, const MarchState& m, bool flaps) {
  os << m.t << ',' << rad2deg(m.body.theta) << ',' << rad2deg(m.body.rate) << ',' << rad2deg(m.body.acceleration)
     << ',' << m.cr << ',' << m.cn << ',' << m.last_drop;
  if (flaps) os << ',' << rad2deg(m.flap.angle) << ',' << rad2deg(m.flap.rate) << ',' << rad2deg(m.flap.acceleration);
  os << '\n';
}

const char* kHistoryHeader = "t,theta_deg,theta_dot_deg,theta_ddot_deg,Cr,Cn,subiteration_drop";
const char* kFlapColumns = ",theta21_deg,theta21_dot_deg,theta21_ddot_deg";

// An uncontrolled run's history continued by a controlled one gains zero flap columns.
std::string with_flap_columns(const std::string& history) {
  std::istringstream in(history);
  std::ostringstream out;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first && line.find("theta21_deg") != std::string::npos) return history;
    out << line << (first ? kFlapColumns : ",0,0,0") << '\n';
    first = false;
  }
  return out.str();
}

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

// The signature is that of the undeformed grid, which a restarted study rebuilds.
Checkpoint make_checkpoint(const FlowSolver& solver, const CoupledMarch& march, const std::string& history,
                           const FlapDeformer* deformer, std::uint64_t base_signature) {
  Checkpoint c;
  if (deformer) {
    c.flaps = true;
    c.points = solver.grid().points();
    c.deformation = deformer->snapshot();
  }
  c.march = march.state();
  c.flow = solver.snapshot();
  c.ni = solver.grid().ni();
  c.nj = solver.grid().nj();
  c.nk = solver.grid().nk();
  c.grid_signature = base_signature;
  c.history = history;
  return c;
}

}  // namespace

std::string run(const Study& st, const RunOptions& ro) {
  st.validate();
  Grid grid = Grid::conical(st.geometry, st.grid);
  const Grid base = grid;
  const std::uint64_t base_signature = grid_signature(base);
  FlowSolver solver(grid, st.flow, st.solver);
  // Flaps: mass properties, and a check before any step that the largest
  // deflection does not fold the grid (the flap swung out over a quarter period).
  WingFlapProperties flap_mass;
  std::unique_ptr<FlapDeformer> deformer;
  if (st.flaps.enabled) {
    flap_mass = st.flaps.mass_set ? st.flaps.mass
                                  : WingFlapProperties::uniform_plate(st.dynamics.roll.inertia, st.geometry.semi_span(),
                                                                      st.flaps.deformation.hinge_fraction);
    FlapDeformer probe(base, st.geometry.semi_span(), st.flow.mach, st.flaps.deformation);
    const int ramp = 200;
    for (int n = 1; n <= ramp; ++n)
      probe.advance(st.flaps.law.amplitude * std::sin(0.5 * kPi * n / ramp), st.time.dt);
    Grid trial = base;
    try {
      trial.move_points(probe.points());
    } catch (const std::runtime_error& e) {
      throw InputError("flaps.amplitude_deg", "a deflection of " + std::to_string(rad2deg(st.flaps.law.amplitude)) +
                                                  " degrees folds the grid (" + e.what() + ")");
    }
    deformer = std::make_unique<FlapDeformer>(base, st.geometry.semi_span(), st.flow.mach, st.flaps.deformation);
  }
  const bool free_roll = st.motion.kind == MotionKind::free_roll;
  const RollMotion body0{deg2rad(st.dynamics.theta0_deg), deg2rad(st.dynamics.theta_dot0_deg), 0.0};
  // The steady start holds the wing still at its initial angle (released at t = 0).
  const RollState s0 = free_roll ? RollState{body0.theta, 0.0} : st.motion.at(0.0);

  // A restart is checked before anything is written.
  Checkpoint restart;
  const bool restarting = !ro.restart.empty();
  if (restarting) {
    if (st.solver.steady) throw InputError("--restart", "needs a time-accurate study (solver.steady = false)");
    restart = read_checkpoint(ro.restart, grid);
    if (restart.flaps && !st.flaps.enabled)
      throw InputError("--restart", "the checkpoint has moving flaps; the study has none (flaps.enabled)");
  }

  Staging stage(ro.out_dir);
  // Ctrl-C in a time-accurate run (steady start included) stops at the next step
  // with a checkpoint and the history so far.
  std::optional<InterruptGuard> guard;
  if (!st.solver.steady && !ro.evaluation) guard.emplace();
  const auto t_start = std::chrono::steady_clock::now();
  json sum;
  sum["study"] = st.name;
  sum["cells"] = grid.cells();
  sum["mode"] = st.mode;
  sum["reference_area"] = st.reference.area;
  sum["reference_length"] = st.reference.length;

  std::ostringstream hist;
  hist.precision(12);
  SteadyReport rep;
  long steps = 0;
  if (!restarting) {
    solver.set_uniform(st.flow.state(s0.theta));
    if (st.perturbation != 0.0) solver.perturb_antisymmetric(st.perturbation);
    Progress bar(st.name + " steady", st.solver.max_iters);
    std::vector<Loads> loads;
    rep = solver.solve_steady(s0, [&](int it, double r) {
      bar.update(it + 1, "res " + fmt(r));
      if (st.solver.steady) loads.push_back(solver.loads(s0, st.reference));
    });
    if (st.solver.steady) {
      hist << "iteration,residual,Cn,Cr\n";
      for (size_t n = 0; n < loads.size(); ++n)
        hist << n + 1 << ',' << rep.history[n] << ',' << loads[n].CN << ',' << loads[n].Cr << '\n';
    }
    sum["residual_drop"] = rep.drop();
    sum["iterations"] = rep.iterations;
    steps = rep.iterations;
    const double asym0 = analysis::wall_asymmetry(solver);
    sum["steady_start_symmetric"] = asym0 < 1e-6;
    if (free_roll && !st.solver.steady) {
      const Loads L0 = solver.loads(s0, st.reference);
      sum["steady_start_Cr"] = L0.Cr;
      if (asym0 < 1e-6 && body0.theta == 0.0 && body0.rate == 0.0)
        std::fprintf(stderr,
                     "wingrock: note: the steady flow at theta = 0 is symmetric (C_r = %.2e) and the wing starts at "
                     "rest: nothing will set it rolling; set dynamics.theta0_deg or theta_dot0_deg\n",
                     L0.Cr);
    }
  }

  RollState s_end = s0;
  if (free_roll)
    sum["dynamics"] = {{"inertia", st.dynamics.roll.inertia}, {"damping", st.dynamics.roll.damping},
                       {"stiffness", st.dynamics.roll.stiffness}, {"coupling", st.dynamics.coupling}};
  if (!st.solver.steady) {
    CoupledMarch march(solver, st.reference, st.time.dt);
    if (free_roll)
      march.set_free_roll(st.dynamics.roll,
                          st.dynamics.coupling == "subiterated" ? Coupling::subiterated : Coupling::paper);
    else
      march.set_prescribed([&](double t) {
        double acc = 0.0;
        const RollState s = st.motion.at(t, &acc);
        return RollMotion{s.theta, s.rate, acc};
      });
    std::vector<double> ts, ths;
    if (restarting) {
      solver.restore(restart.flow);
      march.restore(restart.march);
      hist << (st.flaps.enabled ? with_flap_columns(restart.history) : restart.history);
      // The history rows before the checkpoint feed the limit-cycle analysis too.
      std::istringstream in(restart.history);
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        std::istringstream ls(line);
        double t = 0.0, th = 0.0;
        char comma;
        ls >> t >> comma >> th;
        ts.push_back(t);
        ths.push_back(th);
      }
    } else {
      march.start(body0);
      hist << kHistoryHeader << (st.flaps.enabled ? kFlapColumns : "") << '\n';
      history_row(hist, march.state(), st.flaps.enabled);
      ts.push_back(0.0);
      ths.push_back(rad2deg(march.state().body.theta));
    }
    double flap_effort = 0.0, flap_max = 0.0, nd_worst = 0.0;
    DeformationReport last_nd;
    if (st.flaps.enabled) {
      solver.begin_grid_motion();
      march.set_flaps(st.flaps.law, flap_mass, st.flaps.model, [&](double, const FlapMotion& f) {
        if (st.flaps.deformation.pressure_coefficient > 0.0) deformer->set_pressure(point_pressure(solver));
        last_nd = deformer->advance(f.angle, st.time.dt);
        const Grid before = grid;
        grid.move_points(deformer->points());
        solver.grid_moved(swept_volumes(before, grid));
      });
      if (st.flaps.trigger_after >= 0.0) march.set_flap_trigger(st.flaps.trigger_after);
      if (restarting && restart.flaps) {
        // Continue a controlled run: the deformed grid, the deformation, the law's start.
        grid.move_points(restart.points);
        deformer->restore(restart.deformation);
        march.restore(restart.march);
      }
      sum["flap_mass"] = {{"ixx1", flap_mass.ixx1}, {"ixx2", flap_mass.ixx2}, {"m2", flap_mass.m2},
                          {"l1", flap_mass.l1}, {"l2", flap_mass.l2}};
    }
    const long n = std::lround(st.time.t_end / st.time.dt);
    const fs::path ckdir = ro.out_dir / "checkpoints";
    auto step_of = [&](double t) { return std::lround(t / st.time.dt); };
    const long disturb_step = st.disturbance.t >= 0.0 ? step_of(st.disturbance.t) : -1;
    Progress bar(st.name + " unsteady", ro.evaluation ? 0 : n);
    const long first = march.state().step;
    const auto t_march = std::chrono::steady_clock::now();
    const std::clock_t cpu_march = std::clock();
    for (long m = first + 1; m <= n; ++m) {
      if (m - 1 == disturb_step)
        march.disturb(deg2rad(st.disturbance.theta_deg), deg2rad(st.disturbance.theta_dot_deg));
      march.advance();
      const MarchState& ms = march.state();
      history_row(hist, ms, st.flaps.enabled);
      if (st.flaps.enabled) {
        flap_effort += ms.flap.angle * ms.flap.angle * st.time.dt;
        flap_max = std::max(flap_max, std::abs(ms.flap.angle));
        nd_worst = std::max(nd_worst, last_nd.residual_last);
      }
      ts.push_back(ms.t);
      ths.push_back(rad2deg(ms.body.theta));
      if (!ro.evaluation) bar.update(m, "t " + fmt(ms.t) + " theta " + fmt(rad2deg(ms.body.theta)) + " deg");
      if (ro.stop && ro.stop->load()) throw Interrupted("evaluation abandoned at t = " + std::to_string(ms.t));
      for (double tc : st.output.checkpoints)
        if (step_of(tc) == m)
          write_checkpoint(ckdir / time_tag("t", ms.t, ".ckpt"), make_checkpoint(solver, march, hist.str(), deformer.get(), base_signature));
      for (double tsn : st.output.snapshots)
        if (step_of(tsn) == m)
          write_field_outputs(st, solver, march.frame(), stage.dir(), time_tag("snapshot_t", ms.t, "_"));
      if (g_interrupt.load()) {
        const fs::path ck = ckdir / "interrupted.ckpt";
        write_checkpoint(ck, make_checkpoint(solver, march, hist.str(), deformer.get(), base_signature));
        io::write_atomic(stage.dir() / "history.csv", hist.str());
        stage.commit();
        throw Interrupted("interrupted at t = " + std::to_string(ms.t) + " (step " + std::to_string(m) +
                          "); history and checkpoint written; continue with --restart " + ck.string());
      }
    }
    if (!ro.evaluation)
      write_checkpoint(ckdir / "final.ckpt", make_checkpoint(solver, march, hist.str(), deformer.get(), base_signature));
    steps = n - first;
    sum["march_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_march).count();
    // CPU time of the march (all threads): steadier than wall time on a shared machine.
    sum["march_cpu_s"] = static_cast<double>(std::clock() - cpu_march) / CLOCKS_PER_SEC;
    s_end = march.frame();
    const LimitCycle lc = analyse_limit_cycle(ts, ths);
    sum["limit_cycle"] = lc.limit_cycle;
    sum["t_limit_cycle"] = lc.t_limit_cycle;
    sum["theta_max_deg"] = lc.theta_max;
    sum["theta_min_deg"] = lc.theta_min;
    sum["theta_mean_deg"] = lc.theta_mean;
    sum["amplitude_deg"] = lc.amplitude;
    sum["period"] = lc.period;
    sum["frequency"] = lc.frequency;
    sum["cycles"] = lc.cycles;
    sum["theta_final_deg"] = ths.back();
    if (st.flaps.enabled) {
      sum["flap_effort"] = flap_effort;
      sum["flap_t0"] = march.flap_start();
      sum["flap_max_deg"] = rad2deg(flap_max);
      sum["nd_residual_max"] = nd_worst;
      const GridQuality q = grid_quality(grid, base);
      sum["grid_min_volume_ratio"] = q.min_volume_ratio;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const Loads L = solver.loads(s_end, st.reference);
  sum["steps"] = steps;
  sum["wall_s"] = wall;
  const double sweeps = st.solver.steady ? 1.0 : st.solver.subiterations;
  sum["cell_steps_per_s"] = static_cast<double>(grid.cells()) * static_cast<double>(steps) * sweeps / wall;
  sum["CN"] = L.CN;
  sum["Cr"] = L.Cr;
  sum["CY"] = L.CY;
  const double asym = analysis::wall_asymmetry(solver);
  sum["wall_cp_asymmetry"] = asym;
  sum["symmetric"] = asym < 1e-6;
  if (st.geometry.body == Body::cone && std::abs(st.flow.alpha_deg) < 1e-12) {
    sum["cone_surface_cp"] = analysis::mean_surface_cp(solver);
    sum["shock_angle_deg"] = rad2deg(analysis::conical_shock_angle(solver));
    const auto tm = theory::taylor_maccoll(st.flow.mach, deg2rad(st.geometry.cone_half_angle_deg), st.flow.gamma);
    if (tm.ok) sum["taylor_maccoll"] = {{"surface_cp", tm.surface_cp}, {"shock_angle_deg", rad2deg(tm.shock_angle)}};
  }

  io::write_atomic(stage.dir() / "history.csv", hist.str());
  if (!ro.evaluation) write_field_outputs(st, solver, s_end, stage.dir(), "");
  if (st.output.plots && !ro.evaluation) {
    if (st.solver.steady) {
      gnuplot(stage.dir(), residual_script(st.name));
    } else {
      gnuplot(stage.dir(), time_history_script(st.name));
      gnuplot(stage.dir(), phase_plane_script(st.name));
    }
  }
  const std::string text = sum.dump(2) + "\n";
  io::write_atomic(stage.dir() / "summary.json", text);
  stage.commit();
  return text;
}

}  // namespace wr::study
