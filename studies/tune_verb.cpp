#include "studies/tune_verb.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <algorithm>
#include <set>
#include <sstream>
#include <thread>
#include <toml++/toml.h>

#include "core/coupling/checkpoint.hpp"
#include "core/io/output.hpp"
#include "fitting/equation_error.hpp"
#include "fitting/history.hpp"
#include "fitting/reduced_flap.hpp"
#include "optim/tuner.hpp"
#include "studies/plots.hpp"
#include "studies/progress.hpp"
#include "studies/run.hpp"
#include "studies/study.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace wr::study {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_tune_sigint(int) { g_stop.store(true); }

// The [tune] section.
struct TuneSettings {
  fs::path checkpoint;  // empty: computed into OUT/base
  double t0 = 0.0;
  optim::ObjectiveSpec objective;
  std::vector<FlapDecay> laws = {FlapDecay::none, FlapDecay::decaying, FlapDecay::exponential};
  optim::LawSpace bounds;
  optim::TunerOptions coupled;          // the coupled optimisations (and the refinement's algorithm)
  optim::TunerOptions reduced;          // the reduced-model optimisations
  std::string fidelity = "multi";       // coupled | reduced | multi
  int refine_evaluations = 10;
  optim::Algorithm refine_algorithm = optim::Algorithm::cobyla;  // moves after n + 1 points (BOBYQA needs 2n + 1)
  int doe_points = 0, starts = 1;               // coupled stage: DOE sweep per law, optimisations per law
  int reduced_doe = 0, reduced_starts = 1;      // reduced stage
  double refine_step = 0.1;
  int parallel = 0;                     // 0: one per core
  std::vector<double> training_frequencies = {4.0, 8.0};
  double training_amplitude_deg = 1.0;
  std::vector<int> model_terms = {1, 2, 3, 4, 5, 13, 14, 15};
  fs::path model;                       // a reduced model from an earlier study (skips training)
};

struct TableReader {
  const toml::table& t;
  std::string where;
  std::set<std::string> used;
  const toml::node* get(const std::string& k) {
    used.insert(k);
    return t.get(k);
  }
  void number(const std::string& k, double& out) {
    if (const toml::node* n = get(k)) {
      if (auto v = n->value<double>()) out = *v;
      else throw InputError(where + "." + k, "expected a number");
    }
  }
  void integer(const std::string& k, int& out) {
    if (const toml::node* n = get(k)) {
      if (!n->is_integer()) throw InputError(where + "." + k, "expected an integer");
      const int64_t v = *n->value<int64_t>();
      if (v < 0 || v > 1000000) throw InputError(where + "." + k, "out of range: " + std::to_string(v));
      out = static_cast<int>(v);
    }
  }
  bool text(const std::string& k, std::string& out) {
    if (const toml::node* n = get(k)) {
      if (auto v = n->value<std::string>()) {
        out = *v;
        return true;
      }
      throw InputError(where + "." + k, "expected a string");
    }
    return false;
  }
  std::vector<double> numbers(const std::string& k, size_t need = 0) {
    std::vector<double> out;
    if (const toml::node* n = get(k)) {
      const toml::array* a = n->as_array();
      if (!a) throw InputError(where + "." + k, "expected a list of numbers");
      for (const auto& e : *a) {
        auto v = e.value<double>();
        if (!v) throw InputError(where + "." + k, "expected numbers in the list");
        out.push_back(*v);
      }
      if (need && out.size() != need)
        throw InputError(where + "." + k, "expected " + std::to_string(need) + " numbers, e.g. [lower, upper]");
    }
    return out;
  }
  void range(const std::string& k, optim::Range& r) {
    const auto v = numbers(k, 2);
    if (!v.empty()) r = {v[0], v[1]};
  }
  void reject_unknown(const std::set<std::string>& tables = {}) {
    for (auto&& [key, v] : t) {
      const std::string k(key.str());
      if (tables.count(k)) continue;
      if (!used.count(k)) throw InputError(where + "." + k, "unknown key");
      (void)v;
    }
  }
};

