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

void Progress::update(const std::string& stage, std::int64_t step, double time) {
  const auto now = clock::now();
  const double since_print = std::chrono::duration<double>(now - last_print_).count();
  if (terminal_ ? since_print < 0.2 : (step < next_plain_step_ && since_print < 30.0)) return;
  last_print_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double rate = wall > 0 ? static_cast<double>(step) / wall : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - step) / rate : -1.0;
  char buf[256];
  std::snprintf(buf, sizeof buf, "[%s] step %lld/%lld  t = %.4g s  %.3g steps/s  ETA %s",
                stage.c_str(), static_cast<long long>(step), static_cast<long long>(total_), time,
                rate, human_seconds(eta).c_str());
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
