#include "studies/bench_verb.hpp"

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/flow/solver.hpp"

namespace wr::study {

namespace {

// Steady implicit iterations of the default conical case on an ni x nj x 2 grid.
void steady_iteration(benchmark::State& state, int ni, int nj, int threads) {
  omp_set_num_threads(threads);
  GeometryOptions geo;
  GridOptions go;
  go.ni = ni;
  go.nj = nj;
  const Grid grid = Grid::conical(geo, go);
  FlowSolver solver(grid, FlowConditions{}, SolverOptions{});
  const RollState s;
  for (int it = 0; it < 20; ++it) solver.steady_iteration(s);  // leave the start transient
  for (auto _ : state) benchmark::DoNotOptimize(solver.steady_iteration(s));
  const double cells = static_cast<double>(grid.cells());
  state.counters["cell_steps_per_s"] =
      benchmark::Counter(cells * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  // Inverted rate: seconds per (cells x iterations / 1e6), i.e. microseconds per cell per iteration.
  state.counters["us_per_cell"] = benchmark::Counter(cells * static_cast<double>(state.iterations()) / 1e6,
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["threads"] = threads;
}

// Keeps the per-thread-count means for the closing lines.
class Reporter : public benchmark::ConsoleReporter {
 public:
  Reporter() : ConsoleReporter(OO_Tabular) {}
  struct Line {
    std::string name;
    double cell_steps_per_s;
  };
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if ((r.run_type == Run::RT_Aggregate && r.aggregate_name == "mean") ||
          (r.run_type == Run::RT_Iteration && r.repetitions <= 1))
        lines.push_back({r.run_name.function_name, r.counters.at("cell_steps_per_s").value});
  }
  std::vector<Line> lines;
};

}  // namespace

int run_bench(const BenchCommand& c) {
  const int maxt = omp_get_max_threads();
  std::vector<int> counts = {1};
  const int nt = c.threads > 0 ? c.threads : maxt;
  if (nt > 1) counts.push_back(nt);
  for (int t : counts) {
    const std::string name = "conical_steady_iteration/" + std::to_string(c.ni) + "x" + std::to_string(c.nj) +
                             "x2/threads:" + std::to_string(t);
    benchmark::RegisterBenchmark(name.c_str(), steady_iteration, c.ni, c.nj, t)
        ->Iterations(c.iterations)
        ->Repetitions(c.repetitions)
        ->ReportAggregatesOnly(true)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
  int argc = 1;
  char arg0[] = "wingrock-bench";
  char* argv[] = {arg0, nullptr};
  benchmark::Initialize(&argc, argv);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  for (const auto& l : reporter.lines)
    std::printf("%s: %.3e cell-steps/s, %.3f us per cell per iteration (mean of %d)\n", l.name.c_str(),
                l.cell_steps_per_s, 1e6 / l.cell_steps_per_s, c.repetitions);
  return 0;
}

}  // namespace wr::study