TuneSettings read_tune(const toml::table& tt, const Study& st) {
  TuneSettings s;
  TableReader r{tt, "tune", {}};
  std::string ck;
  if (r.text("checkpoint", ck)) s.checkpoint = ck;
  s.t0 = st.flaps.law.t0;
  r.number("t0", s.t0);
  const auto win = r.numbers("window", 2);
  s.objective.t0 = s.t0;
  s.objective.start = win.empty() ? s.t0 : win[0];
  s.objective.end = win.empty() ? st.time.t_end : win[1];
  r.number("band_deg", s.objective.band_deg);
  r.number("max_angle_deg", s.objective.max_angle_deg);
  r.number("max_rate_deg", s.objective.max_rate_deg);
  if (const toml::node* n = r.get("laws")) {
    const toml::array* a = n->as_array();
    if (!a || a->empty()) throw InputError("tune.laws", "expected a list such as [\"none\", \"decaying\", \"exponential\"]");
    s.laws.clear();
    for (const auto& e : *a) {
      auto v = e.value<std::string>();
      if (!v) throw InputError("tune.laws", "expected strings");
      s.laws.push_back(optim::parse_decay(*v, "tune.laws"));
    }
  }
  std::string alg = "bobyqa", local = "bobyqa", ralg = "mlsl", falg = "cobyla";
  r.text("algorithm", alg);
  r.text("refine_algorithm", falg);
  s.refine_algorithm = optim::parse_algorithm(falg, "tune.refine_algorithm");
  if (optim::is_global(s.refine_algorithm))
    throw InputError("tune.refine_algorithm", "must be a local algorithm (bobyqa, cobyla, sbplx, neldermead)");
  r.text("local_algorithm", local);
  r.text("reduced_algorithm", ralg);
  s.coupled.algorithm = optim::parse_algorithm(alg, "tune.algorithm");
  s.coupled.local = optim::parse_algorithm(local, "tune.local_algorithm");
  s.reduced.algorithm = optim::parse_algorithm(ralg, "tune.reduced_algorithm");
  s.reduced.local = s.coupled.local;
  s.coupled.max_evaluations = 14;
  s.reduced.max_evaluations = 3000;
  r.integer("max_evaluations", s.coupled.max_evaluations);
  r.integer("reduced_evaluations", s.reduced.max_evaluations);
  r.integer("refine_evaluations", s.refine_evaluations);
  r.integer("doe_points", s.doe_points);
  r.integer("starts", s.starts);
  r.integer("reduced_doe_points", s.reduced_doe);
  r.integer("reduced_starts", s.reduced_starts);
  r.number("refine_step", s.refine_step);
  r.number("max_time_s", s.coupled.max_time_s);
  r.number("xtol_rel", s.coupled.xtol_rel);
  r.number("ftol_rel", s.coupled.ftol_rel);
  r.number("initial_step", s.coupled.initial_step);
  r.number("failure_penalty", s.coupled.failure_penalty);
  s.reduced.xtol_rel = 1e-4;
  s.reduced.ftol_rel = 1e-8;
  s.reduced.failure_penalty = s.coupled.failure_penalty;
  int seed = 1;
  r.integer("seed", seed);
  s.coupled.seed = s.reduced.seed = static_cast<unsigned>(seed);
  r.integer("parallel", s.parallel);
  r.text("fidelity", s.fidelity);
  if (s.fidelity != "coupled" && s.fidelity != "reduced" && s.fidelity != "multi")
    throw InputError("tune.fidelity", "expected coupled, reduced or multi, got \"" + s.fidelity + "\"");
  if (const auto f = r.numbers("training_frequencies"); !f.empty()) s.training_frequencies = f;
  r.number("training_amplitude_deg", s.training_amplitude_deg);
  if (const toml::node* n = r.get("model_terms")) {
    const toml::array* a = n->as_array();
    if (!a) throw InputError("tune.model_terms", "expected a list of term numbers (1-12 wing, 13-15 flap)");
    s.model_terms.clear();
    for (const auto& e : *a) {
      auto v = e.value<int64_t>();
      if (!v) throw InputError("tune.model_terms", "expected integers");
      s.model_terms.push_back(static_cast<int>(*v));
    }
  }
  std::string model;
  if (r.text("model", model)) s.model = model;
  std::set<std::string> tables;
  if (const toml::table* b = tt["bounds"].as_table()) {
    tables.insert("bounds");
    TableReader br{*b, "tune.bounds", {}};
    br.range("amplitude_deg", s.bounds.amplitude_deg);
    br.range("frequency", s.bounds.frequency);
    br.range("rate", s.bounds.rate);
    br.range("delay", s.bounds.delay);
    br.reject_unknown();
  }
  if (const toml::table* w = tt["weights"].as_table()) {
    tables.insert("weights");
    TableReader wr{*w, "tune.weights", {}};
    wr.number("amplitude", s.objective.w_amplitude);
    wr.number("rms", s.objective.w_rms);
    wr.number("settling", s.objective.w_settling);
    wr.number("mean", s.objective.w_mean);
    wr.number("effort", s.objective.w_effort);
    wr.reject_unknown();
  }
  r.reject_unknown(tables);
  // Checks that need no simulation.
  s.bounds.t0 = s.t0;
  s.bounds.validate("tune.bounds");
  s.coupled.validate();
  s.reduced.validate();
  s.objective.validate(st.time.t_end);
  if (!(s.t0 > 0.0 && s.t0 < st.time.t_end))
    throw InputError("tune.t0", "the control start must lie inside (0, time.t_end)");
  if (s.starts < 1 || s.reduced_starts < 1) throw InputError("tune.starts", "needs at least one start");
  if (s.refine_evaluations < 1) throw InputError("tune.refine_evaluations", "must be >= 1");
  if (!(s.refine_step > 0.0 && s.refine_step <= 1.0)) throw InputError("tune.refine_step", "must lie in (0, 1]");
  if (s.training_frequencies.empty()) throw InputError("tune.training_frequencies", "needs at least one frequency");
  if (!(std::abs(s.training_amplitude_deg) > 0.0 && std::abs(s.training_amplitude_deg) <= 10.0))
    throw InputError("tune.training_amplitude_deg", "must lie in (0, 10] degrees");
  return s;
}

