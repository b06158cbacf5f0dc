// Leading-edge flap laws (docs/theory.md section 8): theta21(t) with analytic derivatives.
//   sine:        A sin(k (t - t0))
//   decaying:    A / (1 + r (t - t0)) sin(k (t - t0))   (the paper's r = 1)
//   exponential: A exp(-(t - t0) / tau) sin(k (t - t0))
// Zero before t0.  Angles in radians, time in L / a_inf.
#pragma once

#include <string>

#include "core/types.hpp"

namespace wr {

enum class FlapDecay { none, decaying, exponential };

struct FlapLaw {
  FlapDecay decay = FlapDecay::none;
  double amplitude = 0.0;  // rad
  double frequency = 0.0;  // reduced frequency k_f
  double t0 = 0.0;
  double tau = 1.0;  // exponential decay time
  double rate = 1.0; // decaying law's r
};

struct FlapMotion {
  double angle, rate, acceleration;
};

FlapMotion evaluate(const FlapLaw& law, double t);

/// Wing and flap mass properties of Eqs. 14-15 (docs/theory.md section 4).
struct WingFlapProperties {
  double ixx1 = 0.0, ixx2 = 0.0, m2 = 0.0, l1 = 0.0, l2 = 0.0;
  /// A uniform thin plate of the delta planform (semi-span s at x = 1), flaps
  /// outboard of hinge_fraction h of the local half-span; l1 = h s, l2 = (1 - h) s
  /// at the station x = 1.  The plate's density is scaled so that Eq. 15's
  /// inertia at theta21 = 0, ixx1 + 2 ixx2 - m2 l2^2 / 2 - m2 l1 l2, equals the
  /// case's composite inertia: with the flaps still, Eq. 15 is Eq. 16.
  static WingFlapProperties uniform_plate(double composite_inertia, double semi_span, double hinge_fraction);
  /// A = 2 ixx2 - m2 l2^2 / 2 - m2 l1 l2: the flaps' inertial coupling in Eq. 15 (at theta21 = 0).
  double coupling() const { return 2.0 * ixx2 - 0.5 * m2 * l2 * l2 - m2 * l1 * l2; }
  /// ixx1 + A: Eq. 15's inertia with the flaps still (Eq. 16's I).
  double composite_inertia() const { return ixx1 + coupling(); }
  void validate() const;
};

enum class FlapModel { linear, nonlinear };  // Eq. 15, Eq. 14

/// theta1'' from Eq. 15 (linear) or Eq. 14 (nonlinear), given C_r, the flap
/// motion theta21 (relative to the wing) and the wing state.
double wing_flap_acceleration(const WingFlapProperties& p, FlapModel model, double damping, double stiffness,
                              double theta1, double rate1, double cr, const FlapMotion& flap);

}  // namespace wr
