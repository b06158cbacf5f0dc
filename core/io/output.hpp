// Plain-text outputs of a flow field: atomic file writes, surface-Cp CSV, and a
// legacy-VTK structured grid of the crossflow plane (opens in ParaView).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/flow/solver.hpp"

namespace wr::io {

/// Writes `content` to `path` through a temporary file in the same folder and a
/// rename, so a reader never sees a partial file.  Throws std::runtime_error.
void write_atomic(const std::filesystem::path& path, const std::string& content);

std::string surface_cp_csv(const std::vector<WallPoint>& points);

/// The section of layer k as a VTK STRUCTURED_GRID: points (seam closed by
/// repeating i = 0), cell data rho, velocity (body axes), p, Cp, Mach, the velocity
/// relative to the rolling frame and its crossflow part (v, w).
std::string vtk_crossflow(const FlowSolver& solver, const RollState& s, int k = 0);

/// The whole 3-D field as one VTK STRUCTURED_GRID (the same cell data).
std::string vtk_field(const FlowSolver& solver, const RollState& s);

/// A ParaView time series (.pvd) of (time, file name) pairs.
std::string pvd(const std::vector<std::pair<double, std::string>>& files);

/// Gnuplot-ready blocks of the crossflow plane of layer k (y/x, z/x, Cp, v', w' per
/// cell centre, blank line between i lines) for contour and vector plots; v', w' the
/// conical crossflow velocity (conical) or the plane's (v, w) relative to the frame (3-D).
std::string crossflow_table(const FlowSolver& solver, const RollState& s, int k = 0);
/// A mode's crossflow plane (layer k): y/x, z/x, the pressure perturbation over q_inf
/// and the crossflow velocity perturbation (v, w), linearised about the solver's
/// flow; `shape` holds the conserved perturbation of every interior cell (k, j, i order).
std::string mode_crossflow_table(const FlowSolver& solver, const std::vector<State>& shape, int k = 0);

}  // namespace wr::io
