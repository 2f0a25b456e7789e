#pragma once
// A simulation driven by an embedding program (the C API, the Python module): advanced by a
// number of steps, to a time or to the end, paused between steps with its fields readable and
// writable in place. Simulation::run keeps the stage machine; it runs on a worker thread that
// waits in RunOptions::after_step while the program holds control, so a paused run computes
// bitwise what an uninterrupted run computes.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/simulation.hpp"

namespace htmsph {

/// A call the run's state does not allow (advancing a run that ended or failed, a monitor
/// table before the end).
class EmbedStateError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

struct EmbedOptions {
  std::filesystem::path out_dir = "out";
  int threads = 0;               // 0: all cores
  std::ostream* log = nullptr;   // progress and notes; nullptr: silent
};

/// A particle field in place: its components, each `length` values (structure of arrays).
struct FieldView {
  std::string name;
  std::vector<std::vector<double>*> components;
  [[nodiscard]] std::size_t length() const {
    return components.empty() ? 0 : components.front()->size();
  }
};

class EmbeddedRun {
 public:
  EmbeddedRun(Scene scene, EmbedOptions options);
  /// A run paused between steps ends as a stop request (checkpoint and frame written).
  ~EmbeddedRun();
  EmbeddedRun(const EmbeddedRun&) = delete;
  EmbeddedRun& operator=(const EmbeddedRun&) = delete;

  /// Advance by `steps` steps, until the time reaches `time` (s, within rounding), or to the
  /// end; each returns early where the run ends. Rethrows what the run threw (RunError,
  /// ResultFileError, CheckpointError); EmbedStateError once it has ended or failed.
  void step(std::int64_t steps);
  void run_to(double time);
  void run_to_end();

  [[nodiscard]] bool finished() const;
  [[nodiscard]] std::int64_t steps() const;
  [[nodiscard]] double time() const;
  [[nodiscard]] std::size_t particles() const;
  [[nodiscard]] const std::filesystem::path& result_path() const { return result_; }
  [[nodiscard]] Simulation& simulation() { return *sim_; }
  /// Of the finished run.
  [[nodiscard]] const RunSummary& summary() const { return summary_; }

  /// Fields named as in the result file (u v sigma p T D vw kappa), plus X and volume.
  /// Throws std::invalid_argument for a name not known or not held by the scene's physics.
  FieldView field(const std::string& name);
  /// The fields of field() this scene holds.
  [[nodiscard]] std::vector<std::string> field_names() const;

  struct MonitorInfo {
    std::string name;
    std::vector<std::string> columns;
  };
  [[nodiscard]] const std::vector<MonitorInfo>& monitors() const { return monitors_; }
  /// A monitor's columns sampled from the current state. Throws std::invalid_argument for an
  /// unknown monitor.
  std::vector<double> sample_monitor(const std::string& name);
  /// The recorded rows (time, step, columns) of a finished run, row-major; EmbedStateError
  /// before the end.
  std::vector<double> monitor_table(const std::string& name);

 private:
  enum class Phase { idle, running, paused, done };
  void advance(std::int64_t target_step, double target_time);
  [[nodiscard]] bool reached() const;  // with mutex_ held
  void after_step();                   // the worker thread, between steps
  std::size_t monitor_index(const std::string& name) const;

  std::unique_ptr<Simulation> sim_;
  EmbedOptions options_;
  std::filesystem::path result_;
  std::vector<MonitorInfo> monitors_;
  RunSummary summary_;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  Phase phase_ = Phase::idle;
  bool cancel_ = false;
  std::int64_t target_step_ = 0;
  double target_time_ = 0;
  std::exception_ptr error_;
  bool failed_ = false;
  std::string failure_;
  std::atomic<int> stop_{0};
  std::thread worker_;
};

}  // namespace htmsph
