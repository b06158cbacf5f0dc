// Tuning (issue 6): each NLopt algorithm finds a known optimum; the objective
// parts; the journal and resume; bad input.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "fitting/reduced_flap.hpp"
#include "optim/tuner.hpp"
#include "optim/tuning_study.hpp"

namespace fs = std::filesystem;
using namespace wr;
using namespace wr::optim;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("wingrock_tuner_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A smooth bowl in (amplitude_deg, frequency) with its minimum 0.1 at (1.3, 6.2).
Outcome bowl(const FlapControl& control, const std::string&) {
  const FlapLaw& law = control.law;
  const double a = rad2deg(law.amplitude), k = law.frequency;
  Outcome o;
  o.parts.objective = 0.1 + (a - 1.3) * (a - 1.3) + 0.5 * (k - 6.2) * (k - 6.2) + 0.2 * (a - 1.3) * (k - 6.2);
  return o;
}

LawSpace bowl_space() {
  LawSpace s;
  s.amplitude_deg = {-3.0, 3.0};
  s.frequency = {3.0, 9.0};
  return s;
}

ObjectiveSpec dummy_objective() {
  ObjectiveSpec o;
  o.t0 = 0.0;
  o.start = 0.0;
  o.end = 1.0;
  return o;
}

struct AlgoCase {
  Algorithm algorithm;
  int evaluations;
  double tolerance;  // on each parameter
};

class EachAlgorithm : public ::testing::TestWithParam<AlgoCase> {};

TEST_P(EachAlgorithm, FindsTheKnownOptimumOfABowl) {
  const AlgoCase c = GetParam();
  const fs::path dir = fresh(std::string("bowl_") + algorithm_name(c.algorithm));
  Journal journal(dir / "journal.jsonl", false);
  TunerOptions o;
  o.algorithm = c.algorithm;
  o.max_evaluations = c.evaluations;
  o.xtol_rel = 1e-6;
  o.ftol_rel = 1e-10;
  o.seed = 7;
  const TuneResult r = tune("bowl", bowl_space(), dummy_objective(), o, bowl, journal);
  ASSERT_EQ(r.best_x.size(), 2u);
  EXPECT_NEAR(r.best_x[0], 1.3, c.tolerance) << algorithm_name(c.algorithm) << " " << r.stop_reason;
  EXPECT_NEAR(r.best_x[1], 6.2, c.tolerance) << algorithm_name(c.algorithm);
  EXPECT_NEAR(r.best.parts.objective, 0.1, c.tolerance * c.tolerance * 2.0);
  EXPECT_LE(r.evaluations, c.evaluations);
  // Points an algorithm revisits are looked up, not evaluated again.
  EXPECT_EQ(static_cast<int>(journal.entries().size()) + r.reused, r.evaluations);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Tuner, EachAlgorithm,
                         ::testing::Values(AlgoCase{Algorithm::bobyqa, 200, 1e-4},
                                           AlgoCase{Algorithm::cobyla, 400, 1e-3},
                                           AlgoCase{Algorithm::sbplx, 600, 1e-3},
                                           AlgoCase{Algorithm::neldermead, 600, 1e-3},
                                           AlgoCase{Algorithm::direct_l, 1500, 1e-2},
                                           AlgoCase{Algorithm::crs2, 3000, 1e-2},
                                           AlgoCase{Algorithm::isres, 8000, 3e-2},
                                           AlgoCase{Algorithm::mlsl, 3000, 1e-3}),
                         [](const auto& param_info) {
                           std::string n = algorithm_name(param_info.param.algorithm);
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// A linear reduced model, theta'' = -w^2 theta - c theta' + b theta21, released
// from theta = 2 deg; the flap law's amplitude alone is free (frequency w,
// started at t0).  theta is linear in the amplitude A, theta = u + A g, so the RMS
// objective's minimiser is A* = -<u, g> / <g, g>, computed here from two
// simulations independently of the optimiser.
TEST(Tuner, ReducedLinearModelReachesTheSuperpositionOptimum) {
  fitting::FlapReducedModel m;
  m.roll = RollDynamics{1.0, 0.0, 0.0};
  m.aero.a[0] = -36.0;  // a1: stiffness
  m.aero.a[1] = -0.6;   // a2: damping
  m.aero.f[0] = 3.0;    // flap moment per rad
  m.props = WingFlapProperties{1.0, 0.0, 0.0, 0.0, 0.0};
  const RollMotion start{deg2rad(2.0), 0.0, 0.0};
  ObjectiveSpec obj;
  obj.t0 = 0.0;
  obj.start = 1.0;
  obj.end = 6.0;
  obj.w_amplitude = 0.0;
  obj.w_rms = 1.0;
  LawSpace space;
  space.amplitude_deg = {-10.0, 10.0};
  space.frequency = {6.0, 6.0};
  space.delay = {0.0, 0.0};
  const double dt = 0.0025;
  auto trace_of = [&](const FlapLaw& law) { return optim::trace_of(fitting::simulate(m, law, start, 0.0, obj.end, dt)); };
  const Trace u = trace_of(space.law({0.0}));
  const Trace u1 = trace_of(space.law({1.0}));
  double ug = 0.0, gg = 0.0, uu = 0.0, span = 0.0;
  for (size_t i = 0; i < u.t.size(); ++i) {
    if (u.t[i] < obj.start - 1e-12) continue;
    const double w = (i == 0 || u.t[i - 1] < obj.start - 1e-12 || i + 1 == u.t.size()) ? 0.5 : 1.0;
    const double g = u1.theta_deg[i] - u.theta_deg[i];
    ug += w * u.theta_deg[i] * g;
    gg += w * g * g;
    uu += w * u.theta_deg[i] * u.theta_deg[i];
    span += w * dt;
  }
  const double a_star = -ug / gg;
  const double rms_star = std::sqrt((uu - ug * ug / gg) * dt / span);
  ASSERT_GT(std::abs(a_star), 0.1);
  ASSERT_LT(std::abs(a_star), 10.0);
  const Evaluator ev = [&](const FlapControl& control, const std::string&) {
    const FlapLaw& law = control.law;
    Outcome o;
    o.parts = obj.measure(trace_of(law));
    return o;
  };
  for (Algorithm a : {Algorithm::cobyla, Algorithm::sbplx, Algorithm::neldermead, Algorithm::direct_l}) {
    const fs::path dir = fresh(std::string("linear_") + algorithm_name(a));
    Journal journal(dir / "journal.jsonl", false);
    TunerOptions o;
    o.algorithm = a;
    o.max_evaluations = 300;
    o.xtol_rel = 1e-7;
    o.ftol_rel = 1e-12;
    const TuneResult r = tune("linear", space, obj, o, ev, journal);
    EXPECT_NEAR(r.best_x[0], a_star, 2e-3 * std::abs(a_star) + 1e-3) << algorithm_name(a);
    // The least RMS that superposition allows, below doing nothing.
    EXPECT_NEAR(r.best.parts.rms_deg, rms_star, 1e-6 * rms_star) << algorithm_name(a);
    EXPECT_LT(r.best.parts.rms_deg, 0.7 * obj.measure(u).rms_deg);
    fs::remove_all(dir);
  }
}

TEST(Tuner, ResumeRedoesNoEvaluationAndEndsAtTheSameBest) {
  const fs::path dir = fresh("resume");
  TunerOptions o;
  o.algorithm = Algorithm::sbplx;
  o.max_evaluations = 60;
  int calls = 0;
  bool kill = true;
  std::atomic<bool> stop{false};
  const Evaluator counted = [&](const FlapControl& control, const std::string& id) {
    ++calls;
    if (kill && calls == 25) stop.store(true);  // "killed" after the 25th evaluation
    return bowl(control, id);
  };
  TuneResult whole;
  {
    Journal j(dir / "whole.jsonl", false);
    whole = tune("bowl", bowl_space(), dummy_objective(), o, bowl, j);
  }
  {
    Journal j(dir / "part.jsonl", false);
    const TuneResult part = tune("bowl", bowl_space(), dummy_objective(), o, counted, j, &stop);
    EXPECT_EQ(part.stop_reason, "interrupted");
    EXPECT_EQ(static_cast<int>(j.entries().size()), 25);
  }
  // A kill in the middle of writing leaves a torn last line: it is dropped.
  { std::ofstream(dir / "part.jsonl", std::ios::app) << "{\"tag\": \"bowl\", \"ind"; }
  calls = 0;
  kill = false;
  stop.store(false);
  Journal j(dir / "part.jsonl", true);
  EXPECT_EQ(j.loaded(), 25);
  const TuneResult resumed = tune("bowl", bowl_space(), dummy_objective(), o, counted, j, &stop);
  EXPECT_EQ(resumed.reused, 25);
  EXPECT_EQ(calls, resumed.evaluations - 25);
  EXPECT_EQ(resumed.best_x, whole.best_x);
  EXPECT_EQ(resumed.best.parts.objective, whole.best.parts.objective);
  // No evaluation twice in the journal.
  const auto all = j.entries();
  for (size_t a = 0; a < all.size(); ++a)
    for (size_t b = a + 1; b < all.size(); ++b) EXPECT_NE(all[a].x, all[b].x);
  EXPECT_EQ(static_cast<int>(all.size()), whole.evaluations - whole.reused);
  EXPECT_EQ(resumed.evaluations, whole.evaluations);
  fs::remove_all(dir);
}

TEST(Tuner, FailedEvaluationsScoreThePenaltyAndTheStudyGoesOn) {
  const fs::path dir = fresh("failed");
  Journal j(dir / "journal.jsonl", false);
  TunerOptions o;
  o.algorithm = Algorithm::bobyqa;
  o.max_evaluations = 80;
  const Evaluator flaky = [&](const FlapControl& control, const std::string& id) {
    const FlapLaw& law = control.law;
    if (rad2deg(law.amplitude) > 2.5) throw DivergenceError("negative pressure", 12, 1.0);
    return bowl(control, id);
  };
  const TuneResult r = tune("bowl", bowl_space(), dummy_objective(), o, flaky, j);
  EXPECT_NEAR(r.best_x[0], 1.3, 1e-3);
  bool saw_failure = false;
  for (const auto& e : j.entries())
    if (e.status == optim::Status::failed) {
      saw_failure = true;
      EXPECT_EQ(e.parts.objective, o.failure_penalty);
      EXPECT_NE(e.message.find("negative pressure"), std::string::npos);
    }
  // BOBYQA's first steps reach A = 1.5 +- 1.5 only, so force a failure check directly.
  if (!saw_failure) {
    LawSpace s = bowl_space();
    s.amplitude_deg = {2.6, 3.0};
    Journal j2(dir / "journal2.jsonl", false);
    const TuneResult r2 = tune("hot", s, dummy_objective(), o, flaky, j2);
    EXPECT_TRUE(r2.best_x.empty());
    EXPECT_EQ(r2.failed, r2.evaluations);
  }
  fs::remove_all(dir);
}

TEST(Tuner, FlapLimitsAreConstraints) {
  const fs::path dir = fresh("constraints");
  ObjectiveSpec obj = dummy_objective();
  obj.max_angle_deg = 1.0;  // the bowl's optimum (1.3) is infeasible: the best is at 1.0
  for (Algorithm a : {Algorithm::cobyla, Algorithm::bobyqa}) {
    Journal j(dir / (std::string(algorithm_name(a)) + ".jsonl"), false);
    TunerOptions o;
    o.algorithm = a;
    o.max_evaluations = 300;
    o.xtol_rel = 1e-7;
    const TuneResult r = tune("c", bowl_space(), obj, o, bowl, j);
    EXPECT_LE(r.best_x[0], 1.0 + 1e-4) << algorithm_name(a);
    EXPECT_NEAR(r.best_x[0], 1.0, 2e-2) << algorithm_name(a);
  }
  fs::remove_all(dir);
}

TEST(Tuner, ObjectivePartsOfAKnownHistory) {
  // theta = 2 sin(2 pi t) + 0.5 on [0, 4], flaps 0.01 rad throughout.
  Trace tr;
  for (int i = 0; i <= 4000; ++i) {
    const double t = i * 1e-3;
    tr.t.push_back(t);
    tr.theta_deg.push_back(0.5 + 2.0 * std::sin(2.0 * kPi * t));
    tr.flap_rad.push_back(0.01);
  }
  ObjectiveSpec o;
  o.t0 = 1.0;
  o.start = 2.0;
  o.end = 4.0;
  o.band_deg = 0.5;
  o.w_amplitude = 1.0;
  o.w_effort = 10.0;
  const Parts p = o.measure(tr);
  EXPECT_NEAR(p.amplitude_deg, 2.0, 1e-4);
  EXPECT_NEAR(p.mean_deg, 0.5, 1e-6);
  EXPECT_NEAR(p.rms_deg, std::sqrt(0.25 + 2.0), 1e-5);
  EXPECT_NEAR(p.effort, 1e-4 * 3.0, 1e-12);
  EXPECT_NEAR(p.settling_time, 3.0 - 1e-3 * std::ceil(1e3 * std::asin(0.25) / (2 * kPi)), 2e-3);
  EXPECT_NEAR(p.objective, 2.0 + 10.0 * 3e-4, 1e-4);
  o.end = 5.0;
  EXPECT_THROW(o.measure(tr), InputError);
}

TEST(Tuner, BadInputIsRefusedBeforeAnyEvaluation) {
  const fs::path dir = fresh("bad");
  int calls = 0;
  const Evaluator counted = [&](const FlapControl& control, const std::string& id) {
    ++calls;
    return bowl(control, id);
  };
  Journal j(dir / "journal.jsonl", false);
  LawSpace inverted = bowl_space();
  inverted.frequency = {9.0, 3.0};
  EXPECT_THROW(tune("x", inverted, dummy_objective(), TunerOptions{}, counted, j), InputError);
  EXPECT_THROW(parse_algorithm("simplex", "tune.algorithm"), InputError);
  EXPECT_THROW(parse_decay("linear", "tune.laws"), InputError);
  ObjectiveSpec late = dummy_objective();
  late.end = 7.0;
  EXPECT_THROW(late.validate(5.0), InputError);
  EXPECT_EQ(calls, 0);
  // A fresh study never overwrites an existing journal.
  { std::ofstream(dir / "journal.jsonl") << ""; }
  EXPECT_THROW(Journal(dir / "journal.jsonl", false), InputError);
  fs::remove_all(dir);
}

// The feedback law as a tuned family: the parameters are the free gains, the
// hardware (delay, lag, limits) comes from the space, and on a reduced model with
// negative damping the tuned Kd is the best of a fine scan of the same objective.
TEST(Tuner, FeedbackGainsAreTunedOnTheReducedModel) {
  LawSpace sp;
  sp.feedback = true;
  sp.kp = {0.0, 0.0};
  sp.kd = {0.0, 3.0};
  sp.ki = {0.0, 0.0};
  sp.hardware.lag = 0.1;
  sp.hardware.max_angle = deg2rad(8.0);
  sp.t0 = 0.5;
  ASSERT_EQ(sp.names(), std::vector<std::string>{"kd"});
  const FlapControl c = sp.control({1.25});
  EXPECT_TRUE(c.feedback);
  EXPECT_EQ(c.gains.kd, 1.25);
  EXPECT_EQ(c.gains.kp, 0.0);
  EXPECT_EQ(c.gains.lag, 0.1);
  EXPECT_EQ(c.gains.t0, 0.5);
  EXPECT_EQ(c.law.amplitude, 0.0);  // no open-loop motion
  EXPECT_EQ(sp.x_of(c), std::vector<double>{1.25});
  EXPECT_EQ(parse_law("feedback", "tune.laws"), (LawKind{FlapDecay::none, true}));
  EXPECT_STREQ(law_name(sp.kind()), "feedback");
  EXPECT_THROW(parse_law("pid", "tune.laws"), InputError);

  // Constraints: the actuator's limit against the objective's.
  ObjectiveSpec obj;
  obj.t0 = 0.5;
  obj.start = 3.0;
  obj.end = 8.0;
  obj.w_amplitude = 0.0;
  obj.w_rms = 1.0;
  obj.w_effort = 20.0;
  obj.max_angle_deg = 10.0;
  EXPECT_NEAR(obj.constraints(c)[0], -2.0, 1e-12);
  obj.max_angle_deg = 6.0;
  EXPECT_NEAR(obj.constraints(c)[0], 2.0, 1e-12);
  obj.max_angle_deg = 8.0;  // the actuator's limit is the objective's (deg -> rad -> deg rounds)
  EXPECT_LE(obj.constraints(c)[0], 0.0);
  obj.max_angle_deg = 10.0;

  // Plant: I theta'' = +0.4 theta' - 4 theta + 1.5 theta21 (unstable without control).
  fitting::FlapReducedModel m;
  m.roll = RollDynamics{1.0, 0.0, 0.0};
  m.aero.a[0] = -4.0;
  m.aero.a[1] = 0.4;
  m.aero.f[0] = -1.5;  // theta21 = -Kd theta' gives the moment +1.5 Kd theta': Kd < 0 damps
  m.props = WingFlapProperties{1.0, 0.0, 0.0, 0.0, 0.0};
  sp.kd = {-3.0, 0.0};
  const RollMotion start{deg2rad(3.0), 0.0, 0.0};
  const double dt = 0.005;
  const Evaluator ev = [&](const FlapControl& fc, const std::string&) {
    Outcome o;
    o.parts = obj.measure(trace_of(fitting::simulate(m, FlapFeedback(fc.gains, dt), start, 0.0, obj.end, dt)));
    return o;
  };
  double scan_best = 1e300, scan_kd = 0.0;
  for (int i = 0; i <= 300; ++i) {
    const double kd = -3.0 + 3.0 * i / 300.0;
    const double f = ev(sp.control({kd}), "scan").parts.objective;
    if (f < scan_best) scan_best = f, scan_kd = kd;
  }
  ASSERT_GT(scan_kd, -2.99);  // an interior optimum: effort against residual motion
  ASSERT_LT(scan_kd, -0.01);
  const fs::path dir = fresh("feedback");
  Journal j(dir / "journal.jsonl", false);
  TunerOptions o;
  o.algorithm = Algorithm::bobyqa;
  o.max_evaluations = 60;
  o.xtol_rel = 1e-6;
  const TuneResult r = tune("feedback", sp, obj, o, ev, j);
  ASSERT_EQ(r.best_x.size(), 1u);
  EXPECT_NEAR(r.best_x[0], scan_kd, 0.02);
  EXPECT_LE(r.best.parts.objective, scan_best + 1e-9);
  EXPECT_TRUE(r.best_control.feedback);
  EXPECT_EQ(r.best_control.gains.kd, r.best_x[0]);
  EXPECT_GT(r.best.parts.peak_flap_deg, 0.0);
  EXPECT_LE(r.best.parts.peak_flap_deg, 8.0 + 1e-9);
  // The journal keeps the parameters' names in the order of x.
  Journal again(dir / "journal.jsonl", true);
  ASSERT_FALSE(again.entries().empty());
  EXPECT_EQ(again.entries().front().names, std::vector<std::string>{"kd"});
  EXPECT_EQ(again.entries().front().law, "feedback");
  fs::remove_all(dir);
}

// Robust design on the reduced model: the same gains scored under two stiffnesses;
// the study's best is scored by the worst condition (or the mean), and each
// condition's parts are the reduced model's own response under that condition.
TEST(Tuner, RobustDesignScoresTheWorstOrMeanCondition) {
  const fs::path dir = fresh("robust");
  SimulationOptions sim;
  sim.geometry.body = Body::delta;
  sim.motion.kind = MotionKind::free_roll;
  sim.solver.steady = false;
  sim.dynamics.roll = RollDynamics{1.0, 0.0, 0.0};
  sim.flaps.enabled = true;
  sim.flaps.mass_set = true;
  sim.flaps.mass = WingFlapProperties{1.0, 0.0, 0.0, 0.0, 0.0};
  sim.time.dt = 0.005;
  sim.time.t_end = 8.0;
  Checkpoint start;
  start.march.t = 0.5;
  start.march.body = RollMotion{deg2rad(3.0), 0.0, 0.0};
  TuningSettings ts;
  ts.t0 = 0.5;
  ts.fidelity = Fidelity::reduced;
  ts.laws = {{FlapDecay::none, true}};
  ts.bounds.kp = {0.0, 0.0};
  ts.bounds.kd = {-3.0, 0.0};
  ts.bounds.hardware.lag = 0.1;
  ts.bounds.hardware.max_angle = deg2rad(8.0);
  ts.objective.t0 = 0.5;
  ts.objective.start = 3.0;
  ts.objective.end = 8.0;
  ts.objective.w_amplitude = 0.0;
  ts.objective.w_rms = 1.0;
  ts.objective.w_effort = 20.0;
  ts.objective.max_angle_deg = 10.0;
  ts.reduced.algorithm = Algorithm::bobyqa;
  ts.reduced.max_evaluations = 80;
  ts.reduced.xtol_rel = 1e-6;
  ts.parallel = 1;
  ReducedModelInfo model;
  model.a[0] = -4.0;
  model.a[1] = 0.4;
  model.f[0] = -1.5;
  Journal j(dir / "journal.jsonl", false);
  TuningContext cx;
  cx.simulation = sim;
  cx.start = start;
  cx.out = dir;
  cx.journal = &j;
  cx.model = model;
  // Stiffer and softer structure (k = +-0.8 beside the aerodynamic 4).
  ts.conditions = {{"soft", std::nullopt, -0.8, std::nullopt, std::nullopt},
                   {"stiff", std::nullopt, 0.8, std::nullopt, std::nullopt}};
  cx.condition_starts = {start, start};
  ts.validate(sim.time.t_end);
  const TuningOutcome worst = run_tuning_study(ts, cx);
  const TuneResult* b = worst.best();
  ASSERT_NE(b, nullptr);
  ASSERT_EQ(b->best.conditions.size(), 2u);
  // Each condition's parts, recomputed independently.
  fitting::FlapReducedModel m;
  m.aero.a = model.a;
  m.aero.f = model.f;
  m.props = sim.flaps.mass;
  std::vector<double> each;
  for (double k : {-0.8, 0.8}) {
    m.roll = RollDynamics{1.0, 0.0, k};
    const auto r = fitting::simulate(m, FlapFeedback(b->best_control.gains, sim.time.dt), start.march.body, 0.5, 8.0,
                                     sim.time.dt);
    each.push_back(ts.objective.measure(trace_of(r)).objective);
  }
  EXPECT_NEAR(b->best.conditions[0].objective, each[0], 1e-12);
  EXPECT_NEAR(b->best.conditions[1].objective, each[1], 1e-12);
  EXPECT_DOUBLE_EQ(b->best.parts.objective, std::max(each[0], each[1]));
  EXPECT_NE(each[0], each[1]);
  // The mean over the conditions.
  const fs::path dir2 = fresh("robust_mean");
  Journal j2(dir2 / "journal.jsonl", false);
  cx.journal = &j2;
  cx.out = dir2;
  ts.robust = Robust::mean;
  const TuningOutcome mean = run_tuning_study(ts, cx);
  const TuneResult* bm = mean.best();
  ASSERT_NE(bm, nullptr);
  ASSERT_EQ(bm->best.conditions.size(), 2u);
  EXPECT_NEAR(bm->best.parts.objective,
              0.5 * (bm->best.conditions[0].objective + bm->best.conditions[1].objective), 1e-12);
  // The worst-case optimum is no better in its worst condition than the mean's is on average.
  EXPECT_GE(b->best.parts.objective, bm->best.parts.objective - 1e-12);
  // Bad input: a massless wing, a name that is not a folder, and two of the same name.
  TuningSettings bad = ts;
  bad.conditions = {{"x", std::nullopt, std::nullopt, 0.0, std::nullopt}};
  EXPECT_THROW(bad.validate(sim.time.t_end), InputError);
  bad.conditions = {{"a/b", std::nullopt, 0.1, std::nullopt, std::nullopt}};
  EXPECT_THROW(bad.validate(sim.time.t_end), InputError);
  bad.conditions = {{"x", std::nullopt, 0.1, std::nullopt, std::nullopt}, {"x", std::nullopt, 0.2, std::nullopt, std::nullopt}};
  EXPECT_THROW(bad.validate(sim.time.t_end), InputError);
  fs::remove_all(dir);
  fs::remove_all(dir2);
}

TEST(Tuner, HaltonPointsFillTheBoundsWithoutRepeats) {
  LawSpace s = bowl_space();
  s.decay = FlapDecay::decaying;
  s.rate = {0.5, 1.5};
  std::vector<std::vector<double>> pts;
  for (int k = 1; k <= 64; ++k) {
    const auto x = halton_point(s, k);
    ASSERT_EQ(x.size(), 3u);
    for (size_t d = 0; d < x.size(); ++d) {
      EXPECT_GE(x[d], s.lower()[d]);
      EXPECT_LE(x[d], s.upper()[d]);
    }
    for (const auto& p : pts) EXPECT_NE(p, x);
    pts.push_back(x);
  }
  // The first base-2 points halve the amplitude range: -3 + 6 * (1/2, 1/4, 3/4).
  EXPECT_DOUBLE_EQ(pts[0][0], 0.0);
  EXPECT_DOUBLE_EQ(pts[1][0], -1.5);
  EXPECT_DOUBLE_EQ(pts[2][0], 1.5);
}

// Stochastic algorithms seed NLopt's generator per optimisation; run side by side on
// two threads they give what they give alone (the generator is per thread), so a
// parallel study replays exactly on --resume.
TEST(Tuner, StochasticAlgorithmsAreReproducibleInParallel) {
  const fs::path dir = fresh("parallel_seed");
  TunerOptions o;
  o.algorithm = Algorithm::crs2;
  o.max_evaluations = 300;
  o.seed = 11;
  auto run_one = [&](const std::string& name) {
    Journal j(dir / (name + ".jsonl"), false);
    return tune("bowl", bowl_space(), dummy_objective(), o, bowl, j).objectives;
  };
  const std::vector<double> alone = run_one("alone");
  std::vector<double> a, b;
  run_parallel({[&] { a = run_one("a"); }, [&] { b = run_one("b"); }}, 2);
  EXPECT_EQ(a, alone);
  EXPECT_EQ(b, alone);
  fs::remove_all(dir);
}

TEST(Tuner, ParallelJobsAllRunAndErrorsPropagate) {
  std::atomic<int> done{0};
  std::vector<std::function<void()>> jobs;
  for (int i = 0; i < 5; ++i) jobs.emplace_back([&] { ++done; });
  run_parallel(jobs, 2);
  EXPECT_EQ(done.load(), 5);
  jobs.emplace_back([] { throw std::runtime_error("boom"); });
  EXPECT_THROW(run_parallel(jobs, 2), std::runtime_error);
}

}  // namespace
