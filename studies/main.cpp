// The `wingrock` command.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <toml++/toml.h>

#include "fitting/equation_error.hpp"
#include "fitting/roll_moment_model.hpp"
#include "optim/nlopt_info.hpp"
#include "core/coupling/checkpoint.hpp"
#include "studies/bench_verb.hpp"
#include "studies/compare_verb.hpp"
#include "studies/provenance.hpp"
#include "studies/sweep_verb.hpp"
#include "studies/tune_verb.hpp"
#include "studies/fit_verb.hpp"
#include "studies/loop_verb.hpp"
#include "studies/ranks.hpp"
#include "studies/run.hpp"
#include "studies/study_files.hpp"


namespace fs = std::filesystem;

namespace {
int run_main(int argc, char** argv);
}

int main(int argc, char** argv) {
  wr::study::record_invocation(argc, argv);
  wr::study::ranks::Session mpi(argc, argv);  // MPI when started by mpirun or srun
  return run_main(argc, argv);
}

namespace {

// One line on stderr; the ranks above 0 name themselves.
void report(const char* what) {
  if (wr::study::ranks::Session::rank() > 0)
    std::fprintf(stderr, "wingrock: rank %d: %s\n", wr::study::ranks::Session::rank(), what);
  else
    std::fprintf(stderr, "wingrock: %s\n", what);
}

int run_main(int argc, char** argv) {
  using wr::study::ranks::Session;
  CLI::App app{"wingrock: prediction and control of slender-wing rock"};
  app.require_subcommand(0, 1);
  app.footer(
      "Exit codes: 0 done; 1 an unexpected error; 2 bad input (a study, key, value, file, checkpoint or command\n"
      "line); 3 the flow diverged; 4 a fit failed; 130 interrupted (Ctrl-C or SIGTERM: a checkpoint was written).\n"
      "Each error is one line on standard error: wingrock: error: <what and where>.  docs/studies.md has every key.");

  std::string study_file;
  std::vector<std::string> sets;
  std::string out_dir, restart;
  auto* run = app.add_subcommand("run", "run a study (default: studies/conical_rock_free_short.toml, a wing that rocks)");
  run->add_option("study", study_file, "study file (TOML), or a shipped study's name (conical_rock_free)");
  run->add_option("--set", sets, "override a key: section.key=value")->take_all();
  run->add_option("--out", out_dir, "output folder (default runs/<study>)");
  run->add_option("--restart", restart, "continue from a checkpoint");

  std::string show_file;
  std::vector<std::string> show_sets;
  auto* show = app.add_subcommand("show", "print a study as a run would use it: its bases merged, --set applied, every default");
  show->add_option("study", show_file, "study file (TOML) or a shipped study's name")->required();
  show->add_option("--set", show_sets, "override a key: section.key=value")->take_all();

  wr::study::BenchCommand benchc;
  auto* bench = app.add_subcommand("bench", "cell-steps per second of the implicit iteration (Google Benchmark)");
  bench->add_option("--sizes", benchc.sizes, "N of the N x N x 2 grids, e.g. 32,64,128,256 (default 64)")
      ->delimiter(',');
  bench->add_option("--ni", benchc.ni, "one grid: cells around (instead of --sizes)");
  bench->add_option("--nj", benchc.nj, "one grid: cells normal (instead of --sizes)");
  bench->add_option("--factorization", benchc.factorization, "block, diagonal or both (default both)");
  bench->add_option("--mode", benchc.mode, "conical (default) or 3d (the 3-D grid, --ni/--nj/--nk points, default 48 x 32 x 32)");
  bench->add_option("--nk", benchc.nk, "3-D: axial points (default 32)");
  bench->add_option("--parts", benchc.parts, "all, iteration, residual or sweeps (default all)");
  bench->add_option("--sweep-precision", benchc.sweep_precision,
                    "the diagonal form's sweeps in double (default) or single precision");
  bench->add_option("--csv", benchc.csv, "also write the summary table to this CSV file");
  bench->add_option("--iters", benchc.iterations,
                    "timed iterations per repetition at 64 x 64, scaled with the grid (default 50)");
  bench->add_option("--threads", benchc.threads, "second thread count (default: all cores)");
  bench->add_option("--repetitions", benchc.repetitions, "repetitions (default 3)");

  wr::study::FitCommand fitc;
  auto* fit = app.add_subcommand("fit", "fit the 12-term rolling-moment model to a history (Ceres)");
  fit->add_option("history", fitc.inputs, "history.csv with t, theta_deg, theta_dot_deg, Cr, or a run folder (several with --model lag)")->required();
  fit->add_option("--model", fitc.model, "12-term (default) or lag: the 12-term part plus a first-order lag state of the flow");
  fit->add_option("--lag-terms", fitc.lag_terms, "--model lag: the lag's input terms, of 1 (th), 3 (th^3), 5 (th th'^2), 6 (th'^3); default 1");
  fit->add_flag("--added-inertia", fitc.added_inertia, "--model lag: also fit an added-inertia term m th''");
  fit->add_option("--flap-terms", fitc.flap_terms, "--model lag: the flap's quasi-steady terms, of f1 (d), f2 (d'), f3 (d'')");
  fit->add_flag("--equal-weights", fitc.equal_weights, "--model lag: each run weighs the same (its misfit divided by its C_r's RMS)");
  fit->add_flag("--second-lag", fitc.second_lag, "--model lag: a second, linear lag of the roll, tau2 x2' + x2 = b2 th");
  fit->add_flag("--flap-lag", fitc.flap_lag, "--model lag: the flap's own lag state, tau_f y' + y = c d");
  fit->add_option("--cycle-damping", fitc.cycle_damping, "--model lag: the free wing's limit cycle at these dampings (default: the run's)")
      ->delimiter(',');
  fit->add_option("--from", fitc.from, "window start time");
  fit->add_option("--to", fitc.to, "window end time");
  fit->add_option("--terms", fitc.terms, "terms to fit, e.g. a1,a2,a3,a4,a5 (default all twelve)");
  fit->add_option("--loss", fitc.loss, "squared (default), huber or cauchy");
  fit->add_option("--loss-scale", fitc.loss_scale, "robust loss scale in C_r units (default from the data)");
  fit->add_option("--out", fitc.out, "output folder (default: fit/ beside the history)");
  fit->add_option("--inertia", fitc.inertia);
  fit->add_option("--damping", fitc.damping);
  fit->add_option("--stiffness", fitc.stiffness);
  fit->add_flag("--output-error", fitc.output_error, "also identify by output error (Ceres through CVODE)");

  wr::study::PhaseCommand phc;
  auto* phase = app.add_subcommand("phase", "phase plane of the reduced ODE (CVODE, KINSOL)");
  phase->add_option("model", phc.model, "model.json from `wingrock fit`")->required();
  phase->add_option("--inertia", phc.inertia);
  phase->add_option("--damping", phc.damping);
  phase->add_option("--stiffness", phc.stiffness);
  phase->add_option("--range-deg", phc.range_deg, "search range of theta (default 60)");
  phase->add_option("--t-end", phc.t_end, "portrait trajectory length (default 60)");
  phase->add_option("--hopf", phc.hopf, "find the Hopf point in damping, stiffness or a coefficient a1..a12");
  phase->add_option("--hopf-range", phc.hopf_range, "lo,hi of the --hopf parameter")->delimiter(',')->expected(2);
  phase->add_option("--bifurcation", phc.bifurcation, "limit cycles at N values of the --hopf parameter (bifurcation diagram)");
  phase->add_option("--cfd", phc.cfd, "CSV of CFD limit cycles (parameter,amplitude_deg) for the diagram");
  phase->add_option("--mark", phc.marks, "label=value: a vertical line on the diagram (another onset estimate)");
  phase->add_option("--history", phc.history, "history.csv to overlay (default: the one the model was fitted to)");
  phase->add_option("--out", phc.out, "output folder (default: phase/ beside the model)");

  wr::study::CompareCommand cmpc;
  auto* compare = app.add_subcommand("compare", "overlay and tabulate runs (controlled and uncontrolled)");
  compare->add_option("runs", cmpc.runs, "run folders")->required();
  compare->add_option("--out", cmpc.out, "output folder (default: beside the first run, compare_<runs>)");
  compare->add_option("--band", cmpc.band_deg, "settling band in degrees (default 1)");
  compare->add_option("--window", cmpc.window, "final fraction of each history for amplitude and mean (default 0.2)");

  wr::study::TuneCommand tunec;
  auto* tune = app.add_subcommand("tune", "tune the flap law with NLopt around the coupled simulation");
  tune->add_option("study", tunec.study, "tuning study file (run sections plus [tune])")->required();
  tune->add_option("--out", tunec.out, "output folder (default runs/<study>)");
  tune->add_flag("--resume", tunec.resume, "continue an interrupted study from its journal");
  tune->add_option("--set", tunec.overrides, "section.key=value overrides (tune.key too)");
  wr::study::SweepCommand sweepc;
  auto* sweep = app.add_subcommand("sweep", "run a base study over values of its keys (in parallel, resumable)");
  sweep->add_option("sweep", sweepc.sweep, "sweep file (TOML, [sweep] section)")->required();
  sweep->add_option("--out", sweepc.out, "output folder (default runs/<sweep>)");
  sweep->add_flag("--resume", sweepc.resume, "continue an interrupted sweep from its journal");
  sweep->add_option("--set", sweepc.overrides, "sweep.key=value, or section.key=value for every run")->take_all();
  wr::study::LoopCommand loopc;
  auto* loop = app.add_subcommand("loop", "linear analysis of the feedback law on the reduced model (root locus, margins)");
  loop->add_option("study", loopc.study, "study file with flaps.law = \"feedback\" (dynamics, flap mass, gains)")->required();
  loop->add_option("--model", loopc.model, "model.json of `wingrock fit` or reduced_model.json of `wingrock tune`")->required();
  loop->add_option("--set", loopc.sets, "override a key: section.key=value")->take_all();
  loop->add_option("--locus", loopc.locus, "root locus against: gain (all gains scaled, default), kp, kd or ki");
  loop->add_option("--locus-max", loopc.locus_max, "largest multiplier (gain) or |gain| of the locus (default 3)");
  loop->add_option("--out", loopc.out, "output folder (default loop/ beside the model)");
  auto* version = app.add_subcommand("version", "versions of the workbench and its libraries");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (Session::rank() == 0) app.exit(e);  // the help, or the parse error's line
    return e.get_exit_code() == 0 ? 0 : 2;  // a bad command line is bad input (docs/studies.md "Exit codes")
  }
  if (Session::size() > 1 && !*sweep && !*tune) {
    if (Session::rank() == 0)
      std::fprintf(stderr, "wingrock: error: only sweep and tune run on MPI ranks; run the %s verb without mpirun\n",
                   app.get_subcommands().empty() ? "version" : app.get_subcommands().front()->get_name().c_str());
    return 2;
  }

