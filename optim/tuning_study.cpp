#include "optim/tuning_study.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cctype>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/io/history.hpp"
#include "core/io/output.hpp"
#include "fitting/equation_error.hpp"

namespace fs = std::filesystem;

namespace wr::optim {

const char* fidelity_name(Fidelity f) {
  switch (f) {
    case Fidelity::coupled: return "coupled";
    case Fidelity::reduced: return "reduced";
    case Fidelity::multi: return "multi";
  }
  return "?";
}

void TuningSettings::validate(double t_end) const {
  LawSpace b = bounds;
  b.t0 = t0;
  b.validate("tune.bounds");
  coupled.validate();
  reduced.validate();
  objective.validate(t_end);
  if (!(t0 > 0.0 && t0 < t_end))
    throw InputError("tune.t0", "the control start must lie inside (0, time.t_end), got " + std::to_string(t0));
  if (laws.empty()) throw InputError("tune.laws", "expected a list such as [\"none\", \"decaying\", \"exponential\"]");
  if (starts < 1 || reduced_starts < 1) throw InputError("tune.starts", "needs at least one start");
  if (refine_evaluations < 1)
    throw InputError("tune.refine_evaluations", "must be >= 1, got " + std::to_string(refine_evaluations));
  if (is_global(refine_algorithm))
    throw InputError("tune.refine_algorithm", "must be a local algorithm (bobyqa, cobyla, sbplx, neldermead)");
  if (!(refine_step > 0.0 && refine_step <= 1.0))
    throw InputError("tune.refine_step", "must lie in (0, 1], got " + std::to_string(refine_step));
  if (training_frequencies.empty()) throw InputError("tune.training_frequencies", "needs at least one frequency");
  for (size_t i = 0; i < conditions.size(); ++i) {
    const std::string at = "tune.condition[" + std::to_string(i) + "]";
    const Condition& c = conditions[i];
    if (c.name.empty()) throw InputError(at + ".name", "each condition needs a name");
    for (char ch : c.name)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.'))
        throw InputError(at + ".name", "\"" + c.name + "\" is not a folder name (letters, digits, - _ .)");
    for (size_t j = 0; j < i; ++j)
      if (conditions[j].name == c.name) throw InputError(at + ".name", "two conditions are named \"" + c.name + "\"");
    if (c.inertia && !(*c.inertia > 0.0)) throw InputError(at + ".inertia", "must be positive");
    if (c.alpha_deg && !(*c.alpha_deg > -60.0 && *c.alpha_deg < 60.0))
      throw InputError(at + ".alpha_deg", "must lie in (-60, 60)");
  }
  if (!(std::abs(training_amplitude_deg) > 0.0 && std::abs(training_amplitude_deg) <= 10.0))
    throw InputError("tune.training_amplitude_deg",
                     "must lie in (0, 10] degrees, got " + std::to_string(training_amplitude_deg));
}

SimulationOptions Condition::apply(SimulationOptions s) const {
  if (alpha_deg) s.flow.alpha_deg = *alpha_deg;
  if (stiffness) s.dynamics.roll.stiffness = *stiffness;
  if (inertia) {  // the wing's own part changes; the flaps' mass (when given) stays
    if (s.flaps.mass_set) s.flaps.mass.ixx1 += *inertia - s.dynamics.roll.inertia;
    s.dynamics.roll.inertia = *inertia;
  }
  if (damping) s.dynamics.roll.damping = *damping;
  return s;
}

Trace trace_of(const fitting::FlapResponse& r) {
  Trace tr;
  tr.t = r.t;
  tr.theta_deg.reserve(r.theta.size());
  for (double th : r.theta) tr.theta_deg.push_back(rad2deg(th));
  tr.flap_rad = r.flap;
  return tr;
}

Parts combine(const std::vector<Parts>& v, Robust r) {
  if (v.empty()) return Parts{};
  if (r == Robust::worst)
    return *std::max_element(v.begin(), v.end(), [](const Parts& a, const Parts& b) { return a.objective < b.objective; });
  Parts m;
  for (const Parts& p : v) {
    m.amplitude_deg += p.amplitude_deg;
    m.rms_deg += p.rms_deg;
    m.settling_time += p.settling_time;
    m.mean_deg += p.mean_deg;
    m.effort += p.effort;
    m.peak_flap_deg += p.peak_flap_deg;
    m.objective += p.objective;
  }
  const double n = static_cast<double>(v.size());
  m.amplitude_deg /= n, m.rms_deg /= n, m.settling_time /= n, m.mean_deg /= n, m.effort /= n;
  m.peak_flap_deg /= n, m.objective /= n;
  return m;
}

const TuneResult* TuningOutcome::best() const {
  const std::vector<TuneResult>& final_results = coupled.empty() ? reduced : coupled;
  const TuneResult* b = nullptr;
  for (const auto& r : final_results)
    if (!r.best_x.empty() && (!b || r.best.parts.objective < b->best.parts.objective)) b = &r;
  return b;
}

namespace {

Trace trace_of(const RollHistory& h) {
  Trace tr;
  tr.t = h.t;
  tr.theta_deg = h.theta_deg();
  tr.flap_rad = h.flap;
  return tr;
}

const char* kInterrupted = "tuning interrupted; the journal keeps every finished evaluation: continue with --resume";

// A start where every parameter matters: a law with zero amplitude makes the
// frequency, rate and delay irrelevant (the objective is flat in them there).
std::vector<double> informative_start(const LawSpace& sp, const FlapControl& paper) {
  std::vector<double> x = sp.x_of(paper);
  const auto names = sp.names();
  const auto lo = sp.lower(), hi = sp.upper();
  for (size_t k = 0; k < x.size(); ++k)
    if (names[k] == "amplitude_deg" && std::abs(x[k]) < 1e-3 * (hi[k] - lo[k]))
      x[k] = lo[k] + 0.75 * (hi[k] - lo[k]);
  return x;
}

}  // namespace

namespace {

// One tuning study: its evaluators and its stages, run in order by run().
class TuningStudy {
 public:
  TuningStudy(const TuningSettings& ts, const TuningContext& cx)
      : ts_(ts), cx_(cx), st_(cx.simulation), journal_(*cx.journal) {
    cores_ = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    parallel_ = ts.parallel > 0 ? ts.parallel : cores_;
    out_.parallel = parallel_;
    out_.threads_per_evaluation = std::max(1, cores_ / parallel_);
    // Progress over the coupled evaluations (the expensive ones).
    const int nlaws = static_cast<int>(ts.laws.size());
    expected_ = 2;
    if (ts.fidelity == Fidelity::coupled) expected_ += nlaws * (ts.coupled.max_evaluations * ts.starts + ts.doe_points);
    if (ts.fidelity == Fidelity::multi) expected_ += nlaws * (ts.refine_evaluations + 1);
    if (ts.fidelity != Fidelity::coupled && !cx.model) expected_ += static_cast<int>(ts.training_frequencies.size());
    coupled_ = [this](const FlapControl& c, const std::string& id) { return coupled(c, id); };
    reduced_ = [this](const FlapControl& c, const std::string&) { return reduced(c); };
    paper_.law = st_.flaps.law;
    paper_.law.t0 = ts.t0;
    paper_.feedback = st_.flaps.feedback;
    paper_.gains = st_.flaps.gains;
    paper_.gains.t0 = ts.t0;
    out_.paper = paper_;
  }

