#include "studies/tune_verb.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "core/coupling/checkpoint.hpp"
#include "core/io/history.hpp"
#include "core/io/output.hpp"
#include "fitting/equation_error.hpp"
#include "fitting/history.hpp"
#include "fitting/model_file.hpp"
#include "fitting/reduced_flap.hpp"
#include "optim/tuner.hpp"
#include "optim/tuning_study.hpp"
#include "studies/interrupt.hpp"
#include "studies/plots.hpp"
#include "studies/progress.hpp"
#include "studies/provenance.hpp"
#include "studies/ranks.hpp"
#include "studies/run.hpp"
#include "studies/study.hpp"
#include "studies/study_files.hpp"
#include "studies/toml_reader.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace wr::study {

namespace {

// The [tune] section: the study's settings plus where its inputs come from.
struct TuneSettings : optim::TuningSettings {
  fs::path checkpoint;           // empty: computed into OUT/base
  std::string training_history;  // "base" (OUT/base/history.csv) or a history.csv; empty: none
  fs::path model;                // a reduced model from an earlier study (skips training)
};

TuneSettings read_tune(TomlReader& r, const Study& st) {
  TuneSettings s;
  std::string ck;
  if (r.text("tune.checkpoint", ck)) s.checkpoint = ck;
  s.t0 = st.flaps.law.t0;
  r.number("tune.t0", s.t0);
  std::vector<double> win;
  r.numbers("tune.window", win, 2, "[t_start, t_end]");
  s.objective.t0 = s.t0;
  s.objective.start = win.empty() ? s.t0 : win[0];
  s.objective.end = win.empty() ? st.time.t_end : win[1];
  r.number("tune.band_deg", s.objective.band_deg);
  r.number("tune.max_angle_deg", s.objective.max_angle_deg);
  r.number("tune.max_rate_deg", s.objective.max_rate_deg);
  std::vector<std::string> laws;
  if (r.texts("tune.laws", laws)) {
    s.laws.clear();
    for (const auto& l : laws) s.laws.push_back(optim::parse_law(l, "tune.laws"));
  }
  std::string alg = "bobyqa", local = "bobyqa", ralg = "mlsl", falg = "cobyla";
  r.text("tune.algorithm", alg);
  r.text("tune.refine_algorithm", falg);
  r.text("tune.local_algorithm", local);
  r.text("tune.reduced_algorithm", ralg);
  s.refine_algorithm = optim::parse_algorithm(falg, "tune.refine_algorithm");
  s.coupled.algorithm = optim::parse_algorithm(alg, "tune.algorithm");
  s.coupled.local = optim::parse_algorithm(local, "tune.local_algorithm");
  s.reduced.algorithm = optim::parse_algorithm(ralg, "tune.reduced_algorithm");
  s.reduced.local = s.coupled.local;
  s.coupled.max_evaluations = 14;
  s.reduced.max_evaluations = 3000;
  r.integer("tune.max_evaluations", s.coupled.max_evaluations, 0, 1000000);
  r.integer("tune.reduced_evaluations", s.reduced.max_evaluations, 0, 1000000);
  r.integer("tune.refine_evaluations", s.refine_evaluations, 0, 1000000);
  r.integer("tune.doe_points", s.doe_points, 0, 1000000);
  r.integer("tune.starts", s.starts, 0, 1000000);
  r.integer("tune.reduced_doe_points", s.reduced_doe, 0, 1000000);
  r.integer("tune.reduced_starts", s.reduced_starts, 0, 1000000);
  r.number("tune.refine_step", s.refine_step);
  r.number("tune.max_time_s", s.coupled.max_time_s);
  r.number("tune.xtol_rel", s.coupled.xtol_rel);
  r.number("tune.ftol_rel", s.coupled.ftol_rel);
  r.number("tune.initial_step", s.coupled.initial_step);
  r.number("tune.failure_penalty", s.coupled.failure_penalty);
  s.reduced.xtol_rel = 1e-4;
  s.reduced.ftol_rel = 1e-8;
  s.reduced.failure_penalty = s.coupled.failure_penalty;
  int seed = 1;
  r.integer("tune.seed", seed, 0, 1000000);
  s.coupled.seed = s.reduced.seed = static_cast<unsigned>(seed);
  r.integer("tune.parallel", s.parallel, 0, 1000000);
  r.choice("tune.fidelity", s.fidelity,
           {{"coupled", optim::Fidelity::coupled},
            {"reduced", optim::Fidelity::reduced},
            {"multi", optim::Fidelity::multi}});
  r.numbers("tune.training_frequencies", s.training_frequencies, 0, "[4.0, 8.0]");
  r.number("tune.training_amplitude_deg", s.training_amplitude_deg);
  if (r.integers("tune.model_terms", s.model_terms) && s.model_terms.empty())
    throw InputError("tune.model_terms", "expected a list of term numbers (1-12 wing, 13-15 flap)");
  std::string model;
  if (r.text("tune.model", model)) s.model = model;
  r.text("tune.training_history", s.training_history);
  for (int k = 0;; ++k) {
    const std::string at = "tune.condition[" + std::to_string(k) + "]";
    if (!r.has(at)) break;
    optim::Condition c;
    r.text(at + ".name", c.name);
    double v = 0.0;
    if (r.number(at + ".alpha_deg", v)) c.alpha_deg = v;
    if (r.number(at + ".stiffness", v)) c.stiffness = v;
    if (r.number(at + ".inertia", v)) c.inertia = v;
    if (r.number(at + ".damping", v)) c.damping = v;
    s.conditions.push_back(c);
  }
  r.choice("tune.robust", s.robust,
           {{"worst", optim::Robust::worst}, {"mean", optim::Robust::mean}});
  if (!s.training_history.empty() && s.training_history != "base" &&
      !fs::exists(s.training_history))
    throw InputError("tune.training_history", "no history " + s.training_history);
  if (s.training_history == "base" && !s.checkpoint.empty())
    throw InputError("tune.training_history",
                     "\"base\" is the run the study computes when tune.checkpoint is absent; "
                     "give the uncontrolled history's file instead");
  auto range = [&](const char* k, optim::Range& out) {
    std::vector<double> v;
    if (r.numbers(std::string("tune.bounds.") + k, v, 2, "[lower, upper]")) out = {v[0], v[1]};
  };
  range("amplitude_deg", s.bounds.amplitude_deg);
  range("frequency", s.bounds.frequency);
  range("rate", s.bounds.rate);
  range("delay", s.bounds.delay);
  range("kp", s.bounds.kp);
  range("kd", s.bounds.kd);
  range("ki", s.bounds.ki);
  // The feedback law's hardware: the study's own (flaps.law = "feedback"), else tune.feedback.*;
  // an actuator without an angle limit saturates at the objective's tune.max_angle_deg.
  FeedbackGains& hw = s.bounds.hardware;
  hw = st.flaps.gains;
  r.number("tune.feedback.delay", hw.delay);
  r.number("tune.feedback.lag", hw.lag);
  double a_deg = rad2deg(hw.max_angle), r_deg = rad2deg(hw.max_rate);
  r.number("tune.feedback.max_angle_deg", a_deg);
  r.number("tune.feedback.max_rate_deg", r_deg);
  if (!std::isfinite(a_deg) && std::isfinite(s.objective.max_angle_deg))
    a_deg = s.objective.max_angle_deg;
  if (!std::isfinite(r_deg) && std::isfinite(s.objective.max_rate_deg))
    r_deg = s.objective.max_rate_deg;
  hw.max_angle = deg2rad(a_deg);
  hw.max_rate = deg2rad(r_deg);
  try {
    hw.validate();
  } catch (const InputError& e) {  // name the tune key
    const std::string k = e.key();
    const std::string detail = std::string(e.what()).substr(k.size() + 2);
    throw InputError(k.rfind("flaps.", 0) == 0 ? "tune.feedback." + k.substr(6) : k, detail);
  }
  r.number("tune.weights.amplitude", s.objective.w_amplitude);
  r.number("tune.weights.rms", s.objective.w_rms);
  r.number("tune.weights.settling", s.objective.w_settling);
  r.number("tune.weights.mean", s.objective.w_mean);
  r.number("tune.weights.effort", s.objective.w_effort);
  r.number("tune.weights.peak_flap", s.objective.w_peak_flap);
  r.reject_unknown();
  s.bounds.t0 = s.t0;
  s.validate(st.time.t_end);  // checks that need no simulation
  return s;
}

std::string time_tag(double t) {
  std::ostringstream os;
  os << "t" << std::fixed;
  os.precision(4);
  os << t << ".ckpt";
  return os.str();
}

json parts_json(const optim::Parts& p) {
  return {{"objective", p.objective},
          {"amplitude_deg", p.amplitude_deg},
          {"rms_deg", p.rms_deg},
          {"settling_time", p.settling_time},
          {"mean_deg", p.mean_deg},
          {"effort", p.effort},
          {"peak_flap_deg", p.peak_flap_deg}};
}

json law_json(const optim::FlapControl& c, double t0) {
  if (c.feedback) {
    const FeedbackGains& g = c.gains;
    return {
        {"decay", "feedback"},
        {"kp", g.kp},
        {"kd", g.kd},
        {"ki", g.ki},
        {"delay", g.delay},
        {"lag", g.lag},
        {"max_angle_deg", std::isfinite(g.max_angle) ? json(rad2deg(g.max_angle)) : json(nullptr)},
        {"max_rate_deg", std::isfinite(g.max_rate) ? json(rad2deg(g.max_rate)) : json(nullptr)}};
  }
  const FlapLaw& l = c.law;
  json j = {{"decay", optim::decay_name(l.decay)},
            {"amplitude_deg", rad2deg(l.amplitude)},
            {"frequency", l.frequency},
            {"delay", l.t0 - t0}};
  if (l.decay == FlapDecay::decaying) j["rate"] = l.rate;
  if (l.decay == FlapDecay::exponential) j["rate"] = 1.0 / l.tau;
  return j;
}

std::string law_text(const optim::FlapControl& c, double t0) {
  std::ostringstream os;
  os.precision(4);
  if (c.feedback) {
    os << "feedback Kp " << c.gains.kp << ", Kd " << c.gains.kd << ", Ki " << c.gains.ki;
    return os.str();
  }
  const FlapLaw& l = c.law;
  os << optim::decay_name(l.decay) << " A " << rad2deg(l.amplitude) << " deg, k " << l.frequency;
  if (l.decay == FlapDecay::decaying) os << ", r " << l.rate;
  if (l.decay == FlapDecay::exponential) os << ", r " << 1.0 / l.tau;
  os << ", delay " << l.t0 - t0;
  return os.str();
}

}  // namespace

