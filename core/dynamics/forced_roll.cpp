#include "core/dynamics/forced_roll.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "core/types.hpp"

namespace wr {

namespace {

struct Harmonic {
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;
};

// Least-squares c0 + c1 sin(w t) + c2 cos(w t) over the samples of [a, b) (to half
// a sample step h: a whole number of periods sampled once each).
Harmonic fit(const std::vector<double>& t, const std::vector<double>& cr, double w, double a, double b, double h) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] < a - 0.5 * h || t[i] >= b - 0.5 * h) continue;
    const Eigen::Vector3d phi(1.0, std::sin(w * t[i]), std::cos(w * t[i]));
    A += phi * phi.transpose();
    r += phi * cr[i];
  }
  const Eigen::Vector3d c = A.ldlt().solve(r);
  return {c[0], c[1], c[2]};
}

}  // namespace

ForcedRollDerivatives analyse_forced_roll(const std::vector<double>& t, const std::vector<double>& cr,
                                          const std::vector<double>& theta, double amplitude, double w,
                                          const ForcedRollAnalysisOptions& o) {
  ForcedRollDerivatives d;
  if (t.size() < 8 || cr.size() != t.size() || theta.size() != t.size()) return d;
  if (!(amplitude != 0.0 && w > 0.0)) throw InputError("motion.amplitude_deg", "a forced roll needs A != 0 and w > 0");
  const double period = 2.0 * kPi / w;
  // Cycles are counted from the first sample; a sample every dt, so whole cycles
  // end where the sample nearest to k T lies.
  const double t0 = t.front();
  const double h = t[1] - t[0];  // the sample step
  // A cycle is whole when the samples reach to within one step of its end.
  const int available = static_cast<int>(std::floor((t.back() - t0 + h) / period)) - o.skip_cycles;
  if (available < 1) return d;
  const int n = o.use_cycles > 0 ? std::min(o.use_cycles, available) : available;
  const int first = o.skip_cycles + available - n;  // the last n whole cycles
  d.ok = true;
  d.cycles_used = n;
  d.t_start = t0 + first * period;
  d.t_end = d.t_start + n * period;
  const Harmonic all = fit(t, cr, w, d.t_start, d.t_end, h);
  d.Cr_mean = all.c0;
  d.Cr_theta = all.c1 / amplitude;
  d.Cr_thetadot = all.c2 / (amplitude * w);
  Harmonic last, prev;
  for (int k = 0; k < n; ++k) {
    const double a = d.t_start + k * period;
    const Harmonic c = fit(t, cr, w, a, a + period, h);
    d.cycle_thetadot.push_back(c.c2 / (amplitude * w));
    prev = last;
    last = c;
  }
  d.cycle_change = n >= 2 ? std::max(std::abs(last.c1 - prev.c1), std::abs(last.c2 - prev.c2)) /
                                std::max(std::hypot(last.c1, last.c2), 1e-300)
                          : std::numeric_limits<double>::quiet_NaN();
  // The work of C_r over the last cycle, the integral of C_r dtheta = A w int C_r cos(w t) dt:
  // only the first cos harmonic does work against a sinusoidal motion, so it is
  // pi A c2 of that cycle, whatever the moment's higher harmonics.
  d.energy_per_cycle = kPi * amplitude * last.c2;
  return d;
}

}  // namespace wr
