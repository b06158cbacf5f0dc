// Linear analysis of the feedback loop on the reduced model (docs/theory.md, "Feedback
// flap control"): the reduced model with flap terms linearised at theta = 0,
//
//   (I_e - m) theta'' = (a1 - k) theta + (a2 - lambda) theta' + f1 d + f2 d' + (f3 - A) d'' + x + x2 + y
//   lag d' = u(t - delay) - d,   u = -(Kp theta + Kd theta' + Ki z),  z' = theta
//   tau x' + x = b1 theta,  tau2 x2' + x2 = b2 theta,  tau_f y' + y = c d
//   (a lag model's states, those it has)
//
// with I_e and A the wing-flap inertia and the flap's inertial coupling of Eq. 15
// (Eq. 14 linearised at d = 0 is the same).  The states (theta, theta', z, d, d', x, x2, y)
// follow E x' = M x + B v (v the actuator's command; the actuator row is algebraic,
// so E is singular and the generalised eigenproblem has infinite eigenvalues, which
// are dropped).  The delay is exact in the loop's frequency response and a (2,2) Pade
// approximant in the eigenvalues.  Limits on the flap angle and rate are not in the
// linear model.  Pure: no I/O.
#pragma once

#include <complex>
#include <vector>

#include "core/dynamics/flap_feedback.hpp"
#include "fitting/reduced_flap.hpp"

namespace wr::fitting {

/// The finite closed-loop eigenvalues (sorted by real part, largest first).
std::vector<std::complex<double>> closed_loop_eigenvalues(const FlapReducedModel& m, const FeedbackGains& g);

/// The loop gain L(i w) with the loop broken at the actuator's command, in the
/// negative-feedback convention: the closed loop's characteristic equation is 1 + L = 0.
std::complex<double> loop_gain(const FlapReducedModel& m, const FeedbackGains& g, double w);

struct LoopMargins {
  bool stable = false;            // the closed loop at the given gains
  double growth_rate = 0.0;       // the largest real part of the closed-loop eigenvalues
  double frequency = 0.0;         // its imaginary part (>= 0)
  // Gain margins: the loop stays stable for gain multipliers in (gain_low, gain_high);
  // gain_low = 0 when it is stable down to no control (open-loop stable),
  // gain_high = infinity when no upper bound was found.
  double gain_low = 0.0, gain_high = 0.0;
  // Phase margin (degrees) at the gain crossover |L| = 1 that sets it, and the delay
  // margin: the smallest extra sensor delay that makes the loop unstable.
  double phase_margin_deg = 0.0, crossover_frequency = 0.0;
  double delay_margin = 0.0;
  bool has_crossover = false;
};

/// The margins of the loop (frequencies searched on [w_lo, w_hi]).
LoopMargins loop_margins(const FlapReducedModel& m, const FeedbackGains& g, double w_lo = 1e-3, double w_hi = 1e3);

}  // namespace wr::fitting