  TuningOutcome run() {
    if (cx_.condition_starts.size() != ts_.conditions.size())
      throw std::invalid_argument("run_tuning_study: one start checkpoint per condition is needed");
    const bool need_model = ts_.fidelity != Fidelity::coupled;
    baselines_and_training(need_model);
    if (need_model) identify_model();
    out_.verify.assign(ts_.laws.size(), Evaluation{});
    if (need_model)
      out_.reduced = run_stage("reduced-", reduced_, ts_.reduced, ts_.reduced_doe, ts_.reduced_starts, false);
    if (ts_.fidelity == Fidelity::coupled)
      out_.coupled = run_stage("coupled-", coupled_, ts_.coupled, ts_.doe_points, ts_.starts, true);
    if (ts_.fidelity == Fidelity::multi) verify_and_refine();
    if (stopped()) throw Interrupted(kInterrupted);
    // Baselines by the reduced model too (the reduced study's reference, and the model's fidelity).
    if (need_model) {
      out_.baseline_reduced = reduced(paper_).parts;
      out_.uncontrolled_reduced = reduced(FlapControl{}).parts;
    }
    if (!out_.best()) throw InputError("tune", "no evaluation succeeded (see journal.jsonl)");
    return out_;
  }

 private:
  bool stopped() const { return cx_.stop && cx_.stop->load(); }

