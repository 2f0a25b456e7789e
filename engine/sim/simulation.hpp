#pragma once
// A simulation built from a scene: particles, links and the step graph, run stage by stage
// with frames and monitors written to a result directory. What the command line and
// embedding programs call.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/graph/step_graph.hpp"
#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"

namespace htmsph {

class MechanicsModel;
class FractureModel;
class ThermalModel;
class SeepageModel;
struct CheckpointData;
struct RunPosition;
struct FrameScalar;

struct RunOptions {
  std::filesystem::path out_dir = "out";
  int threads = 0;               // 0: all cores
  std::ostream* log = nullptr;   // progress and notes; nullptr: silent
  bool terminal = false;         // progress line rewritten in place
  /// Continue from this checkpoint (find_checkpoint) instead of starting: out_dir is the run
  /// directory it came from. The checkpoint's scene must be this simulation's.
  const CheckpointData* resume = nullptr;
  /// Non-zero asks the run to stop (a signal handler sets it): at the next step boundary it
  /// writes a checkpoint, a frame of the current state and the monitors, and returns with
  /// RunSummary::stopped.
  const std::atomic<int>* stop = nullptr;
  /// Whether a stop writes its checkpoint (false: only the frame, the monitors and the links;
  /// the run cannot be resumed from where it stopped). Read when the stop happens: an
  /// embedding program that owns these options may change it while the run is paused.
  bool stop_checkpoint = true;
  /// Called after every step, once its frame and monitor samples are written: an embedding
  /// program (engine/capi) pauses the run here, reads and writes fields, or sets `stop`.
  std::function<void()> after_step = nullptr;
};

struct RunSummary {
  std::int64_t steps = 0;
  double time = 0;               // s
  std::int64_t frames = 0;
  double wall_seconds = 0;
  std::vector<std::int64_t> stage_steps;  // steps each stage took (a stop rule may end it early)
  std::filesystem::path result;  // DIR/run.h5
  bool stopped = false;          // ended early by RunOptions::stop; resumable
  std::int64_t checkpoints = 0;  // checkpoints written by this run
  std::filesystem::path checkpoint;  // the latest of them
  double guard_seconds = 0;      // wall time of the stability guards' checks
  // The energy balance of the interval checks (docs/CHECKPOINT.md): (energy growth - work
  // done) / the energies' scale, the largest and the latest seen (0 without checks).
  double energy_excess_max = 0;
  double energy_excess_last = 0;
};

/// Where a run stands after its latest step (Simulation::step_status), for the program that
/// RunOptions::after_step hands control to.
struct StepStatus {
  std::size_t stage = 0;          // index into Scene::stages of the latest step's stage
  std::int64_t stage_step = 0;    // steps that stage has taken (0 before the first step)
  std::int64_t stage_steps = 0;   // steps planned for it (a stop rule may end it sooner)
  double dt = 0;                  // s, the latest step's (0 before the first step)
  /// The mechanics' relative residual after the latest step, where that step moved the rock
  /// and its stage has a stop rule (the figure the rule compares); empty otherwise.
  std::optional<double> residual;
};

/// Builds a simulation's links from the particles' reference positions and areas: by
/// default build_links; a sweep's cases pass a cache of them (engine/sweep/link_cache.hpp),
/// which must return what build_links returns for the same inputs.
using LinkBuilder = std::function<Links(std::span<const double> X, std::span<const double> Y,
                                        std::span<const double> area, const LinkOptions& options)>;

class Simulation {
 public:
  /// Discretise the scene, build the links and the step graph. With `build_particles`
  /// false only the graph is assembled (for `htmsph graph`). `links`, when given, builds
  /// the links instead of build_links.
  explicit Simulation(Scene scene, bool build_particles = true, const LinkBuilder& links = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Run every stage; write DIR/run.h5, DIR/run.xdmf, DIR/monitors/*.csv and the scene's
  /// checkpoints under DIR/checkpoints. Throws RunError when the run diverges (the frames
  /// written so far and the last good state's frame stay in the file), CheckpointError for
  /// a checkpoint that cannot be resumed, ResultFileError for files that cannot be written.
  RunSummary run(const RunOptions& options);

  [[nodiscard]] const Scene& scene() const { return scene_; }
  [[nodiscard]] const SimState& state() const { return state_; }
  /// The state, to set initial conditions the scene format cannot express (an embedding
  /// program's initial velocity field, a test's perturbation) before run().
  [[nodiscard]] SimState& mutable_state() { return state_; }
  /// The mechanics model (null without physics.mechanics).
  [[nodiscard]] const MechanicsModel* mechanics() const { return mechanics_.get(); }
  /// The fracture model (null without physics.fracture).
  [[nodiscard]] const FractureModel* fracture() const { return fracture_.get(); }
  /// The thermal model (null without physics.heat).
  [[nodiscard]] const ThermalModel* thermal() const { return thermal_.get(); }
  /// The seepage model (null without physics.seepage).
  [[nodiscard]] const SeepageModel* seepage() const { return seepage_.get(); }
  [[nodiscard]] const StepGraph& graph() const { return graph_; }
  /// A study hook (htmsph validate --stability), before run(): divide every particle's heat
  /// capacity rho c V by `heat` and its seepage capacity S V by `seepage` (factors > 0; 1
  /// leaves it). An explicit diffusion update then runs at that factor times the step its
  /// stable limit allows, exactly as a larger dt would (the scene format refuses one). It
  /// changes the physics (the diffusivities grow by the factors): for such studies only.
  /// Throws std::invalid_argument for a factor that is not finite and > 0.
  void scale_capacities(double heat, double seepage);
  /// A test hook, before run(): run every step's nodes one after another with the check of
  /// their declared reads and writes (engine/sim/field_audit.hpp); a node that writes what
  /// it does not declare stops the run with a GraphError. Many times slower.
  /// With `only` the check covers that node alone (to find the node a difference comes from).
  void audit_declarations(bool on, std::string only = {}) {
    audit_ = on;
    audit_only_ = std::move(only);
  }
  /// Where the run stands after its latest step; read it from RunOptions::after_step (or
  /// when run() has returned), not while a step computes.
  [[nodiscard]] const StepStatus& step_status() const { return status_; }
  /// From RunOptions::after_step: the next step first puts the pore pressures and
  /// temperatures that its stage holds (fixed-value boundary conditions) back on their
  /// particles, so that a write over them between steps does not outlast the step. A step
  /// that begins a stage holds that stage's values anyway.
  void hold_fixed_values() { rehold_ = true; }
  /// Lines worth telling the user before a run (physics without kernels, ...).
  [[nodiscard]] const std::vector<std::string>& notes() const { return notes_; }

 private:
  Scene scene_;
  Scene mechanics_scene_;  // scene_ with the stress coupling switches applied (active_coupling.hpp)
  SimState state_;
  std::unique_ptr<MechanicsModel> mechanics_;
  std::unique_ptr<FractureModel> fracture_;
  std::unique_ptr<ThermalModel> thermal_;
  std::unique_ptr<SeepageModel> seepage_;
  StepGraph graph_;
  std::vector<std::string> notes_;
  bool audit_ = false;
  std::string audit_only_;
  StepStatus status_;
  bool rehold_ = false;  // hold_fixed_values() asked: hold them before the next step

  // engine/sim/checkpointing.cpp
  [[nodiscard]] CheckpointData capture(const RunPosition& position);
  RunPosition restore(const CheckpointData& data);

  // engine/sim/run_loop.cpp: the parts of run(), over the state of one run
  struct Run;
  void begin_run(Run& r, int threads, std::int64_t total_steps);
  void open_result(Run& r, int threads);
  [[nodiscard]] std::vector<FrameScalar> frame_scalars(const Run& r) const;
  void begin_stage(Run& r, std::size_t s);
  /// The fixed pore pressures and temperatures of stage `s` (the current one) on their
  /// particles again.
  void hold_fixed(std::size_t s);
  void run_stage(Run& r, std::size_t s);
  void end_stage(Run& r, std::size_t s, std::int64_t taken, bool moves);
  void check_guards(Run& r, bool moves);
  /// At a step boundary: stop when asked (true), else write a checkpoint when due.
  bool step_boundary(Run& r, std::size_t stage, std::int64_t stage_step);
  void write_checkpoint_at(Run& r, std::size_t stage, std::int64_t stage_step);
  void stop_here(Run& r, std::size_t stage, std::int64_t stage_step);
  void report_totals(Run& r) const;
};

}  // namespace htmsph
