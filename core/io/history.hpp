// The roll history of a time-accurate run: one owner of its schema.
//
// In memory the columns are vectors in radians and radians per unit time:
//   t, theta, rate, acceleration (theta, theta', theta''), cr, cn (C_r, C_N),
//   subiteration_drop (the step's last subiteration residual over its first),
// and, when flaps move, flap, flap_rate, flap_acc (theta21 and its derivatives).
// On disk (history.csv) the columns are, in this order,
//   t, theta_deg, theta_dot_deg, theta_ddot_deg, Cr, Cn, subiteration_drop
//   [, theta21_deg, theta21_dot_deg, theta21_ddot_deg]
// in degrees and degrees per unit time, 12 significant digits.  The reader needs
// t, theta_deg, theta_dot_deg and Cr (other programs' histories may carry only
// those); missing optional columns read as zeros, the flap columns as absent.
// Checkpoints hold the columns in binary (core/coupling/checkpoint.hpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace wr {

struct RollHistory {
  std::vector<double> t, theta, rate, acceleration, cr, cn, subiteration_drop;
  std::vector<double> flap, flap_rate, flap_acc;  // empty: no flap columns

  size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
  bool has_flaps() const { return with_flaps_ || !flap.empty(); }
  /// Declares the flap columns (an uncontrolled history continued by a controlled
  /// run gains zero flap rows for its earlier steps).
  void enable_flaps();

  struct Row {
    double t = 0.0, theta = 0.0, rate = 0.0, acceleration = 0.0, cr = 0.0, cn = 0.0, subiteration_drop = 0.0;
    double flap = 0.0, flap_rate = 0.0, flap_acc = 0.0;
  };
  /// Appends a row (its flap values are kept only when has_flaps()).
  void append(const Row& r);
  /// Drops the rows after the first `n`.
  void truncate(size_t n);
  /// The rows with t in [t0, t1]; throws InputError when the window holds no data.
  RollHistory window(double t0, double t1) const;
  /// One period's history (its last row the first's phase, one period on, as a
  /// harmonic-balance run writes it) repeated from its start through t_end: the cycle
  /// held.  Throws std::invalid_argument for fewer than two rows or no period.
  RollHistory repeated(double t_end) const;
  /// theta in degrees (the limit-cycle analysis' unit).
  std::vector<double> theta_deg() const;

 private:
  Row row(size_t i) const;  // row i (columns a hand-assembled history left empty read 0)
  bool with_flaps_ = false;
};

/// history.csv text of the columns above.
std::string history_csv(const RollHistory& h);
/// Throws InputError naming `name` and the problem (missing column, too few
/// rows, a non-number or NaN with its line).  `min_rows`: rows required.
RollHistory parse_history_csv(const std::string& text, const std::string& name, size_t min_rows = 20);
RollHistory read_history_csv(const std::filesystem::path& file, size_t min_rows = 20);

/// The convergence history of a steady run (history.csv of steady studies):
/// iteration, residual, Cn, Cr.
std::string convergence_csv(const std::vector<double>& residuals, const std::vector<double>& cn,
                            const std::vector<double>& cr);

}  // namespace wr
