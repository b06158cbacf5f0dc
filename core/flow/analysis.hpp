// Measurements taken from a computed conical field (no I/O).
#pragma once

#include "core/flow/solver.hpp"

namespace wr::analysis {

/// Conical shock angle (rad) measured from the field: on every radial grid line,
/// the place of steepest pressure rise (parabolic fit between cell centres); the
/// ray angle atan(r / x) is averaged over the lines.
double conical_shock_angle(const FlowSolver& solver, int k = 0);

/// Mean wall Cp over the section (for an axisymmetric body the surface value).
double mean_surface_cp(const FlowSolver& solver, int k = 0);

/// Antisymmetry of the wall pressure: max |Cp(y) - Cp(-y)| over mirrored faces (of
/// every wall layer in 3-D).
double wall_asymmetry(const FlowSolver& solver);

/// The largest departure of the pressure in the outermost cells from the free
/// stream, max |p - p_inf| / q_inf.  Measured on the 80-degree delta at alpha 35,
/// M 1.4 (steady, 5 orders): 0.04-0.05 at outer radius 1.5 on grids 16 x 12 to
/// 128 x 128 (C_N within 0.03 % of radius 3's), 0.011 at radius 3, 0.15 at 0.8
/// (C_N -0.5 %), 0.21-0.23 at 0.6 (C_N -1.2 %): the bow shock meets the boundary.
double outer_pressure_deviation(const FlowSolver& solver);

/// The primary vortices of a crossflow plane (layer k): the cell of least static
/// pressure above the wing (z > 0) on each side, its Cp and place (y / x, z / x).
struct VortexCore {
  double cp = 0.0, y = 0.0, z = 0.0;
};
struct VortexPair {
  VortexCore left, right;  // y < 0, y > 0
};
VortexPair vortex_cores(const FlowSolver& solver, int k);

/// The flow's departure from mirror symmetry: the RMS of the field's antisymmetric
/// part (y -> -y, the y momentum flipped) over the RMS of its departure from the free
/// stream at theta = 0.  0 for a symmetric flow; a fraction for an asymmetric one.
double field_asymmetry(const FlowSolver& solver);

/// Above this outer deviation a shock is taken to reach the far field.
inline constexpr double kOuterShockDeviation = 0.1;

}  // namespace wr::analysis
