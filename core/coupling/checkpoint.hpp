// Checkpoints: the whole state of a coupled run (flow with its time levels, body,
// coupling history, time and step) plus the history rows so far (binary columns), so a restarted
// run continues bit for bit.  Binary, native doubles; a format version, the grid's
// dimensions and signature, and a checksum are checked on load.  Written
// atomically (temporary file, then rename).
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "core/coupling/march.hpp"
#include "core/io/history.hpp"

namespace wr {

inline constexpr std::uint32_t kCheckpointVersion = 5;  // 4: history rows in binary; 5: the feedback law's state

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Checkpoint {
  MarchState march;
  FlowSolver::Snapshot flow;
  int ni = 0, nj = 0, nk = 0;
  std::uint64_t grid_signature = 0;
  RollHistory history;  // the rows up to and including this step
  // Moving flaps: the deformed grid and the deformation's state.
  bool flaps = false;
  std::vector<Vec3> points;
  FlapDeformer::Snapshot deformation;
};

/// FNV-1a hash of the grid points: two grids with the same signature are the same grid.
std::uint64_t grid_signature(const Grid& grid);

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c);

/// Reads and checks a checkpoint against `grid`; throws CheckpointError naming the
/// file and the problem (not a checkpoint, other version, truncated, corrupted,
/// other grid).
Checkpoint read_checkpoint(const std::filesystem::path& path, const Grid& grid);

}  // namespace wr
