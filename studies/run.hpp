// `wingrock run`: a study's coupled simulation (core/coupling/simulation.hpp) run
// under the command's interrupt guard, with its outputs: summary.json,
// history.csv, surface_cp.csv, crossflow.vtk, PNG plots, checkpoints.  Results
// are assembled in a staging folder and moved in only when the run succeeds, so
// a failed run leaves an earlier result untouched.
#pragma once

#include <filesystem>
#include <string>

#include "studies/interrupt.hpp"
#include "studies/study.hpp"

namespace wr::study {

struct RunOptions {
  std::filesystem::path out_dir;
  std::filesystem::path restart;  // checkpoint to continue from (empty: start afresh)
  bool quiet = false;             // no progress line and no notes (a run among others in a sweep)
};

/// Returns the summary JSON text.  Throws InputError, CheckpointError,
/// DivergenceError; Interrupted after SIGINT or SIGTERM (checkpoint and history
/// written, no summary).
std::string run(const Study& study, const RunOptions& options);

/// summary.json of a run (the keys of docs/studies.md).
std::string summary_json(const Study& study, const RunSummary& summary);

}  // namespace wr::study
