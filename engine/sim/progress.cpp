#include "engine/sim/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace htmsph {

Progress::Progress(std::ostream& out, bool terminal, std::int64_t total_steps)
    : out_(out), terminal_(terminal), total_(std::max<std::int64_t>(total_steps, 1)),
      start_(clock::now()), last_print_(start_) {
  next_plain_step_ = std::max<std::int64_t>(total_ / 10, 1);
}

std::string Progress::human_seconds(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600),
                  static_cast<int>(s / 60) % 60);
  }
  return buf;
}

std::int64_t Progress::steps_to_target(double first, double best, std::int64_t done,
                                       double target, std::int64_t left) {
  left = std::max<std::int64_t>(left, 0);
  if (!(best > 0) || !(target > 0) || best <= target) return std::min<std::int64_t>(left, 1);
  if (!(first > best) || done <= 0) return left;
  const double rate = std::log(first / best) / static_cast<double>(done);  // per step
  const double need = std::log(best / target) / rate;
  return need < static_cast<double>(left) ? static_cast<std::int64_t>(std::ceil(need * (1 - 1e-12))) : left;
}

void Progress::begin_stage(std::int64_t step, std::int64_t steps, double target) {
  stage_first_ = step;
  stage_end_ = step + steps;
  target_ = target;
  first_measure_ = best_measure_ = 0;
}

void Progress::end_stage(std::int64_t step) {
  if (step < stage_end_) total_ = std::max<std::int64_t>(total_ - (stage_end_ - step), 1);
  stage_end_ = step;
}

void Progress::update(const std::string& stage, std::int64_t step, double time, double measure) {
  // The stop rule's measure: the first after the stage's first step and the least since (a
  // damped balance oscillates; its envelope decays).
  if (target_ > 0 && measure > 0 && std::isfinite(measure)) {
    if (first_measure_ == 0) {
      first_measure_ = best_measure_ = measure;
      stage_first_ = step;
    }
    best_measure_ = std::min(best_measure_, measure);
  }
  const auto now = clock::now();
  const double since_print = std::chrono::duration<double>(now - last_print_).count();
  if (terminal_ ? since_print < 0.2 : (step < next_plain_step_ && since_print < 30.0)) return;
  last_print_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double rate = wall > 0 ? static_cast<double>(step) / wall : 0.0;
  std::int64_t left = total_ - step;
  char rule[96] = "";
  if (target_ > 0 && first_measure_ > 0) {
    // The stage's remaining steps as its stop rule's measure predicts them.
    const std::int64_t planned = std::max<std::int64_t>(stage_end_ - step, 0);
    const std::int64_t expect = steps_to_target(first_measure_, best_measure_,
                                                step - stage_first_, target_, planned);
    left -= planned - expect;
    std::snprintf(rule, sizeof rule, " (stop rule in ~%lld steps)", static_cast<long long>(expect));
  }
  const double eta = rate > 0 ? static_cast<double>(left) / rate : -1.0;
  char buf[384];
  std::snprintf(buf, sizeof buf, "[%s] step %lld/%lld  t = %.4g s  %.3g steps/s  ETA %s%s",
                stage.c_str(), static_cast<long long>(step), static_cast<long long>(total_), time,
                rate, human_seconds(eta).c_str(), rule);
  if (terminal_) {
    out_ << "\r\033[K" << buf << std::flush;
    line_open_ = true;
  } else {
    out_ << buf << '\n' << std::flush;
    while (next_plain_step_ <= step) next_plain_step_ += std::max<std::int64_t>(total_ / 10, 1);
  }
}

void Progress::note(const std::string& line) {
  if (line_open_) {
    out_ << "\r\033[K";
    line_open_ = false;
  }
  out_ << line << '\n' << std::flush;
}

void Progress::finish(std::int64_t step, double time) {
  const double wall = std::chrono::duration<double>(clock::now() - start_).count();
  char buf[256];
  std::snprintf(buf, sizeof buf, "done: %lld steps, t = %.6g s, wall %s (%.3g steps/s)",
                static_cast<long long>(step), time, human_seconds(wall).c_str(),
                wall > 0 ? static_cast<double>(step) / wall : 0.0);
  note(buf);
}

}  // namespace htmsph