std::string time_tag(double t) {
  std::ostringstream os;
  os << "t" << std::fixed;
  os.precision(4);
  os << t << ".ckpt";
  return os.str();
}

optim::Trace trace_of(const fitting::RollHistory& h) {
  optim::Trace tr;
  tr.t = h.t;
  for (double th : h.theta) tr.theta_deg.push_back(rad2deg(th));
  tr.flap_rad = h.flap;
  return tr;
}

json parts_json(const optim::Parts& p) {
  return {{"objective", p.objective},       {"amplitude_deg", p.amplitude_deg}, {"rms_deg", p.rms_deg},
          {"settling_time", p.settling_time}, {"mean_deg", p.mean_deg},        {"effort", p.effort}};
}

json law_json(const FlapLaw& l, double t0) {
  json j = {{"decay", optim::decay_name(l.decay)},
            {"amplitude_deg", rad2deg(l.amplitude)},
            {"frequency", l.frequency},
            {"delay", l.t0 - t0}};
  if (l.decay == FlapDecay::decaying) j["rate"] = l.rate;
  if (l.decay == FlapDecay::exponential) j["rate"] = 1.0 / l.tau;
  return j;
}

std::string law_text(const FlapLaw& l, double t0) {
  std::ostringstream os;
  os.precision(4);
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
    throw Interrupted("tuning interrupted; the journal keeps every finished evaluation: continue with --resume");
  }
}

