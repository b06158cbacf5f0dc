// The one reader of model files: `wingrock fit`'s model.json (12-term, or kind "lag")
// and a tuning study's reduced_model.json (arrays a and f), for phase, loop and tune
// (each takes both kinds).
// A bad or foreign file is one InputError naming the file and the problem.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fitting/equation_error.hpp"
#include "fitting/lag_model.hpp"

namespace wr::fitting {

struct ModelFile {
  std::string kind = "12-term";  // "12-term" or "lag"
  Coefficients a{};
  FlapCoefficients f{};
  std::vector<int> terms;        // the fitted terms (1-12, 13-15 for f1-f3), when the file says
  LagModel lag;                  // kind "lag": the whole model (its a equals a above)
  std::optional<double> inertia, damping, stiffness;  // the dynamics the file records
  std::filesystem::path history;  // the history it was fitted to, when one
  std::string method;
  double r2 = 0.0, rms = 0.0;
  int samples = 0;
  /// The rolling-moment model: the lag model itself, or the 12-term one (a, f) as a
  /// lag model with no state.
  LagModel aero() const;
};

/// Reads a model file.  InputError on a missing or unreadable file, bad JSON, units
/// other than rad, an unknown coefficient, or a file of neither form.
ModelFile read_model_file(const std::filesystem::path& file);

}  // namespace wr::fitting
