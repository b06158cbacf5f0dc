// The flow's own antisymmetric mode from a seeded run of a fixed wing: the
// rolling moment's relaxation C_r(t) -> C_inf fitted, over t >= t_start, by a
// second-order linear recurrence (Prony's method with a constant):
//   x_n = a1 x_{n-1} + a2 x_{n-2} + c,
// on samples every `stride` steps; the roots z of z^2 = a1 z + a2 give the mode
// e^{(sigma + i omega) t} with z = e^{(sigma + i omega) h}.  Complex roots: a damped
// (sigma < 0) or growing oscillation of angular frequency omega; real roots: a sum
// of two exponentials, of which the slower is reported (omega = 0).  Pure function.
#pragma once

#include <string>
#include <vector>

namespace wr {

struct FlowMode {
  bool ok = false;
  bool oscillatory = false;
  double growth_rate = 0.0;  // sigma, per unit time (negative: the mode decays)
  double frequency = 0.0;    // omega, rad per unit time (0: monotone)
  double fit_rms = 0.0;      // RMS of the recurrence's residual over that of x
  int samples = 0;
};

/// `t` uniform; `stride` > 0 (0: chosen so that the window holds about 200 samples).
FlowMode analyse_flow_mode(const std::vector<double>& t, const std::vector<double>& x, double t_start,
                           int stride = 0);

}  // namespace wr
