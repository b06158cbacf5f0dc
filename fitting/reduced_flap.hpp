// The reduced roll model with flap input (multi-fidelity tuning, docs/theory.md section 8):
//   C_r = sum a_k r_k(th, th') + f1 theta21 + f2 theta21' + f3 theta21''
// and, for a lag model (fitting/lag_model.hpp), its states x and y and the added
// inertia, with the wing-flap dynamics of Eq. 15 (or 14) and theta21(t) from the flap
// law, integrated by the same RK4 step as the coupled simulation's body (the states
// in the same step).
#pragma once

#include <vector>

#include "core/dynamics/flap_feedback.hpp"
#include "core/dynamics/flap_law.hpp"
#include "core/dynamics/roll_dynamics.hpp"
#include "fitting/equation_error.hpp"
#include "fitting/lag_model.hpp"
#include "fitting/roll_moment_model.hpp"

namespace wr::fitting {

struct FlapReducedModel {
  LagModel aero;  // the rolling moment: aero.a, aero.f and, for a lag model, its states
  RollDynamics roll;
  WingFlapProperties props;
  FlapModel model = FlapModel::linear;
  LagStates start;  // the lag model's states where a march starts (LagModel::states_after)
  /// The quasi-steady moment (without the states and the added inertia).
  double moment(double th, double om, const FlapMotion& m) const {
    return evaluate(aero.a, th, om) + aero.f[0] * m.angle + aero.f[1] * m.rate + aero.f[2] * m.acceleration;
  }
};

struct FlapResponse {
  std::vector<double> t, theta, rate, flap;  // rad
  bool diverged = false;                      // |theta| passed the bound
};

/// From the body state `start` at t_start to t_end in steps of dt.
FlapResponse simulate(const FlapReducedModel& m, const FlapLaw& law, const RollMotion& start, double t_start,
                      double t_end, double dt, double divergence_bound = 3.0);

/// The same with the feedback law closing the loop (sampled every dt, as in the
/// coupled march): `controller` starts from its given state.
FlapResponse simulate(const FlapReducedModel& m, FlapFeedback controller, const RollMotion& start, double t_start,
                      double t_end, double dt, double divergence_bound = 3.0);

}  // namespace wr::fitting
