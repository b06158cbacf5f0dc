#include "optim/tuner.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <nlopt.hpp>
#include <sstream>
#include <thread>

#include "core/types.hpp"

namespace wr::optim {

namespace {

const std::map<std::string, Algorithm>& algorithms() {
  static const std::map<std::string, Algorithm> m = {
      {"bobyqa", Algorithm::bobyqa}, {"cobyla", Algorithm::cobyla},     {"sbplx", Algorithm::sbplx},
      {"neldermead", Algorithm::neldermead}, {"direct-l", Algorithm::direct_l}, {"crs2", Algorithm::crs2},
      {"isres", Algorithm::isres},   {"mlsl", Algorithm::mlsl}};
  return m;
}

nlopt::algorithm nlopt_of(Algorithm a) {
  switch (a) {
    case Algorithm::bobyqa: return nlopt::LN_BOBYQA;
    case Algorithm::cobyla: return nlopt::LN_COBYLA;
    case Algorithm::sbplx: return nlopt::LN_SBPLX;
    case Algorithm::neldermead: return nlopt::LN_NELDERMEAD;
    case Algorithm::direct_l: return nlopt::GN_DIRECT_L;
    case Algorithm::crs2: return nlopt::GN_CRS2_LM;
    case Algorithm::isres: return nlopt::GN_ISRES;
    case Algorithm::mlsl: return nlopt::G_MLSL_LDS;
  }
  return nlopt::LN_BOBYQA;
}

bool takes_constraints(Algorithm a) { return a == Algorithm::cobyla || a == Algorithm::isres; }

const char* result_text(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "evaluation limit";
    case nlopt::MAXTIME_REACHED: return "time limit";
    default: return "stopped";
  }
}

struct Context {
  const std::string* tag;
  const LawSpace* space;
  const ObjectiveSpec* objective;
  const TunerOptions* options;
  const Evaluator* evaluate;
  Journal* journal;
  const std::atomic<bool>* stop;
  nlopt::opt* opt;
  TuneResult* result;
  bool constraints_to_nlopt;
};

double violation(const std::vector<double>& g) {
  double v = 0.0;
  for (double gi : g) v += std::max(0.0, gi);
  return v;
}

double objective_fn(unsigned n, const double* xp, double*, void* data) {
  auto& c = *static_cast<Context*>(data);
  TuneResult& r = *c.result;
  const std::vector<double> x(xp, xp + n);
  const int index = r.evaluations++;
  Evaluation e;
  if (auto found = c.journal->find(*c.tag, x)) {
    e = *found;
    ++r.reused;
  } else {
    if (c.stop && c.stop->load()) {
      --r.evaluations;
      c.opt->force_stop();
      return HUGE_VAL;
    }
    e.tag = *c.tag;
    e.law = law_name(c.space->kind());
    e.index = index;
    e.names = c.space->names();
    e.x = x;
    const FlapControl law = c.space->control(x);
    const double v = violation(c.objective->constraints(law));
    const auto t0 = std::chrono::steady_clock::now();
    if (v > 0.0 && !c.constraints_to_nlopt) {
      e.status = Status::infeasible;
      e.message = "flap angle or rate limit exceeded by " + std::to_string(v);
      e.parts.objective = c.options->failure_penalty * (1.0 + v);
    } else {
      std::ostringstream id;
      id << *c.tag << '-' << index;
      Outcome o;
      try {
        o = (*c.evaluate)(law, id.str());
      } catch (const std::exception& ex) {
        if (c.stop && c.stop->load()) {  // abandoned by an interrupt: not a result
          --r.evaluations;
          c.opt->force_stop();
          return HUGE_VAL;
        }
        o.status = Status::failed;
        o.message = ex.what();
      }
      e.parts = o.parts;
      e.status = o.status;
      e.message = o.message;
      e.history = o.history;
      e.conditions = o.conditions;
      if (e.status != Status::ok || !std::isfinite(e.parts.objective)) {
        e.status = Status::failed;
        e.parts.objective = c.options->failure_penalty;
      }
    }
    e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    c.journal->append(e, e.wall_s > 0.05);  // cheap (reduced-model) evaluations are not fsynced one by one
  }
  if (e.status == Status::failed) ++r.failed;
  r.objectives.push_back(e.parts.objective);
  const bool feasible = e.status == Status::ok && (!c.constraints_to_nlopt ||
                                             violation(c.objective->constraints(c.space->control(x))) <= 0.0);
  if (feasible && (r.best_x.empty() || e.parts.objective < r.best.parts.objective)) {
    r.best_x = x;
    r.best = e;
  }
  return e.parts.objective;
}

double constraint_fn(unsigned n, const double* xp, double*, void* data) {
  auto& c = *static_cast<std::pair<Context*, int>*>(data);
  const std::vector<double> x(xp, xp + n);
  return c.first->objective->constraints(c.first->space->control(x))[static_cast<size_t>(c.second)];
}

}  // namespace

