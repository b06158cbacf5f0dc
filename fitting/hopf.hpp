// The onset of rock in the reduced model: the Hopf point of the equilibrium
// theta = 0 of I th'' + lambda th' + k th = C_r,fit(th, th') as a parameter p
// varies (lambda, an aerodynamic coefficient, or alpha through a family of
// fitted models), computed directly from the linearisation, not by time marching.
//
// At theta = 0 the Jacobian has trace (a2 - lambda) / I and determinant
// (k - a1) / I; the Hopf point is the root of the trace in [lo, hi] (bracketed,
// bisection and secant) where the determinant is positive (a focus, frequency
// sqrt(det)).  Its criticality comes from averaging: with the linear part at the
// Hopf point, x = A cos(phi), the amplitude obeys dA/dt = c3 A^3 + c5 A^5 for the
// model's odd polynomial, c3 < 0 supercritical (a small stable cycle is born),
// c3 > 0 subcritical (an unstable cycle collapses onto the focus, and the wing
// jumps to a large cycle).  The small-cycle amplitude near the point is then
// A ~ sqrt(-sigma / c3) with sigma the equilibrium's growth rate.
#pragma once

#include <functional>

#include "fitting/reduced_ode.hpp"

namespace wr::fitting {

struct HopfPoint {
  bool found = false;
  double parameter = 0.0;  // p at the crossing
  double frequency = 0.0;  // rad per unit time, sqrt(det) there
  double c3 = 0.0, c5 = 0.0;  // averaged amplitude equation at the point
  bool supercritical = false;
  double growth_slope = 0.0;  // d sigma / dp at the point (sigma = trace / 2)
};

/// The equilibrium theta = 0's eigenvalues' real part, sigma = (a2 - lambda) / (2 I),
/// and the determinant (k - a1) / I.
double equilibrium_growth(const ReducedModel& m);
double equilibrium_determinant(const ReducedModel& m);

/// dA/dt of the averaged amplitude equation at amplitude A (rad) about the
/// linear oscillator of frequency w: (1 / (2 pi w)) int_0^{2 pi} -F sin(phi) dphi,
/// F the acceleration beyond the linear restoring term.
double averaged_growth(const ReducedModel& m, double amplitude, double w);

/// The Hopf point of the family m(p) on [lo, hi]; found = false when sigma does
/// not change sign there or the equilibrium is a saddle at the crossing.
HopfPoint find_hopf(const std::function<ReducedModel(double)>& family, double lo, double hi);

}  // namespace wr::fitting
