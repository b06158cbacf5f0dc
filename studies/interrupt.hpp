// One stop flag for the whole command, raised by SIGINT (Ctrl-C) or SIGTERM (a
// batch scheduler's time limit): runs stop at the next step with a checkpoint,
// tuning studies after their running evaluations with the journal intact.
#pragma once

#include <atomic>
#include "core/types.hpp"

namespace wr::study {

/// Installs the SIGINT and SIGTERM handlers for its lifetime (nested guards share
/// them) and clears the flag when the outermost one is made.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  /// The flag the handlers raise.
  static const std::atomic<bool>* flag();
  static bool raised() { return flag()->load(); }
  /// Which signal raised it (SIGINT or SIGTERM), 0 if none.
  static int signal_number();
};

using wr::Interrupted;

}  // namespace wr::study
