// Running a study: builds the grid and solver from the typed options, marches,
// and writes the results (summary.json, history.csv, surface_cp.csv,
// crossflow.vtk, PNG plots) into the output folder.  Results are assembled in a
// staging folder and moved in only when the run succeeds, so a failed run
// leaves an earlier result untouched.
#pragma once

#include <atomic>
#include <filesystem>
#include <stdexcept>

#include "studies/study.hpp"

namespace wr::study {

struct RunOptions {
  std::filesystem::path out_dir;
  std::filesystem::path restart;  // checkpoint to continue from (empty: start afresh)
  /// An evaluation inside a tuning study: no progress line, no SIGINT handler (the
  /// caller has one), no field outputs, plots or final checkpoint; only
  /// summary.json and history.csv.  `stop`, when set, abandons the run (Interrupted).
  bool evaluation = false;
  const std::atomic<bool>* stop = nullptr;
};

/// Raised when SIGINT stopped a run after writing its checkpoint and history.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Returns the summary JSON text.  Throws InputError / DivergenceError.
std::string run(const Study& study, const RunOptions& options);

}  // namespace wr::study
