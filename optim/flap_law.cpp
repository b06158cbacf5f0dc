#include "optim/flap_law.hpp"

#include <cmath>
#include <nlopt.hpp>

namespace wr::optim {

FlapMotion evaluate(const FlapLaw& law, double t) {
  if (t < law.t0) return {0.0, 0.0, 0.0};
  const double s = t - law.t0, k = law.frequency;
  // envelope e(s) and its derivatives
  double e = 1.0, e1 = 0.0, e2 = 0.0;
  if (law.decay == FlapDecay::decaying) {
    e = 1.0 / (1.0 + s);
    e1 = -e * e;
    e2 = 2.0 * e * e * e;
  } else if (law.decay == FlapDecay::exponential) {
    e = std::exp(-s / law.tau);
    e1 = -e / law.tau;
    e2 = e / (law.tau * law.tau);
  }
  const double sn = std::sin(k * s), cs = std::cos(k * s);
  const double A = law.amplitude;
  return {A * e * sn, A * (e1 * sn + e * k * cs), A * (e2 * sn + 2.0 * e1 * k * cs - e * k * k * sn)};
}

std::string nlopt_version() {
  return "NLopt " + std::to_string(nlopt::version_major()) + "." + std::to_string(nlopt::version_minor()) +
         "." + std::to_string(nlopt::version_bugfix());
}

}  // namespace wr::optim
