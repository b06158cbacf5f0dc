// Roll dynamics alone: RK4 against the exact damped oscillator.
#include <gtest/gtest.h>

#include <cmath>

#include "core/dynamics/roll_dynamics.hpp"

namespace wr {
namespace {

// Underdamped I th'' + l th' + k th = C (constant), th(0) = th0, th'(0) = 0.
double exact(const RollDynamics& d, double C, double th0, double t) {
  const double s = C / d.stiffness;  // static deflection
  const double z = d.damping / (2 * d.inertia), w0 = std::sqrt(d.stiffness / d.inertia);
  const double wd = std::sqrt(w0 * w0 - z * z);
  const double A = th0 - s;
  return s + A * std::exp(-z * t) * (std::cos(wd * t) + z / wd * std::sin(wd * t));
}

double error_at(const RollDynamics& d, double dt, double T) {
  RollMotion m{0.3, 0.0, 0.0};
  const double C = 0.05;
  const int n = static_cast<int>(std::lround(T / dt));
  for (int s = 0; s < n; ++s) m = rk4_step(d, m, s * dt, dt, [&](double) { return C; });
  return std::abs(m.theta - exact(d, C, 0.3, T));
}

TEST(RollDynamics, RungeKuttaIsFourthOrderOnTheDampedOscillator) {
  const RollDynamics d{0.02, 0.2, 0.74};  // the paper's conical case
  const double e1 = error_at(d, 0.01, 2.0), e2 = error_at(d, 0.005, 2.0), e3 = error_at(d, 0.0025, 2.0);
  const double p1 = std::log2(e1 / e2), p2 = std::log2(e2 / e3);
  std::printf("errors %.3e %.3e %.3e, orders %.2f %.2f\n", e1, e2, e3, p1, p2);
  EXPECT_NEAR(p1, 4.0, 0.3);
  EXPECT_NEAR(p2, 4.0, 0.3);
}

TEST(RollDynamics, UndampedEnergyDriftIsSmallAndFallsWithTheStep) {
  const RollDynamics d{0.02, 0.0, 0.74};
  auto drift = [&](double dt) {
    RollMotion m{0.5, 0.0, 0.0};
    auto energy = [&](const RollMotion& x) { return 0.5 * d.inertia * x.rate * x.rate + 0.5 * d.stiffness * x.theta * x.theta; };
    const double e0 = energy(m);
    for (int s = 0; s < static_cast<int>(40.0 / dt); ++s) m = rk4_step(d, m, s * dt, dt, [](double) { return 0.0; });
    return std::abs(energy(m) / e0 - 1.0);
  };
  const double a = drift(0.0025), b = drift(0.00125);
  std::printf("relative energy drift over t = 40: %.3e (dt 0.0025), %.3e (dt 0.00125)\n", a, b);
  EXPECT_LT(a, 1e-5);
  // RK4 on the harmonic oscillator: |g|^2 = 1 - (w h)^6 / 72 per step, so the drift over
  // a fixed time falls as h^5.
  EXPECT_NEAR(std::log2(a / b), 5.0, 0.3);
}

}  // namespace
}  // namespace wr
