// Leading-edge flap laws (design.md 3.9): theta21(t) with analytic derivatives.
//   sine:        A sin(k (t - t0))
//   decaying:    A / (1 + (t - t0)) sin(k (t - t0))
//   exponential: A exp(-(t - t0) / tau) sin(k (t - t0))
// Zero before t0.  Angles in radians, time in L / a_inf.
#pragma once

#include <string>

namespace wr::optim {

enum class FlapDecay { none, decaying, exponential };

struct FlapLaw {
  FlapDecay decay = FlapDecay::none;
  double amplitude = 0.0;  // rad
  double frequency = 0.0;  // reduced frequency k_f
  double t0 = 0.0;
  double tau = 1.0;  // exponential decay time
};

struct FlapMotion {
  double angle, rate, acceleration;
};

FlapMotion evaluate(const FlapLaw& law, double t);

/// NLopt's version (proves the optimiser links).
std::string nlopt_version();

}  // namespace wr::optim
