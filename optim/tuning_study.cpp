#include "optim/tuning_study.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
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
  if (!(std::abs(training_amplitude_deg) > 0.0 && std::abs(training_amplitude_deg) <= 10.0))
    throw InputError("tune.training_amplitude_deg",
                     "must lie in (0, 10] degrees, got " + std::to_string(training_amplitude_deg));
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
std::vector<double> informative_start(const LawSpace& sp, const FlapLaw& paper) {
  std::vector<double> x = sp.x_of(paper);
  const auto names = sp.names();
  const auto lo = sp.lower(), hi = sp.upper();
  for (size_t k = 0; k < x.size(); ++k)
    if (names[k] == "amplitude_deg" && std::abs(x[k]) < 1e-3 * (hi[k] - lo[k]))
      x[k] = lo[k] + 0.75 * (hi[k] - lo[k]);
  return x;
}

}  // namespace

TuningOutcome run_tuning_study(const TuningSettings& ts, const TuningContext& cx) {
  const SimulationOptions& st = cx.simulation;
  Journal& journal = *cx.journal;
  const std::atomic<bool>* stop = cx.stop;
  auto stopped = [&] { return stop && stop->load(); };
  TuningOutcome out;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int parallel = ts.parallel > 0 ? ts.parallel : cores;
  const int threads_per_eval = std::max(1, cores / parallel);
  out.parallel = parallel;
  out.threads_per_evaluation = threads_per_eval;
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
  if (ts.fidelity == Fidelity::coupled) expected += nlaws * (ts.coupled.max_evaluations * ts.starts + ts.doe_points);
  if (ts.fidelity == Fidelity::multi) expected += nlaws * (ts.refine_evaluations + 1);
  if (ts.fidelity != Fidelity::coupled && !cx.model) expected += static_cast<int>(ts.training_frequencies.size());
  std::mutex progress_mutex;
  int coupled_done = 0;

  const fs::path evals = cx.out / "evaluations";
  // A coupled evaluation: the controlled run continued from the checkpoint, in-process.
  auto coupled_run = [&](const FlapLaw& law, const std::string& id, bool flaps) -> RollHistory {
    omp_set_num_threads(std::max(threads_per_eval, cores / std::max(1, active.load())));
    SimulationOptions s = st;
    s.flaps.enabled = flaps;
    s.flaps.law = law;
    s.flaps.trigger_after = -1.0;
    CoupledSimulation sim(s, cx.start);
    if (sim.run(stop) == RunStatus::interrupted) throw Interrupted("evaluation " + id + " abandoned");
    fs::create_directories(evals / id);
    io::write_atomic(evals / id / "history.csv", history_csv(sim.history()));  // for plots
    {
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++coupled_done;
      if (cx.progress) cx.progress(coupled_done, expected, id);
    }
    return sim.history();
  };
  auto history_of = [](const std::string& id) { return (fs::path("evaluations") / id / "history.csv").string(); };
  // Training histories are kept in memory for the model fit.
  std::mutex training_mutex;
  std::vector<RollHistory> training_histories(ts.training_frequencies.size());
  const Evaluator coupled = [&](const FlapLaw& law, const std::string& id) {
    Outcome o;
    o.parts = ts.objective.measure(trace_of(coupled_run(law, id, true)));
    o.history = history_of(id);
    return o;
  };
  // A single journalled evaluation (baselines, training runs, verifications).
  auto single = [&](const std::string& tag, const std::string& law, const std::vector<double>& x,
                    const std::function<Outcome()>& f, const std::vector<std::string>& names = {}) {
    if (auto e = journal.find(tag, x)) return *e;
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
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception& ex) {
      if (stopped()) throw Interrupted(kInterrupted);
      e.status = Status::failed;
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
  out.paper = paper;
  std::vector<Evaluation> training(ts.training_frequencies.size());
  std::vector<std::function<void()>> first_jobs;
  if (ts.fidelity != Fidelity::reduced) {
    first_jobs.emplace_back(counted([&] {
      out.baseline = single("baseline", "baseline", {rad2deg(paper.amplitude), paper.frequency},
                            [&] { return coupled(paper, "baseline"); }, {"amplitude_deg", "frequency"});
    }));
    first_jobs.emplace_back(counted([&] {
      out.uncontrolled = single("uncontrolled", "uncontrolled", {}, [&] {
        Outcome o;
        o.parts = ts.objective.measure(trace_of(coupled_run(FlapLaw{}, "uncontrolled", false)));
        o.history = history_of("uncontrolled");
        return o;
      });
    }));
  }
  const bool need_model = ts.fidelity != Fidelity::coupled;
  if (need_model && !cx.model)
    for (size_t i = 0; i < ts.training_frequencies.size(); ++i)
      first_jobs.emplace_back(counted([&, i] {
        FlapLaw law;
        law.amplitude = deg2rad(ts.training_amplitude_deg);
        law.frequency = ts.training_frequencies[i];
        law.t0 = ts.t0;
        const std::string id = "training-" + std::to_string(i);
        training[i] = single("training", "training", {ts.training_amplitude_deg, law.frequency}, [&] {
          const RollHistory h = coupled_run(law, id, true);
          {
            std::lock_guard<std::mutex> lock(training_mutex);
            training_histories[i] = h;
          }
          Outcome o;
          o.parts = ts.objective.measure(trace_of(h));
          o.history = history_of(id);
          return o;
        }, {"amplitude_deg", "frequency"});
      }));
  run_parallel(first_jobs, parallel);
  if (stopped()) throw Interrupted(kInterrupted);

  // The reduced model with flap input.
  fitting::FlapReducedModel rm;
  if (need_model) {
    if (cx.model) {
      out.model = cx.model;
    } else {
      RollHistory all;
      all.enable_flaps();
      for (size_t i = 0; i < training.size(); ++i) {
        const Evaluation& e = training[i];
        if (e.status != Status::ok) throw InputError("tune.training_frequencies", "a training run failed: " + e.message);
        // A training run found in the journal (resume) left its history on disk.
        const RollHistory h = (training_histories[i].empty() ? read_history_csv(cx.out / e.history)
                                                             : training_histories[i])
                                  .window(ts.t0, st.time.t_end);
        for (size_t k = 0; k < h.size(); ++k)
          all.append({h.t[k], h.theta[k], h.rate[k], h.acceleration[k], h.cr[k], h.cn[k], h.subiteration_drop[k],
                      h.flap[k], h.flap_rate[k], h.flap_acc[k]});
      }
      fitting::FitOptions fo;
      fo.terms = ts.model_terms;
      const fitting::FitResult fr = fitting::fit_equation_error(all, fo);
      ReducedModelInfo m;
      m.method = "equation-error on the training runs";
      m.terms = fr.terms;
      m.a = fr.a;
      m.f = fr.flap;
      m.r2 = fr.r2;
      m.rms = fr.rms;
      m.samples = fr.samples;
      out.model = m;
    }
    rm.a = out.model->a;
    rm.f = out.model->f;
    rm.roll = st.dynamics.roll;
    rm.props = st.flap_mass();
    rm.model = st.flaps.model;
  }
  const RollMotion start = cx.start.march.body;
  const Evaluator reduced = [&](const FlapLaw& law, const std::string&) {
    const auto r = fitting::simulate(rm, law, start, ts.t0, st.time.t_end, st.time.dt);
    Outcome o;
    if (r.diverged) {
      o.status = Status::failed;
      o.message = "the reduced model diverged";
      return o;
    }
    Trace tr;
    tr.t = r.t;
    for (double th : r.theta) tr.theta_deg.push_back(rad2deg(th));
    tr.flap_rad = r.flap;
    o.parts = ts.objective.measure(tr);
    return o;
  };

  // The optimisations, one per decay law, the laws in parallel.
  out.verify.assign(ts.laws.size(), Evaluation{});
  auto space_of = [&](FlapDecay d) {
    LawSpace s = ts.bounds;
    s.t0 = ts.t0;
    s.decay = d;
    return s;
  };
  // One stage: per law an optional design-of-experiments sweep (Halton points), then
  // `starts` optimisations from the best points (the first from the paper's law when
  // there is no DOE); every independent evaluation or optimisation runs in parallel.
  auto run_stage = [&](const std::string& prefix, const Evaluator& ev, const TunerOptions& opts, int doe_points,
                       int starts, bool count_jobs) {
    const size_t nl = ts.laws.size();
    std::vector<std::vector<Evaluation>> doe(nl, std::vector<Evaluation>(static_cast<size_t>(doe_points)));
    std::vector<std::function<void()>> jobs;
    auto wrap = [&](std::function<void()> f) { return count_jobs ? counted(std::move(f)) : f; };
    for (size_t i = 0; i < nl; ++i)
      for (int k = 0; k < doe_points; ++k)
        jobs.emplace_back(wrap([&, i, k] {
          const LawSpace sp = space_of(ts.laws[i]);
          const std::vector<double> x = halton_point(sp, k + 1);
          const std::string tag = prefix + "doe-" + decay_name(ts.laws[i]);
          doe[i][static_cast<size_t>(k)] = single(tag, decay_name(ts.laws[i]), x,
                                                  [&] { return ev(sp.law(x), tag + "-" + std::to_string(k)); },
                                                  sp.names());
        }));
    run_parallel(jobs, parallel);
    jobs.clear();
    std::vector<std::vector<TuneResult>> runs(nl, std::vector<TuneResult>(static_cast<size_t>(starts)));
    for (size_t i = 0; i < nl; ++i)
      for (int s_i = 0; s_i < starts; ++s_i)
        jobs.emplace_back(wrap([&, i, s_i] {
          const LawSpace sp = space_of(ts.laws[i]);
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
            o.start = informative_start(sp, paper);
          o.seed = opts.seed + static_cast<unsigned>(s_i);
          std::string tag = prefix + decay_name(ts.laws[i]);
          if (starts > 1) tag += "-s" + std::to_string(s_i);
          runs[i][static_cast<size_t>(s_i)] = tune(tag, sp, ts.objective, o, ev, journal, stop);
        }));
    run_parallel(jobs, parallel);
    std::vector<TuneResult> best(nl);
    for (size_t i = 0; i < nl; ++i) {
      int b = -1;
      int n_evals = 0, reused = 0, failed = 0;
      std::vector<double> objectives;
      for (int s_i = 0; s_i < starts; ++s_i) {
        const auto& r = runs[i][static_cast<size_t>(s_i)];
        n_evals += r.evaluations;
        reused += r.reused;
        failed += r.failed;
        objectives.insert(objectives.end(), r.objectives.begin(), r.objectives.end());
        if (!r.best_x.empty() &&
            (b < 0 || r.best.parts.objective < runs[i][static_cast<size_t>(b)].best.parts.objective))
          b = s_i;
      }
      best[i] = runs[i][static_cast<size_t>(std::max(b, 0))];
      if (starts > 1) best[i].tag = prefix + decay_name(ts.laws[i]);
      // A DOE point may beat every optimisation.
      for (const auto& e : doe[i])
        if (e.status == Status::ok && (best[i].best_x.empty() || e.parts.objective < best[i].best.parts.objective)) {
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
  if (need_model) out.reduced = run_stage("reduced-", reduced, ts.reduced, ts.reduced_doe, ts.reduced_starts, false);
  if (ts.fidelity == Fidelity::coupled)
    out.coupled = run_stage("coupled-", coupled, ts.coupled, ts.doe_points, ts.starts, true);
  if (ts.fidelity == Fidelity::multi) {
    out.coupled.assign(ts.laws.size(), TuneResult{});
    std::vector<std::function<void()>> jobs;
    for (size_t i = 0; i < ts.laws.size(); ++i)
      jobs.emplace_back(counted([&, i] {
        const LawSpace sp = space_of(ts.laws[i]);
        const TuneResult& red = out.reduced[i];
        const std::string tag = std::string("refine-") + decay_name(ts.laws[i]);
        // The reduced optimum measured by the coupled simulation, then refined from there.
        // Journalled under the refinement's tag: when the refinement starts at this very
        // point (BOBYQA moves a start that lies on a bound), it is looked up, not redone.
        if (!red.best_x.empty()) {
          const std::vector<double> x = red.best_x;
          out.verify[i] = single(tag, decay_name(ts.laws[i]), x, [&] { return coupled(sp.law(x), tag + "-verify"); },
                                 sp.names());
        }
        TunerOptions o = ts.coupled;
        o.algorithm = ts.refine_algorithm;
        o.max_evaluations = ts.refine_evaluations;
        o.initial_step = ts.refine_step;
        o.start = red.best_x.empty() ? informative_start(sp, paper) : red.best_x;
        TuneResult& cop = out.coupled[i];
        cop = tune(tag, sp, ts.objective, o, coupled, journal, stop);
        // The verified point may stay the best.
        const Evaluation& v = out.verify[i];
        if (v.status == Status::ok && !v.x.empty() &&
            (cop.best_x.empty() || v.parts.objective < cop.best.parts.objective)) {
          cop.best = v;
          cop.best_x = v.x;
          cop.best_law = sp.law(v.x);
        }
      }));
    run_parallel(jobs, parallel);
  }
  if (stopped()) throw Interrupted(kInterrupted);

  // Baselines by the reduced model too (the reduced study's reference, and the model's fidelity).
  if (need_model) {
    out.baseline_reduced = reduced(paper, "").parts;
    out.uncontrolled_reduced = reduced(FlapLaw{}, "").parts;
  }
  if (!out.best()) throw InputError("tune", "no evaluation succeeded (see journal.jsonl)");
  return out;
}

}  // namespace wr::optim
