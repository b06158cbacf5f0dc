#include "studies/interrupt.hpp"

#include <csignal>

namespace wr::study {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
int g_depth = 0;
void (*g_previous_int)(int) = SIG_DFL;
void (*g_previous_term)(int) = SIG_DFL;

extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

}  // namespace

InterruptGuard::InterruptGuard() {
  if (g_depth++ > 0) return;
  g_stop.store(false);
  g_signal.store(0);
  g_previous_int = std::signal(SIGINT, on_signal);
  g_previous_term = std::signal(SIGTERM, on_signal);
}

InterruptGuard::~InterruptGuard() {
  if (--g_depth > 0) return;
  std::signal(SIGINT, g_previous_int);
  std::signal(SIGTERM, g_previous_term);
}

const std::atomic<bool>* InterruptGuard::flag() { return &g_stop; }
int InterruptGuard::signal_number() { return g_signal.load(); }

}  // namespace wr::study