namespace {

std::string run_tune_body(const TuneCommand& c) {
  const auto wall0 = std::chrono::steady_clock::now();
  // The study file: every run section plus [tune].
  std::ifstream in(c.study);
  if (!in) throw InputError(c.study.string(), "cannot open the study file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string name = c.study.stem().string();
  toml::table root;
  try {
    root = toml::parse(ss.str(), c.study.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "line " << e.source().begin.line << ": " << e.description();
    throw InputError(c.study.string(), os.str());
  }
  std::vector<std::string> run_overrides;
  for (const auto& ov : c.overrides) {
    if (ov.rfind("tune.", 0) != 0) {
      run_overrides.push_back(ov);
      continue;
    }
    const auto eq = ov.find('=');
    if (eq == std::string::npos) throw InputError("--set " + ov, "expected tune.key=value");
    const std::string key = ov.substr(5, eq - 5), val = ov.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + val);
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", val}};
    }
    if (!root.contains("tune")) root.insert("tune", toml::table{});
    root["tune"].as_table()->insert_or_assign(key, *parsed.get("v"));
  }
  const toml::table* tt = root["tune"].as_table();
  if (!tt) throw InputError(c.study.string(), "a tuning study needs a [tune] section");
  const toml::table tune_table = *tt;
  root.erase("tune");
  std::ostringstream rest;
  rest << root;
  Study st = parse(rest.str(), name, run_overrides);
  if (!st.flaps.enabled) throw InputError("flaps.enabled", "a tuning study tunes the flaps: set flaps.enabled = true");
  if (st.motion.kind != MotionKind::free_roll)
    throw InputError("motion.kind", "a tuning study needs the free-rolling wing (\"free-roll\")");
  const TuneSettings ts = read_tune(tune_table, st);
  st.output.plots = false;
  st.output.vtk = false;
  st.output.checkpoints.clear();
  st.output.snapshots.clear();

  const fs::path out = c.out.empty() ? fs::path("runs") / name : c.out;
  fs::create_directories(out);
  optim::Journal journal(out / "journal.jsonl", c.resume);  // refuses to overwrite without --resume

  // The shared checkpoint at t0: given, or computed once into OUT/base.
  const Grid grid = Grid::conical(st.geometry, st.grid);
  fs::path ckpt = ts.checkpoint;
  if (!ckpt.empty()) {
    if (!fs::exists(ckpt))
      throw InputError("tune.checkpoint", "no checkpoint " + ckpt.string() +
                                              " (run the uncontrolled study to t0 first, or leave the key out "
                                              "to have the study compute it)");
  } else {
    ckpt = out / "base" / "checkpoints" / time_tag(ts.t0);
    if (!fs::exists(ckpt)) {
      Study base = st;
      base.name = name + " base";
      base.flaps.enabled = false;
      base.time.t_end = ts.t0;
      base.output.checkpoints = {ts.t0};
      base.output.plots = true;
      std::fprintf(stderr, "wingrock: computing the uncontrolled run to t0 = %g once (%s)\n", ts.t0,
                   (out / "base").string().c_str());
      RunOptions ro;
      ro.out_dir = out / "base";
      run(base, ro);
    }
  }
  const Checkpoint ck = read_checkpoint(ckpt, grid);
  if (std::abs(ck.march.t - ts.t0) > 0.5 * st.time.dt)
    throw InputError("tune.checkpoint", "the checkpoint is at t = " + std::to_string(ck.march.t) +
                                            ", not at the control start tune.t0 = " + std::to_string(ts.t0));
  if (ck.flaps) throw InputError("tune.checkpoint", "the checkpoint is of a controlled run; give an uncontrolled one");
  if (!ts.model.empty() && !fs::exists(ts.model))
    throw InputError("tune.model", "no reduced model " + ts.model.string());

  g_stop.store(false);
  auto previous = std::signal(SIGINT, on_tune_sigint);
  struct Restore {
    void (*p)(int);
    ~Restore() { std::signal(SIGINT, p); }
  } restore{previous};

  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int parallel = ts.parallel > 0 ? ts.parallel : cores;
  const int threads_per_eval = std::max(1, cores / parallel);
  // Jobs running at once; when fewer than `parallel` remain, each evaluation takes more threads.
  std::atomic<int> active{0};
  auto counted = [&](std::function<void()> f) {
    return [&active, f] {
      ++active;
      struct Done {
        std::atomic<int>& a;
        ~Done() { --a; }
      } done{active};
      f();
    };
  };

  // Progress over the coupled evaluations (the expensive ones).
  int expected = 2;
  const int nlaws = static_cast<int>(ts.laws.size());
  if (ts.fidelity == "coupled") expected += nlaws * (ts.coupled.max_evaluations * ts.starts + ts.doe_points);
  if (ts.fidelity == "multi") expected += nlaws * (ts.refine_evaluations + 1);
  if (ts.fidelity != "coupled" && ts.model.empty()) expected += static_cast<int>(ts.training_frequencies.size());
  Progress bar(name + " tune (coupled evaluations)", expected);
  std::mutex bar_mutex;
  std::atomic<int> coupled_done{0};
  std::atomic<double> coupled_wall{0.0};

  const fs::path evals = out / "evaluations";
  // A coupled evaluation: the controlled run from the checkpoint, in its own folder.
  auto coupled_run = [&](const FlapLaw& law, const std::string& id, bool flaps) -> fitting::RollHistory {
    omp_set_num_threads(std::max(threads_per_eval, cores / std::max(1, active.load())));
    Study s = st;
    s.flaps.enabled = flaps;
    s.flaps.law = law;
    s.flaps.trigger_after = -1.0;
    RunOptions ro;
    ro.out_dir = evals / id;
    ro.restart = ckpt;
    ro.evaluation = true;
    ro.stop = &g_stop;
    const auto t1 = std::chrono::steady_clock::now();
    run(s, ro);
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    coupled_wall.store(coupled_wall.load() + w);
    {
      std::lock_guard<std::mutex> lock(bar_mutex);
      bar.update(++coupled_done, id);
    }
    return fitting::read_history(ro.out_dir / "history.csv");
  };
  const optim::Evaluator coupled = [&](const FlapLaw& law, const std::string& id) {
    optim::Outcome o;
    o.parts = ts.objective.measure(trace_of(coupled_run(law, id, true)));
    o.history = (fs::path("evaluations") / id / "history.csv").string();
    return o;
  };
  // A single journalled evaluation (baselines, training runs).
  auto single = [&](const std::string& tag, const std::vector<double>& x, const std::function<optim::Outcome()>& f,
                    const std::vector<std::string>& names = {}) {
    if (auto e = journal.find(tag, x)) return *e;
    optim::Evaluation e;
    e.tag = tag;
    e.x = x;
    e.names = names;
    const auto t1 = std::chrono::steady_clock::now();
    try {
      const optim::Outcome o = f();
      e.parts = o.parts;
      e.history = o.history;
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception& ex) {
      if (g_stop.load()) throw Interrupted("interrupted");
      e.status = "failed";
      e.message = ex.what();
      e.parts.objective = ts.coupled.failure_penalty;
    }
    e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    journal.append(e);
    return e;
  };

  // The paper's law (the study's [flaps]) and no control, by the same objective.
  FlapLaw paper = st.flaps.law;
  paper.t0 = ts.t0;
  optim::Evaluation baseline, uncontrolled;
  std::vector<optim::Evaluation> training(ts.training_frequencies.size());
  std::vector<std::function<void()>> first_jobs;
  const bool need_coupled_baselines = ts.fidelity != "reduced";
  if (need_coupled_baselines) {
    first_jobs.emplace_back(counted([&] {
      baseline = single("baseline", {rad2deg(paper.amplitude), paper.frequency}, [&] { return coupled(paper, "baseline"); },
                        {"amplitude_deg", "frequency"});
    }));
    first_jobs.emplace_back(counted([&] {
      uncontrolled = single("uncontrolled", {}, [&] {
        optim::Outcome o;
        o.parts = ts.objective.measure(trace_of(coupled_run(FlapLaw{}, "uncontrolled", false)));
        o.history = "evaluations/uncontrolled/history.csv";
        return o;
      });
    }));
  }
  const bool need_model = ts.fidelity != "coupled";
  if (need_model && ts.model.empty())
    for (size_t i = 0; i < ts.training_frequencies.size(); ++i)
      first_jobs.emplace_back(counted([&, i] {
        const double f = ts.training_frequencies[i];
        FlapLaw law;
        law.amplitude = deg2rad(ts.training_amplitude_deg);
        law.frequency = f;
        law.t0 = ts.t0;
        std::ostringstream id;
        id << "training-" << i;
        training[i] = single("training", {ts.training_amplitude_deg, f}, [&] { return coupled(law, id.str()); },
                            {"amplitude_deg", "frequency"});
      }));
  optim::run_parallel(first_jobs, parallel);
  if (g_stop.load()) throw Interrupted("tuning interrupted; the journal keeps every finished evaluation: continue with --resume");

  // The reduced model with flap input.
  fitting::FlapReducedModel rm;
  json model_json;
  const WingFlapProperties flap_mass =
      st.flaps.mass_set ? st.flaps.mass
                        : WingFlapProperties::uniform_plate(st.dynamics.roll.inertia, st.geometry.semi_span(),
                                                            st.flaps.deformation.hinge_fraction);
  if (need_model) {
    if (!ts.model.empty()) {
      std::ifstream mi(ts.model);
      try {
        model_json = json::parse(mi);
      } catch (const std::exception& e) {
        throw InputError("tune.model", std::string("not a model file: ") + e.what());
      }
    } else {
      fitting::RollHistory all;
      for (const auto& e : training) {
        if (e.status != "ok") throw InputError("tune.training_frequencies", "a training run failed: " + e.message);
        const fitting::RollHistory h = fitting::read_history(out / e.history).window(ts.t0, st.time.t_end);
        for (size_t i = 0; i < h.size(); ++i) {
          all.t.push_back(h.t[i]);
          all.theta.push_back(h.theta[i]);
          all.rate.push_back(h.rate[i]);
          all.cr.push_back(h.cr[i]);
          all.flap.push_back(h.flap[i]);
          all.flap_rate.push_back(h.flap_rate[i]);
          all.flap_acc.push_back(h.flap_acc[i]);
        }
      }
      fitting::FitOptions fo;
      fo.terms = ts.model_terms;
      const fitting::FitResult fr = fitting::fit_equation_error(all, fo);
      model_json["method"] = "equation-error on the training runs";
      model_json["terms"] = fr.terms;
      model_json["a"] = fr.a;
      model_json["f"] = fr.flap;
      model_json["r2"] = fr.r2;
      model_json["rms"] = fr.rms;
      model_json["samples"] = fr.samples;
      model_json["training_frequencies"] = ts.training_frequencies;
      model_json["training_amplitude_deg"] = ts.training_amplitude_deg;
      io::write_atomic(out / "reduced_model.json", model_json.dump(2) + "\n");
    }
    try {
      rm.a = model_json.at("a").get<fitting::Coefficients>();
      rm.f = model_json.at("f").get<fitting::FlapCoefficients>();
    } catch (const std::exception& e) {
      throw InputError("tune.model", std::string("the model needs arrays a (12) and f (3): ") + e.what());
    }
    rm.roll = st.dynamics.roll;
    rm.props = flap_mass;
    rm.model = st.flaps.model;
  }
  const RollMotion start = ck.march.body;
  const optim::Evaluator reduced = [&](const FlapLaw& law, const std::string&) {
    const auto r = fitting::simulate(rm, law, start, ts.t0, st.time.t_end, st.time.dt);
    optim::Outcome o;
    if (r.diverged) {
      o.status = "failed";
      o.message = "the reduced model diverged";
      return o;
    }
    optim::Trace tr;
    tr.t = r.t;
    for (double th : r.theta) tr.theta_deg.push_back(rad2deg(th));
    tr.flap_rad = r.flap;
    o.parts = ts.objective.measure(tr);
    return o;
  };

  // The optimisations, one per decay law, the laws in parallel.
  std::vector<optim::TuneResult> red(ts.laws.size()), cop(ts.laws.size());
  std::vector<optim::Evaluation> verify(ts.laws.size());
  auto space_of = [&](FlapDecay d) {
    optim::LawSpace s = ts.bounds;
    s.decay = d;
    return s;
  };
  // One stage: per law an optional design-of-experiments sweep (Halton points), then
  // `starts` optimisations from the best points; every independent evaluation or
  // optimisation of all the laws runs in parallel.  Returns the best per law.
  auto run_stage = [&](const std::string& prefix, const optim::Evaluator& ev, const optim::TunerOptions& opts,
                   int doe_points, int starts, bool count_jobs) {
    const size_t nl = ts.laws.size();
    std::vector<std::vector<optim::Evaluation>> doe(nl, std::vector<optim::Evaluation>(static_cast<size_t>(doe_points)));
    std::vector<std::function<void()>> jobs;
    auto wrap = [&](std::function<void()> f) { return count_jobs ? counted(std::move(f)) : f; };
    for (size_t i = 0; i < nl; ++i)
      for (int k = 0; k < doe_points; ++k)
        jobs.emplace_back(wrap([&, i, k] {
          const optim::LawSpace sp = space_of(ts.laws[i]);
          const std::vector<double> x = optim::halton_point(sp, k + 1);
          const std::string tag = prefix + "doe-" + optim::decay_name(ts.laws[i]);
          doe[i][static_cast<size_t>(k)] =
              single(tag, x, [&] { return ev(sp.law(x), tag + "-" + std::to_string(k)); }, sp.names());
        }));
    optim::run_parallel(jobs, parallel);
    jobs.clear();
    std::vector<std::vector<optim::TuneResult>> runs(nl, std::vector<optim::TuneResult>(static_cast<size_t>(starts)));
    for (size_t i = 0; i < nl; ++i)
      for (int st_i = 0; st_i < starts; ++st_i)
        jobs.emplace_back(wrap([&, i, st_i] {
          const optim::LawSpace sp = space_of(ts.laws[i]);
          optim::TunerOptions o = opts;
          // Starts: the best DOE points in order, else the middle and then Halton points.
          std::vector<optim::Evaluation> ranked = doe[i];
          std::sort(ranked.begin(), ranked.end(),
                    [](const auto& a, const auto& b) { return a.parts.objective < b.parts.objective; });
          if (static_cast<size_t>(st_i) < ranked.size() && ranked[static_cast<size_t>(st_i)].status == "ok")
            o.start = ranked[static_cast<size_t>(st_i)].x;
          else if (st_i > 0)
            o.start = optim::halton_point(sp, 1000 + st_i);
          o.seed = opts.seed + static_cast<unsigned>(st_i);
          std::string tag = prefix + optim::decay_name(ts.laws[i]);
          if (starts > 1) tag += "-s" + std::to_string(st_i);
          runs[i][static_cast<size_t>(st_i)] = optim::tune(tag, sp, ts.objective, o, ev, journal, &g_stop);
        }));
    optim::run_parallel(jobs, parallel);
    std::vector<optim::TuneResult> best(nl);
    for (size_t i = 0; i < nl; ++i) {
      int b = -1;
      int n_evals = 0, reused = 0, failed = 0;
      std::vector<double> objectives;
      for (int st_i = 0; st_i < starts; ++st_i) {
        const auto& r = runs[i][static_cast<size_t>(st_i)];
        n_evals += r.evaluations;
        reused += r.reused;
        failed += r.failed;
        objectives.insert(objectives.end(), r.objectives.begin(), r.objectives.end());
        if (!r.best_x.empty() &&
            (b < 0 || r.best.parts.objective < runs[i][static_cast<size_t>(b)].best.parts.objective))
          b = st_i;
      }
      best[i] = runs[i][static_cast<size_t>(std::max(b, 0))];
      if (starts > 1) best[i].tag = prefix + optim::decay_name(ts.laws[i]);
      // A DOE point may beat every optimisation.
      for (const auto& e : doe[i])
        if (e.status == "ok" && (best[i].best_x.empty() || e.parts.objective < best[i].best.parts.objective)) {
          best[i].best = e;
          best[i].best_x = e.x;
          best[i].best_law = space_of(ts.laws[i]).law(e.x);
        }
      std::vector<double> all;
      for (const auto& e : doe[i]) all.push_back(e.parts.objective);
      all.insert(all.end(), objectives.begin(), objectives.end());
      best[i].objectives = all;
      best[i].evaluations = n_evals + doe_points;
      best[i].reused = reused;
      best[i].failed = failed;
    }
    return best;
  };
  if (need_model) red = run_stage("reduced-", reduced, ts.reduced, ts.reduced_doe, ts.reduced_starts, false);
  if (ts.fidelity == "coupled") cop = run_stage("coupled-", coupled, ts.coupled, ts.doe_points, ts.starts, true);
  if (ts.fidelity == "multi") {
    std::vector<std::function<void()>> jobs;
    for (size_t i = 0; i < ts.laws.size(); ++i)
      jobs.emplace_back(counted([&, i] {
        const optim::LawSpace sp = space_of(ts.laws[i]);
        {
          // The reduced optimum measured by the coupled simulation, then refined from there.
          if (!red[i].best_x.empty()) {
            std::vector<double> x = red[i].best_x;
            // Journalled under the refinement's tag: when the refinement starts at this very
            // point (BOBYQA moves a start that lies on a bound), it is looked up, not redone.
            const std::string tag = std::string("refine-") + optim::decay_name(ts.laws[i]);
            verify[i] = single(tag, x, [&] { return coupled(sp.law(x), tag + "-verify"); }, sp.names());
          }
          optim::TunerOptions o = ts.coupled;
          o.algorithm = ts.refine_algorithm;
          o.max_evaluations = ts.refine_evaluations;
          o.initial_step = ts.refine_step;
          o.start = red[i].best_x.empty() ? sp.midpoint() : red[i].best_x;
          cop[i] = optim::tune(std::string("refine-") + optim::decay_name(ts.laws[i]), sp, ts.objective, o, coupled,
                               journal, &g_stop);
          // NLopt's BOBYQA moves a start that lies on a bound; the verified point may stay the best.
          if (verify[i].status == "ok" && (cop[i].best_x.empty() || verify[i].parts.objective < cop[i].best.parts.objective)) {
            cop[i].best = verify[i];
            cop[i].best_x = verify[i].x;
            cop[i].best_law = sp.law(verify[i].x);
          }
        }
      }));
    optim::run_parallel(jobs, parallel);
  }
  if (g_stop.load()) throw Interrupted("tuning interrupted; the journal keeps every finished evaluation: continue with --resume");

  // Baseline by the reduced model too (the reduced study's reference, and the model's fidelity).
  optim::Parts baseline_reduced, uncontrolled_reduced;
  if (need_model) {
    baseline_reduced = reduced(paper, "").parts;
    FlapLaw none;
    uncontrolled_reduced = reduced(none, "").parts;
  }

  // Results.
  const std::vector<optim::TuneResult>& final_results = ts.fidelity == "reduced" ? red : cop;
  int best_i = -1;
  for (size_t i = 0; i < final_results.size(); ++i)
    if (!final_results[i].best_x.empty() &&
        (best_i < 0 || final_results[i].best.parts.objective < final_results[static_cast<size_t>(best_i)].best.parts.objective))
      best_i = static_cast<int>(i);
  if (best_i < 0) throw InputError("tune", "no evaluation succeeded (see journal.jsonl)");
  const optim::TuneResult& best = final_results[static_cast<size_t>(best_i)];

  json sum;
  sum["study"] = name;
  sum["fidelity"] = ts.fidelity;
  sum["t0"] = ts.t0;
  sum["window"] = {ts.objective.start, ts.objective.end};
  sum["weights"] = {{"amplitude", ts.objective.w_amplitude}, {"rms", ts.objective.w_rms},
                    {"settling", ts.objective.w_settling}, {"mean", ts.objective.w_mean},
                    {"effort", ts.objective.w_effort}};
  sum["best"] = law_json(best.best_law, ts.t0);
  sum["best"]["tag"] = best.tag;
  sum["best"]["parts"] = parts_json(best.best.parts);
  sum["objective"] = best.best.parts.objective;
  const bool coupled_ref = ts.fidelity != "reduced";
  sum["baseline"] = law_json(paper, ts.t0);
  sum["baseline_objective"] = coupled_ref ? baseline.parts.objective : baseline_reduced.objective;
  sum["baseline_parts"] = parts_json(coupled_ref ? baseline.parts : baseline_reduced);
  sum["uncontrolled_objective"] = coupled_ref ? uncontrolled.parts.objective : uncontrolled_reduced.objective;
  sum["uncontrolled_parts"] = parts_json(coupled_ref ? uncontrolled.parts : uncontrolled_reduced);
  int n_coupled = 0, n_reduced = 0, n_reused = 0, n_failed = 0;
  double coupled_wall_total = 0.0;
  for (const auto& e : journal.entries()) {
    const bool is_reduced = e.tag.rfind("reduced-", 0) == 0;
    (is_reduced ? n_reduced : n_coupled)++;
    if (!is_reduced) coupled_wall_total += e.wall_s;
    if (e.status == "failed") ++n_failed;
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
  table << "| law | tuned law | objective | amplitude_deg | rms_deg | settling | mean_deg | effort | evaluations |\n"
        << "|---|---|---|---|---|---|---|---|---|\n";
  csv.precision(10);
  csv << "law,stage,objective,amplitude_deg,rms_deg,settling_time,mean_deg,effort,evaluations,parameters\n";
  auto row = [&](const std::string& label, const std::string& law, const optim::Parts& p, int n) {
    table.precision(4);
    table << "| " << label << " | " << law << " | " << p.objective << " | " << p.amplitude_deg << " | " << p.rms_deg
          << " | " << p.settling_time << " | " << p.mean_deg << " | " << p.effort << " | " << n << " |\n";
  };
  auto add_law = [&](const optim::TuneResult& r, const char* stage) {
    if (r.best_x.empty()) return;
    json j = law_json(r.best_law, ts.t0);
    j["stage"] = stage;
    j["tag"] = r.tag;
    j["parts"] = parts_json(r.best.parts);
    j["evaluations"] = r.evaluations;
    j["stop"] = r.stop_reason;
    if (!r.best.history.empty()) j["history"] = r.best.history;
    laws.push_back(j);
    row(r.tag, law_text(r.best_law, ts.t0), r.best.parts, r.evaluations);
    const auto& p = r.best.parts;
    csv << optim::decay_name(r.best_law.decay) << ',' << stage << ',' << p.objective << ',' << p.amplitude_deg << ','
        << p.rms_deg << ',' << p.settling_time << ',' << p.mean_deg << ',' << p.effort << ',' << r.evaluations << ",\""
        << law_text(r.best_law, ts.t0) << "\"\n";
  };
  for (const auto& r : red) add_law(r, "reduced");
  for (const auto& r : cop) add_law(r, ts.fidelity == "coupled" ? "coupled" : "refined");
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
  if (ts.fidelity == "multi") {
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
      mf.push_back({{"law", optim::decay_name(ts.laws[i])},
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
  sum["threads_per_evaluation"] = threads_per_eval;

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
  io::write_atomic(out / "tune.csv", csv.str());
  io::write_atomic(out / "tune_table.md", table.str());
  {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,650 font 'Sans,11'\nset grid\nset termoption noenhanced\n"
       << "set datafile separator ','\nset output 'objective.png'\nset title '" << name
       << ": objective against evaluation'\nset xlabel 'evaluation'\nset ylabel 'objective'\nset logscale y\n"
       << "set yrange [*:" << 10.0 * std::max(1e-12, sum["uncontrolled_objective"].get<double>()) << "]\n"
       << (need_model ? "set logscale x\nset xlabel 'evaluation (log scale)'\n" : "") << "plot ";
    bool firstp = true;
    int colour = 0;
    for (const auto* rs : {&red, &cop})
      for (const auto& r : *rs) {
        if (r.objectives.empty()) continue;
        ++colour;
        gp << (firstp ? "" : ", ") << "'objective_trace.csv' skip 1 using ($2+1):(strcol(1) eq '" << r.tag
           << "' ? $3 : 1/0) with points pt 7 ps 0.6 lc " << colour << " title '" << r.tag
           << "', '' skip 1 using ($2+1):(strcol(1) eq '" << r.tag << "' ? $4 : 1/0) with lines lc " << colour
           << " notitle";
        firstp = false;
      }

    gp << "\n";
    if (!firstp) gnuplot(out, gp.str());
  }
  if (coupled_ref && !best.best.history.empty()) {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,800 font 'Sans,11'\nset grid\nset termoption noenhanced\n"
       << "set datafile separator ','\nset output 'responses.png'\nset multiplot layout 2,1 title '" << name
       << ": tuned, paper and uncontrolled (coupled simulation)'\nset ylabel 'theta (deg)'\n"
       << "set xrange [" << std::max(0.0, ts.t0 - 0.5) << ":" << st.time.t_end << "]\n"
       << "set arrow from " << ts.t0 << ", graph 0 to " << ts.t0 << ", graph 1 nohead dt 2\n"
       << "plot '" << uncontrolled.history << "' skip 1 using 1:2 with lines lw 2 lc 1 title 'uncontrolled', '"
       << baseline.history << "' skip 1 using 1:2 with lines lw 2 lc 2 title 'paper: " << law_text(paper, ts.t0)
       << "', '" << best.best.history << "' skip 1 using 1:2 with lines lw 2 lc 3 title 'tuned: "
       << law_text(best.best_law, ts.t0)
       << "'\nset xlabel 't'\nset ylabel 'theta21 (deg)'\n"
       << "plot '" << baseline.history << "' skip 1 using 1:8 with lines lw 2 lc 2 title 'paper', '"
       << best.best.history << "' skip 1 using 1:8 with lines lw 2 lc 3 title 'tuned'\nunset multiplot\n";
    gnuplot(out, gp.str());
  }
  const std::string text = sum.dump(2) + "\n";
  io::write_atomic(out / "summary.json", text);
  std::fprintf(stderr, "%s", table.str().c_str());
  return text;
}

}  // namespace

}  // namespace wr::study
