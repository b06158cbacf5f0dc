#include "fitting/hopf.hpp"

#include <cmath>

#include "core/types.hpp"

namespace wr::fitting {

double equilibrium_growth(const ReducedModel& m) { return 0.5 * (m.a[1] - m.damping) / m.inertia; }

double equilibrium_determinant(const ReducedModel& m) { return (m.stiffness - m.a[0]) / m.inertia; }

double averaged_growth(const ReducedModel& m, double A, double w) {
  // The acceleration beyond -w^2 theta (which the linear oscillator carries).
  constexpr int n = 128;  // exact for the degree-5 trigonometric integrand
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * (i + 0.5) / n;
    const double th = A * std::cos(phi), om = -A * w * std::sin(phi);
    const double F = m.acceleration(th, om) + w * w * th;
    sum += -F * std::sin(phi);
  }
  return sum * (2.0 * kPi / n) / (2.0 * kPi * w);
}

HopfPoint find_hopf(const std::function<ReducedModel(double)>& family, double lo, double hi) {
  HopfPoint h;
  double a = lo, b = hi;
  double fa = equilibrium_growth(family(a)), fb = equilibrium_growth(family(b));
  if (!(fa * fb <= 0.0)) return h;
  for (int it = 0; it < 200 && b - a > 1e-14 * (1.0 + std::abs(a)); ++it) {
    // Secant inside the bracket, bisection when it strays.
    double c = fb != fa ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
    if (!(c > a && c < b) || it % 3 == 2) c = 0.5 * (a + b);
    const double fc = equilibrium_growth(family(c));
    if (fc == 0.0) {
      a = b = c;
      break;
    }
    if ((fc < 0.0) == (fa < 0.0)) {
      a = c;
      fa = fc;
    } else {
      b = c;
      fb = fc;
    }
  }
  h.parameter = 0.5 * (a + b);
  const ReducedModel m = family(h.parameter);
  const double det = equilibrium_determinant(m);
  if (!(det > 0.0)) return h;  // a saddle: no oscillation is born
  h.found = true;
  h.frequency = std::sqrt(det);
  // The linear part's damping is zero here, so the averaged growth is the
  // nonlinearity's: fit c3 A^3 + c5 A^5 from two small amplitudes.
  ReducedModel lin0 = m;
  lin0.a[1] = m.damping;  // remove the residual linear damping exactly
  const double A1 = 0.05, A2 = 0.1;
  const double g1 = averaged_growth(lin0, A1, h.frequency), g2 = averaged_growth(lin0, A2, h.frequency);
  // g = c3 A^3 + c5 A^5  ->  g / A^3 = c3 + c5 A^2
  const double y1 = g1 / (A1 * A1 * A1), y2 = g2 / (A2 * A2 * A2);
  h.c5 = (y2 - y1) / (A2 * A2 - A1 * A1);
  h.c3 = y1 - h.c5 * A1 * A1;
  h.supercritical = h.c3 < 0.0;
  const double dp = 1e-6 * (1.0 + std::abs(h.parameter));
  h.growth_slope = (equilibrium_growth(family(h.parameter + dp)) - equilibrium_growth(family(h.parameter - dp))) /
                   (2.0 * dp);
  return h;
}

}  // namespace wr::fitting
