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
  /// A stage starts at run step `step` with at most `steps` steps; `target` > 0: its stop
  /// rule ends it once the measure given to update() falls below target.
  void begin_stage(std::int64_t step, std::int64_t steps, double target = 0);
  /// The stage ended at run step `step`: the steps it did not take leave the total.
  void end_stage(std::int64_t step);
  /// Report that `step` steps of the run are done at simulated time `time`; `measure` is the
  /// stop rule's current value (the residual) in a stage with a target.
  void update(const std::string& stage, std::int64_t step, double time, double measure = 0);
  /// Final line: steps, simulated time, wall time and rate.
  void finish(std::int64_t step, double time);
  /// Print a line of its own (a note or a stage heading) without breaking the progress line.
  void note(const std::string& line);

  /// "1h02m", "3m20s", "12.3 s": a duration for people.
  static std::string human_seconds(double s);

  /// Steps until a measure that fell from `first` to `best` over `done` steps reaches
  /// `target`, decaying at the same exponential rate; `left` (the stage's remaining steps)
  /// where it does not fall or falls too slowly to reach it within them.
  static std::int64_t steps_to_target(double first, double best, std::int64_t done,
                                      double target, std::int64_t left);

 private:
  using clock = std::chrono::steady_clock;
  std::ostream& out_;
  bool terminal_;
  std::int64_t total_;
  clock::time_point start_, last_print_;
  std::int64_t next_plain_step_ = 0;
  bool line_open_ = false;
  // The current stage: its first step, planned end, stop-rule target and measures seen.
  std::int64_t stage_first_ = 0, stage_end_ = 0;
  double target_ = 0, first_measure_ = 0, best_measure_ = 0;
};

}  // namespace htmsph
