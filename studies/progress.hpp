// Progress of a long run with its ETA.  On a terminal: one line redrawn four times a
// second.  Otherwise (a batch job's log, a pipe): a plain line every `every_s`
// seconds (output.progress_every_s, default 30), so that a log shows the run alive.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace wr::study {

class Progress {
 public:
  Progress(std::string label, long total, double every_s = 30.0)
      : label_(std::move(label)),
        total_(total),
        tty_(total > 0 && ::isatty(2) != 0),
        every_s_(every_s),
        start_(clock::now()),
        last_(start_) {}
  void update(long done, const std::string& detail) {
    if (total_ <= 0) return;
    const auto now = clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    const double el = std::chrono::duration<double>(now - start_).count();
    const double eta = done > 0 ? el * static_cast<double>(total_ - done) / static_cast<double>(done) : 0.0;
    const double pct = 100.0 * static_cast<double>(done) / static_cast<double>(total_);
    if (tty_) {
      if (since < 0.25 && done < total_) return;
      last_ = now;
      std::fprintf(stderr, "\r%s %3.0f%% %ld/%ld %s  elapsed %.0f s  ETA %.0f s   ", label_.c_str(), pct, done, total_,
                   detail.c_str(), el, eta);
      std::fflush(stderr);
      return;
    }
    if (since < every_s_) return;
    last_ = now;
    std::fprintf(stderr, "wingrock: %s %.0f%% (%ld of %ld) %s, elapsed %.0f s, about %.0f s left\n", label_.c_str(), pct,
                 done, total_, detail.c_str(), el, eta);
    std::fflush(stderr);
  }
  ~Progress() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  using clock = std::chrono::steady_clock;
  std::string label_;
  long total_;
  bool tty_;
  double every_s_;
  clock::time_point start_, last_;
};

}  // namespace wr::study
