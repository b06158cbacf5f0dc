// The tuned flap law (docs/theory.md section 8): amplitude, reduced frequency, the decay
// law's rate and a start delay after the control start t0, each between bounds.
// A parameter whose bounds coincide is held fixed and is not a free variable.
//   none:        theta21 = A sin(k (t - ts))
//   decaying:    theta21 = A / (1 + r (t - ts)) sin(k (t - ts))
//   exponential: theta21 = A exp(-r (t - ts)) sin(k (t - ts))     (tau = 1 / r)
// with ts = t0 + delay.  Amplitudes in degrees here, radians in FlapLaw.
//   feedback:    theta21 = sat(-Kp theta - Kd theta' - Ki int theta) from t0 through the
//                study's sensor delay, actuator lag and limits (core/dynamics/flap_feedback.hpp);
//                the gains Kp, Kd, Ki are the parameters.
#pragma once

#include <string>
#include <vector>

#include "core/dynamics/flap_feedback.hpp"
#include "core/dynamics/flap_law.hpp"

namespace wr::optim {

/// A family of laws: an open-loop decay law, or the feedback law.
struct LawKind {
  FlapDecay decay = FlapDecay::none;
  bool feedback = false;
  bool operator==(const LawKind&) const = default;
};

/// What an evaluation applies from t0: the open-loop law, or the feedback law's gains.
struct FlapControl {
  FlapLaw law;  // open loop (amplitude 0: no flap motion)
  bool feedback = false;
  FeedbackGains gains;
};

struct Range {
  double lo = 0.0, hi = 0.0;
  bool fixed() const { return lo == hi; }
};

struct LawSpace {
  FlapDecay decay = FlapDecay::none;
  bool feedback = false;  // the feedback law: kp, kd, ki are the parameters
  Range kp{0.0, 0.0}, kd{0.0, 5.0}, ki{0.0, 0.0};
  FeedbackGains hardware;  // feedback: delay, lag and limits (the gains and t0 are set by control())
  Range amplitude_deg{-3.0, 3.0};
  Range frequency{3.0, 9.0};
  Range rate{0.2, 4.0};  // decaying and exponential only
  Range delay{0.0, 0.0};
  double t0 = 0.0;

  /// The free parameters' names, in the order of x.
  std::vector<std::string> names() const;
  std::vector<double> lower() const;
  std::vector<double> upper() const;
  std::vector<double> midpoint() const;
  LawKind kind() const { return {decay, feedback}; }
  /// The open-loop flap law of the free parameters x (fixed ones at their bound).
  FlapLaw law(const std::vector<double>& x) const;
  /// The control of x: law(x), or for the feedback law its gains.
  FlapControl control(const std::vector<double>& x) const;
  /// x of a law (for a start point); parameters outside the bounds are clamped.
  std::vector<double> x_of(const FlapLaw& law) const;
  std::vector<double> x_of(const FlapControl& c) const;
  /// Throws InputError naming `where`.range when a range is inverted or not finite.
  void validate(const std::string& where) const;
};

/// The index-th point (index >= 1) of the Halton sequence (bases 2, 3, 5, 7) scaled
/// to the space's bounds: a deterministic design-of-experiments sweep.
std::vector<double> halton_point(const LawSpace& space, int index);

const char* decay_name(FlapDecay d);
/// "none" (or "sine"), "decaying", "exponential"; throws InputError naming `key`.
FlapDecay parse_decay(const std::string& s, const std::string& key);
/// decay_name, or "feedback".
const char* law_name(LawKind k);
/// parse_decay's names or "feedback"; throws InputError naming `key`.
LawKind parse_law(const std::string& s, const std::string& key);

}  // namespace wr::optim
