#include "optim/objective.hpp"

#include <algorithm>
#include <cmath>

#include "core/types.hpp"

namespace wr::optim {

void ObjectiveSpec::validate(double t_end) const {
  if (!(start >= t0 && end > start && end <= t_end + 1e-9))
    throw InputError("tune.window", "the objective window [" + std::to_string(start) + ", " + std::to_string(end) +
                                        "] must lie inside the controlled run [t0 = " + std::to_string(t0) +
                                        ", t_end = " + std::to_string(t_end) + "]");
  for (double w : {w_amplitude, w_rms, w_settling, w_mean, w_effort, w_peak_flap})
    if (!(w >= 0.0 && std::isfinite(w))) throw InputError("tune.weights", "weights must be finite and >= 0");
  if (!(w_amplitude + w_rms + w_settling + w_mean + w_effort + w_peak_flap > 0.0))
    throw InputError("tune.weights", "every weight is zero: nothing to minimise");
  if (!(band_deg > 0.0)) throw InputError("tune.band_deg", "must be positive");
  if (!(max_angle_deg > 0.0)) throw InputError("tune.max_angle_deg", "must be positive");
  if (!(max_rate_deg > 0.0)) throw InputError("tune.max_rate_deg", "must be positive");
}

Parts ObjectiveSpec::measure(const Trace& tr) const {
  if (tr.t.empty() || tr.t.front() > start + 1e-9 || tr.t.back() < end - 1e-9)
    throw InputError("tune.window", "the history does not cover the objective window");
  double lo = 1e300, hi = -1e300, sum = 0.0, sum2 = 0.0, span = 0.0;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    if (tr.t[i] < start - 1e-12 || tr.t[i] > end + 1e-12) continue;
    lo = std::min(lo, tr.theta_deg[i]);
    hi = std::max(hi, tr.theta_deg[i]);
    if (i > 0 && tr.t[i - 1] >= start - 1e-12) {
      const double h = tr.t[i] - tr.t[i - 1];
      sum += 0.5 * h * (tr.theta_deg[i] + tr.theta_deg[i - 1]);
      sum2 += 0.5 * h * (tr.theta_deg[i] * tr.theta_deg[i] + tr.theta_deg[i - 1] * tr.theta_deg[i - 1]);
      span += h;
    }
  }
  Parts p;
  p.amplitude_deg = 0.5 * (hi - lo);
  const double mean = span > 0.0 ? sum / span : 0.5 * (hi + lo);
  p.mean_deg = std::abs(mean);
  p.rms_deg = span > 0.0 ? std::sqrt(sum2 / span) : 0.0;
  // Settling: the last time after t0 outside the band about the window mean.
  double last_out = t0;
  for (size_t i = 0; i < tr.t.size(); ++i)
    if (tr.t[i] >= t0 && tr.t[i] <= end + 1e-12 && std::abs(tr.theta_deg[i] - mean) > band_deg) last_out = tr.t[i];
  p.settling_time = last_out - t0;
  for (size_t i = 1; i < tr.t.size() && !tr.flap_rad.empty(); ++i) {
    if (tr.t[i - 1] < t0 - 1e-12 || tr.t[i] > end + 1e-12) continue;
    const double a = tr.flap_rad[i - 1], b = tr.flap_rad[i];
    p.effort += 0.5 * (tr.t[i] - tr.t[i - 1]) * (a * a + b * b);
    p.peak_flap_deg = std::max(p.peak_flap_deg, rad2deg(std::max(std::abs(a), std::abs(b))));
  }
  p.objective = w_amplitude * p.amplitude_deg + w_rms * p.rms_deg + w_settling * p.settling_time + w_mean * p.mean_deg +
                w_effort * p.effort + w_peak_flap * p.peak_flap_deg;
  return p;
}

std::vector<double> ObjectiveSpec::constraints(const FlapLaw& law) const {
  double amax = 0.0, rmax = 0.0;
  const int n = 4000;
  for (int i = 0; i <= n; ++i) {
    const double t = t0 + (end - t0) * i / n;
    const FlapMotion m = evaluate(law, t);
    amax = std::max(amax, std::abs(m.angle));
    rmax = std::max(rmax, std::abs(m.rate));
  }
  return {rad2deg(amax) - max_angle_deg, rad2deg(rmax) - max_rate_deg};
}

std::vector<double> ObjectiveSpec::constraints(const FlapControl& c) const {
  if (!c.feedback) return constraints(c.law);
  // An actuator limit equal to the objective's is within it (degrees to radians and back round).
  auto over = [](double limit_rad, double allowed_deg) {
    const double d = rad2deg(limit_rad) - allowed_deg;
    return std::abs(d) <= 1e-9 * std::abs(allowed_deg) ? 0.0 : d;
  };
  return {over(c.gains.max_angle, max_angle_deg), over(c.gains.max_rate, max_rate_deg)};
}

}  // namespace wr::optim
