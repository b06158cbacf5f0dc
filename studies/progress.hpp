// Progress line with an ETA, shown only when stderr is a terminal.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace wr::study {

class Progress {
 public:
  Progress(std::string label, long total)
      : label_(std::move(label)), total_(total), tty_(total > 0 && ::isatty(2) != 0), start_(clock::now()), last_(start_) {}
  void update(long done, const std::string& detail) {
    if (!tty_) return;
    const auto now = clock::now();
    if (now - last_ < std::chrono::milliseconds(250) && done < total_) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double eta = done > 0 ? el * static_cast<double>(total_ - done) / static_cast<double>(done) : 0.0;
    std::fprintf(stderr, "\r%s %3.0f%% %ld/%ld %s  elapsed %.0f s  ETA %.0f s   ", label_.c_str(),
                 100.0 * static_cast<double>(done) / static_cast<double>(total_), done, total_, detail.c_str(), el, eta);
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
  clock::time_point start_, last_;
};

}  // namespace wr::study
