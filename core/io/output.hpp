// Plain-text outputs of a flow field: atomic file writes, surface-Cp CSV, and a
// legacy-VTK structured grid of the crossflow plane (opens in ParaView).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/flow/solver.hpp"

namespace wr::io {

/// Writes `content` to `path` through a temporary file in the same folder and a
/// rename, so a reader never sees a partial file.  Throws std::runtime_error.
void write_atomic(const std::filesystem::path& path, const std::string& content);

std::string surface_cp_csv(const std::vector<WallPoint>& points);

/// The k = 0 section as a VTK STRUCTURED_GRID: points (seam closed by repeating
/// i = 0), cell data rho, velocity (body axes), p, Cp, Mach, and the crossflow
/// velocity (v, w) relative to the rolling frame.
std::string vtk_crossflow(const FlowSolver& solver, const RollState& s);

/// Gnuplot-ready blocks of the crossflow plane (y/x, z/x, Cp, v', w' per cell centre,
/// blank line between i lines) for contour and vector plots.
std::string crossflow_table(const FlowSolver& solver, const RollState& s);

}  // namespace wr::io
