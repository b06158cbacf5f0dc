// `wingrock sweep SWEEP.toml [--out DIR] [--resume] [--set ...]`: a base study run
// over values of its keys, in parallel on the cores (one thread a run by
// default), each run in its own folder; a journal (optim's) makes an interrupted
// sweep resumable without redoing finished runs.  Results: sweep.csv (the varied
// keys and chosen summary keys per run), sweep.png (a family of curves: a summary
// key against the first varied key, one curve per value of the second), and with
// two varied keys sweep_map.png (the map with its zero contour).  See
// docs/studies.md "Sweeps".
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace wr::study {

struct SweepCommand {
  std::filesystem::path sweep;
  std::filesystem::path out;  // default runs/<sweep name>
  bool resume = false;
  std::vector<std::string> overrides;  // sweep.key=value, or run keys applied to every run
};

/// Returns the table (CSV text).  Throws InputError before any run on bad input,
/// Interrupted when SIGINT or SIGTERM stopped the sweep (the journal keeps every
/// finished run).
std::string run_sweep(const SweepCommand& c);

}  // namespace wr::study
