#include "core/dynamics/flap_law.hpp"

#include <cmath>

namespace wr {

FlapMotion evaluate(const FlapLaw& law, double t) {
  if (t < law.t0) return {0.0, 0.0, 0.0};
  const double s = t - law.t0, k = law.frequency;
  // envelope e(s) and its derivatives
  double e = 1.0, e1 = 0.0, e2 = 0.0;
  if (law.decay == FlapDecay::decaying) {
    const double r = law.rate;
    e = 1.0 / (1.0 + r * s);
    e1 = -r * e * e;
    e2 = 2.0 * r * r * e * e * e;
  } else if (law.decay == FlapDecay::exponential) {
    e = std::exp(-s / law.tau);
    e1 = -e / law.tau;
    e2 = e / (law.tau * law.tau);
  }
  const double sn = std::sin(k * s), cs = std::cos(k * s);
  const double A = law.amplitude;
  return {A * e * sn, A * (e1 * sn + e * k * cs), A * (e2 * sn + 2.0 * e1 * k * cs - e * k * k * sn)};
}

WingFlapProperties WingFlapProperties::uniform_plate(double I, double s, double h) {
  // Per unit plate density sigma: I_total = s^3 / 6, one flap I = s^3 (1 - h^3) / 12,
  // m2 = (1 - h) s / 2; Eq. 15's inertia = s^3 [1/6 - (1 - h)^2 (1 + h) / 4].
  const double unit = s * s * s * (1.0 / 6.0 - 0.25 * (1 - h) * (1 - h) * (1 + h));
  const double sigma = I / unit;
  WingFlapProperties p;
  p.ixx2 = sigma * s * s * s * (1.0 - h * h * h) / 12.0;
  p.ixx1 = sigma * s * s * s / 6.0 - 2.0 * p.ixx2;
  p.m2 = sigma * (1.0 - h) * s / 2.0;
  p.l1 = h * s;
  p.l2 = (1.0 - h) * s;
  return p;
}

void WingFlapProperties::validate() const {
  if (!(ixx1 > 0.0)) throw InputError("flaps.ixx1", "must be positive");
  if (!(ixx2 >= 0.0)) throw InputError("flaps.ixx2", "must be >= 0");
  if (!(m2 >= 0.0 && l1 >= 0.0 && l2 >= 0.0)) throw InputError("flaps.m2", "m2, l1, l2 must be >= 0");
  if (!(composite_inertia() > 0.0))
    throw InputError("flaps.ixx1", "the wing-flap inertia of Eq. 15 must be positive");
}

double wing_flap_acceleration(const WingFlapProperties& p, FlapModel model, double lambda, double k, double th1,
                              double om1, double cr, const FlapMotion& f) {
  const double mll = p.m2 * p.l1 * p.l2;
  const double base = 2.0 * p.ixx2 - 0.5 * p.m2 * p.l2 * p.l2;
  if (model == FlapModel::linear) {
    const double A = base - mll;
    return (cr - A * f.acceleration - lambda * om1 - k * th1) / (p.ixx1 + A);
  }
  const double c = std::cos(f.angle), s = std::sin(f.angle);
  const double A = base - mll * c;
  const double rhs = cr - A * f.acceleration + mll * f.rate * f.rate * s + mll * om1 * om1 * s +
                     2.0 * mll * om1 * f.rate * s - lambda * om1 - k * th1;
  return rhs / (p.ixx1 + A);
}

}  // namespace wr
