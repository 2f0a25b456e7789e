#pragma once
// A simulation built from a scene: particles, links and the step graph, run stage by stage
// with frames and monitors written to a result directory. What the command line and
// embedding programs call.
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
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

struct RunOptions {
  std::filesystem::path out_dir = "out";
  int threads = 0;               // 0: all cores
  std::ostream* log = nullptr;   // progress and notes; nullptr: silent
  bool terminal = false;         // progress line rewritten in place
};

struct RunSummary {
  std::int64_t steps = 0;
  double time = 0;               // s
  std::int64_t frames = 0;
  double wall_seconds = 0;
  std::vector<std::int64_t> stage_steps;  // steps each stage took (a stop rule may end it early)
  std::filesystem::path result;  // DIR/run.h5
};

class Simulation {
 public:
  /// Discretise the scene, build the links and the step graph. With `build_particles`
  /// false only the graph is assembled (for `htmsph graph`).
  explicit Simulation(Scene scene, bool build_particles = true);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Run every stage; write DIR/run.h5, DIR/run.xdmf, DIR/monitors/*.csv.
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
  /// Lines worth telling the user before a run (physics without kernels, ...).
  [[nodiscard]] const std::vector<std::string>& notes() const { return notes_; }

 private:
  Scene scene_;
  SimState state_;
  std::unique_ptr<MechanicsModel> mechanics_;
  std::unique_ptr<FractureModel> fracture_;
  std::unique_ptr<ThermalModel> thermal_;
  std::unique_ptr<SeepageModel> seepage_;
  StepGraph graph_;
  std::vector<std::string> notes_;
};

}  // namespace htmsph
