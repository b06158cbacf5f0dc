// The coupled time march: the flow solver and the roll of the body, in sequence.
//
// Free roll (Eq. 16) has two couplings:
//  - paper:       RK4 over dt with the latest C_r held constant, then the flow step
//                 with that motion (first order in the coupling; docs/theory.md section 4);
//  - subiterated: before every flow subiteration the body is re-integrated by RK4
//                 with C_r interpolated linearly between C_r(t_n) and the current
//                 iterate's C_r (the first subiteration extrapolates from the last
//                 two steps).  Converged subiterations make it second order in dt.
// Prescribed motions take theta(t) and its derivatives from a function.
#pragma once

#include <functional>

#include "core/dynamics/flap_feedback.hpp"
#include "core/dynamics/flap_law.hpp"
#include "core/dynamics/roll_dynamics.hpp"
#include "core/flow/solver.hpp"

namespace wr {

enum class Coupling { paper, subiterated };

/// The state of the coupled system between steps (saved in checkpoints).
struct MarchState {
  double t = 0.0;
  long step = 0;
  RollMotion body;       // theta (rad), rate, acceleration
  double cr = 0.0, cn = 0.0;
  double cr_prev = 0.0;  // C_r one step earlier (subiterated coupling's predictor)
  bool have_prev = false;
  double last_drop = 0.0;  // last step's subiteration residual drop
  FlapMotion flap{0.0, 0.0, 0.0};  // theta21 and its derivatives (rad)
  double flap_law_t0 = 0.0;        // the law's start (a trigger may have set it)
  bool flap_trigger_armed = false;
  FeedbackState feedback;          // the feedback law's state (flaps.law = "feedback")
};

class CoupledMarch {
 public:
  using Motion = std::function<RollMotion(double t)>;

  CoupledMarch(FlowSolver& solver, const ReferenceValues& ref, double dt);

  void set_free_roll(const RollDynamics& dynamics, Coupling coupling);
  void set_prescribed(Motion motion);
  bool free_roll() const { return free_; }

  /// Leading-edge flaps: theta21(t) from `law`; with free roll the wing obeys
  /// Eq. 15 or 14 with `props`.  `move_grid(t, flap)` is called before every flow
  /// step to deform the grid to the flaps at t (it must tell the solver).
  using GridMover = std::function<void(double, const FlapMotion&)>;
  void set_flaps(const FlapLaw& law, const WingFlapProperties& props, FlapModel model, GridMover move_grid);
  bool flaps() const { return flaps_; }
  /// Starts the flap law (sets its t0) at the first step end after `after` where
  /// C_r changes sign, instead of at a fixed t0 (the paper's t0 = 13.02 is such an
  /// instant: theta1 = -4 deg, C_r = 0).
  void set_flap_trigger(double after);
  /// The flaps follow the roll through `controller` instead of the law (after set_flaps).
  void set_flap_feedback(const FlapFeedback& controller);
  /// The flap law's start time (after a trigger fired: when it fired; < 0: not yet).
  double flap_start() const { return feedback_ ? controller_.gains().t0 : trigger_armed_ ? -1.0 : law_.t0; }

  /// Starts at t = 0 with the body at `body` (free roll) or the prescribed motion.
  void start(const RollMotion& body);
  /// Advances one step of dt.
  void advance();
  /// Kick: adds to theta and theta' (a disturbance between steps).
  void disturb(double dtheta, double drate);

  const MarchState& state() const { return state_; }
  /// Restores the state; with flaps set, also the law's start and the trigger.
  void restore(const MarchState& s) {
    state_ = s;
    if (flaps_) {
      law_.t0 = s.flap_law_t0;
      trigger_armed_ = s.flap_trigger_armed;
      if (feedback_) controller_.restore(s.feedback);
    }
  }
  RollState frame() const { return {state_.body.theta, state_.body.rate}; }

 private:
  RollMotion integrate(double cr0, double slope) const;
  double body_acceleration(double t, double th, double om, double cr) const;

  FlowSolver& solver_;
  ReferenceValues ref_;
  double dt_;
  bool free_ = false;
  RollDynamics dyn_;
  Coupling coupling_ = Coupling::paper;
  Motion motion_;
  MarchState state_;
  bool flaps_ = false;
  FlapLaw law_;
  WingFlapProperties props_;
  FlapModel model_ = FlapModel::linear;
  GridMover move_grid_;
  bool trigger_armed_ = false;
  double trigger_after_ = 0.0;
  bool feedback_ = false;
  FlapFeedback controller_;
  FlapMotion flap_at(double t) const { return feedback_ ? controller_.within(t) : evaluate(law_, t); }
};

}  // namespace wr
