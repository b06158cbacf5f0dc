// The reduced roll ODE  I th'' + L th' + K th = C_r,fit(th, th')  and its phase
// plane (docs/theory.md section 7): trajectories by CVODE, limit cycles on the Poincare
// section th' = 0 (maxima of th), equilibria by KINSOL with the Jacobian's
// eigenvalues.  th in rad, time in L / a_inf.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "fitting/roll_moment_model.hpp"

namespace wr::fitting {

struct ReducedModel {
  Coefficients a{};
  double inertia = 1.0, damping = 0.0, stiffness = 0.0;
  double acceleration(double th, double om) const {
    return (evaluate(a, th, om) - damping * om - stiffness * th) / inertia;
  }
  void validate() const;
};

struct Trajectory {
  std::vector<double> t, theta, rate;
  bool diverged = false;  // |theta| passed the bound
};

struct OdeOptions {
  double rtol = 1e-10, atol = 1e-12;
  double divergence_bound = 3.0;  // rad
};

/// CVODE (BDF, dense) from (th0, om0) to t_end, sampled every dt_out.
Trajectory integrate(const ReducedModel& m, double th0, double om0, double t_end, double dt_out,
                     const OdeOptions& o = {});

/// CVODE (BDF, dense) of y' = f(t, y) for y.size() states from y0, sampled every
/// dt_out to t_end; stops (diverged) when the solver fails or |y[0]| passes the bound.
struct StateTrajectory {
  std::vector<double> t;
  std::vector<std::vector<double>> y;
  bool diverged = false;
};
StateTrajectory integrate_states(const std::function<void(double, const double*, double*)>& f, std::vector<double> y0,
                                 double t_end, double dt_out, const OdeOptions& o = {});

/// theta at the given (increasing) times, from (th0, om0) at times[0].  Returns
/// false when the integration fails or diverges (the rest is left as NaN).
bool integrate_at(const ReducedModel& m, double th0, double om0, const std::vector<double>& times,
                  std::vector<double>& theta, const OdeOptions& o = {});

/// Successive maxima of theta (Poincare section th' = 0, th' decreasing) from
/// (A0, 0); returns (time, theta) of each return; stops at divergence.
struct Return {
  double t, theta;
};
std::vector<Return> poincare_returns(const ReducedModel& m, double A0, int returns, const OdeOptions& o = {});

struct LimitCycleOrbit {
  double amplitude;  // rad, the maximum of theta on the cycle
  double period;
  bool stable;       // |dP/dA| < 1
  double multiplier; // dP/dA
};
/// Fixed points of the return map on amplitudes in [a_min, a_max].
std::vector<LimitCycleOrbit> find_limit_cycles(const ReducedModel& m, double a_min, double a_max, int scan = 40,
                                               const OdeOptions& o = {});

struct Equilibrium {
  double theta;         // rad (theta' = 0)
  double re[2], im[2];  // Jacobian eigenvalues
  std::string type;     // stable focus, unstable focus, stable node, unstable node, saddle, centre
};
/// Roots of th'' = 0 at th' = 0 found by KINSOL from starts spread over [-range, range].
std::vector<Equilibrium> find_equilibria(const ReducedModel& m, double range, int starts = 41);

}  // namespace wr::fitting
