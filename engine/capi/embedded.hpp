#pragma once
// A simulation driven by an embedding program (the C API, the Python module): advanced by a
// number of steps, to a time or to the end, paused between steps with its fields readable and
// writable in place. Simulation::run keeps the stage machine; it runs on a worker thread that
// waits in RunOptions::after_step while the program holds control, so a paused run computes
// bitwise what an uninterrupted run computes.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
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

/// An advance that ended because AdvanceHooks::interrupted asked for a stop: the run has
/// stopped as the command line's Ctrl-C stops it (checkpoint and frame written).
class EmbedInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What an advance (step, run_to, run_to_end) does on the calling thread while it waits.
struct AdvanceHooks {
  /// Polled every `poll` while the run computes; true asks the run to stop at its next step
  /// boundary as the command line's Ctrl-C does (a checkpoint, a frame of the current state,
  /// the monitors). The advance waits for the stop, then throws EmbedInterrupted. Must not
  /// throw.
  std::function<bool()> interrupted;
  std::chrono::milliseconds poll{50};
  /// With `every` > 0: called with the run paused after every step whose number (steps())
  /// is a multiple of `every`; it may read and write fields. false ends the advance there
  /// (the run stays paused); what it throws ends the advance too and propagates.
  std::function<bool()> on_step;
  std::int64_t every = 0;
};

/// Where the run stands after its latest step (Simulation's StepStatus and the clock).
struct EmbedStatus {
  std::int64_t step = 0;
  double time = 0;                  // s
  std::size_t stage = 0;            // the latest step's stage (0 before the first step)
  std::string stage_name;
  std::int64_t stage_step = 0;      // steps that stage has taken
  std::int64_t stage_steps = 0;     // steps planned for it (0 before the first step)
  double dt = 0;                    // s, the latest step's (0 before the first step)
  std::optional<double> residual;   // where the stage has a stop rule (StepStatus::residual)
};

struct EmbedOptions {
  std::filesystem::path out_dir = "out";
  int threads = 0;               // 0: all cores
  std::ostream* log = nullptr;   // progress and notes; nullptr: silent
};

/// A particle field in place: its components, each `length` values (structure of arrays).
/// The components of every field lie one after another in one allocation (component c at
/// components[0].data() + c length; state/column.hpp), so that the field is also a
/// length x k array in column-major order.
struct FieldView {
  std::string name;
  std::vector<std::span<double>> components;
  [[nodiscard]] std::size_t length() const {
    return components.empty() ? 0 : components.front().size();
  }
};

class EmbeddedRun {
 public:
  EmbeddedRun(Scene scene, EmbedOptions options);
  /// close(true) where it was not closed: a run paused between steps ends as a stop request
  /// (checkpoint and frame written). Reports nothing.
  ~EmbeddedRun();
  EmbeddedRun(const EmbeddedRun&) = delete;
  EmbeddedRun& operator=(const EmbeddedRun&) = delete;

  /// Advance by `steps` steps, until the time reaches `time` (s, within rounding), or to the
  /// end; each returns early where the run ends. Rethrows what the run threw (RunError,
  /// ResultFileError, CheckpointError); EmbedStateError once it has ended, failed or been
  /// closed; EmbedInterrupted where hooks.interrupted stopped it.
  void step(std::int64_t steps, const AdvanceHooks& hooks = {});
  void run_to(double time, const AdvanceHooks& hooks = {});
  void run_to_end(const AdvanceHooks& hooks = {});
  /// End the run now: one paused between steps ends as a stop request, with a checkpoint
  /// (htmsph run --resume goes on from it) where `checkpoint`, else with only the frame of
  /// the current state, the monitors and the links; one paused after the run's very last
  /// step finishes instead. A run never advanced writes nothing. Later advances throw
  /// EmbedStateError; fields stay readable. Rethrows what the run threw while it stopped.
  void close(bool checkpoint);