namespace {
std::string run_tune_body(const TuneCommand& c);
}

std::string run_tune(const TuneCommand& c) {
  try {
    return run_tune_body(c);
  } catch (const Interrupted&) {
    // Whichever evaluation SIGINT abandoned, the study as a whole stopped.
    throw Interrupted(
        "tuning interrupted; the journal keeps every finished evaluation: continue with --resume");
  }
}

namespace {

// Where the uncontrolled checkpoint at t0 is (given, or OUT/<base_dir>/checkpoints).
fs::path start_checkpoint_file(const TuneSettings& ts, const fs::path& out,
                               const std::string& base_dir) {
  if (base_dir == "base" && !ts.checkpoint.empty()) return ts.checkpoint;
  return out / base_dir / "checkpoints" / time_tag(ts.t0);
}

// The uncontrolled checkpoint at t0: tune.checkpoint, or computed once into OUT/<base>
// (a robust design's condition that changes the flow gets its own, base-<name>);
// checked against the study's grid and t0.

Checkpoint start_checkpoint(const Study& st, const TuneSettings& ts, const fs::path& out,
                            const std::string& name, const std::string& base_dir = "base") {
  const Grid grid = Grid::make(st.geometry, st.grid);
  fs::path ckpt = base_dir == "base" ? ts.checkpoint : fs::path();
  if (!ckpt.empty()) {
    if (!fs::exists(ckpt))
      throw InputError("tune.checkpoint",
                       "no checkpoint " + ckpt.string() +
                           " (run the uncontrolled study to t0 first, or leave the key out "
                           "to have the study compute it)");
  } else {
    ckpt = start_checkpoint_file(ts, out, base_dir);
    if (!fs::exists(ckpt)) {
      Study base = st;
      base.name = name + " " + base_dir;
      base.flaps.enabled = false;
      base.time.t_end = ts.t0;
      base.output.checkpoints = {ts.t0};
      base.output.plots = true;
      std::fprintf(stderr, "wingrock: computing the uncontrolled run to t0 = %g once (%s)\n", ts.t0,
                   (out / base_dir).string().c_str());
      RunOptions ro;
      ro.out_dir = out / base_dir;
      ro.replace_partial = true;
      run(base, ro);
    }
  }
  Checkpoint c = read_checkpoint(ckpt, grid);
  if (std::abs(c.march.t - ts.t0) > 0.5 * st.time.dt)
    throw InputError("tune.checkpoint",
                     "the checkpoint is at t = " + std::to_string(c.march.t) +
                         ", not at the control start tune.t0 = " + std::to_string(ts.t0));
  if (c.flaps)
    throw InputError("tune.checkpoint",
                     "the checkpoint is of a controlled run; give an uncontrolled one");
  return c;
}

// A reduced model from an earlier study's reduced_model.json.
optim::ReducedModelInfo read_model(const fs::path& file) {
  if (!fs::exists(file)) throw InputError("tune.model", "no reduced model " + file.string());
  // fit's model.json or an earlier study's reduced_model.json (fitting/model_file.hpp).
  const fitting::ModelFile mf = fitting::read_model_file(file);
  optim::ReducedModelInfo m;
  m.method = mf.method.empty() ? "from " + file.string() : mf.method;
  m.a = mf.a;
  m.f = mf.f;
  if (mf.kind == "lag") m.lag = mf.lag;
  m.terms = mf.terms;
  m.r2 = mf.r2;
  m.rms = mf.rms;
  m.samples = mf.samples;
  return m;
}

// objective.png (objective against evaluation, per optimisation) and responses.png
// (tuned, paper's and uncontrolled coupled responses).
void write_plots(const fs::path& out, const std::string& name, const Study& st,
                 const TuneSettings& ts, const optim::TuningOutcome& o,
                 double uncontrolled_objective) {
  const auto& red = o.reduced;
  const auto& cop = o.coupled;
  const auto& baseline = o.baseline;
  const auto& uncontrolled = o.uncontrolled;
  const optim::FlapControl& paper = o.paper;
  const optim::TuneResult& best = *o.best();
  const bool need_model = ts.fidelity != optim::Fidelity::coupled;
  const bool coupled_ref = ts.fidelity != optim::Fidelity::reduced;
  // Objective against evaluation, and the responses overlaid.
  std::ostringstream trace;
  trace.precision(10);
  trace << "tag,index,objective,best_so_far\n";
  for (const auto* rs : {&red, &cop})
    for (const auto& r : *rs) {
      double b = HUGE_VAL;
      for (size_t k = 0; k < r.objectives.size(); ++k) {
        b = std::min(b, r.objectives[k]);
        trace << r.tag << ',' << k << ',' << r.objectives[k] << ',' << b << '\n';
      }
    }
  io::write_atomic(out / "objective_trace.csv", trace.str());
  {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,650 font 'Sans,11'\nset grid\nset termoption noenhanced\n"
       << "set datafile separator ','\nset output 'objective.png'\nset title '" << name
       << ": objective against evaluation'\nset xlabel 'evaluation'\nset ylabel 'objective'\nset "
          "logscale y\n"
       << "set yrange [*:" << 10.0 * std::max(1e-12, uncontrolled_objective) << "]\n"
       << (need_model ? "set logscale x\nset xlabel 'evaluation (log scale)'\n" : "") << "plot ";
    bool firstp = true;
    int colour = 0;
    for (const auto* rs : {&red, &cop})
      for (const auto& r : *rs) {
        if (r.objectives.empty()) continue;
        ++colour;
        gp << (firstp ? "" : ", ") << "'objective_trace.csv' skip 1 using ($2+1):(strcol(1) eq '"
           << r.tag << "' ? $3 : 1/0) with points pt 7 ps 0.6 lc " << colour << " title '" << r.tag
           << "', '' skip 1 using ($2+1):(strcol(1) eq '" << r.tag << "' ? $4 : 1/0) with lines lc "
           << colour << " notitle";
        firstp = false;
      }

    gp << "\n";
    if (!firstp) gnuplot(out, gp.str());
  }
  if (coupled_ref && !best.best.history.empty()) {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,800 font 'Sans,11'\nset grid\nset termoption noenhanced\n"
       << "set datafile separator ','\nset output 'responses.png'\nset multiplot layout 2,1 title '"
       << name << ": tuned, paper and uncontrolled ("
       << (st.time_method == SimulationOptions::TimeMethod::harmonic_balance
               ? "limit cycles by harmonic balance, held"
               : "coupled simulation")
       << ")'\nset ylabel 'theta (deg)'\n"
       << "set xrange [" << std::max(0.0, ts.t0 - 0.5) << ":" << st.time.t_end << "]\n"
       << "set arrow from " << ts.t0 << ", graph 0 to " << ts.t0 << ", graph 1 nohead dt 2\n"
       << "plot '" << uncontrolled.history
       << "' skip 1 using 1:2 with lines lw 2 lc 1 title 'uncontrolled', '" << baseline.history
       << "' skip 1 using 1:2 with lines lw 2 lc 2 title 'paper: " << law_text(paper, ts.t0)
       << "', '" << best.best.history << "' skip 1 using 1:2 with lines lw 2 lc 3 title 'tuned: "
       << law_text(best.best_control, ts.t0) << "'\nset xlabel 't'\nset ylabel 'theta21 (deg)'\n"
       << "plot '" << baseline.history << "' skip 1 using 1:8 with lines lw 2 lc 2 title 'paper', '"
       << best.best.history
       << "' skip 1 using 1:8 with lines lw 2 lc 3 title 'tuned'\nunset multiplot\n";
    gnuplot(out, gp.str());
  }
}

// A tuning study read and checked (every rank reads the same).
struct TuneSetup {
  std::string name;
  Study st;
  TuneSettings ts;
  fs::path out;
};

TuneSetup read_setup(const TuneCommand& c) {
  TuneSetup u;
  // The study file: every run section plus [tune], by the one reader.
  u.name = c.study.stem().string();
  TomlReader reader(read_study(c.study), c.study.string());
  for (const auto& ov : c.overrides) reader.set(ov);
  if (!reader.has_table("tune"))
    throw InputError(c.study.string(), "a tuning study needs a [tune] section");
  Study st = parse(reader, u.name, /*tune_allowed=*/true);
  if (!st.flaps.enabled)
    throw InputError("flaps.enabled", "a tuning study tunes the flaps: set flaps.enabled = true");
  if (st.motion.kind != MotionKind::free_roll)
    throw InputError("motion.kind", "a tuning study needs the free-rolling wing (\"free-roll\")");
  u.ts = read_tune(reader, st);
  if (st.time_method == SimulationOptions::TimeMethod::harmonic_balance) {
    // Each law scored on the closed loop's limit cycle (held over the window), solved by
    // harmonic balance from the steady flow: no start checkpoint, no reduced model.
    if (u.ts.fidelity != optim::Fidelity::coupled)
      throw InputError("tune.fidelity",
                       "harmonic balance scores each law on its coupled limit cycle: set "
                       "\"coupled\" (the reduced model's score is a transient)");
    for (const optim::LawKind& k : u.ts.laws)
      if (!k.feedback)
        throw InputError("tune.laws",
                         "harmonic balance tunes the feedback law only (\"feedback\"): an "
                         "open-loop law is not periodic in the free wing's cycle");
    if (!u.ts.checkpoint.empty())
      throw InputError("tune.checkpoint",
                       "harmonic balance starts each cycle from the steady flow: leave it out");
    if (!u.ts.training_history.empty() || !u.ts.model.empty())
      throw InputError(!u.ts.model.empty() ? "tune.model" : "tune.training_history",
                       "a reduced model has no part in a harmonic-balance tuning study");
  }
  for (size_t i = 0; i < u.ts.conditions.size();
       ++i) {  // each condition's study is valid, before any run
    try {
      u.ts.conditions[i].apply(st).validate();
    } catch (const InputError& e) {
      throw InputError("tune.condition[" + std::to_string(i) + "]", std::string(e.what()));
    }
  }
  st.output.plots = false;
  st.output.vtk = false;
  st.output.checkpoints.clear();
  st.output.snapshots.clear();
  u.st = st;
  u.out = c.out.empty() ? fs::path("runs") / u.name : c.out;
  return u;
}

// Threads of one coupled evaluation under MPI: OMP_NUM_THREADS, or one (a rank a core).
int threads_per_rank() {
  const char* v = std::getenv("OMP_NUM_THREADS");
  const int n = v ? std::atoi(v) : 1;
  return std::max(1, n);
}

// What a rank needs to run coupled evaluations: the study, its conditions and their
// start checkpoints.  Rank 0 computed the checkpoints before any evaluation; the
// other ranks read them from the study folder, which all ranks must share.
struct CoupledWorker {
  TuneSetup u;
  Checkpoint start;
  std::vector<Checkpoint> condition_starts;

