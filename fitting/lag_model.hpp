// A rolling-moment model that carries the flow's own state (docs/theory.md section 7b):
// the paper's 12-term quasi-steady part, a first-order lag and an added-inertia term,
//
//   C_r = P12(th, th') + x + m th''
//   tau x' + x = g(th, th') = sum_k b_k phi_k(th, th'),
//
//   (second) + x2,                          tau2 x2' + x2 = b2 th
//   (flaps)  + f1 d + f2 d' + f3 d'' + y,   tau_f y' + y = c d
//
// phi_k among the first six regressors of the 12-term model: th, th^3, th th'^2,
// th'^3 (k = 1, 3, 5, 6; g may depend on amplitude).  th' and th^2 th' are refused:
// each is the rate of th or th^3 / 3, and through the lag a rate term equals a direct
// term plus a lag of the term itself (tau x' + x = b th' is x = (b / tau) th + z,
// tau z' + z = -(b / tau) th), so the fit would have no unique answer.  With no lag terms it is the 12-term
// model.  In the manner of Goman & Khrabrov's internal-state models: the state is
// the part of the moment that follows the motion with the flow's delay tau.
//
// Identification (Ceres) from several histories at once (forced and free runs): the
// state is simulated along each measured history (exactly for an input linear between
// samples) from a starting value of its own, and the model's C_r is fitted to the
// history's; tau is bounded positive (fitted as log tau), started from the best of a
// grid of taus on which the rest is a linear least-squares problem.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "fitting/equation_error.hpp"
#include "fitting/reduced_ode.hpp"

