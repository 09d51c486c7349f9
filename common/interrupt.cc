#include "common/interrupt.h"

#include <signal.h>

#include <csignal>

namespace crowdbench {
namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void OnSignal(int signal) {
  if (g_signal == 0) {
    g_signal = signal;
    return;
  }
  // Asked again: end now, as the signal would have without a handler (both calls are
  // async-signal-safe; the signal is delivered once this handler returns).
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

}  // namespace

const char* Interrupted::signal_name() const noexcept {
  return signal_ == SIGINT ? "SIGINT" : signal_ == SIGTERM ? "SIGTERM" : "a signal";
}

const char* Interrupted::what() const noexcept {
  return signal_ == SIGINT ? "interrupted (SIGINT)"
         : signal_ == SIGTERM ? "interrupted (SIGTERM)"
                              : "interrupted";
}

void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // writes and reads go on; the loops look at the flag
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() { return g_signal; }

void ThrowIfInterrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

}  // namespace crowdbench
