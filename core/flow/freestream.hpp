// Free-stream conditions and their expression in the rolling body frame.
//
// Body axes: x from the apex along the root chord (the roll axle), y to the
// right wing, z up (leeward).  With the axle at incidence alpha and the wing
// rolled by theta (right-handed about +x), the free stream in body axes is
//   V = M (cos a, sin a sin theta, sin a cos theta).
// Non-dimensional: rho_inf = 1, a_inf = 1, p_inf = 1/gamma, |V| = M.
#pragma once

#include <cmath>

#include "core/flow/gas.hpp"

namespace wr {

struct FlowConditions {
  double mach = 1.4;
  double alpha_deg = 35.0;
  double gamma = 1.4;

  void validate() const {
    if (!(mach > 0.05 && mach < 10.0))
      throw InputError("flow.mach", "must lie in (0.05, 10), got " + std::to_string(mach));
    if (!(alpha_deg > -60.0 && alpha_deg < 60.0))
      throw InputError("flow.alpha_deg", "must lie in (-60, 60), got " + std::to_string(alpha_deg));
    if (!(gamma > 1.0 && gamma < 2.0))
      throw InputError("flow.gamma", "must lie in (1, 2), got " + std::to_string(gamma));
  }
  double p_inf() const { return 1.0 / gamma; }
  double q_inf() const { return 0.5 * mach * mach; }
  Vec3 velocity(double theta) const {
    const double a = deg2rad(alpha_deg);
    return mach * Vec3(std::cos(a), std::sin(a) * std::sin(theta), std::sin(a) * std::cos(theta));
  }
  State state(double theta) const { return gas::conservative(1.0, velocity(theta), p_inf(), gamma); }
};

/// The body's roll state as the flow sees it: angle (rad) and rate (rad per
/// unit time L/a_inf).  The frame rotates with omega = (rate, 0, 0).
struct RollState {
  double theta = 0.0;
  double rate = 0.0;
  Vec3 omega() const { return Vec3(rate, 0.0, 0.0); }
};

/// Reference quantities of the force and moment coefficients:
///   C_n = N / (q S),  C_r = M_x / (q S L).
struct ReferenceValues {
  double area = 1.0;
  double length = 1.0;
};

}  // namespace wr