namespace wr::fitting {

/// The lag model's states at one time: the roll's x and x2, the flap's y.
struct LagStates {
  double x = 0.0, x2 = 0.0, y = 0.0;
};

struct LagModel {
  Coefficients a{};           // the quasi-steady part (zero where not fitted)
  std::vector<int> lag_terms; // k of phi_k (1..6) in g
  std::vector<double> b;      // their coefficients
  double tau = 1.0;           // the lag (L / a_inf); no state when lag_terms is empty
  double added_inertia = 0.0; // m: C_r per rad per unit time squared
  // A second, linear lag of the roll: tau2 x2' + x2 = b2 th (two time constants follow
  // the derivatives over a wider band of frequencies than one).
  bool lag2 = false;
  double tau2 = 1.0, b2 = 0.0;
  // The flaps' own moment (d = theta21, rad): quasi-steady terms and their own lag.
  FlapCoefficients f{};       // f1 d + f2 d' + f3 d''
  bool flap_lag = false;      // the flap state y: tau_f y' + y = c d
  double flap_gain = 0.0;     // c
  double flap_tau = 1.0;      // tau_f
  bool has_state() const { return !lag_terms.empty(); }
  /// The wing's states: x (when has_state()) and x2 (when lag2).
  int wing_states() const { return (has_state() ? 1 : 0) + (lag2 ? 1 : 0); }
  bool has_flap_terms() const { return flap_lag || f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0; }
  /// g(th, th').
  double lag_input(double th, double thd) const;
  /// The model's C_r along a history (th, th', th'' and the flap's angle, rate and
  /// acceleration measured), the states from x0 and y0 at the first row.
  std::vector<double> cr_along(const RollHistory& h, double x0, double y0 = 0.0, double x20 = 0.0) const;
  /// Small-amplitude response to th = Re(e^{i w t}): C_r = Re(H(w) e^{i w t}); the
  /// forced-roll derivatives are Cr_theta = Re H, Cr_thetadot = Im H / w.
  std::complex<double> response(double w) const;
  /// The states at the last row of a history, from rest (zero) at its first: the
  /// flow's memory of the motion, to start a reduced march from a coupled run's time.
  LagStates states_after(const RollHistory& h) const;
  /// The same for the flap, d = Re(e^{i w t}): f1 + i w f2 - w^2 f3 + c / (1 + i w tau_f).
  std::complex<double> flap_response(double w) const;
};

/// The roll dynamics I th'' + L th' + K th = C_r with the lag model, linearised at
/// th = th' = x = x2 = 0: the eigenvalues of the (2 + wing_states()) square system.
std::vector<std::complex<double>> linear_eigenvalues(const LagModel& m, double inertia, double damping,
                                                     double stiffness);

/// Where the least stable eigenvalue of linear_eigenvalues crosses zero as the damping
/// (in_damping) or the stiffness runs over [lo, hi]: the first crossing of a 400-point
/// scan, refined by bisection; found = false when there is none.
struct LagHopf {
  bool found = false;
  double parameter = 0.0, frequency = 0.0;
};
LagHopf lag_hopf(const LagModel& m, double inertia, double damping, double stiffness, bool in_damping, double lo,
                 double hi);

/// The free wing with the lag model, I th'' + L th' + K th = C_r (CVODE): released at
/// (th0, th0'), the state at rest (x = 0).  Its limit cycle, when the motion settles
/// into one: the amplitude (the mean of the last peaks of |th|) and the period.
struct LagCycle {
  bool settled = false;     // the last peaks agree to 0.5 %
  bool diverged = false;
  double amplitude = 0.0;   // rad
  double period = 0.0;
  double t_settled = 0.0;
  std::vector<double> state;  // the full state (th, th', x, x2) at a peak of the cycle
  // The Floquet multipliers of the periodic orbit of the full state (the trivial one, 1,
  // removed), from the monodromy matrix by finite differences over one period: the
  // cycle is stable when all lie inside the unit circle.
  std::vector<std::complex<double>> multipliers;
  double largest_multiplier() const;  // |mu| of the least stable (0 without multipliers)
};
/// The free wing with the lag model from (th0, th0', x0), x2 at rest: th, th', then x
/// and x2 (those the model has) every dt_out (CVODE).
StateTrajectory lag_simulate(const LagModel& m, double inertia, double damping, double stiffness, double th0,
                             double thd0, double x0, double t_end, double dt_out);
/// The same from a full state y0 (th, th', then x and x2 as the model has them).
StateTrajectory lag_simulate_from(const LagModel& m, double inertia, double damping, double stiffness,
                                  std::vector<double> y0, double t_end, double dt_out);
LagCycle lag_free_cycle(const LagModel& m, double inertia, double damping, double stiffness, double th0,
                        double thd0, double t_end = 400.0);

struct LagFitOptions {
  std::vector<int> terms = {1, 2, 3, 4, 5};  // of the quasi-steady part
  std::vector<int> lag_terms = {1};          // of g (1, 3, 5, 6)
  bool added_inertia = false;
  bool lag2 = false;                         // the second, linear lag of the roll
  bool equal_weights = false;                // each history's misfit scaled by its C_r's RMS
  std::vector<int> flap_terms;               // f1..f3 as 1, 2, 3 (the histories' flap columns)
  bool flap_lag = false;                     // the flap's own state y
  double tau_min = 0.02, tau_max = 50.0;     // of tau and tau_f
  void validate() const;
};

struct LagFitResult {
  LagModel model;
  Coefficients a_std_error{};
  std::vector<double> b_std_error;
  double tau_std_error = 0.0, added_inertia_std_error = 0.0;
  double tau2_std_error = 0.0, b2_std_error = 0.0;
  FlapCoefficients f_std_error{};
  double flap_gain_std_error = 0.0, flap_tau_std_error = 0.0;
  std::vector<double> x0;            // the state's start in each history
  std::vector<double> y0;            // the flap state's
  std::vector<double> x20;           // the second state's
  std::vector<double> rms_by_history;  // C_r misfit of each history
  double rms = 0.0, r2 = 0.0;
  double condition = 0.0;            // of the scaled Jacobian at the solution
  int samples = 0, iterations = 0;
  std::vector<std::string> warnings;
  std::string solver_report;
};

/// What each history is (for the identifiability warnings).
enum class HistoryKind { free, forced, other };

/// Fits the lag model to the histories (each at least 20 rows).  Throws InputError on
/// bad options or data, FitError when Ceres finds no usable solution.
LagFitResult fit_lag(const std::vector<RollHistory>& histories, const std::vector<HistoryKind>& kinds,
                     const LagFitOptions& options);

}  // namespace wr::fitting