  /// Ended at the end of its last stage.
  [[nodiscard]] bool finished() const;
  /// Ended early by a stop (close, an interrupt); resumable where it wrote a checkpoint.
  [[nodiscard]] bool stopped() const;
  /// "new" (never advanced), "paused", "running" (advancing on another thread), "finished",
  /// "stopped", "failed" or "closed" (closed before it began).
  [[nodiscard]] std::string state() const;
  [[nodiscard]] std::int64_t steps() const;
  [[nodiscard]] double time() const;
  [[nodiscard]] EmbedStatus status() const;
  [[nodiscard]] std::size_t particles() const;
  [[nodiscard]] const std::filesystem::path& result_path() const { return result_; }
  [[nodiscard]] Simulation& simulation() { return *sim_; }
  [[nodiscard]] const Simulation& simulation() const { return *sim_; }
  /// Of the finished run.
  [[nodiscard]] const RunSummary& summary() const { return summary_; }

  /// Fields named as in the result file (u v sigma p T D vw kappa), plus X and volume.
  /// Throws std::invalid_argument for a name not known or not held by the scene's physics.
  FieldView field(const std::string& name);
  /// The fields of field() this scene holds.
  [[nodiscard]] std::vector<std::string> field_names() const;
  /// The current positions X + u (X without mechanics), row-major n x 2.
  [[nodiscard]] std::vector<double> positions() const;

  /// The scene's regions (the built-in all, left, right, bottom, top, wall:HOLE, hole:HOLE,
  /// then its [[region]]s), materials and stages, by name.
  [[nodiscard]] const std::vector<std::string>& region_names() const;
  [[nodiscard]] std::vector<std::string> material_names() const;
  [[nodiscard]] std::vector<std::string> stage_names() const;
  /// 1 for each particle of region / material `name`; std::invalid_argument for an unknown
  /// name (the message lists the scene's).
  [[nodiscard]] std::vector<std::uint8_t> region_mask(const std::string& name) const;
  [[nodiscard]] std::vector<std::uint8_t> material_mask(const std::string& name) const;
  /// 1 for each particle whose `field` (p or T) the stage of the latest step holds at a
  /// fixed value (all 0 before the first step); std::invalid_argument for another field or
  /// one the physics lacks.
  [[nodiscard]] std::vector<std::uint8_t> held_mask(const std::string& field) const;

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
  void advance(std::int64_t target_step, double target_time, const AdvanceHooks& hooks);
  /// Run until step `target_step` or time `target_time`: true where it paused there, false
  /// where the run ended; throws as advance does.
  bool advance_to(std::int64_t target_step, double target_time, const AdvanceHooks& hooks);
  /// With mutex_ held: whether the state has reached the step / the time.
  [[nodiscard]] bool reached(std::int64_t target_step, double target_time) const;
  void after_step();                        // the worker thread, between steps
  void request_stop(bool checkpoint);       // with mutex_ held
  void rethrow_failure(std::unique_lock<std::mutex>& lock);  // with mutex_ held, at done
  void require_not_running() const;
  std::size_t monitor_index(const std::string& name) const;

  std::unique_ptr<Simulation> sim_;
  EmbedOptions options_;
  std::filesystem::path result_;
  std::vector<MonitorInfo> monitors_;
  RunSummary summary_;

  // The worker's options: run() holds a reference, and reads stop_checkpoint when it stops;
  // request_stop changes that only while the run is paused.
  RunOptions run_options_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  Phase phase_ = Phase::idle;
  EmbedStatus status_;   // updated by the worker between steps, under mutex_
  bool cancel_ = false;  // stop_ is set: no more pauses, the run ends at a step boundary
  bool closed_ = false;
  std::int64_t target_step_ = 0;
  double target_time_ = 0;
  std::exception_ptr error_;
  bool failed_ = false;
  std::string failure_;
  std::atomic<int> stop_{0};
  std::thread worker_;
};

}  // namespace htmsph
