// `wingrock tune STUDY.toml [--out DIR] [--resume] [--set ...]`: NLopt tunes the
// flap law around the coupled simulation (docs/theory.md section 8, docs/studies.md "Tuning").
// The study file is a controlled study (all the run sections) plus a [tune]
// section; evaluations restart from one checkpoint at the control start t0.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace wr::study {

struct TuneCommand {
  std::filesystem::path study;
  std::filesystem::path out;  // default runs/<study name>
  bool resume = false;
  std::vector<std::string> overrides;
};

/// Returns the summary JSON text; throws InputError before any evaluation on bad
/// input, Interrupted when SIGINT stopped the study (journal intact).
std::string run_tune(const TuneCommand& c);

}  // namespace wr::study
