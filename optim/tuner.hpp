// NLopt around a flap-law evaluator (docs/theory.md section 8).  One optimisation tunes one
// law (a decay law or the feedback law) over its LawSpace; each evaluation is looked up in the journal first
// (resume) and appended to it after.  A failed evaluation (diverged flow, any
// error) scores `failure_penalty` and the optimisation goes on.  Constraints on
// the largest flap angle and rate go to NLopt for COBYLA and ISRES, which take
// them; for the others an infeasible law scores the penalty plus its violation
// without being simulated.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "optim/flap_space.hpp"
#include "optim/journal.hpp"
#include "optim/objective.hpp"

namespace wr::optim {

enum class Algorithm { bobyqa, cobyla, sbplx, neldermead, direct_l, crs2, isres, mlsl };

/// bobyqa, cobyla, sbplx, neldermead, direct-l, crs2, isres, mlsl; throws InputError naming `key`.
Algorithm parse_algorithm(const std::string& name, const std::string& key);
const char* algorithm_name(Algorithm a);
bool is_global(Algorithm a);

struct TunerOptions {
  Algorithm algorithm = Algorithm::bobyqa;
  Algorithm local = Algorithm::bobyqa;  // MLSL's local optimiser
  int max_evaluations = 20;             // per optimisation
  double max_time_s = 0.0;              // 0: no limit
  double xtol_rel = 1e-3, ftol_rel = 1e-4;
  double initial_step = 0.25;           // local algorithms' first step, a fraction of each range
  unsigned seed = 1;                    // stochastic algorithms (CRS2, ISRES, MLSL)
  double failure_penalty = 1e3;
  std::vector<double> start;            // empty: the middle of the bounds
  void validate() const;
};

/// What an evaluation returns (parts of the objective, or a failure).
struct Outcome {
  Parts parts;
  Status status = Status::ok;  // ok or failed
  std::string message;
  std::string history;        // optional file of the evaluation's history
  std::vector<Parts> conditions;  // a robust design: each condition's parts
};
/// Evaluates a law; `id` names the evaluation uniquely within the study (a folder
/// name).  Must be safe to call from several threads at once.
using Evaluator = std::function<Outcome(const FlapControl& control, const std::string& id)>;

struct TuneResult {
  std::string tag;
  LawSpace space;
  std::vector<double> best_x;
  FlapControl best_control;
  Evaluation best;
  int evaluations = 0;  // requested by the optimiser
  int reused = 0;       // of those, found in the journal
  int failed = 0;
  std::vector<double> objectives;  // in evaluation order
  std::string stop_reason;
};

/// Runs one optimisation.  `stop` set from outside (SIGINT) ends it after the
/// running evaluation.
TuneResult tune(const std::string& tag, const LawSpace& space, const ObjectiveSpec& objective,
                const TunerOptions& options, const Evaluator& evaluate, Journal& journal,
                const std::atomic<bool>* stop = nullptr);

/// Runs independent jobs on `workers` threads (one job a thread at a time);
/// rethrows the first exception after all have finished.
void run_parallel(std::vector<std::function<void()>> jobs, int workers);

}  // namespace wr::optim
