// The team size of the solver's parallel loops, chosen by measurement.
//
// A step of the solver is some hundred fork-joins over small loops (one per sweep,
// residual part and boundary), each ending at a barrier.  On a machine where other
// work holds a core, one of two threads is descheduled for a scheduler slice at a
// time, and every barrier waits for it (while the waiting thread spins on a core the
// other needs): two threads then run slower than one, by 2x to 10x (docs/performance.md
// "Threads on a busy machine").  The governor times each unit of work (a physical
// step, or a steady iteration) and runs the next ones on the team that has been
// faster lately: it keeps to its choice and, every so often, tries the other team for
// a few units (the first of them not counted: caches and the wake-up of the team),
// switching when the probe's median unit beats the preferred team's by 3 %.
// Each probe that confirms the choice doubles the interval to the next (to 1536 units
// on the team, to 192 on one thread, whose units do not show the load going away);
// a switch, or the preferred team's median unit growing 30 % slower than at the last probe
// (the machine's load changed), brings the next probe forward.
// The kernels give the same bits on any team (tests/test_parallel.cpp), so switching
// changes the cost of a run, never its result.
//
//   ThreadGovernor gov;               // up to omp_get_max_threads(); adaptive unless
//   for (...) {                       // WINGROCK_ADAPTIVE_THREADS=0
//     gov.begin();                    // sets the team of the next unit
//     step();
//     gov.end();
//   }
#pragma once

#include <array>
#include <chrono>
#include <string>

namespace wr {

struct ThreadStats {
  int max_threads = 1;      // the team the run may use (OMP_NUM_THREADS, or the cores)
  bool adaptive = true;     // false: always max_threads
  long units_single = 0;    // units of work run on one thread
  long units_team = 0;      // units run on max_threads
  int switches = 0;         // changes of the preferred team
  double median_single_s = 0.0, median_team_s = 0.0;  // recent median unit times (0: not measured)
};

class ThreadGovernor {
 public:
  /// `max_threads` <= 0: omp_get_max_threads().  `adaptive` defaults to the
  /// environment (WINGROCK_ADAPTIVE_THREADS=0 turns it off).
  explicit ThreadGovernor(int max_threads = 0);
  ThreadGovernor(int max_threads, bool adaptive);
  ~ThreadGovernor();
  ThreadGovernor(const ThreadGovernor&) = delete;
  ThreadGovernor& operator=(const ThreadGovernor&) = delete;

  /// Sets the team of the next unit of work (omp_set_num_threads).
  void begin();
  /// Ends the unit begun last: its wall time counts for its team.
  void end();
  /// Ends the unit with a given duration (tests).
  void end(double seconds);
  int team() const { return team_; }
  const ThreadStats& stats() const { return stats_; }

  /// Whether the environment turns the governor on (the default) or off.
  static bool adaptive_from_environment();

 private:
  void decide();
  double median_of(int t) const;
  using clock = std::chrono::steady_clock;
  static constexpr int kWindow = 8;    // recent units of each team that are averaged
  static constexpr int kProbeEvery = 48;   // units on the preferred team before the first probes
  static constexpr int kProbeEveryMax = 1536;  // ... doubling after each probe that confirms the choice
  static constexpr int kProbeEveryMaxSingle = 192;  // ... on one thread (its units do not show the load leaving)
  static constexpr int kProbe = 4;     // units of a probe (the first not counted)
  ThreadStats stats_;
  int previous_threads_ = 1;  // restored on destruction
  int preferred_ = 1, team_ = 1;
  int since_probe_ = 0, probe_left_ = 0, interval_ = kProbeEvery;
  double reference_s_ = 0.0;  // the preferred team's median unit at the last decision
  bool skip_next_ = false;
  std::array<std::array<double, kWindow>, 2> recent_{};
  std::array<int, 2> filled_{}, next_{};
  clock::time_point started_;
};

}  // namespace wr
