#include "core/flow/thread_governor.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace wr {

bool ThreadGovernor::adaptive_from_environment() {
  const char* v = std::getenv("WINGROCK_ADAPTIVE_THREADS");
  return !(v && (std::strcmp(v, "0") == 0 || std::strcmp(v, "off") == 0 || std::strcmp(v, "false") == 0));
}

ThreadGovernor::ThreadGovernor(int max_threads) : ThreadGovernor(max_threads, adaptive_from_environment()) {}

ThreadGovernor::ThreadGovernor(int max_threads, bool adaptive) {
  previous_threads_ = omp_get_max_threads();
  stats_.max_threads = max_threads > 0 ? max_threads : previous_threads_;
  stats_.adaptive = adaptive && stats_.max_threads > 1;
  preferred_ = team_ = stats_.max_threads;
  // The first probe early: a run on a busy machine should not wait long for it.
  since_probe_ = kProbeEvery - kWindow;
}

ThreadGovernor::~ThreadGovernor() { omp_set_num_threads(previous_threads_); }

void ThreadGovernor::begin() {
  const int other = preferred_ == 1 ? stats_.max_threads : 1;
  const int next = stats_.adaptive && probe_left_ > 0 ? other : preferred_;
  skip_next_ = next != team_;  // the first unit on a changed team pays for the change
  team_ = next;
  omp_set_num_threads(team_);
  started_ = clock::now();
}

void ThreadGovernor::end() { end(std::chrono::duration<double>(clock::now() - started_).count()); }

void ThreadGovernor::end(double seconds) {
  const int idx = team_ == 1 && stats_.max_threads > 1 ? 0 : 1;
  (idx == 0 ? stats_.units_single : stats_.units_team) += 1;
  if (!stats_.adaptive) return;
  if (!skip_next_) {
    recent_[static_cast<size_t>(idx)][static_cast<size_t>(next_[idx])] = seconds;
    next_[idx] = (next_[idx] + 1) % kWindow;
    filled_[idx] = std::min(filled_[idx] + 1, kWindow);
  }
  skip_next_ = false;
  if (probe_left_ > 0) {
    if (--probe_left_ == 0) decide();
    return;
  }
  ++since_probe_;
  // The load changed: the preferred team slowed down since the last decision.
  const bool drift = reference_s_ > 0.0 && filled_[idx] == kWindow && median_of(idx) > 1.3 * reference_s_;
  if (since_probe_ >= interval_ || (drift && since_probe_ >= kWindow)) {
    if (drift) interval_ = kProbeEvery;
    since_probe_ = 0;
    probe_left_ = kProbe;
    const int other = 1 - idx;  // a probe is judged on its own units alone
    filled_[other] = 0;
    next_[other] = 0;
  }
}

// The median of a team's recent units: a unit held up by the scheduler does not move it.
double ThreadGovernor::median_of(int t) const {
  const int n = filled_[static_cast<size_t>(t)];
  if (n == 0) return 0.0;
  std::array<double, kWindow> v = recent_[static_cast<size_t>(t)];
  // Insertion sort of at most kWindow values (std::sort trips GCC 12's -Warray-bounds here).
  for (size_t i = 1; i < static_cast<size_t>(n); ++i)
    for (size_t j = i; j > 0 && v[j - 1] > v[j]; --j) std::swap(v[j - 1], v[j]);
  return n % 2 ? v[static_cast<size_t>(n / 2)] : 0.5 * (v[static_cast<size_t>(n / 2 - 1)] + v[static_cast<size_t>(n / 2)]);
}

void ThreadGovernor::decide() {
  const double median[2] = {median_of(0), median_of(1)};
  stats_.median_single_s = median[0];
  stats_.median_team_s = median[1];
  if (filled_[0] == 0 || filled_[1] == 0) return;
  const int pref = preferred_ == 1 ? 0 : 1, other = 1 - pref;
  // The probe's median must beat the preferred team's by 3 %.  A median, not every
  // unit: on a VM whose other tenants take a core now and then, one unit of a team's
  // probe in three is held up often enough that a rule on the slowest kept runs on one
  // thread at half the speed (docs/performance.md "Threads on a busy machine"); on a
  // loaded machine the team's units are slow in the median as well.
  if (median[other] < 0.97 * median[pref]) {
    preferred_ = other == 0 ? 1 : stats_.max_threads;
    ++stats_.switches;
    // The samples of the team left behind age from now on: start its window afresh.
    filled_[pref] = 0;
    next_[pref] = 0;
    interval_ = kProbeEvery;
    reference_s_ = median[other];
    return;
  }
  interval_ = std::min(2 * interval_, preferred_ == 1 ? kProbeEveryMaxSingle : kProbeEveryMax);
  reference_s_ = median[pref];
}

}  // namespace wr
