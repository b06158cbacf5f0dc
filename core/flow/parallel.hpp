// Deterministic parallel reductions: a sum over the rows of a grid whose result
// does not depend on the thread count or the threads' timing (each row's partial
// sum is formed by one thread in a fixed order, the partials added in row order).
#pragma once

#include <vector>

namespace wr {

/// sum over rows r in [0, rows) of row_sum(r), rows shared among the threads.
/// `partials` is scratch of at least `rows` (kept by the caller: no allocation).
template <class RowSum>
double ordered_sum(int rows, std::vector<double>& partials, RowSum row_sum) {
  if (partials.size() < static_cast<size_t>(rows)) partials.resize(static_cast<size_t>(rows));
#pragma omp parallel for schedule(static)
  for (int r = 0; r < rows; ++r) partials[static_cast<size_t>(r)] = row_sum(r);
  double sum = 0.0;
  for (int r = 0; r < rows; ++r) sum += partials[static_cast<size_t>(r)];
  return sum;
}

}  // namespace wr
