// Rigid-body roll about the body x axis, Eq. 16 of the paper:
//   I theta'' + lambda theta' + k theta = C_r
// theta in rad, time in L / a_inf.  C_r enters as a function of time so that the
// same four-stage Runge-Kutta step serves the paper's coupling (C_r held at its
// latest value over the step) and higher-order couplings (C_r interpolated).
#pragma once

#include <functional>

#include "core/types.hpp"

namespace wr {

struct RollDynamics {
  double inertia = 0.02;   // I
  double damping = 0.2;    // lambda
  double stiffness = 0.74; // k

  void validate() const {
    if (!(inertia > 0.0)) throw InputError("dynamics.inertia", "must be positive, got " + std::to_string(inertia));
    if (!(damping >= 0.0)) throw InputError("dynamics.damping", "must be >= 0, got " + std::to_string(damping));
    if (!(stiffness >= 0.0))
      throw InputError("dynamics.stiffness", "must be >= 0, got " + std::to_string(stiffness));
  }
  double acceleration(double theta, double rate, double moment) const {
    return (moment - damping * rate - stiffness * theta) / inertia;
  }
};

struct RollMotion {
  double theta = 0.0, rate = 0.0, acceleration = 0.0;
};

/// One classical RK4 step of theta'' = accel(t, theta, theta') from t to t + dt.
inline RollMotion rk4_step(const RollMotion& m, double t, double dt,
                           const std::function<double(double, double, double)>& accel) {
  auto f = [&](double tt, double th, double om, double& dth, double& dom) {
    dth = om;
    dom = accel(tt, th, om);
  };
  double k1t, k1o, k2t, k2o, k3t, k3o, k4t, k4o;
  f(t, m.theta, m.rate, k1t, k1o);
  f(t + 0.5 * dt, m.theta + 0.5 * dt * k1t, m.rate + 0.5 * dt * k1o, k2t, k2o);
  f(t + 0.5 * dt, m.theta + 0.5 * dt * k2t, m.rate + 0.5 * dt * k2o, k3t, k3o);
  f(t + dt, m.theta + dt * k3t, m.rate + dt * k3o, k4t, k4o);
  RollMotion n;
  n.theta = m.theta + dt / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t);
  n.rate = m.rate + dt / 6.0 * (k1o + 2 * k2o + 2 * k3o + k4o);
  n.acceleration = accel(t + dt, n.theta, n.rate);
  return n;
}

/// One RK4 step of Eq. 16 with the moment C_r(t, theta, theta') (a reduced
/// aerodynamic model depends on the state).
inline RollMotion rk4_step(const RollDynamics& d, const RollMotion& m, double t, double dt,
                           const std::function<double(double, double, double)>& moment) {
  return rk4_step(m, t, dt, [&](double tt, double th, double om) { return d.acceleration(th, om, moment(tt, th, om)); });
}

/// One RK4 step with the moment a function of time only (the coupled flow's C_r).
inline RollMotion rk4_step(const RollDynamics& d, const RollMotion& m, double t, double dt,
                           const std::function<double(double)>& moment) {
  return rk4_step(d, m, t, dt, std::function<double(double, double, double)>(
                                   [&](double tt, double, double) { return moment(tt); }));
}

}  // namespace wr
