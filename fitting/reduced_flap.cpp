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
  const LagModel& a = m.aero;
  const bool wing_state = a.has_state(), flap_state = a.flap_lag;
  // theta'' with C_r = C0 + m theta'': the dynamics are affine in C_r (slope s), so
  // theta'' = F(C0) / (1 - m s).
  auto accel = [&](double th, double om, double x, double x2, double y, const FlapMotion& f) {
    double cr = m.moment(th, om, f);
    if (wing_state) cr += x;
    if (a.lag2) cr += x2;
    if (flap_state) cr += y;
    const double acc = wing_flap_acceleration(m.props, m.model, m.roll.damping, m.roll.stiffness, th, om, cr, f);
    if (a.added_inertia == 0.0) return acc;
    const double s = wing_flap_acceleration(m.props, m.model, m.roll.damping, m.roll.stiffness, th, om, cr + 1.0, f) - acc;
    return acc / (1.0 - a.added_inertia * s);
  };
  // The body (theta, omega) and the states (x, y) in one RK4 step.
  struct S {
    double th, om, x, x2, y;
  };
  auto rhs = [&](double t, const S& s) {
    const FlapMotion f = flap(t);
    S d{s.om, accel(s.th, s.om, s.x, s.x2, s.y, f), 0.0, 0.0, 0.0};
    if (wing_state) d.x = (a.lag_input(s.th, s.om) - s.x) / a.tau;
    if (a.lag2) d.x2 = (a.b2 * s.th - s.x2) / a.tau2;
    if (flap_state) d.y = (a.flap_gain * f.angle - s.y) / a.flap_tau;
    return d;
  };
  auto plus = [](const S& s, double h, const S& d) {
    return S{s.th + h * d.th, s.om + h * d.om, s.x + h * d.x, s.x2 + h * d.x2, s.y + h * d.y};
  };
  S s{start.theta, start.rate, m.start.x, m.start.x2, m.start.y};
  const long n = std::lround((t_end - t_start) / dt);
  r.t.reserve(static_cast<size_t>(n + 1));
  for (long i = 0; i <= n; ++i) {
    const double t = t_start + static_cast<double>(i) * dt;
    if (i > 0) {
      const double t0 = t - dt;
      before_step(t0, RollMotion{s.th, s.om, 0.0});
      const S k1 = rhs(t0, s);
      const S k2 = rhs(t0 + 0.5 * dt, plus(s, 0.5 * dt, k1));
      const S k3 = rhs(t0 + 0.5 * dt, plus(s, 0.5 * dt, k2));
      const S k4 = rhs(t0 + dt, plus(s, dt, k3));
      s.th += dt / 6.0 * (k1.th + 2 * k2.th + 2 * k3.th + k4.th);
      s.om += dt / 6.0 * (k1.om + 2 * k2.om + 2 * k3.om + k4.om);
      s.x += dt / 6.0 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
      s.x2 += dt / 6.0 * (k1.x2 + 2 * k2.x2 + 2 * k3.x2 + k4.x2);
      s.y += dt / 6.0 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y);
    }
    r.t.push_back(t);
    r.theta.push_back(s.th);
    r.rate.push_back(s.om);
    r.flap.push_back(flap(t).angle);
    if (!(std::abs(s.th) < bound)) {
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
