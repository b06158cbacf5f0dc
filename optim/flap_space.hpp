// The tuned flap law (docs/theory.md section 8): amplitude, reduced frequency, the decay
// law's rate and a start delay after the control start t0, each between bounds.
// A parameter whose bounds coincide is held fixed and is not a free variable.
//   none:        theta21 = A sin(k (t - ts))
//   decaying:    theta21 = A / (1 + r (t - ts)) sin(k (t - ts))
//   exponential: theta21 = A exp(-r (t - ts)) sin(k (t - ts))     (tau = 1 / r)
// with ts = t0 + delay.  Amplitudes in degrees here, radians in FlapLaw.
#pragma once

#include <string>
#include <vector>

#include "core/dynamics/flap_law.hpp"

namespace wr::optim {

struct Range {
  double lo = 0.0, hi = 0.0;
  bool fixed() const { return lo == hi; }
};

struct LawSpace {
  FlapDecay decay = FlapDecay::none;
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
  /// The flap law of the free parameters x (fixed ones at their bound).
  FlapLaw law(const std::vector<double>& x) const;
  /// x of a law (for a start point); parameters outside the bounds are clamped.
  std::vector<double> x_of(const FlapLaw& law) const;
  /// Throws InputError naming `where`.range when a range is inverted or not finite.
  void validate(const std::string& where) const;
};

/// The index-th point (index >= 1) of the Halton sequence (bases 2, 3, 5, 7) scaled
/// to the space's bounds: a deterministic design-of-experiments sweep.
std::vector<double> halton_point(const LawSpace& space, int index);

const char* decay_name(FlapDecay d);
/// "none" (or "sine"), "decaying", "exponential"; throws InputError naming `key`.
FlapDecay parse_decay(const std::string& s, const std::string& key);

}  // namespace wr::optim
