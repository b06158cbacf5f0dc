// Deterministic parallel reductions: a sum over the rows of a grid whose result
// does not depend on the thread count or the threads' timing (each row's partial
// sum is formed by one thread in a fixed order, the partials added in row order).
#pragma once

#include <vector>

namespace wr {

/// Items [begin, end) of thread t of nt when n items are split into nt consecutive
/// shares, the first n % nt of them one item longer.  Loops that must give every
/// thread the same items (each adding only to its own cells, with no barrier
/// between them) take their shares from here rather than from separate work-shared
/// loops, whose split OpenMP leaves to the implementation.
struct Share {
  int begin, end;
};
inline Share static_share(int n, int nt, int t) {
  const int base = n / nt, extra = n % nt;
  const int begin = t * base + (t < extra ? t : extra);
  return {begin, begin + base + (t < extra ? 1 : 0)};
}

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
