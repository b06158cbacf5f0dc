#include "core/dynamics/flap_feedback.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/types.hpp"

namespace wr {

void FeedbackGains::validate() const {
  for (const auto& [key, v] : {std::pair<const char*, double>{"flaps.kp", kp}, {"flaps.kd", kd}, {"flaps.ki", ki}})
    if (!std::isfinite(v)) throw InputError(key, "must be a finite number");
  if (!(delay >= 0.0 && delay <= 100.0))
    throw InputError("flaps.delay", "the sensor delay must lie in [0, 100], got " + std::to_string(delay));
  if (!(lag >= 0.0 && lag <= 100.0))
    throw InputError("flaps.lag", "the actuator time constant must lie in [0, 100], got " + std::to_string(lag));
  if (!(max_angle > 0.0))
    throw InputError("flaps.max_angle_deg", "the flap angle limit must be positive, got " + std::to_string(max_angle * 180.0 / kPi) + " deg");
  if (!(max_rate > 0.0))
    throw InputError("flaps.max_rate_deg", "the flap rate limit must be positive, got " + std::to_string(max_rate * 180.0 / kPi) + " deg per unit time");
}

std::complex<double> FeedbackGains::response(double w) const {
  if (!(w > 0.0))
    throw std::invalid_argument("FeedbackGains::response: the frequency must be positive");
  const std::complex<double> iw(0.0, w);
  return -(kp + iw * kd + ki / iw) * std::exp(-iw * delay) / (1.0 + iw * lag);
}

namespace {

// The harmonics 1 .. F.size() - 1 of the M samples y(2 pi m / M): F_n = b_n + i a_n for
// y = sum b_n sin(n w t) + a_n cos(n w t), sin and cos from one table of the M angles.
void harmonics_of(const std::vector<double>& y, std::vector<std::complex<double>>& F) {
  const int M = static_cast<int>(y.size());
  std::vector<double> sn(static_cast<size_t>(M)), cs(static_cast<size_t>(M));
  for (int k = 0; k < M; ++k) {
    sn[static_cast<size_t>(k)] = std::sin(2.0 * kPi * k / M);
    cs[static_cast<size_t>(k)] = std::cos(2.0 * kPi * k / M);
  }
  const size_t H = F.size() - 1;
  std::vector<double> a(F.size(), 0.0), b(F.size(), 0.0);
  for (int m = 0; m < M; ++m) {
    const double u = y[static_cast<size_t>(m)];
    for (size_t n = 1; n <= H; ++n) {
      const size_t k = static_cast<size_t>((static_cast<long>(n) * m) % M);
      a[n] += u * cs[k];
      b[n] += u * sn[k];
    }
  }
  for (size_t n = 1; n <= H; ++n) F[n] = std::complex<double>(b[n], a[n]) * (2.0 / M);
}

}  // namespace

std::vector<std::complex<double>> FeedbackGains::periodic_response(double A, double w,
                                                                   int harmonics) const {
  if (!(w > 0.0) || harmonics < 1)
    throw std::invalid_argument("FeedbackGains::periodic_response: w > 0 and harmonics >= 1");
  std::vector<std::complex<double>> F(static_cast<size_t>(harmonics) + 1, 0.0);
  const std::complex<double> iw(0.0, w);
  const std::complex<double> Gc = -(kp + iw * kd + ki / iw) * std::exp(-iw * delay);
  const std::complex<double> c1 = Gc * A;
  const int M = 32 * (harmonics + 1);
  const bool clips = std::abs(Gc) * std::abs(A) > max_angle;
  // The clipped command at phase t = w t_m.
  auto command = [&](double t) {
    return std::clamp(c1.real() * std::sin(t) + c1.imag() * std::cos(t), -max_angle, max_angle);
  };
  if (!clips) {
    F[1] = response(w) * A;
  } else {
    // The clipped command's harmonics, each through the lag.
    std::vector<double> u(static_cast<size_t>(M));
    for (int m = 0; m < M; ++m) u[static_cast<size_t>(m)] = command(2.0 * kPi * m / M);
    harmonics_of(u, F);
    for (int n = 1; n <= harmonics; ++n)
      F[static_cast<size_t>(n)] /= 1.0 + static_cast<double>(n) * iw * lag;
  }
  if (!(std::isfinite(max_rate) && periodic_flap_extremes(F, w).rate > max_rate)) return F;
  // The rate limit binds: the flap depends on its own past.  Its periodic state, marched
  // over whole periods of M steps h = T / M from the unlimited flap's angle at t = 0, as
  // FlapFeedback steps it (the command held over a step, here its value at the step's
  // middle; the lag exact over the step; the rate, then the angle clipped) until a period
  // repeats the last to 1e-13 of the angle limit or the largest command.
  const double h = 2.0 * kPi / w / M;
  const double decay = lag > 0.0 ? std::exp(-h / lag) : 0.0;
  const double scale = std::min(max_angle, std::abs(c1));
  std::vector<double> y(static_cast<size_t>(M)), u(static_cast<size_t>(M));
  for (int m = 0; m < M; ++m) u[static_cast<size_t>(m)] = command(2.0 * kPi * (m + 0.5) / M);
  double x = periodic_flap(F, w, 0.0).angle;
  const int max_periods = 20000;
  for (int period = 0; period < max_periods; ++period) {
    double change = 0.0;
    for (int m = 0; m < M; ++m) {
      const size_t mm = static_cast<size_t>(m);
      if (period > 0) change = std::max(change, std::abs(x - y[mm]));
      y[mm] = x;
      double next = u[mm] + (x - u[mm]) * decay;
      next = std::clamp(next, x - max_rate * h, x + max_rate * h);
      x = std::clamp(next, -max_angle, max_angle);
    }
    if (period > 0 && change <= 1e-13 * scale) break;
    if (period + 1 == max_periods)
      throw std::runtime_error(
          "FeedbackGains::periodic_response: the rate-limited flap did not "
          "settle to a period");
  }
  harmonics_of(y, F);
  return F;
}

FlapMotion periodic_flap(const std::vector<std::complex<double>>& F, double w, double t) {
  FlapMotion f{0.0, 0.0, 0.0};
  const std::complex<double> z1 = std::exp(std::complex<double>(0.0, w * t));
  std::complex<double> z = 1.0;
  for (size_t n = 1; n < F.size(); ++n) {
    z *= z1;
    const double nw = static_cast<double>(n) * w;
    const std::complex<double> v = F[n] * z;
    f.angle += v.imag();
    f.rate += nw * v.real();
    f.acceleration -= nw * nw * v.imag();
  }
  return f;
}

FlapMotion periodic_flap_extremes(const std::vector<std::complex<double>>& F, double w) {
  FlapMotion peak{0.0, 0.0, 0.0};
  if (F.size() < 2) return peak;
  if (std::all_of(F.begin() + 2, F.end(), [](const auto& f) { return f == 0.0; }))
    return {std::abs(F[1]), w * std::abs(F[1]), w * w * std::abs(F[1])};
  const int samples = 16 * static_cast<int>(F.size());
  for (int m = 0; m < samples; ++m) {
    const FlapMotion f = periodic_flap(F, w, 2.0 * kPi / w * m / samples);
    peak = {std::max(peak.angle, std::abs(f.angle)), std::max(peak.rate, std::abs(f.rate)),
            std::max(peak.acceleration, std::abs(f.acceleration))};
  }
  return peak;
}

FlapFeedback::FlapFeedback(const FeedbackGains& gains, double dt) : gains_(gains), dt_(dt) {
  gains_.validate();
  if (!(dt > 0.0)) throw InputError("time.dt", "the feedback law needs a positive step");
}

double FlapFeedback::measured(double t, double& rate) const {
  const auto& s = state_.samples;
  const double tm = t - gains_.delay;
  if (s.empty() || tm <= s.front().t) {  // before the first sample: the first
    rate = s.empty() ? 0.0 : s.front().rate;
    return s.empty() ? 0.0 : s.front().theta;
  }
  for (size_t i = s.size() - 1; i > 0; --i)
    if (s[i - 1].t <= tm) {
      const double w = s[i].t > s[i - 1].t ? (tm - s[i - 1].t) / (s[i].t - s[i - 1].t) : 1.0;
      rate = s[i - 1].rate + w * (s[i].rate - s[i - 1].rate);
      return s[i - 1].theta + w * (s[i].theta - s[i - 1].theta);
    }
  rate = s.front().rate;
  return s.front().theta;
}

FlapMotion FlapFeedback::advance(double t, double theta, double rate) {
  auto& st = state_;
  const FlapMotion old = st.flap;
  if (t + 0.5 * dt_ < gains_.t0) {  // not yet: the flap stays where it is (at rest)
    st.flap = FlapMotion{old.angle, 0.0, 0.0};
    st.t = t + dt_;
    return st.flap;
  }
  // The delay line: this sample, and the oldest still needed.
  st.samples.push_back({t, theta, rate});
  while (st.samples.size() > 2 && st.samples[1].t <= t - gains_.delay) st.samples.erase(st.samples.begin());
  double rate_m = 0.0;
  const double theta_m = measured(t, rate_m);
  st.integral += theta_m * dt_;
  double u = -(gains_.kp * theta_m + gains_.kd * rate_m + gains_.ki * st.integral);
  u = std::clamp(u, -gains_.max_angle, gains_.max_angle);
  double next = gains_.lag > 0.0 ? u + (old.angle - u) * std::exp(-dt_ / gains_.lag) : u;
  next = std::clamp(next, old.angle - gains_.max_rate * dt_, old.angle + gains_.max_rate * dt_);
  next = std::clamp(next, -gains_.max_angle, gains_.max_angle);
  const double r = (next - old.angle) / dt_;
  st.flap = FlapMotion{next, r, (r - old.rate) / dt_};
  st.t = t + dt_;
  return st.flap;
}

FlapMotion FlapFeedback::within(double tau) const {
  const FlapMotion& f = state_.flap;
  return FlapMotion{f.angle - f.rate * (state_.t - tau), f.rate, f.acceleration};
}

}  // namespace wr
