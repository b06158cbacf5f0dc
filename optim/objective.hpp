// Objectives built from a controlled roll history (docs/theory.md section 8), measured on
// the window [start, end] (absolute times) after the control start t0:
//   amplitude_deg  half the peak-to-peak of theta over the window (the residual rock)
//   rms_deg        the root mean square of theta over the window (smooth; quadratic
//                  in the flap amplitude for a linear model)
//   settling_time  from t0 until theta stays within +-band_deg of its window mean
//                  (the whole span t0..end when it never settles)
//   mean_deg       |mean of theta| over the window (the offset)
//   effort         integral of theta21^2 dt from t0 to end (rad^2 time)
//   peak_flap_deg  the largest |theta21| from t0 to end
// and their weighted sum.  Constraints on the largest flap angle and rate are
// properties of the law, checked without a simulation: for an open-loop law its
// largest angle and rate, for the feedback law its actuator's limits.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "optim/flap_space.hpp"

namespace wr::optim {

struct Trace {
  std::vector<double> t, theta_deg, flap_rad;  // flap_rad empty: no flaps
};

struct Parts {
  double amplitude_deg = 0.0, rms_deg = 0.0, settling_time = 0.0, mean_deg = 0.0, effort = 0.0;
  double peak_flap_deg = 0.0;
  double objective = 0.0;
};

struct ObjectiveSpec {
  double t0 = 0.0;           // control start
  double start = 0.0, end = 0.0;  // window
  double band_deg = 0.5;
  double w_amplitude = 1.0, w_rms = 0.0, w_settling = 0.0, w_mean = 0.0, w_effort = 0.0, w_peak_flap = 0.0;
  double max_angle_deg = std::numeric_limits<double>::infinity();
  double max_rate_deg = std::numeric_limits<double>::infinity();  // degrees per unit time

  /// Throws InputError when the window lies outside [t0, t_end] or a weight is negative.
  void validate(double t_end) const;
  /// The parts and the weighted objective of a history; throws InputError when
  /// the trace does not cover the window.
  Parts measure(const Trace& trace) const;
  /// Constraint values g <= 0 of a law: largest |theta21| minus the limit and
  /// largest |theta21'| minus the limit over [t0, end] (degrees, degrees per time).
  std::vector<double> constraints(const FlapLaw& law) const;
  /// The same for a control: the open-loop law's, or the feedback actuator's limits
  /// minus the objective's limits.
  std::vector<double> constraints(const FlapControl& c) const;
};

}  // namespace wr::optim
