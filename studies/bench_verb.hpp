// `wingrock bench`: the cost of the implicit factored iteration on conical
// grids (or, with --mode 3d, the 3-D grid, default 48 x 32 x 32 points), measured
// by Google Benchmark: for each grid size (N x N x 2), each
// factorisation (block, diagonal) and each thread count (one, and `threads`,
// default all cores), three parts:
//   iteration  a whole steady pseudo-time iteration (residual, time steps, sweeps, update)
//   residual   the residual alone (ghosts, fluxes, dissipation, conical faces, source)
//   sweeps     the implicit operator alone (time steps, three factored sweeps)
// Prints Google Benchmark's table, then a summary: microseconds per cell per
// iteration of every part, and the parallel efficiency of each iteration.
#pragma once

#include <string>
#include <vector>

namespace wr::study {

struct BenchCommand {
  std::vector<int> sizes = {64};       // N of the N x N x 2 grids
  int ni = 0, nj = 0;                  // one ni x nj x 2 grid instead (both > 0)
  int nk = 0;                          // 3-D: axial points (default 32)
  std::string mode = "conical";        // "conical" or "3d"
  std::string factorization = "both";  // "block", "diagonal" or "both"
  std::string parts = "all";           // "all", "iteration", "residual" or "sweeps"
  std::string sweep_precision = "double";  // the diagonal form's sweeps: "double" or "single"
  int iterations = 50;  // timed iterations per repetition at 64 x 64 (scaled by 4096 / cells)
  int threads = 0;      // second thread count; 0: all cores
  int repetitions = 3;
  std::string csv;  // also write the summary here
};

/// Returns the process exit code.
int run_bench(const BenchCommand& c);

}  // namespace wr::study
