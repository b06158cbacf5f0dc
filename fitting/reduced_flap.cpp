#include "fitting/reduced_flap.hpp"

#include <cmath>

namespace wr::fitting {

FlapResponse simulate(const FlapReducedModel& m, const FlapLaw& law, const RollMotion& start, double t_start,
                      double t_end, double dt, double bound) {
  FlapResponse r;
  auto accel = [&](double t, double th, double om) {
    const FlapMotion f = evaluate(law, t);
    return wing_flap_acceleration(m.props, m.model, m.roll.damping, m.roll.stiffness, th, om, m.moment(th, om, f), f);
  };
  RollMotion s = start;
  const long n = std::lround((t_end - t_start) / dt);
  r.t.reserve(static_cast<size_t>(n + 1));
  for (long i = 0; i <= n; ++i) {
    const double t = t_start + static_cast<double>(i) * dt;
    if (i > 0) s = rk4_step(s, t - dt, dt, accel);
    r.t.push_back(t);
    r.theta.push_back(s.theta);
    r.rate.push_back(s.rate);
    r.flap.push_back(evaluate(law, t).angle);
    if (!(std::abs(s.theta) < bound)) {
      r.diverged = true;
      break;
    }
  }
  return r;
}

FlapResponse simulate(const FlapReducedModel& m, FlapFeedback controller, const RollMotion& start, double t_start,
                      double t_end, double dt, double bound) {
  FlapResponse r;
  auto accel = [&](double t, double th, double om) {
    const FlapMotion f = controller.within(t);
    return wing_flap_acceleration(m.props, m.model, m.roll.damping, m.roll.stiffness, th, om, m.moment(th, om, f), f);
  };
  RollMotion s = start;
  const long n = std::lround((t_end - t_start) / dt);
  r.t.reserve(static_cast<size_t>(n + 1));
  double flap = controller.state().flap.angle;
  for (long i = 0; i <= n; ++i) {
    const double t = t_start + static_cast<double>(i) * dt;
    if (i > 0) {
      controller.advance(t - dt, s.theta, s.rate);
      s = rk4_step(s, t - dt, dt, accel);
      flap = controller.state().flap.angle;
    }
    r.t.push_back(t);
    r.theta.push_back(s.theta);
    r.rate.push_back(s.rate);
    r.flap.push_back(flap);
    if (!(std::abs(s.theta) < bound)) {
      r.diverged = true;
      break;
    }
  }
  return r;
}

}  // namespace wr::fitting
