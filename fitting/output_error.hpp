// Output-error identification: the model coefficients chosen so that the reduced
// ODE's theta(t), integrated by CVODE from the window's first state, matches the
// history's theta (Ceres, central-difference derivatives through the ODE solve).
// Started from the equation-error estimate; the same scaled parameters.
#pragma once

#include "fitting/equation_error.hpp"
#include "fitting/reduced_ode.hpp"

namespace wr::fitting {

struct OutputErrorResult {
  FitResult fit;           // coefficients, standard errors; r2 and rms refer to theta (rad)
  double rms_cr = 0.0;     // C_r misfit of the resulting model (for comparison)
  int iterations = 0;
};

/// `dynamics` supplies I, L, K (its coefficients are ignored).  Throws InputError
/// when the start model already diverges over the window.
OutputErrorResult fit_output_error(const RollHistory& h, const ReducedModel& dynamics, const FitOptions& options,
                                   const FitResult& start);

}  // namespace wr::fitting