  // A job counted among the running ones (their number sets each evaluation's threads).
  std::function<void()> counted(std::function<void()> f) {
    return [this, f] {
      ++active_;
      struct Done {
        std::atomic<int>& a;
        ~Done() { --a; }
      } done{active_};
      f();
    };
  }

  static std::string history_of(const std::string& id) {
    return (fs::path("evaluations") / id / "history.csv").string();
  }

  // A coupled evaluation: the controlled run continued from the checkpoint, in-process;
  // its history is written for the plots, never read back.
  RollHistory coupled_run(const FlapControl& c, const std::string& id, bool flaps, int cond = -1) {
    const bool robust = cond >= 0;
    const CoupledRequest request{c, id, flaps, cond};
    RollHistory history;
    if (cx_.runner) {
      history = cx_.runner(request);
    } else {
      omp_set_num_threads(std::max(out_.threads_per_evaluation, cores_ / std::max(1, active_.load())));
      CoupledSetup setup{&st_, &ts_.conditions, &cx_.start, &cx_.condition_starts};
      history = run_coupled(setup, request, cx_.stop);
    }
    const fs::path dir = robust ? cx_.out / "evaluations" / id / ts_.conditions[static_cast<size_t>(cond)].name
                                : cx_.out / "evaluations" / id;
    fs::create_directories(dir);
    io::write_atomic(dir / "history.csv", history_csv(history));
    if (cond < 0 || cond + 1 == static_cast<int>(ts_.conditions.size())) {
      std::lock_guard<std::mutex> lock(progress_mutex_);
      ++coupled_done_;
      if (cx_.progress) cx_.progress(coupled_done_, expected_, id);
    }
    return history;
  }

  // A coupled score: the study's, or under a robust design every condition's, combined.
  Outcome coupled(const FlapControl& law, const std::string& id, bool flaps = true) {
    Outcome o;
    if (ts_.conditions.empty()) {
      o.parts = ts_.objective.measure(trace_of(coupled_run(law, id, flaps)));
      o.history = history_of(id);
      return o;
    }
    for (size_t i = 0; i < ts_.conditions.size(); ++i)
      o.conditions.push_back(ts_.objective.measure(trace_of(coupled_run(law, id, flaps, static_cast<int>(i)))));
    o.parts = combine(o.conditions, ts_.robust);
    o.history = (fs::path("evaluations") / id / ts_.conditions.front().name / "history.csv").string();
    return o;
  }

  // The reduced model's score: the study's, or every condition that changes the
  // dynamics only (the model's aerodynamics is the study's), combined.
  Outcome reduced(const FlapControl& c) const {
    std::vector<int> conds;
    for (size_t i = 0; i < ts_.conditions.size(); ++i)
      if (!ts_.conditions[i].changes_flow()) conds.push_back(static_cast<int>(i));
    if (conds.empty()) return reduced_one(c, -1);
    Outcome o;
    for (int i : conds) {
      const Outcome one = reduced_one(c, i);
      if (one.status != Status::ok) return one;
      o.conditions.push_back(one.parts);
    }
    o.parts = combine(o.conditions, ts_.robust);
    return o;
  }

  Outcome reduced_one(const FlapControl& c, int cond) const {
    fitting::FlapReducedModel m = rm_;
    const RollMotion* start = &cx_.start.march.body;
    const RollHistory* before = &cx_.start.history;
    if (cond >= 0) {
      const SimulationOptions s = ts_.conditions[static_cast<size_t>(cond)].apply(st_);
      m.roll = s.dynamics.roll;
      m.props = s.flap_mass();
      start = &cx_.condition_starts[static_cast<size_t>(cond)].march.body;
      before = &cx_.condition_starts[static_cast<size_t>(cond)].history;
    }
    // A lag model starts with the flow's memory of the uncontrolled motion up to t0.
    if (m.aero.wing_states() > 0 || m.aero.flap_lag) m.start = m.aero.states_after(*before);
    const auto& body = *start;
    const auto r = c.feedback
                       ? fitting::simulate(m, FlapFeedback(c.gains, st_.time.dt), body, ts_.t0, st_.time.t_end,
                                           st_.time.dt)
                       : fitting::simulate(m, c.law, body, ts_.t0, st_.time.t_end, st_.time.dt);
    Outcome o;
    if (r.diverged) {
      o.status = Status::failed;
      o.message = "the reduced model diverged";
      return o;
    }
    o.parts = ts_.objective.measure(optim::trace_of(r));
    return o;
  }

