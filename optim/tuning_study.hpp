// A tuning study's stages (design of experiments, multistart, the reduced-model
// stage, coupled verification and refinement, baselines), callable without the
// command line.  The caller gives the controlled simulation's options, the
// uncontrolled checkpoint at the control start t0, a journal and a folder for the
// evaluations' histories; `run_tuning_study` returns every stage's results.
//
// Fidelity:
//   coupled  every evaluation is a coupled simulation restarted from the checkpoint;
//   reduced  the reduced model with flap terms (fitting/reduced_flap.hpp) alone;
//   multi    the reduced model first (trained on forced-flap coupled runs unless a
//            model is given), then each law's reduced optimum verified by the
//            coupled simulation and refined there.
// Coupled evaluations run in-process (core/coupling/simulation.hpp); their
// histories are written to OUT/evaluations/<id>/history.csv for plots, never read
// back.  Independent evaluations and optimisations run in parallel; each
// evaluation takes cores / running-jobs OpenMP threads.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/coupling/simulation.hpp"
#include "fitting/reduced_flap.hpp"
#include "optim/remote.hpp"
#include "optim/tuner.hpp"

namespace wr::optim {

enum class Fidelity { coupled, reduced, multi };

/// A condition of a robust design (tune.condition): the study with these changed.
/// The same law is scored in every condition and the scores combined (Robust).  A
/// changed inertia is the wing's own: explicit flap masses keep theirs (ixx1 moves with it).
struct Condition {
  std::string name;
  std::optional<double> alpha_deg, stiffness, inertia, damping;
  bool changes_flow() const { return alpha_deg.has_value(); }
  SimulationOptions apply(SimulationOptions s) const;
};
enum class Robust { worst, mean };  // the largest objective (its parts), or the mean of each part
/// The conditions' parts combined.
Parts combine(const std::vector<Parts>& parts, Robust r);
/// The objective's view of a reduced-model response (theta in degrees).
Trace trace_of(const fitting::FlapResponse& r);
const char* fidelity_name(Fidelity f);

struct TuningSettings {
  double t0 = 0.0;  // the control start (the checkpoint's time)
  ObjectiveSpec objective;
  std::vector<LawKind> laws = {{FlapDecay::none, false}, {FlapDecay::decaying, false}, {FlapDecay::exponential, false}};
  LawSpace bounds;
  TunerOptions coupled;  // the coupled optimisations (and the refinement's other settings)
  TunerOptions reduced;  // the reduced-model optimisations
  Fidelity fidelity = Fidelity::multi;
  int refine_evaluations = 10;
  Algorithm refine_algorithm = Algorithm::cobyla;  // moves after n + 1 points (BOBYQA needs 2n + 1)
  double refine_step = 0.1;
  int doe_points = 0, starts = 1;           // coupled stage: DOE points per law, optimisations per law
  int reduced_doe = 0, reduced_starts = 1;  // reduced stage
  int parallel = 0;                         // jobs at once; 0: one per core
  std::vector<double> training_frequencies = {4.0, 8.0};
  double training_amplitude_deg = 1.0;
  std::vector<int> model_terms = {1, 2, 3, 4, 5, 13, 14, 15};
  /// Robust design: empty, the study alone.  The reduced model scores the conditions
  /// that change the dynamics only (its aerodynamics is the study's); every coupled
  /// evaluation scores them all.
  std::vector<Condition> conditions;
  Robust robust = Robust::worst;
  /// Throws InputError naming the tune.* key (needs the run's end time).
  void validate(double t_end) const;
};

/// The reduced model's identification (or the model given).
struct ReducedModelInfo {
  std::string method;
  std::vector<int> terms;
  fitting::Coefficients a{};
  fitting::FlapCoefficients f{};
  std::optional<fitting::LagModel> lag;  // a model with the flow's state (fit --model lag): used whole
  double r2 = 0.0, rms = 0.0;
  int samples = 0;
};

struct TuningContext {
  SimulationOptions simulation;  // the controlled study (flaps enabled, free roll)
  Checkpoint start;              // uncontrolled, at t0
  std::filesystem::path out;     // the study folder (evaluations/ goes inside)
  Journal* journal = nullptr;
  const std::atomic<bool>* stop = nullptr;
  std::optional<ReducedModelInfo> model;  // given: no training runs
  /// More identification data beside the training runs (tune.training_history): an
  /// uncontrolled history (its flap columns zero), e.g. the growth from rest, which
  /// holds the small amplitudes the training runs from the cycle do not.
  std::optional<RollHistory> training_extra;
  /// Robust design: each condition's uncontrolled checkpoint at t0 (the study's own when
  /// the condition changes the dynamics only).
  std::vector<Checkpoint> condition_starts;
  /// After each coupled evaluation: (done, expected, id).  Called under a lock.
  std::function<void(int, int, const std::string&)> progress;
  /// Where coupled runs go.  Empty: in this process.  Set (MPI ranks): the request
  /// is handed over and its history comes back; it throws as run_coupled does.
  std::function<RollHistory(const CoupledRequest&)> runner;
};

struct TuningOutcome {
  FlapControl paper;                  // the study's [flaps] law started at t0
  Evaluation baseline, uncontrolled;  // coupled (fidelity coupled or multi)
  std::vector<TuneResult> reduced, coupled;  // per law (coupled: the coupled or refined stage)
  std::vector<Evaluation> verify;     // multi: each reduced optimum by the coupled simulation
  std::optional<ReducedModelInfo> model;
  Parts baseline_reduced, uncontrolled_reduced;
  int parallel = 1, threads_per_evaluation = 1;
  /// The best law of the final stage (reduced for fidelity reduced, else coupled).
  const TuneResult* best() const;
};

/// Runs the study.  Throws InputError when no evaluation succeeded or a training
/// run failed, Interrupted when `stop` was raised (the journal keeps every
/// finished evaluation).
TuningOutcome run_tuning_study(const TuningSettings& settings, const TuningContext& context);

}  // namespace wr::optim
