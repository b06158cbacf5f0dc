#include "core/dynamics/limit_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace wr {

namespace {
struct Extremum {
  double t, value;
};

// Parabola through three samples (Newton form): vertex time and value.
Extremum refine(const std::vector<double>& t, const std::vector<double>& y, size_t i) {
  const double t0 = t[i - 1], t1 = t[i], t2 = t[i + 1];
  const double y0 = y[i - 1], y1 = y[i], y2 = y[i + 1];
  const double d1 = (y1 - y0) / (t1 - t0), d2 = (y2 - y1) / (t2 - t1);
  const double a = (d2 - d1) / (t2 - t0);
  if (a == 0.0) return {t1, y1};
  const double tv = std::clamp(0.5 * (t0 + t1) - 0.5 * d1 / a, t0, t2);
  return {tv, y0 + d1 * (tv - t0) + a * (tv - t0) * (tv - t1)};
}
}  // namespace

LimitCycle analyse_limit_cycle(const std::vector<double>& t, const std::vector<double>& th, double tol,
                               int last_cycles) {
  LimitCycle out;
  const size_t n = std::min(t.size(), th.size());
  if (n < 5) return out;
  std::vector<Extremum> maxima, minima;
  for (size_t i = 1; i + 1 < n; ++i) {
    if (th[i] > th[i - 1] && th[i] >= th[i + 1]) maxima.push_back(refine(t, th, i));
    if (th[i] < th[i - 1] && th[i] <= th[i + 1]) minima.push_back(refine(t, th, i));
  }
  // Full cycles between consecutive maxima, each with the minimum inside it.
  struct Cycle {
    double t0, t1, max, min, mean;
  };
  std::vector<Cycle> cycles;
  size_t jm = 0;
  size_t i0 = 0;
  for (size_t c = 0; c + 1 < maxima.size(); ++c) {
    const double a = maxima[c].t, b = maxima[c + 1].t;
    while (jm < minima.size() && minima[jm].t < a) ++jm;
    if (jm >= minima.size() || minima[jm].t > b) continue;
    // Mean over the cycle by the trapezoidal rule on the samples.
    while (i0 + 1 < n && t[i0 + 1] <= a) ++i0;
    double area = 0.0, span = 0.0;
    for (size_t i = i0; i + 1 < n && t[i] < b; ++i) {
      const double ta = std::max(t[i], a), tb = std::min(t[i + 1], b);
      if (tb <= ta) continue;
      const double w = (t[i + 1] - t[i]);
      const double ya = th[i] + (th[i + 1] - th[i]) * (ta - t[i]) / w;
      const double yb = th[i] + (th[i + 1] - th[i]) * (tb - t[i]) / w;
      area += 0.5 * (ya + yb) * (tb - ta);
      span += tb - ta;
    }
    cycles.push_back({a, b, 0.5 * (maxima[c].value + maxima[c + 1].value), minima[jm].value,
                      span > 0 ? area / span : 0.0});
  }
  // Cycles at round-off level (a motion that has died out) are not cycles.
  double biggest = 0.0;
  for (const Cycle& c : cycles) biggest = std::max(biggest, c.max - c.min);
  std::erase_if(cycles, [&](const Cycle& c) { return c.max - c.min <= 1e-6 * biggest; });
  out.cycles = static_cast<int>(cycles.size());
  for (const Cycle& c : cycles) {
    out.cycle_amplitudes.push_back(0.5 * (c.max - c.min));
    out.cycle_starts.push_back(c.t0);
  }
  if (cycles.size() < 2) return out;
  {
    const size_t last = cycles.size() - 1;
    const double a0 = out.cycle_amplitudes[last - 1], a1 = out.cycle_amplitudes[last];
    const double dt = out.cycle_starts[last] - out.cycle_starts[last - 1];
    if (a0 > 0.0 && a1 > 0.0 && dt > 0.0) out.growth_rate = std::log(a1 / a0) / dt;
  }
  // First cycle after which every cycle-to-cycle change stays within tolerance.
  int settled = -1;
  for (int c = static_cast<int>(cycles.size()) - 1; c >= 1; --c) {
    const double a0 = out.cycle_amplitudes[c - 1], a1 = out.cycle_amplitudes[c];
    if (std::abs(a1 - a0) <= tol * std::max(std::abs(a0), std::abs(a1)) && a1 > 0.0) settled = c - 1;
    else break;
  }
  const int m = std::min<int>(last_cycles, static_cast<int>(cycles.size()));
  double mx = 0, mn = 0, mean = 0, per = 0;
  for (int c = static_cast<int>(cycles.size()) - m; c < static_cast<int>(cycles.size()); ++c) {
    mx += cycles[c].max;
    mn += cycles[c].min;
    mean += cycles[c].mean;
    per += cycles[c].t1 - cycles[c].t0;
  }
  out.theta_max = mx / m;
  out.theta_min = mn / m;
  out.theta_mean = mean / m;
  out.amplitude = 0.5 * (out.theta_max - out.theta_min);
  out.period = per / m;
  out.frequency = 2.0 * std::numbers::pi / out.period;
  // A limit cycle needs at least two settled cycle-to-cycle comparisons.
  if (settled >= 0 && static_cast<int>(cycles.size()) - settled >= 3) {
    out.limit_cycle = true;
    out.t_limit_cycle = cycles[settled].t0;
  }
  return out;
}

}  // namespace wr