Algorithm parse_algorithm(const std::string& name, const std::string& key) {
  const auto it = algorithms().find(name);
  if (it == algorithms().end())
    throw InputError(key, "unknown algorithm \"" + name +
                              "\"; expected bobyqa, cobyla, sbplx, neldermead, direct-l, crs2, isres or mlsl");
  return it->second;
}

const char* algorithm_name(Algorithm a) {
  for (const auto& [k, v] : algorithms())
    if (v == a) return k.c_str();
  return "?";
}

bool is_global(Algorithm a) {
  return a == Algorithm::direct_l || a == Algorithm::crs2 || a == Algorithm::isres || a == Algorithm::mlsl;
}

void TunerOptions::validate() const {
  if (max_evaluations < 1 || max_evaluations > 100000)
    throw InputError("tune.max_evaluations", "must lie in [1, 100000], got " + std::to_string(max_evaluations));
  if (!(max_time_s >= 0.0)) throw InputError("tune.max_time_s", "must be >= 0");
  if (!(xtol_rel >= 0.0 && ftol_rel >= 0.0)) throw InputError("tune.xtol_rel", "tolerances must be >= 0");
  if (!(initial_step > 0.0 && initial_step <= 1.0)) throw InputError("tune.initial_step", "must lie in (0, 1]");
  if (is_global(local)) throw InputError("tune.local_algorithm", "must be a local algorithm");
}

TuneResult tune(const std::string& tag, const LawSpace& space, const ObjectiveSpec& objective,
                const TunerOptions& o, const Evaluator& evaluate, Journal& journal, const std::atomic<bool>* stop) {
  o.validate();
  space.validate("tune.bounds");
  const std::vector<double> lo = space.lower(), hi = space.upper();
  const unsigned n = static_cast<unsigned>(lo.size());
  TuneResult r;
  r.tag = tag;
  r.space = space;
  nlopt::srand(o.seed);  // NLopt's generator is per thread
  nlopt::opt opt(nlopt_of(o.algorithm), n);
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_maxeval(o.max_evaluations);
  if (o.max_time_s > 0.0) opt.set_maxtime(o.max_time_s);
  opt.set_xtol_rel(o.xtol_rel);
  opt.set_ftol_rel(o.ftol_rel);
  std::vector<double> step(n);
  for (unsigned i = 0; i < n; ++i) step[i] = o.initial_step * (hi[i] - lo[i]);
  if (!is_global(o.algorithm)) opt.set_initial_step(step);
  if (o.algorithm == Algorithm::mlsl) {
    nlopt::opt local(nlopt_of(o.local), n);
    local.set_xtol_rel(o.xtol_rel);
    local.set_ftol_rel(o.ftol_rel);
    local.set_initial_step(step);
    opt.set_local_optimizer(local);
  }
  Context c{&tag, &space, &objective, &o, &evaluate, &journal, stop, &opt, &r, takes_constraints(o.algorithm)};
  opt.set_min_objective(objective_fn, &c);
  std::vector<std::pair<Context*, int>> cdata = {{&c, 0}, {&c, 1}};
  if (c.constraints_to_nlopt) {
    if (std::isfinite(objective.max_angle_deg)) opt.add_inequality_constraint(constraint_fn, &cdata[0], 1e-6);
    if (std::isfinite(objective.max_rate_deg)) opt.add_inequality_constraint(constraint_fn, &cdata[1], 1e-6);
  }
  std::vector<double> x = o.start.empty() ? space.midpoint() : o.start;
  if (x.size() != n) throw InputError("tune.start", "expected " + std::to_string(n) + " values");
  for (unsigned i = 0; i < n; ++i)
    if (x[i] < lo[i] || x[i] > hi[i]) throw InputError("tune.start", "the start lies outside the bounds");
  double f = 0.0;
  try {
    r.stop_reason = result_text(opt.optimize(x, f));
  } catch (const nlopt::forced_stop&) {
    r.stop_reason = "interrupted";
  } catch (const nlopt::roundoff_limited&) {
    r.stop_reason = "roundoff limited";
  } catch (const std::exception& ex) {
    r.stop_reason = std::string("NLopt: ") + ex.what();
  }
  if (!r.best_x.empty()) r.best_control = space.control(r.best_x);
  return r;
}

void run_parallel(std::vector<std::function<void()>> jobs, int workers) {
  std::atomic<size_t> next{0};
  std::mutex m;
  std::exception_ptr first;
  auto work = [&] {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      try {
        jobs[i]();
      } catch (...) {
        std::lock_guard<std::mutex> lock(m);
        if (!first) first = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  const int w = std::max(1, std::min<int>(workers, static_cast<int>(jobs.size())));
  for (int i = 1; i < w; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace wr::optim