  static Checkpoint read_start(const TuneSetup& u, const std::string& base_dir) {
    const fs::path f = start_checkpoint_file(u.ts, u.out, base_dir);
    if (!fs::exists(f))
      throw InputError("tune", "rank " + std::to_string(ranks::Session::rank()) + " on " +
                                   ranks::Session::host() + " finds no start checkpoint " +
                                   f.string() +
                                   ": the study folder must be on a file system every rank shares");
    return read_checkpoint(f, Grid::make(u.st.geometry, u.st.grid));
  }
  // A rank above 0: the checkpoints from the study folder (a harmonic-balance study
  // has none: each cycle starts from the steady flow).
  explicit CoupledWorker(TuneSetup setup) : u(std::move(setup)) {
    if (u.st.time_method == SimulationOptions::TimeMethod::harmonic_balance) return;
    start = read_start(u, "base");
    for (const optim::Condition& cond : u.ts.conditions)
      condition_starts.push_back(cond.changes_flow() ? read_start(u, "base-" + cond.name) : start);
  }
  // Rank 0: the checkpoints it already holds.
  CoupledWorker(TuneSetup setup, Checkpoint s, std::vector<Checkpoint> cs)
      : u(std::move(setup)), start(std::move(s)), condition_starts(std::move(cs)) {}
  std::string run(const std::string& task) const {
    omp_set_num_threads(threads_per_rank());
    const optim::CoupledSetup setup{&u.st, &u.ts.conditions, &start, &condition_starts};
    return optim::encode(
        optim::run_coupled(setup, optim::decode_request(task), InterruptGuard::flag()));
  }
};

// A rank above 0: coupled evaluations as rank 0 hands them out.  The start
// checkpoints are read at the first task: rank 0 writes them before any evaluation.
struct TuneRank {
  TuneSetup setup;
  std::optional<CoupledWorker> worker;
};

void serve_tune(const TuneCommand& c) {
  ranks::serve_study<TuneRank>(
      [&] {
        return TuneRank{read_setup(c), std::nullopt};
      },
      [](TuneRank& r, const std::string& task) {
        if (!r.worker) r.worker.emplace(r.setup);
        return r.worker->run(task);
      });
}

std::string run_tune_body(const TuneCommand& c) {
  if (ranks::Session::rank() > 0) {
    serve_tune(c);
    return "";
  }
  const auto wall0 = std::chrono::steady_clock::now();
  const TuneSetup setup = read_setup(c);
  const std::string& name = setup.name;
  const Study& st = setup.st;
  TuneSettings ts = setup.ts;
  const fs::path& out = setup.out;
  fs::create_directories(out);
  optim::Journal journal(out / "journal.jsonl", c.resume);  // refuses to overwrite without --resume
  InterruptGuard guard;  // SIGINT or SIGTERM: stop after the running evaluations

  optim::TuningContext cx;
  cx.simulation = st;
  const bool periodic = st.time_method == SimulationOptions::TimeMethod::harmonic_balance;
  if (!periodic) cx.start = start_checkpoint(st, ts, out, name);
  for (const optim::Condition& cond : ts.conditions) {
    if (periodic || !cond.changes_flow()) {
      cx.condition_starts.push_back(cx.start);
      continue;
    }
    Study at = st;
    static_cast<SimulationOptions&>(at) = cond.apply(st);
    cx.condition_starts.push_back(start_checkpoint(at, ts, out, name, "base-" + cond.name));
  }
  if (!ts.model.empty()) cx.model = read_model(ts.model);
  if (!ts.training_history.empty()) {
    const fs::path h = ts.training_history == "base" ? out / "base" / "history.csv"
                                                     : fs::path(ts.training_history);
    if (!fs::exists(h)) throw InputError("tune.training_history", "no history " + h.string());
    cx.training_extra = read_history_csv(h).window(0.0, ts.t0);
  }
  cx.out = out;
  cx.journal = &journal;
  cx.stop = InterruptGuard::flag();
  std::optional<Progress> shown;
  cx.progress = [&](int done, int expected, const std::string& id) {
    if (!shown) shown.emplace(name + " tune (coupled evaluations)", expected);
    shown->update(done, id);
  };
  // Under MPI the coupled evaluations go to the ranks, as many at once as there are ranks.
  std::optional<ranks::Pool> pool;
  std::optional<CoupledWorker> local;
  if (ranks::Session::active()) {
    local.emplace(setup, cx.start, cx.condition_starts);
    pool.emplace([&](const std::string& task) { return local->run(task); });
    cx.runner = [&](const optim::CoupledRequest& r) {
      return optim::decode_history(pool->run(optim::encode(r)));
    };
    if (ts.parallel == 0) ts.parallel = pool->slots();
  }
  const optim::TuningOutcome o = optim::run_tuning_study(ts, cx);
  pool.reset();  // the other ranks are released
  shown.reset();
  const auto& red = o.reduced;
  const auto& cop = o.coupled;
  const auto& verify = o.verify;
  const auto& baseline = o.baseline;
  const auto& uncontrolled = o.uncontrolled;
  const optim::FlapControl& paper = o.paper;
  const bool need_model = ts.fidelity != optim::Fidelity::coupled;
  const optim::Parts& baseline_reduced = o.baseline_reduced;
  const optim::Parts& uncontrolled_reduced = o.uncontrolled_reduced;
  json model_json;
  if (o.model) {
    model_json["kind"] = o.model->lag ? "lag" : "12-term";
    if (!ts.model.empty()) model_json["file"] = fs::absolute(ts.model).string();
    model_json["method"] = o.model->method;
    model_json["terms"] = o.model->terms;
    model_json["a"] = o.model->a;
    model_json["f"] = o.model->f;
    model_json["r2"] = o.model->r2;
    model_json["rms"] = o.model->rms;
    model_json["samples"] = o.model->samples;
    if (!cx.model) {
      model_json["training_frequencies"] = ts.training_frequencies;
      model_json["training_amplitude_deg"] = ts.training_amplitude_deg;
      io::write_atomic(out / "reduced_model.json", model_json.dump(2) + "\n");
    }
  }
  const int parallel = o.parallel, threads_per_eval = o.threads_per_evaluation;

  // Results.
  const optim::TuneResult& best = *o.best();

  json sum;
  sum["study"] = name;
  sum["fidelity"] = optim::fidelity_name(ts.fidelity);
  // harmonic-balance: each law scored on its limit cycle, held over the window.
  sum["time_method"] = periodic ? "harmonic-balance" : "bdf2";
  sum["t0"] = ts.t0;
  sum["window"] = {ts.objective.start, ts.objective.end};
  sum["weights"] = {
      {"amplitude", ts.objective.w_amplitude}, {"rms", ts.objective.w_rms},
      {"settling", ts.objective.w_settling},   {"mean", ts.objective.w_mean},
      {"effort", ts.objective.w_effort},       {"peak_flap", ts.objective.w_peak_flap}};
  sum["best"] = law_json(best.best_control, ts.t0);
  sum["best"]["tag"] = best.tag;
  sum["best"]["parts"] = parts_json(best.best.parts);
  if (!ts.conditions.empty()) {
    json cj = json::array();
    for (size_t i = 0; i < ts.conditions.size(); ++i) {
      const auto& cd = ts.conditions[i];
      json one = {{"name", cd.name}};
      if (cd.alpha_deg) one["alpha_deg"] = *cd.alpha_deg;
      if (cd.stiffness) one["stiffness"] = *cd.stiffness;
      if (cd.inertia) one["inertia"] = *cd.inertia;
      if (cd.damping) one["damping"] = *cd.damping;
      if (best.best.conditions.size() == ts.conditions.size())
        one["best_parts"] = parts_json(best.best.conditions[i]);
      if (i < o.uncontrolled.conditions.size())
        one["uncontrolled_parts"] = parts_json(o.uncontrolled.conditions[i]);
      if (i < o.baseline.conditions.size())
        one["baseline_parts"] = parts_json(o.baseline.conditions[i]);
      cj.push_back(one);
    }
    sum["conditions"] = cj;
    sum["robust"] = ts.robust == optim::Robust::worst ? "worst" : "mean";
  }
  sum["objective"] = best.best.parts.objective;
  const bool coupled_ref = ts.fidelity != optim::Fidelity::reduced;
  sum["baseline"] = law_json(paper, ts.t0);
  sum["baseline_objective"] = coupled_ref ? baseline.parts.objective : baseline_reduced.objective;
  sum["baseline_parts"] = parts_json(coupled_ref ? baseline.parts : baseline_reduced);
  sum["uncontrolled_objective"] =
      coupled_ref ? uncontrolled.parts.objective : uncontrolled_reduced.objective;
  sum["uncontrolled_parts"] = parts_json(coupled_ref ? uncontrolled.parts : uncontrolled_reduced);
  int n_coupled = 0, n_reduced = 0, n_reused = 0, n_failed = 0;
  double coupled_wall_total = 0.0;
  for (const auto& e : journal.entries()) {
    const bool is_reduced = e.tag.rfind("reduced-", 0) == 0;
    (is_reduced ? n_reduced : n_coupled)++;
    if (!is_reduced) coupled_wall_total += e.wall_s;
    if (e.status == optim::Status::failed) ++n_failed;
  }
  for (const auto& r : red) n_reused += r.reused;
  for (const auto& r : cop) n_reused += r.reused;
  sum["evaluations"] = n_coupled + n_reduced;
  sum["evaluations_coupled"] = n_coupled;
  sum["evaluations_reduced"] = n_reduced;
  sum["evaluations_failed"] = n_failed;
  sum["evaluations_reused_from_journal"] = n_reused;
  sum["coupled_evaluation_mean_wall_s"] = n_coupled > 0 ? coupled_wall_total / n_coupled : 0.0;
  json laws = json::array();
  std::ostringstream table, csv;
  table << "| law | tuned law | objective | amplitude_deg | rms_deg | settling | mean_deg | effort "
           "| evaluations |\n"
        << "|---|---|---|---|---|---|---|---|---|\n";
  csv.precision(10);
  csv << "law,stage,objective,amplitude_deg,rms_deg,settling_time,mean_deg,effort,evaluations,"
         "parameters\n";
  auto row = [&](const std::string& label, const std::string& law, const optim::Parts& p, int n) {
    table.precision(4);
    table << "| " << label << " | " << law << " | " << p.objective << " | " << p.amplitude_deg
          << " | " << p.rms_deg << " | " << p.settling_time << " | " << p.mean_deg << " | "
          << p.effort << " | " << n << " |\n";
  };
  auto add_law = [&](const optim::TuneResult& r, const char* stage) {
    if (r.best_x.empty()) return;
    json j = law_json(r.best_control, ts.t0);
    j["stage"] = stage;
    j["tag"] = r.tag;
    j["parts"] = parts_json(r.best.parts);
    j["evaluations"] = r.evaluations;
    j["stop"] = r.stop_reason;
    if (!r.best.history.empty()) j["history"] = r.best.history;
    laws.push_back(j);
    row(r.tag, law_text(r.best_control, ts.t0), r.best.parts, r.evaluations);
    const auto& p = r.best.parts;
    csv << (r.best_control.feedback ? "feedback" : optim::decay_name(r.best_control.law.decay))
        << ',' << stage << ',' << p.objective << ',' << p.amplitude_deg << ',' << p.rms_deg << ','
        << p.settling_time << ',' << p.mean_deg << ',' << p.effort << ',' << r.evaluations << ",\""
        << law_text(r.best_control, ts.t0) << "\"\n";
  };
  for (const auto& r : red) add_law(r, "reduced");
  for (const auto& r : cop)
    add_law(r, ts.fidelity == optim::Fidelity::coupled ? "coupled" : "refined");
  if (coupled_ref) {
    row("paper's law", law_text(paper, ts.t0), baseline.parts, 1);
    row("uncontrolled", "-", uncontrolled.parts, 1);
  } else {
    row("paper's law (reduced)", law_text(paper, ts.t0), baseline_reduced, 1);
    row("uncontrolled (reduced)", "-", uncontrolled_reduced, 1);
  }
  sum["laws"] = laws;
  if (need_model) {
    sum["reduced_model"] = model_json;
    sum["reduced_model"]["baseline_objective"] = baseline_reduced.objective;
    sum["reduced_model"]["uncontrolled_objective"] = uncontrolled_reduced.objective;
  }
  if (ts.fidelity == optim::Fidelity::multi) {
    // How far the reduced model's optimum lies from the coupled simulation's.
    json mf = json::array();
    for (size_t i = 0; i < ts.laws.size(); ++i) {
      if (red[i].best_x.empty() || cop[i].best_x.empty()) continue;
      const auto lo = red[i].space.lower(), hi = red[i].space.upper();
      double d2 = 0.0;
      for (size_t k = 0; k < lo.size(); ++k) {
        const double d = (red[i].best_x[k] - cop[i].best_x[k]) / (hi[k] - lo[k]);
        d2 += d * d;
      }
      const double verified = verify[i].parts.objective;
      mf.push_back({{"law", optim::law_name(ts.laws[i])},
                    {"reduced_x", red[i].best_x},
                    {"coupled_x", cop[i].best_x},
                    {"names", red[i].space.names()},
                    {"distance_normalised", std::sqrt(d2)},
                    {"reduced_predicted_objective", red[i].best.parts.objective},
                    {"reduced_optimum_coupled_objective", verified},
                    {"refined_objective", cop[i].best.parts.objective}});
    }
    sum["multi_fidelity"] = mf;
  }
  sum["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  sum["parallel"] = parallel;
  sum["threads_per_evaluation"] = ranks::Session::active() ? threads_per_rank() : threads_per_eval;
  sum["ranks"] = ranks::Session::size();

  io::write_atomic(out / "tune.csv", csv.str());
  io::write_atomic(out / "tune_table.md", table.str());
  write_plots(out, name, st, ts, o, sum["uncontrolled_objective"].get<double>());
  stamp(sum, {c.study});
  const std::string text = sum.dump(2) + "\n";
  io::write_atomic(out / "summary.json", text);
  std::fprintf(stderr, "%s", table.str().c_str());
  return text;
}

}  // namespace

}  // namespace wr::study
