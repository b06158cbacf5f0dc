#include "fitting/roll_moment_model.hpp"

#include <ceres/version.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_config.h>

namespace wr::fitting {

std::array<double, 12> regressors(double th, double d) {
  const double t2 = th * th, d2 = d * d;
  return {th,          d,          t2 * th,     t2 * d,      th * d2,      d2 * d,
          t2 * t2 * th, t2 * t2 * d, t2 * d2 * d, t2 * th * d2, th * d2 * d2, d2 * d2 * d};
}

double evaluate(const Coefficients& a, double th, double d) {
  const auto r = regressors(th, d);
  double s = 0.0;
  for (int n = 0; n < 12; ++n) s += a[n] * r[n];
  return s;
}

MomentSplit split(const Coefficients& a, double th, double d) {
  const double t2 = th * th, d2 = d * d;
  // a[n] is a_{n+1}.
  const double mr = (a[0] + a[4] * d2 + a[10] * d2 * d2) * th + (a[2] + a[9] * d2) * t2 * th + a[6] * t2 * t2 * th;
  const double md = (a[1] + a[3] * t2 + a[7] * t2 * t2) * d + (a[5] + a[8] * t2) * d2 * d + a[11] * d2 * d2 * d;
  return {mr, md};
}

std::string dependency_versions() {
  SUNContext ctx = nullptr;
  const bool sundials_ok = SUNContext_Create(nullptr, &ctx) == 0;
  if (sundials_ok) SUNContext_Free(&ctx);
  return std::string("Ceres ") + CERES_VERSION_STRING + ", SUNDIALS " + SUNDIALS_VERSION +
         (sundials_ok ? "" : " (context failed)");
}

}  // namespace wr::fitting
