// The reduced roll ODE: CVODE against the project's RK4, averaging theory, and
// the phase-plane structure of known oscillators.
#include <gtest/gtest.h>

#include <cmath>

#include "core/dynamics/roll_dynamics.hpp"
#include "core/types.hpp"
#include "fitting/reduced_ode.hpp"

namespace wr::fitting {
namespace {

ReducedModel van_der_pol(double eps) {
  // th'' + th = eps (1 - th^2) th':  I = 1, K = 1, C_r = eps th' - eps th^2 th'.
  ReducedModel m;
  m.stiffness = 1.0;
  m.a[1] = eps;
  m.a[3] = -eps;
  return m;
}

TEST(ReducedOde, CvodeAgreesWithTheProjectsRungeKutta) {
  ReducedModel m = van_der_pol(0.5);
  m.a[4] = 0.2;  // a th th'^2 term too
  const Trajectory tr = integrate(m, 0.8, 0.0, 10.0, 0.01);
  const RollDynamics d{m.inertia, m.damping, m.stiffness};
  RollMotion s{0.8, 0.0, 0.0};
  const double dt = 0.001;
  double worst = 0.0;
  for (int n = 1; n <= 10000; ++n) {
    s = rk4_step(d, s, (n - 1) * dt, dt, [&](double, double th, double om) { return evaluate(m.a, th, om); });
    if (n % 10 == 0) worst = std::max(worst, std::abs(s.theta - tr.theta[n / 10]));
  }
  std::printf("max |theta_CVODE - theta_RK4| over t = 0..10: %.3e\n", worst);
  EXPECT_LT(worst, 1e-7);
}

TEST(ReducedOde, VanDerPolLimitCycleHasAmplitudeTwo) {
  const auto lcs = find_limit_cycles(van_der_pol(0.05), 0.2, 4.0);
  ASSERT_EQ(lcs.size(), 1u);
  std::printf("Van der Pol eps 0.05: amplitude %.5f, period %.5f, multiplier %.4f\n", lcs[0].amplitude,
              lcs[0].period, lcs[0].multiplier);
  EXPECT_NEAR(lcs[0].amplitude, 2.0, 0.02);
  EXPECT_NEAR(lcs[0].period, 2 * kPi, 0.02 * 2 * kPi);
  EXPECT_TRUE(lcs[0].stable);
  const auto eq = find_equilibria(van_der_pol(0.05), 2.0);
  ASSERT_EQ(eq.size(), 1u);
  EXPECT_NEAR(eq[0].theta, 0.0, 1e-12);
  EXPECT_EQ(eq[0].type, "unstable focus");
}

// th'' = -th - 0.1 th' + th^3: a stable focus at 0 and saddles at +-1; a start
// inside the separatrix settles, one outside diverges.
TEST(ReducedOde, DuffingWithTwoSaddlesDivergesOutsideTheSeparatrix) {
  ReducedModel m;
  m.stiffness = 1.0;
  m.damping = 0.1;
  m.a[2] = 1.0;
  const auto eq = find_equilibria(m, 2.0);
  ASSERT_EQ(eq.size(), 3u);
  EXPECT_NEAR(eq[0].theta, -1.0, 1e-9);
  EXPECT_EQ(eq[0].type, "saddle");
  EXPECT_EQ(eq[1].type, "stable focus");
  EXPECT_EQ(eq[2].type, "saddle");
  EXPECT_FALSE(integrate(m, 0.6, 0.0, 60.0, 0.1).diverged);
  EXPECT_TRUE(integrate(m, 1.05, 0.0, 60.0, 0.1).diverged);
}

// Nayfeh-Elzebda-Mook model of the 80-degree delta at alpha 25 (Tarn & Hsu 1993):
// phi'' = -w2 phi + mu1 phi' + b1 phi^3 + mu2 phi^2 phi' + b2 phi phi'^2.
TEST(ReducedOde, NayfehElzebdaMookLimitCycleAgainstAveraging) {
  const double a[5] = {-0.05686, 0.03254, 0.07334, -0.35970, 1.46810}, C1 = 0.354, C2 = 0.001;
  ReducedModel m;
  m.damping = C2;
  for (int k = 0; k < 5; ++k) m.a[k] = C1 * a[k];
  const double mu1 = C1 * a[1] - C2, mu2 = C1 * a[3];
  const double averaging = 2.0 * std::sqrt(-mu1 / mu2);
  const auto lcs = find_limit_cycles(m, 0.02, 1.5);
  ASSERT_FALSE(lcs.empty());
  std::printf("NEM alpha 25: limit cycle %.4f rad (%.2f deg), averaging %.4f rad, period %.3f, multiplier %.4f\n",
              lcs[0].amplitude, rad2deg(lcs[0].amplitude), averaging, lcs[0].period, lcs[0].multiplier);
  EXPECT_TRUE(lcs[0].stable);
  // First-order averaging neglects the b1 and b2 terms' effect on the amplitude
  // (they shift the frequency at O(A^2)) and mu1, mu2 are not small against w:
  // agreement to 15 % is what the theory promises here.
  EXPECT_NEAR(lcs[0].amplitude / averaging, 1.0, 0.15);
}

}  // namespace
}  // namespace wr::fitting