  // A single journalled evaluation (baselines, training runs, verifications).
  Evaluation single(const std::string& tag, const std::string& law, const std::vector<double>& x,
                    const std::function<Outcome()>& f, const std::vector<std::string>& names = {}) {
    if (auto e = journal_.find(tag, x)) return *e;
    Evaluation e;
    e.tag = tag;
    e.law = law;
    e.x = x;
    e.names = names;
    const auto t1 = std::chrono::steady_clock::now();
    try {
      const Outcome o = f();
      e.parts = o.parts;
      e.history = o.history;
      e.conditions = o.conditions;
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception& ex) {
      if (stopped()) throw Interrupted(kInterrupted);
      e.status = Status::failed;
      e.message = ex.what();
      e.parts.objective = ts_.coupled.failure_penalty;
    }
    e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    journal_.append(e);
    return e;
  }

  LawSpace space_of(LawKind k) const {
    LawSpace s = ts_.bounds;
    s.t0 = ts_.t0;
    s.decay = k.decay;
    s.feedback = k.feedback;
    return s;
  }

  // The paper's law and no control by the coupled simulation; the training runs.
  void baselines_and_training(bool need_model) {
    training_.assign(ts_.training_frequencies.size(), Evaluation{});
    training_histories_.assign(ts_.training_frequencies.size(), RollHistory{});
    std::vector<std::function<void()>> jobs;
    if (ts_.fidelity != Fidelity::reduced) {
      jobs.emplace_back(counted([this] {
        const bool fb = paper_.feedback;
        out_.baseline = single("baseline", "baseline",
                               fb ? std::vector<double>{paper_.gains.kp, paper_.gains.kd, paper_.gains.ki}
                                  : std::vector<double>{rad2deg(paper_.law.amplitude), paper_.law.frequency},
                               [this] { return coupled(paper_, "baseline"); },
                               fb ? std::vector<std::string>{"kp", "kd", "ki"}
                                  : std::vector<std::string>{"amplitude_deg", "frequency"});
      }));
      jobs.emplace_back(counted([this] {
        out_.uncontrolled =
            single("uncontrolled", "uncontrolled", {}, [this] { return coupled(FlapControl{}, "uncontrolled", false); });
      }));
    }
    if (need_model && !cx_.model)
      for (size_t i = 0; i < ts_.training_frequencies.size(); ++i)
        jobs.emplace_back(counted([this, i] {
          FlapControl law;
          law.law.amplitude = deg2rad(ts_.training_amplitude_deg);
          law.law.frequency = ts_.training_frequencies[i];
          law.law.t0 = ts_.t0;
          const std::string id = "training-" + std::to_string(i);
          training_[i] = single("training", "training", {ts_.training_amplitude_deg, law.law.frequency}, [&] {
            const RollHistory h = coupled_run(law, id, true);
            {
              std::lock_guard<std::mutex> lock(training_mutex_);
              training_histories_[i] = h;
            }
            Outcome o;
            o.parts = ts_.objective.measure(trace_of(h));
            o.history = history_of(id);
            return o;
          }, {"amplitude_deg", "frequency"});
        }));
    run_parallel(jobs, parallel_);
    if (stopped()) throw Interrupted(kInterrupted);
  }

