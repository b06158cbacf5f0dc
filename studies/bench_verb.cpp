#include "studies/bench_verb.hpp"

#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <filesystem>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "core/flow/solver.hpp"
#include "core/io/output.hpp"

namespace wr::study {

namespace {

enum class Part { iteration, residual, sweeps };
const char* part_name(Part p) {
  return p == Part::iteration ? "iteration" : p == Part::residual ? "residual" : "sweeps";
}

struct Config {
  int ni, nj, nk, threads;  // points; nk = 2: the conical layer
  FactorizationKind factorization;
  Part part;
  SweepPrecision precision = SweepPrecision::double_precision;
};

// The default conical case (alpha 35, M 1.4) on an ni x nj x 2 grid, or the 3-D
// case (alpha 30, M 0.3, the hemisphere-cylinder grid) on ni x nj x nk points, 20
// iterations past its impulsive start, then the timed part.
void run_part(benchmark::State& state, Config c) {
  omp_set_num_threads(c.threads);
  GeometryOptions geo;
  GridOptions go;
  go.ni = c.ni;
  go.nj = c.nj;
  FlowConditions flow;
  if (c.nk > 2) {
    go.mode = GridMode::three_d;
    go.nk = c.nk;
    go.outer_radius = 2.0;
    flow.mach = 0.3;
    flow.alpha_deg = 30.0;
  }
  const Grid grid = Grid::make(geo, go);
  SolverOptions so;
  so.factorization = c.factorization;
  so.sweep_precision = c.precision;
  FlowSolver solver(grid, flow, so);
  const RollState s;
  for (int it = 0; it < 20; ++it) solver.steady_iteration(s);
  std::vector<State> R(static_cast<size_t>(grid.cells())), rhs = R;
  solver.residual(s, R);
  for (auto _ : state) {
    switch (c.part) {
      case Part::iteration:
        benchmark::DoNotOptimize(solver.steady_iteration(s));
        break;
      case Part::residual:
        solver.residual(s, R);
        break;
      case Part::sweeps:
        std::copy(R.begin(), R.end(), rhs.begin());
        solver.factored_solve(s, rhs);
        break;
    }
    benchmark::ClobberMemory();
  }
  const double cells = static_cast<double>(grid.cells());
  state.counters["cell_steps_per_s"] = benchmark::Counter(
      cells * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Keeps the mean of each benchmark for the summary.
class Reporter : public benchmark::ConsoleReporter {
 public:
  Reporter() : ConsoleReporter(OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if ((r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") ||
          (r.run_type == Run::RT_Iteration && r.repetitions <= 1))
        rate[r.run_name.function_name] = r.counters.at("cell_steps_per_s").value;
  }
  std::map<std::string, double> rate;
};

std::string grid_name(int ni, int nj, int nk) {
  return std::to_string(ni) + "x" + std::to_string(nj) + "x" + std::to_string(nk);
}

std::string name_of(const Config& c) {
  return std::string(c.nk > 2 ? "3d/" : "conical/") +
         (c.factorization == FactorizationKind::block ? "block" : "diagonal") + "/" +
         part_name(c.part) + "/" + grid_name(c.ni, c.nj, c.nk) +
         "/threads:" + std::to_string(c.threads) +
         (c.precision == SweepPrecision::single_precision ? "/single" : "");
}

}  // namespace

int run_bench(const BenchCommand& c) {
  std::vector<FactorizationKind> forms;
  if (c.factorization == "block" || c.factorization == "both")
    forms.push_back(FactorizationKind::block);
  if (c.factorization == "diagonal" || c.factorization == "both")
    forms.push_back(FactorizationKind::diagonal);
  if (forms.empty())
    throw InputError("bench --factorization",
                     "must be block, diagonal or both, got \"" + c.factorization + "\"");
  std::vector<Part> parts;
  if (c.parts == "all" || c.parts == "iteration") parts.push_back(Part::iteration);
  if (c.parts == "all" || c.parts == "residual") parts.push_back(Part::residual);
  if (c.parts == "all" || c.parts == "sweeps") parts.push_back(Part::sweeps);
  if (parts.empty())
    throw InputError("bench --parts",
                     "must be all, iteration, residual or sweeps, got \"" + c.parts + "\"");
  if (c.sweep_precision != "double" && c.sweep_precision != "single")
    throw InputError("bench --sweep-precision",
                     "must be double or single, got \"" + c.sweep_precision + "\"");
  const SweepPrecision precision = c.sweep_precision == "single" ? SweepPrecision::single_precision
                                                                 : SweepPrecision::double_precision;
  if (precision == SweepPrecision::single_precision && c.factorization != "diagonal")
    throw InputError("bench --sweep-precision",
                     "single applies to the diagonal form only: give --factorization diagonal");
  if (c.mode != "conical" && c.mode != "3d")
    throw InputError("bench --mode", "must be conical or 3d, got \"" + c.mode + "\"");
  const bool three_d = c.mode == "3d";
  std::vector<std::tuple<int, int, int>> grids;
  if (three_d) {
    // The paper's 48 x 32 x 32 unless given.
    grids.emplace_back(c.ni > 0 ? c.ni : 48, c.nj > 0 ? c.nj : 32, c.nk > 0 ? c.nk : 32);
  } else if (c.ni > 0 || c.nj > 0) {
    grids.emplace_back(c.ni > 0 ? c.ni : 64, c.nj > 0 ? c.nj : 64, 2);
  } else {
    for (int n : c.sizes) grids.emplace_back(n, n, 2);
  }
  for (const auto& [ni, nj, nk] : grids)
    if (ni < 8 || nj < 8 || ni > 2048 || nj > 2048 || (three_d && (nk < 16 || nk > 1024)))
      throw InputError(three_d ? "bench --ni/--nj/--nk" : "bench --sizes",
                       "grids must have 8 to 2048 points a direction (3-D: nk 16 to 1024), got " +
                           grid_name(ni, nj, nk));
  if (c.iterations < 1) throw InputError("bench --iters", "must be >= 1");
  if (!c.csv.empty()) {
    const std::filesystem::path dir = std::filesystem::absolute(c.csv).parent_path();
    if (!std::filesystem::is_directory(dir))
      throw InputError("bench --csv", "the folder " + dir.string() + " does not exist");
  }
  if (c.repetitions < 1) throw InputError("bench --repetitions", "must be >= 1");
  const int maxt = omp_get_max_threads();
  std::vector<int> counts = {1};
  const int nt = c.threads > 0 ? c.threads : maxt;
  if (nt > 1) counts.push_back(nt);

  std::vector<Config> configs;
  for (const auto& [ni, nj, nk] : grids)
    for (FactorizationKind f : forms)
      for (Part p : parts)
        for (int t : counts) configs.push_back({ni, nj, nk, t, f, p, precision});
  for (const Config& cf : configs) {
    // The same work per repetition at every size: iterations x cells ~ iters x 4096.
    const long iters = std::max(
        3L, static_cast<long>(c.iterations) * 4096L / (static_cast<long>(cf.ni) * cf.nj * (cf.nk - 1)));
    benchmark::RegisterBenchmark(name_of(cf).c_str(), run_part, cf)
        ->Iterations(iters)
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

  // Summary: us per cell per iteration of each part; parallel efficiency of the iteration.
  std::string table = "grid,factorization,threads";
  for (Part p : parts) table += std::string(",") + part_name(p) + "_us";
  table += ",efficiency\n";
  std::printf(
      "\nmicroseconds per cell per iteration (median of %d repetitions%s)\n", c.repetitions,
      precision == SweepPrecision::single_precision ? ", the sweeps in single precision" : "");
  std::printf("%-12s %-9s %7s", "grid", "form", "threads");
  for (Part p : parts) std::printf(" %10s", part_name(p));
  std::printf(" %10s\n", "efficiency");
  for (const auto& [ni, nj, nk] : grids)
    for (FactorizationKind f : forms)
      for (int t : counts) {
        const std::string grid = grid_name(ni, nj, nk);
        const char* form = f == FactorizationKind::block ? "block" : "diagonal";
        std::printf("%-12s %-9s %7d", grid.c_str(), form, t);
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s,%s,%d", grid.c_str(), form, t);
        table += buf;
        for (Part p : parts) {
          const double r = reporter.rate[name_of({ni, nj, nk, t, f, p, precision})];
          std::printf(" %10.3f", r > 0.0 ? 1e6 / r : 0.0);
          std::snprintf(buf, sizeof buf, ",%.4f", r > 0.0 ? 1e6 / r : 0.0);
          table += buf;
        }
        // Efficiency of the whole iteration (or the first part measured) against one thread.
        const Part p0 = parts.front();
        const double r1 = reporter.rate[name_of({ni, nj, nk, 1, f, p0, precision})],
                     rt = reporter.rate[name_of({ni, nj, nk, t, f, p0, precision})];
        const double eff = r1 > 0.0 ? rt / (r1 * t) : 0.0;
        std::printf(" %9.0f%%\n", 100.0 * eff);
        std::snprintf(buf, sizeof buf, ",%.3f\n", eff);
        table += buf;
      }
  if (!c.csv.empty()) {
    io::write_atomic(c.csv, table);
    std::printf("wingrock: bench summary in %s\n", c.csv.c_str());
  }
  return 0;
}

}  // namespace wr::study
