#pragma once
// SIGINT and SIGTERM as a request to stop a run cleanly (RunOptions::stop): while a
// StopOnSignals lives, the first such signal sets its flag (the run then writes a
// checkpoint and its frames and returns); a second one ends the process at once, as without
// the handler. A signal the process was started ignoring (SIGINT of a shell's background
// job) stays ignored. One per process at a time; for command-line programs, not libraries.
#include <atomic>

namespace htmsph {

class StopOnSignals {
 public:
  StopOnSignals();   // installs the handlers
  ~StopOnSignals();  // puts the previous ones back
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

  /// Non-zero (the signal number) once a signal arrived.
  [[nodiscard]] const std::atomic<int>* flag() const;
  [[nodiscard]] int signal() const { return flag()->load(); }
};

}  // namespace htmsph
