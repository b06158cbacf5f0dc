// A roll history read from CSV (design.md section 5 columns): t, theta_deg,
// theta_dot_deg, Cr, and the flap columns theta21_deg, theta21_dot_deg,
// theta21_ddot_deg when present.  Stored in radians and radians per unit time.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace wr::fitting {

struct RollHistory {
  std::vector<double> t, theta, rate, cr;  // rad, rad per unit time
  std::vector<double> flap, flap_rate, flap_acc;  // theta21 and derivatives (empty: no flap columns)
  size_t size() const { return t.size(); }
  bool has_flaps() const { return !flap.empty(); }
  /// The rows with t in [t0, t1]; throws InputError when the window holds no data.
  RollHistory window(double t0, double t1) const;
};

/// Throws InputError naming the file and the problem (missing column, too few
/// rows, a non-number or NaN with its line).
RollHistory read_history(const std::filesystem::path& file);
RollHistory parse_history(const std::string& text, const std::string& name);

}  // namespace wr::fitting
