#include "core/coupling/march.hpp"

namespace wr {

CoupledMarch::CoupledMarch(FlowSolver& solver, const ReferenceValues& ref, double dt)
    : solver_(solver), ref_(ref), dt_(dt) {
  motion_ = [](double) { return RollMotion{}; };
}

void CoupledMarch::set_free_roll(const RollDynamics& dynamics, Coupling coupling) {
  free_ = true;
  dyn_ = dynamics;
  coupling_ = coupling;
}

void CoupledMarch::set_prescribed(Motion motion) {
  free_ = false;
  motion_ = std::move(motion);
}

void CoupledMarch::set_flaps(const FlapLaw& law, const WingFlapProperties& props, FlapModel model,
                             GridMover move_grid) {
  flaps_ = true;
  law_ = law;
  props_ = props;
  model_ = model;
  move_grid_ = std::move(move_grid);
}

void CoupledMarch::set_flap_feedback(const FlapFeedback& controller) {
  feedback_ = true;
  controller_ = controller;
}

void CoupledMarch::set_flap_trigger(double after) {
  trigger_armed_ = true;
  trigger_after_ = after;
  law_.t0 = 1e300;  // not before the trigger
}

double CoupledMarch::body_acceleration(double t, double th, double om, double cr) const {
  if (flaps_) return wing_flap_acceleration(props_, model_, dyn_.damping, dyn_.stiffness, th, om, cr, flap_at(t));
  return dyn_.acceleration(th, om, cr);
}

void CoupledMarch::start(const RollMotion& body) {
  state_ = MarchState{};
  state_.body = free_ ? body : motion_(0.0);
  const Loads L = solver_.loads(frame(), ref_);
  state_.cr = L.Cr;
  state_.cn = L.CN;
  if (flaps_) state_.flap = feedback_ ? FlapMotion{0.0, 0.0, 0.0} : evaluate(law_, 0.0);
  if (feedback_) {
    controller_.restore(FeedbackState{});
    state_.feedback = controller_.state();
  }
  if (free_) state_.body.acceleration = body_acceleration(0.0, state_.body.theta, state_.body.rate, L.Cr);
}

void CoupledMarch::disturb(double dtheta, double drate) {
  state_.body.theta += dtheta;
  state_.body.rate += drate;
  if (free_) state_.body.acceleration = body_acceleration(state_.t, state_.body.theta, state_.body.rate, state_.cr);
}

// RK4 from the state at t_n over dt with C_r(t_n + s) = cr0 + slope * s.
RollMotion CoupledMarch::integrate(double cr0, double slope) const {
  const double tn = state_.t;
  return rk4_step(state_.body, tn, dt_,
                  [&](double tau, double th, double om) { return body_acceleration(tau, th, om, cr0 + slope * (tau - tn)); });
}

void CoupledMarch::advance() {
  const double t1 = static_cast<double>(state_.step + 1) * dt_;
  RollMotion next;
  if (flaps_ && trigger_armed_ && state_.t >= trigger_after_ && state_.have_prev && state_.cr * state_.cr_prev <= 0.0) {
    law_.t0 = state_.t;
    trigger_armed_ = false;
  }
  if (flaps_) {
    // The feedback law samples the wing at t_n (its state before the step).
    state_.flap = feedback_ ? controller_.advance(state_.t, state_.body.theta, state_.body.rate) : evaluate(law_, t1);
    if (feedback_) state_.feedback = controller_.state();
    state_.flap_law_t0 = law_.t0;
    state_.flap_trigger_armed = trigger_armed_;
    move_grid_(t1, state_.flap);
  }
  if (!free_) {
    next = motion_(t1);
    const RollState s{next.theta, next.rate};
    state_.last_drop = solver_.unsteady_step(dt_, s);
  } else if (coupling_ == Coupling::paper) {
    next = integrate(state_.cr, 0.0);
    state_.last_drop = solver_.unsteady_step(dt_, RollState{next.theta, next.rate});
  } else {
    const double cr_n = state_.cr;
    const double pred_slope = state_.have_prev ? (cr_n - state_.cr_prev) / dt_ : 0.0;
    next = integrate(cr_n, pred_slope);
    state_.last_drop = solver_.unsteady_step(dt_, [&](int m) {
      if (m > 0) {
        // Current iterate's moment at t_{n+1} with the body where it now is.
        const double cr_it = solver_.loads(RollState{next.theta, next.rate}, ref_).Cr;
        next = integrate(cr_n, (cr_it - cr_n) / dt_);
      }
      return RollState{next.theta, next.rate};
    });
  }
  const Loads L = solver_.loads(RollState{next.theta, next.rate}, ref_);
  state_.cr_prev = state_.cr;
  state_.have_prev = true;
  state_.cr = L.Cr;
  state_.cn = L.CN;
  state_.body = next;
  if (free_) state_.body.acceleration = body_acceleration(t1, next.theta, next.rate, L.Cr);
  state_.t = t1;
  ++state_.step;
}

}  // namespace wr
