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

}  // namespace wr::analysis
