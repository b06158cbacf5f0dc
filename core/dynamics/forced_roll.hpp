// Roll-damping derivatives from a forced-roll history: the wing rolled as
// theta = theta0 + A sin(w t), the rolling moment C_r(t) analysed over whole
// cycles after the transient.  Pure function.
//
// Over the cycles used, a least-squares harmonic fit
//   C_r = c0 + c1 sin(w t) + c2 cos(w t)
// gives the in-phase derivative Cr_theta = c1 / A (per rad), the out-of-phase
// derivative Cr_thetadot = c2 / (A w) (per rad per unit time; positive feeds the
// motion: negative aerodynamic damping), and Cr_mean = c0.  energy_per_cycle is the
// work of the moment over the last cycle, the integral of C_r dtheta; against the
// sinusoidal motion only the first cos harmonic does work, so it is pi A c2 of that
// cycle's fit, exact for any moment shape (positive feeds the motion; for the
// linear model pi A^2 w Cr_thetadot).  At large amplitude the energy, not a derivative, decides
// whether a free wing sustains a cycle of that amplitude.  cycle_change is the
// change of the harmonic fit between the last two cycles relative to its size,
// max(|dc1|, |dc2|) / sqrt(c1^2 + c2^2): small once the transient has gone.
#pragma once

#include <vector>

namespace wr {

struct ForcedRollAnalysisOptions {
  int skip_cycles = 1;  // whole cycles dropped at the start (the transient)
  int use_cycles = 0;   // cycles analysed after them (0: every remaining whole cycle)
};

struct ForcedRollDerivatives {
  bool ok = false;  // false: fewer than one whole cycle after the skipped ones
  int cycles_used = 0;
  double t_start = 0.0, t_end = 0.0;  // the analysed window
  double Cr_theta = 0.0, Cr_thetadot = 0.0, Cr_mean = 0.0;
  double energy_per_cycle = 0.0;
  double cycle_change = 0.0;  // NaN with one cycle only
  std::vector<double> cycle_thetadot;  // Cr_thetadot of each cycle used, in order
};

/// `t`, `cr`, `theta` the samples (uniform steps); `amplitude` (rad) and `frequency` (rad per unit time)
/// of the forced motion theta = theta0 + A sin(w t).
ForcedRollDerivatives analyse_forced_roll(const std::vector<double>& t, const std::vector<double>& cr,
                                          const std::vector<double>& theta, double amplitude, double frequency,
                                          const ForcedRollAnalysisOptions& options = {});

}  // namespace wr
