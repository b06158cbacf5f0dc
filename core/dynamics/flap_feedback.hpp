// Feedback flap control (flaps.law = "feedback"): the flap angle theta21 follows
// the measured roll state through a sampled PID law, a sensor delay, a first-order
// actuator and the actuator's limits,
//
//   u     = sat(-Kp theta_m - Kd theta'_m - Ki int theta_m dt, max_angle)
//   theta_m(t) = theta(t - delay)                    (linear interpolation in the samples)
//   lag theta21' = u - theta21                       (exact over a step, u held)
//   |theta21'| <= max_rate,  |theta21| <= max_angle  (rate, then angle)
//
// sampled once per time step: advance(t, theta, theta') takes the wing's state at
// t_n and returns the flap motion over [t_n, t_n + dt] (the angle at t_n + dt, the
// step's mean rate, its change of rate over dt).  The law acts from t0; before it
// the flap is still and the integral empty.  The whole state (the integral, the flap,
// the delay line) is FeedbackState, which checkpoints hold: a restart continues bit
// for bit.  Pure: no I/O.  Angles in rad, time in L / a_inf.
#pragma once

#include <complex>
#include <limits>
#include <vector>

#include "core/dynamics/flap_law.hpp"

namespace wr {

struct FeedbackGains {
  double kp = 0.0, kd = 0.0, ki = 0.0;  // per rad: rad of flap per rad of roll (Kd: per rad per unit time)
  double delay = 0.0;                   // sensor delay
  double lag = 0.0;                     // actuator time constant (0: none)
  double max_angle = std::numeric_limits<double>::infinity();  // rad
  double max_rate = std::numeric_limits<double>::infinity();   // rad per unit time
  double t0 = 0.0;                      // the control's start
  void validate() const;  // InputError naming the flaps.* key
  /// The law's steady response to a sinusoidal roll, its limits not reached: with
  /// theta = Im(a e^{i w t}) the flap settles to theta21 = Im(G a e^{i w t}),
  ///   G(w) = -(Kp + i w Kd + Ki / (i w)) e^{-i w delay} / (1 + i w lag)
  /// (the integral of a zero-mean roll taken with zero mean: the loop's settled state).
  /// The continuous law; the sampled one of FlapFeedback adds half a step's lag.
  std::complex<double> response(double w) const;
  /// The law's periodic response to theta = A sin(w t) with its limits: the command
  /// u = sat(Im(Gc A e^{i w t}), max_angle), Gc = -(Kp + i w Kd + Ki / (i w)) e^{-i w delay},
  /// through the lag.  Its harmonics F_n, theta21(t) = sum_{n=1..harmonics} Im(F_n e^{i n w t})
  /// (F_0 = 0): the clipped command's by a discrete Fourier transform of M = 32 (harmonics
  /// + 1) samples, each times 1 / (1 + i n w lag).  A command inside the limit gives F_1 =
  /// G(w) A alone.  Where that flap's rate passes max_rate, the flap depends on its own
  /// past: it is marched over whole periods of M steps, as FlapFeedback steps it, until a
  /// period repeats the last, and F_n are that period's.
  std::vector<std::complex<double>> periodic_response(double A, double w, int harmonics) const;
};

/// theta21, its rate and acceleration at t of the periodic flap sum_n Im(F_n e^{i n w t}).
FlapMotion periodic_flap(const std::vector<std::complex<double>>& F, double w, double t);
/// The periodic flap's largest |angle| and |rate| over its period: exact (|F_1|, w |F_1|)
/// for its first harmonic alone, else the largest of 16 samples a harmonic.
FlapMotion periodic_flap_extremes(const std::vector<std::complex<double>>& F, double w);

struct FeedbackSample {
  double t, theta, rate;
};

struct FeedbackState {
  double t = 0.0;  // the time of `flap` (the end of the last step)
  double integral = 0.0;
  FlapMotion flap{0.0, 0.0, 0.0};
  std::vector<FeedbackSample> samples;  // the delay line (oldest first)
};

class FlapFeedback {
 public:
  FlapFeedback() = default;
  FlapFeedback(const FeedbackGains& gains, double dt);

  /// The flap over the step from t (wing at theta, rate) to t + dt.
  FlapMotion advance(double t, double theta, double rate);
  /// The flap at time tau within the step that advance() last returned: the angle
  /// linear between the step's ends, the step's rate and acceleration.
  FlapMotion within(double tau) const;

  const FeedbackGains& gains() const { return gains_; }
  const FeedbackState& state() const { return state_; }
  void restore(const FeedbackState& s) { state_ = s; }

 private:
  double measured(double t, double& rate) const;  // the delayed measurement
  FeedbackGains gains_;
  double dt_ = 0.0;
  FeedbackState state_;
};

}  // namespace wr
