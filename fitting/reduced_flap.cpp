#include "fitting/reduced_flap.hpp"

#include <cmath>
#include <functional>

namespace wr::fitting {

namespace {

// The one march of both flap sources: `before_step(t)` is called at the start of
// every step from t (the feedback law samples the wing there), `flap(t)` gives the
// flap motion inside a step and at its end.
FlapResponse march(const FlapReducedModel& m, const RollMotion& start, double t_start, double t_end, double dt,
                   double bound, const std::function<void(double, const RollMotion&)>& before_step,
                   const std::function<FlapMotion(double)>& flap) {
  FlapResponse r;
  auto accel = [&](double t, double th, double om) {
    const FlapMotion f = flap(t);
    return wing_flap_acceleration(m.props, m.model, m.roll.damping, m.roll.stiffness, th, om, m.moment(th, om, f), f);
  };
  RollMotion s = start;
  const long n = std::lround((t_end - t_start) / dt);
  r.t.reserve(static_cast<size_t>(n + 1));
  for (long i = 0; i <= n; ++i) {
    const double t = t_start + static_cast<double>(i) * dt;
    if (i > 0) {
      before_step(t - dt, s);
      s = rk4_step(s, t - dt, dt, accel);
    }
    r.t.push_back(t);
    r.theta.push_back(s.theta);
    r.rate.push_back(s.rate);
    r.flap.push_back(flap(t).angle);
    if (!(std::abs(s.theta) < bound)) {
      r.diverged = true;
      break;
    }
  }
  return r;
}

}  // namespace

FlapResponse simulate(const FlapReducedModel& m, const FlapLaw& law, const RollMotion& start, double t_start,
                      double t_end, double dt, double bound) {
  return march(m, start, t_start, t_end, dt, bound, [](double, const RollMotion&) {},
               [&law](double t) { return evaluate(law, t); });
}

FlapResponse simulate(const FlapReducedModel& m, FlapFeedback controller, const RollMotion& start, double t_start,
                      double t_end, double dt, double bound) {
  return march(m, start, t_start, t_end, dt, bound,
               [&controller](double t, const RollMotion& s) { controller.advance(t, s.theta, s.rate); },
               [&controller](double t) { return controller.within(t); });
}

}  // namespace wr::fitting
