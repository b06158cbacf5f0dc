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

// 4: history rows in binary; 5: the feedback law's state; 6: the study, run folder and pieces
inline constexpr std::uint32_t kCheckpointVersion = 6;

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One stretch of a run between a start or restart and its end or interruption.
struct RunPiece {
  double t_start = 0.0, t_end = 0.0;
  long steps = 0;       // physical steps (steady iterations not counted)
  double wall_s = 0.0;  // wall time, the steady start included
};

/// What a checkpoint says of the run that wrote it (empty when its writer set none).
struct CheckpointProvenance {
  std::string study_name;
  std::string study;       // the resolved study (TOML): every key with the value used
  std::string run_folder;  // where the run's results go
  std::vector<RunPiece> pieces;  // the run's pieces up to this checkpoint, this one's last
};

struct Checkpoint {
  CheckpointProvenance provenance;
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

/// The provenance, time and step of a checkpoint, without a grid to check it against
/// (the file's format and checksum are checked).  Version 5 files have no provenance.
struct CheckpointInfo {
  std::uint32_t version = 0;
  CheckpointProvenance provenance;
  double t = 0.0;
  long step = 0;
};
CheckpointInfo read_checkpoint_info(const std::filesystem::path& path);

}  // namespace wr
