// Limit-cycle analysis of a sampled roll history theta(t).  Pure function.
//
// Cycles run from one local maximum of theta to the next (parabolic refinement of
// each extremum).  A cycle's amplitude is half its peak-to-peak range.  The limit
// cycle is reached at the first cycle from which every later cycle-to-cycle
// amplitude change stays below `tolerance` (relative); `t_limit_cycle` is the start
// of that cycle.  Figures of the settled motion (max, min, mean, amplitude, period)
// are averaged over the last `last_cycles` full cycles.  Cycles whose range is below
// 1e-6 of the largest (a motion that has died out to round-off) are dropped.
#pragma once

#include <vector>

namespace wr {

struct LimitCycle {
  bool limit_cycle = false;
  int cycles = 0;                // full cycles found
  double t_limit_cycle = -1.0;   // -1: not reached
  double theta_max = 0.0, theta_min = 0.0, theta_mean = 0.0;  // same unit as theta
  double amplitude = 0.0;        // half peak-to-peak over the last cycles
  double period = 0.0;
  double frequency = 0.0;        // 2 pi / period (angular, as the paper quotes it)
  std::vector<double> cycle_amplitudes, cycle_starts;
  // The growth rate of the last two whole cycles, ln(A_n / A_{n-1}) / (t_n - t_{n-1})
  // (per unit time; negative: decaying); 0 with fewer than two cycles.
  double growth_rate = 0.0;
};

LimitCycle analyse_limit_cycle(const std::vector<double>& t, const std::vector<double>& theta,
                               double tolerance = 0.005, int last_cycles = 3);

}  // namespace wr
