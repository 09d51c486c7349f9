#pragma once
// Stopping cleanly on SIGINT (Ctrl-C) and SIGTERM: the handler only records the signal; the
// long loops (frames, scenes, kinds) call ThrowIfInterrupted() between steps, the exception
// unwinds through StagedDir (which removes its temporary folder) and main reports it in one
// line with exit status 128 + signal (130 for SIGINT, 143 for SIGTERM).
//
// A second signal while the first is being handled ends the process at once by the signal's
// default action, as a user pressing Ctrl-C twice expects. What that leaves is what SIGKILL
// leaves: at worst a temporary folder that still carries its marker (StagedDir removes the
// marker last), which the next run into the same place removes.

#include <exception>

namespace crowdbench {

class Interrupted : public std::exception {
 public:
  explicit Interrupted(int signal) : signal_(signal) {}
  int signal() const { return signal_; }
  /// "SIGINT", "SIGTERM".
  const char* signal_name() const noexcept;
  /// 128 + the signal, as a shell reports a process the signal ended.
  int exit_status() const { return 128 + signal_; }
  const char* what() const noexcept override;

 private:
  int signal_;
};

/// Installs the SIGINT and SIGTERM handlers (idempotent).
void InstallInterruptHandlers();

/// The first signal received since InstallInterruptHandlers(), or 0.
int InterruptSignal();

/// @throws Interrupted after SIGINT or SIGTERM.
void ThrowIfInterrupted();

}  // namespace crowdbench