  // The reduced model with flap input: given, or fitted to the training runs.
  void identify_model() {
    if (cx_.model) {
      out_.model = cx_.model;
    } else {
      RollHistory all;
      all.enable_flaps();
      for (size_t i = 0; i < training_.size(); ++i) {
        const Evaluation& e = training_[i];
        if (e.status != Status::ok) throw InputError("tune.training_frequencies", "a training run failed: " + e.message);
        // A training run found in the journal (a resumed study) left its history on disk.
        const RollHistory h = (training_histories_[i].empty() ? read_history_csv(cx_.out / e.history)
                                                              : training_histories_[i])
                                  .window(ts_.t0, st_.time.t_end);
        for (size_t k = 0; k < h.size(); ++k)
          all.append({h.t[k], h.theta[k], h.rate[k], h.acceleration[k], h.cr[k], h.cn[k], h.subiteration_drop[k],
                      h.flap[k], h.flap_rate[k], h.flap_acc[k]});
      }
      if (cx_.training_extra) {
        const RollHistory& h = *cx_.training_extra;
        for (size_t k = 0; k < h.size(); ++k) {
          const bool f = h.has_flaps();
          all.append({h.t[k], h.theta[k], h.rate[k], h.acceleration[k], h.cr[k], h.cn[k], h.subiteration_drop[k],
                      f ? h.flap[k] : 0.0, f ? h.flap_rate[k] : 0.0, f ? h.flap_acc[k] : 0.0});
        }
      }
      fitting::FitOptions fo;
      fo.terms = ts_.model_terms;
      const fitting::FitResult fr = fitting::fit_equation_error(all, fo);
      ReducedModelInfo m;
      m.method = cx_.training_extra ? "equation-error on the training runs and tune.training_history"
                                    : "equation-error on the training runs";
      m.terms = fr.terms;
      m.a = fr.a;
      m.f = fr.flap;
      m.r2 = fr.r2;
      m.rms = fr.rms;
      m.samples = fr.samples;
      out_.model = m;
    }
    if (out_.model->lag) {
      rm_.aero = *out_.model->lag;
    } else {
      rm_.aero.a = out_.model->a;
      rm_.aero.f = out_.model->f;
    }
    rm_.roll = st_.dynamics.roll;
    rm_.props = st_.flap_mass();
    rm_.model = st_.flaps.model;
  }

  // One stage: per law an optional design-of-experiments sweep (Halton points), then
  // `starts` optimisations from the best points (the first from the paper's law when
  // there is no DOE); every independent evaluation or optimisation runs in parallel.
  // Returns the best per law.
  std::vector<TuneResult> run_stage(const std::string& prefix, const Evaluator& ev, const TunerOptions& opts,
                                    int doe_points, int starts, bool count_jobs) {
    const size_t nl = ts_.laws.size();
    std::vector<std::vector<Evaluation>> doe(nl, std::vector<Evaluation>(static_cast<size_t>(doe_points)));
    std::vector<std::function<void()>> jobs;
    auto wrap = [&](std::function<void()> f) { return count_jobs ? counted(std::move(f)) : f; };
    for (size_t i = 0; i < nl; ++i)
      for (int k = 0; k < doe_points; ++k)
        jobs.emplace_back(wrap([&, i, k] {
          const LawSpace sp = space_of(ts_.laws[i]);
          const std::vector<double> x = halton_point(sp, k + 1);
          const std::string tag = prefix + "doe-" + law_name(ts_.laws[i]);
          doe[i][static_cast<size_t>(k)] = single(tag, law_name(ts_.laws[i]), x,
                                                  [&] { return ev(sp.control(x), tag + "-" + std::to_string(k)); },
                                                  sp.names());
        }));
    run_parallel(jobs, parallel_);
    jobs.clear();
    std::vector<std::vector<TuneResult>> runs(nl, std::vector<TuneResult>(static_cast<size_t>(starts)));
    for (size_t i = 0; i < nl; ++i)
      for (int s_i = 0; s_i < starts; ++s_i)
        jobs.emplace_back(wrap([&, i, s_i] {
          const LawSpace sp = space_of(ts_.laws[i]);
          TunerOptions o = opts;
          // Starts: the best DOE points in order, else the paper's law and then Halton points.
          std::vector<Evaluation> ranked = doe[i];
          std::sort(ranked.begin(), ranked.end(),
                    [](const auto& a, const auto& b) { return a.parts.objective < b.parts.objective; });
          if (static_cast<size_t>(s_i) < ranked.size() && ranked[static_cast<size_t>(s_i)].status == Status::ok)
            o.start = ranked[static_cast<size_t>(s_i)].x;
          else if (s_i > 0)
            o.start = halton_point(sp, 1000 + s_i);
          else
            o.start = informative_start(sp, paper_);
          o.seed = opts.seed + static_cast<unsigned>(s_i);
          std::string tag = prefix + law_name(ts_.laws[i]);
          if (starts > 1) tag += "-s" + std::to_string(s_i);
          runs[i][static_cast<size_t>(s_i)] = tune(tag, sp, ts_.objective, o, ev, journal_, cx_.stop);
        }));
    run_parallel(jobs, parallel_);
    std::vector<TuneResult> best(nl);
    for (size_t i = 0; i < nl; ++i) best[i] = best_of(runs[i], doe[i], prefix, i, starts, doe_points);
    return best;
  }

