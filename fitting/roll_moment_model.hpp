// The 12-term rolling-moment model (Eq. 17) and its split into restoring and
// damping moments (docs/theory.md section 6; the consistent form, not the misprinted Eq. 18).
//
//   C_r = a1 th + a2 th' + a3 th^3 + a4 th^2 th' + a5 th th'^2 + a6 th'^3
//       + a7 th^5 + a8 th^4 th' + a9 th^2 th'^3 + a10 th^3 th'^2 + a11 th th'^4 + a12 th'^5
//
// th in radians, th' in radians per unit time.
#pragma once

#include <array>
#include <string>

namespace wr::fitting {

using Coefficients = std::array<double, 12>;

/// The twelve regressors at (th, th').
std::array<double, 12> regressors(double th, double thd);

double evaluate(const Coefficients& a, double th, double thd);

struct MomentSplit {
  double restoring;  // M_r
  double damping;    // M_d
};
MomentSplit split(const Coefficients& a, double th, double thd);

/// Versions of the libraries this folder is built on (proves they link).
std::string dependency_versions();

}  // namespace wr::fitting
