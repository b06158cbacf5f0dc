#include "studies/run.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/flow/analysis.hpp"
#include "core/io/output.hpp"
#include "core/theory/theory.hpp"
#include "studies/plots.hpp"
#include "studies/progress.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace wr::study {

namespace {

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
    for (const auto& e : fs::directory_iterator(dir_)) fs::rename(e.path(), out_ / e.path().filename());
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

void write_field_outputs(const Study& st, const FlowSolver& solver, const RollState& rs, const fs::path& dir,
                         bool plots) {
  io::write_atomic(dir / "surface_cp.csv", io::surface_cp_csv(solver.surface_cp()));
  if (st.vtk) io::write_atomic(dir / "crossflow.vtk", io::vtk_crossflow(solver, rs));
  io::write_atomic(dir / "crossflow.dat", io::crossflow_table(solver, rs));
  if (plots) {
    const double w = 1.6 * st.geometry.semi_span() + 0.02;
    const double vs = 0.15 * w / st.flow.mach;
    gnuplot(dir, surface_cp_script(st.name));
    gnuplot(dir, crossflow_script(st.name, w, vs));
  }
}

}  // namespace

std::string run(const Study& st, const RunOptions& ro) {
  st.validate();
  const Grid grid = Grid::conical(st.geometry, st.grid);
  FlowSolver solver(grid, st.flow, st.solver);
  const bool free_roll = st.motion.kind == MotionKind::free_roll;
  RollMotion body{deg2rad(st.dynamics.theta0_deg), deg2rad(st.dynamics.theta_dot0_deg), 0.0};
  // The steady start holds the wing still at theta0 (the release happens at t = 0).
  const RollState s0 = free_roll ? RollState{body.theta, 0.0} : st.motion.at(0.0);
  solver.set_uniform(st.flow.state(s0.theta));
  if (st.perturbation != 0.0) solver.perturb_antisymmetric(st.perturbation);

  Staging stage(ro.out_dir);
  const auto t_start = std::chrono::steady_clock::now();
  json sum;
  sum["study"] = st.name;
  sum["cells"] = grid.cells();
  sum["mode"] = st.mode;
  sum["reference_area"] = st.reference.area;
  sum["reference_length"] = st.reference.length;

  // Steady solution (the whole run when steady, the start of an unsteady run otherwise).
  std::ostringstream hist;
  hist.precision(12);
  SteadyReport rep;
  {
    SolverOptions so = st.solver;
    Progress bar(st.name + " steady", so.max_iters);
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
  }
  sum["residual_drop"] = rep.drop();
  sum["iterations"] = rep.iterations;
  long steps = rep.iterations;

  RollState s_end = s0;
  if (!st.solver.steady) {
    hist << "t,theta_deg,theta_dot_deg,theta_ddot_deg,Cr,Cn,subiteration_drop\n";
    const long n = std::lround(st.time.t_end / st.time.dt);
    Progress bar(st.name + " unsteady", n);
    double acc0 = 0.0;
    RollState a = st.motion.at(0.0, &acc0);
    Loads L0 = solver.loads(a, st.reference);
    if (free_roll) {
      a = RollState{body.theta, body.rate};
      acc0 = body.acceleration = st.dynamics.roll.acceleration(body.theta, body.rate, L0.Cr);
    }
    hist << 0.0 << ',' << rad2deg(a.theta) << ',' << rad2deg(a.rate) << ',' << rad2deg(acc0) << ',' << L0.Cr << ','
         << L0.CN << ",0\n";
    double cr_latest = L0.Cr;
    for (long m = 1; m <= n; ++m) {
      const double t = static_cast<double>(m) * st.time.dt;
      double acc = 0.0;
      RollState s;
      if (free_roll) {
        // The paper's coupling: RK4 over dt with the latest C_r, then the flow step.
        body = rk4_step(st.dynamics.roll, body, t - st.time.dt, st.time.dt, [&](double) { return cr_latest; });
        s = RollState{body.theta, body.rate};
        acc = body.acceleration;
      } else {
        s = st.motion.at(t, &acc);
      }
      const double drop = solver.unsteady_step(st.time.dt, s);
      const Loads L = solver.loads(s, st.reference);
      cr_latest = L.Cr;
      hist << t << ',' << rad2deg(s.theta) << ',' << rad2deg(s.rate) << ',' << rad2deg(acc) << ',' << L.Cr << ','
           << L.CN << ',' << drop << '\n';
      bar.update(m, "t " + fmt(t) + " theta " + fmt(rad2deg(s.theta)));
      s_end = s;
    }
    steps = n;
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
  write_field_outputs(st, solver, s_end, stage.dir(), st.plots);
  if (st.plots) gnuplot(stage.dir(), st.solver.steady ? residual_script(st.name) : time_history_script(st.name));
  const std::string text = sum.dump(2) + "\n";
  io::write_atomic(stage.dir() / "summary.json", text);
  stage.commit();
  return text;
}

void bench(int ni, int nj, int iterations, int threads) {
  GeometryOptions geo;
  GridOptions go;
  go.ni = ni;
  go.nj = nj;
  const Grid grid = Grid::conical(geo, go);
  FlowConditions fc;
  SolverOptions so;
  const int maxt = omp_get_max_threads();
  std::vector<int> counts = {1};
  if (threads > 1 || (threads == 0 && maxt > 1)) counts.push_back(threads > 0 ? threads : maxt);
  for (int nt : counts) {
    omp_set_num_threads(nt);
    FlowSolver solver(grid, fc, so);
    RollState s;
    for (int it = 0; it < 20; ++it) solver.steady_iteration(s);  // warm-up and leave the start transient
    const auto t0 = std::chrono::steady_clock::now();
    for (int it = 0; it < iterations; ++it) solver.steady_iteration(s);
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cs = static_cast<double>(grid.cells()) * iterations / el;
    std::printf("grid %d x %d x 2 (%ld cells), threads %d: %.3e cell-steps/s, %.3f us per cell per iteration\n",
                ni, nj, grid.cells(), nt, cs, 1e6 / cs);
  }
}

}  // namespace wr::study