  // The best of a law's optimisations and DOE points, with their evaluation counts.
  TuneResult best_of(const std::vector<TuneResult>& runs, const std::vector<Evaluation>& doe,
                     const std::string& prefix, size_t i, int starts, int doe_points) const {
    int b = -1;
    int n_evals = 0, reused = 0, failed = 0;
    std::vector<double> objectives;
    for (int s_i = 0; s_i < starts; ++s_i) {
      const auto& r = runs[static_cast<size_t>(s_i)];
      n_evals += r.evaluations;
      reused += r.reused;
      failed += r.failed;
      objectives.insert(objectives.end(), r.objectives.begin(), r.objectives.end());
      if (!r.best_x.empty() && (b < 0 || r.best.parts.objective < runs[static_cast<size_t>(b)].best.parts.objective))
        b = s_i;
    }
    TuneResult best = runs[static_cast<size_t>(std::max(b, 0))];
    if (starts > 1) best.tag = prefix + law_name(ts_.laws[i]);
    // A DOE point may beat every optimisation.
    for (const auto& e : doe)
      if (e.status == Status::ok && (best.best_x.empty() || e.parts.objective < best.best.parts.objective)) {
        best.best = e;
        best.best_x = e.x;
        best.best_control = space_of(ts_.laws[i]).control(e.x);
      }
    std::vector<double> all;
    for (const auto& e : doe) all.push_back(e.parts.objective);
    all.insert(all.end(), objectives.begin(), objectives.end());
    best.objectives = all;
    best.evaluations = n_evals + doe_points;
    best.reused = reused;
    best.failed = failed;
    return best;
  }

  // Multi-fidelity: each law's reduced optimum measured by the coupled simulation,
  // then refined there.
  void verify_and_refine() {
    out_.coupled.assign(ts_.laws.size(), TuneResult{});
    std::vector<std::function<void()>> jobs;
    for (size_t i = 0; i < ts_.laws.size(); ++i)
      jobs.emplace_back(counted([this, i] {
        const LawSpace sp = space_of(ts_.laws[i]);
        const TuneResult& red = out_.reduced[i];
        const std::string tag = std::string("refine-") + law_name(ts_.laws[i]);
        // Journalled under the refinement's tag: when the refinement starts at this very
        // point (BOBYQA moves a start that lies on a bound), it is looked up, not redone.
        if (!red.best_x.empty()) {
          const std::vector<double> x = red.best_x;
          out_.verify[i] = single(tag, law_name(ts_.laws[i]), x,
                                  [&] { return coupled(sp.control(x), tag + "-verify"); }, sp.names());
        }
        TunerOptions o = ts_.coupled;
        o.algorithm = ts_.refine_algorithm;
        o.max_evaluations = ts_.refine_evaluations;
        o.initial_step = ts_.refine_step;
        o.start = red.best_x.empty() ? informative_start(sp, paper_) : red.best_x;
        TuneResult& cop = out_.coupled[i];
        cop = tune(tag, sp, ts_.objective, o, coupled_, journal_, cx_.stop);
        // The verified point may stay the best.
        const Evaluation& v = out_.verify[i];
        if (v.status == Status::ok && !v.x.empty() &&
            (cop.best_x.empty() || v.parts.objective < cop.best.parts.objective)) {
          cop.best = v;
          cop.best_x = v.x;
          cop.best_control = sp.control(v.x);
        }
      }));
    run_parallel(jobs, parallel_);
  }

  const TuningSettings& ts_;
  const TuningContext& cx_;
  const SimulationOptions& st_;
  Journal& journal_;
  TuningOutcome out_;
  FlapControl paper_;
  int cores_ = 1, parallel_ = 1, expected_ = 0;
  std::atomic<int> active_{0};
  std::mutex progress_mutex_, training_mutex_;
  int coupled_done_ = 0;
  std::vector<Evaluation> training_;
  std::vector<RollHistory> training_histories_;
  fitting::FlapReducedModel rm_;
  Evaluator coupled_, reduced_;
};

}  // namespace

TuningOutcome run_tuning_study(const TuningSettings& ts, const TuningContext& cx) {
  return TuningStudy(ts, cx).run();
}

}  // namespace wr::optim
