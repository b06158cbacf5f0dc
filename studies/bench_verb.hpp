// `wingrock bench`: the cost of the implicit factored iteration (residual,
// dissipation, three sweeps) on a conical grid, measured by Google Benchmark on
// one thread and on `threads` (default: all cores).  Prints Google Benchmark's
// table plus one line per thread count with cell-steps per second and
// microseconds per cell per iteration.
#pragma once

namespace wr::study {

struct BenchCommand {
  int ni = 64, nj = 64;
  int iterations = 50;  // timed iterations per repetition (after 20 untimed ones)
  int threads = 0;      // 0: all cores
  int repetitions = 3;
};

/// Returns the process exit code.
int run_bench(const BenchCommand& c);

}  // namespace wr::study
