// Equation-error identification of the rolling-moment model (Eq. 17) with Ceres:
// minimise sum rho((sum_k a_k r_k(th_i, th'_i) - C_r,i)^2) over a chosen subset of
// the twelve terms.  Regressors are scaled to unit RMS before the solve (the
// quintic terms are orders of magnitude smaller than the linear ones); standard
// errors come from Ceres' covariance of the scaled problem, scaled back and
// multiplied by the residual variance.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "fitting/history.hpp"
#include "fitting/roll_moment_model.hpp"

namespace ceres {
class Problem;
}

namespace wr::fitting {

enum class Loss { squared, huber, cauchy };

/// Ceres could not produce a usable solution (a numerical outcome of the data,
/// not a mistake in the user's input): carries Ceres' own message.
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Flap terms of the rolling moment: f1 theta21 + f2 theta21' + f3 theta21'',
/// chosen as terms 13, 14 and 15 of a fit (the history needs the flap columns).
using FlapCoefficients = std::array<double, 3>;

struct FitOptions {
  std::vector<int> terms = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};  // 1-based a_k; 13-15: f1-f3
  Loss loss = Loss::squared;
  double loss_scale = 0.0;  // 0: 1.345 x the RMS of C_r about its mean, / 10
  double max_condition = 1e10;  // of the scaled regressor matrix
  void validate() const;
};

struct FitResult {
  Coefficients a{};        // zero for terms not fitted
  Coefficients std_error{};
  FlapCoefficients flap{}, flap_std_error{};  // terms 13-15
  std::vector<int> terms;
  double r2 = 0.0, rms = 0.0;
  double condition = 0.0;  // of the scaled regressor matrix
  int samples = 0;
  std::string solver_report;
};

/// Fills result.a and result.std_error from the scaled parameters x (a_k = x_c /
/// scale_c) of a solved Ceres problem: Ceres' covariance (J^T J)^-1 times the
/// residual variance rss / (n - p).  Standard errors are NaN when the covariance
/// is rank deficient.
void unscale_with_errors(ceres::Problem& problem, std::vector<double>& x, const std::vector<double>& scale,
                         double rss, int n, FitResult& result);

/// Throws InputError("fit", ...) when the window is ill-conditioned for the
/// chosen terms (for example theta nearly constant) or has too few samples.
FitResult fit_equation_error(const RollHistory& h, const FitOptions& options);

/// The largest |theta| of each whole half-cycle (between successive sign changes
/// of theta) of a history: the amplitudes the motion passed through.
std::vector<double> half_cycle_peaks(const RollHistory& h);

/// Whether a fit identifies its model, in words (empty when it does): a window that
/// holds one amplitude only (the peaks vary by less than 25 %: the odd powers of
/// theta and theta' are then nearly collinear with the linear terms) and
/// coefficients whose standard errors exceed their values; with nonlinear terms, a
/// window with no half-cycle below 5 degrees (the model then says nothing about small
/// amplitudes).  With the whole history
/// it names a window that includes the growth (from the first half-cycle above 10 %
/// of the largest peak).
std::vector<std::string> fit_warnings(const FitResult& r, const RollHistory& window, const RollHistory& full);

}  // namespace wr::fitting