  try {
    if (*version || app.get_subcommands().empty()) {
      std::printf("wingrock %s (%s, %s, %s)\n", wr::study::version_line().c_str(), wr::fitting::dependency_versions().c_str(),
                  wr::optim::nlopt_version().c_str(), Session::built_with_mpi() ? "MPI ranks" : "no MPI");
      if (app.get_subcommands().empty()) std::printf("%s", app.help().c_str());
      return 0;
    }
    if (*show) {
      const wr::study::Study shown = wr::study::load(wr::study::find_study(show_file), show_sets);
      for (const std::string& n : shown.notes) report(("note: " + n).c_str());
      std::printf("%s", shown.resolved.c_str());
      return 0;
    }
    if (*fit) {
      // A run folder stands for its history.csv.
      for (fs::path& p : fitc.inputs)
        if (fs::is_directory(p)) p /= "history.csv";
      fitc.history = fitc.inputs.front();
      if (fitc.out.empty()) fitc.out = fitc.history.parent_path() / "fit";
      std::printf("%s", wr::study::run_fit(fitc).c_str());
      std::printf("wingrock: model and plots in %s\n", fs::absolute(fitc.out).string().c_str());
      return 0;
    }
    if (*phase) {
      if (phc.out.empty()) phc.out = phc.model.parent_path() / "phase";
      std::printf("%s", wr::study::run_phase(phc).c_str());
      std::printf("wingrock: phase portrait in %s\n", fs::absolute(phc.out).string().c_str());
      return 0;
    }
    if (*loop) {
      loopc.study = wr::study::find_study(loopc.study.string());
      if (loopc.out.empty()) loopc.out = loopc.model.parent_path() / "loop";
      std::printf("%s", wr::study::run_loop(loopc).c_str());
      std::printf("wingrock: loop analysis in %s\n", fs::absolute(loopc.out).string().c_str());
      return 0;
    }
    if (*tune) {
      tunec.study = wr::study::find_study(tunec.study.string());
      const fs::path out = tunec.out.empty() ? fs::path("runs") / tunec.study.stem() : tunec.out;
      tunec.out = out;
      const std::string table = wr::study::run_tune(tunec);
      if (Session::rank() > 0) return 0;
      std::printf("%s", table.c_str());
      std::printf("wingrock: tuning results, journal and plots in %s\n", fs::absolute(out).string().c_str());
      return 0;
    }
    if (*sweep) {
      sweepc.sweep = wr::study::find_study(sweepc.sweep.string());
      const fs::path out = sweepc.out.empty() ? fs::path("runs") / sweepc.sweep.stem() : sweepc.out;
      sweepc.out = out;
      const std::string table = wr::study::run_sweep(sweepc);
      if (Session::rank() > 0) return 0;
      std::printf("%s", table.c_str());
      std::printf("wingrock: sweep table, runs and plots in %s\n", fs::absolute(out).string().c_str());
      return 0;
    }
    if (*compare) {
      if (cmpc.out.empty()) cmpc.out = cmpc.default_out();
      std::printf("%s", wr::study::run_compare(cmpc).c_str());
      std::printf("wingrock: comparison in %s\n", fs::absolute(cmpc.out).string().c_str());
      return 0;
    }
    if (*bench) {
#ifdef WINGROCK_HAVE_BENCHMARK
      return wr::study::run_bench(benchc);
#else
      std::fprintf(stderr, "wingrock: error: bench: this build has no Google Benchmark (configure with -DWINGROCK_BENCHMARK=ON)\n");
      return 2;
#endif
    }
    if (*run) {
      wr::study::RunOptions ro;
      wr::study::Study st;
      if (restart.empty()) {
        st = wr::study::load(wr::study::find_study(study_file.empty() ? "conical_rock_free_short" : study_file), sets);
        ro.out_dir = out_dir.empty() ? fs::path("runs") / st.name : fs::path(out_dir);
      } else {
        // A restart continues the checkpoint's own study into its own folder; a study
        // file or --set may change only what leaves the solution so far as it is.
        const wr::study::RestartPlan plan = wr::study::plan_restart(restart, study_file, sets);
        st = plan.study;
        ro.out_dir = out_dir.empty() ? plan.out_dir : fs::path(out_dir);
        ro.pieces = plan.pieces;
      }
      ro.restart = restart;
      for (const std::string& n : st.notes) report(("note: " + n).c_str());
      const std::string summary = wr::study::run(st, ro);
      std::printf("%s", summary.c_str());
      std::printf("wingrock: result: %s\n", wr::study::result_line(summary).c_str());
      std::printf("wingrock: results and plots in %s\n", fs::absolute(ro.out_dir).string().c_str());
      return 0;
    }
  } catch (const wr::Interrupted& e) {
    if (::isatty(2)) std::fprintf(stderr, "\n");  // below the progress line
    report(e.what());
    return 130;
  } catch (const wr::CheckpointError& e) {
    report((std::string("error: ") + e.what()).c_str());
    return 2;
  } catch (const wr::InputError& e) {
    report((std::string("error: ") + e.what()).c_str());
    return 2;
  } catch (const wr::FileError& e) {
    report((std::string("error: ") + e.what()).c_str());
    return 2;
  } catch (const fs::filesystem_error& e) {
    // "PATH: reason" in one line, like the other input errors.
    std::string what = e.path1().empty() ? std::string("file system") : e.path1().string();
    report(("error: " + what + ": " + e.code().message()).c_str());
    return 2;
  } catch (const wr::fitting::FitError& e) {
    report((std::string("error: ") + e.what()).c_str());
    return 4;
  } catch (const wr::DivergenceError& e) {
    report((std::string("error: ") + e.what()).c_str());
    return 3;
  } catch (const std::exception& e) {
    report((std::string("error: ") + e.what()).c_str());
    return 1;
  }
  return 0;
}

}  // namespace
