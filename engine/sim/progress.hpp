#pragma once
// Progress of a long run: on a terminal one line rewritten in place (stage, step, simulated
// time, steps/s, ETA) at most five times a second; otherwise a plain line per interval
// (every 10% of the run or 30 s, whichever comes first).
#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

namespace htmsph {

class Progress {
 public:
  Progress(std::ostream& out, bool terminal, std::int64_t total_steps);
  /// Report that `step` steps of the run are done at simulated time `time`.
  void update(const std::string& stage, std::int64_t step, double time);
  /// Final line: steps, simulated time, wall time and rate.
  void finish(std::int64_t step, double time);
  /// Print a line of its own (a note or a stage heading) without breaking the progress line.
  void note(const std::string& line);

  /// "1h02m", "3m20s", "12.3 s": a duration for people.
  static std::string human_seconds(double s);

 private:
  using clock = std::chrono::steady_clock;
  std::ostream& out_;
  bool terminal_;
  std::int64_t total_;
  clock::time_point start_, last_print_;
  std::int64_t next_plain_step_ = 0;
  bool line_open_ = false;
};

}  // namespace htmsph
