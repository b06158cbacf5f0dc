// `wingrock fit` and `wingrock phase`: the fitting/ folder's command-line front ends.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace wr::study {

struct FitCommand {
  std::filesystem::path history;
  std::optional<double> from, to;
  std::string terms;  // "a1,a2,..." or empty for all twelve
  std::string loss = "squared";
  double loss_scale = 0.0;
  std::filesystem::path out;
  std::optional<double> inertia, damping, stiffness;
};

/// Writes model.json, fit.csv, summary.json and fit.png into `out`; returns summary text.
std::string run_fit(const FitCommand& c);

}  // namespace wr::study
