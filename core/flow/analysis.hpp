// Measurements taken from a computed conical field (no I/O).
#pragma once

#include "core/flow/solver.hpp"

namespace wr::analysis {

/// Conical shock angle (rad) measured from the field: on every radial grid line,
/// the place of steepest pressure rise (parabolic fit between cell centres); the
/// ray angle atan(r / x) is averaged over the lines.
double conical_shock_angle(const FlowSolver& solver);

/// Mean wall Cp over the section (for an axisymmetric body the surface value).
double mean_surface_cp(const FlowSolver& solver);

/// Antisymmetry of the wall pressure: max |Cp(y) - Cp(-y)| over mirrored faces.
double wall_asymmetry(const FlowSolver& solver);

/// The largest pressure sensor |p+ - 2p + p-| / (p+ + 2p + p-) along the normal
/// grid lines over the outer cells (j = nj - 3 .. nj - 2): about 1e-4 in smooth
/// flow, 1e-2 or more where a captured shock meets the far field (measured on the
/// 80-degree delta at alpha 35, M 1.4: 2.7e-3 at outer radius 1.5, 5.8e-4 at 3,
/// 2.2e-2 at 0.6 where C_N moves by 1.2 %; docs/validation.md section 4).
double outer_pressure_sensor(const FlowSolver& solver);

/// Above this outer sensor a shock is taken to reach the far field.
inline constexpr double kOuterShockSensor = 1e-2;

}  // namespace wr::analysis
