#pragma once
// The step as a oneTBB flow graph, assembled from kernel nodes that declare the fields
// they read and write. compile() checks the declarations and derives the edges:
//   - a node that reads a field runs after the earlier node that writes it (read after write);
//   - a node that writes a field runs after the earlier nodes that read it (write after read);
//   - two nodes writing the same field are rejected, unless the later one also reads it
//     (an update, ordered after the first); a blind second write would make the result
//     depend on the order the nodes happen to run in.
// "Earlier" is the order of add(): the assembly (engine/sim/assemble.cpp) is the one place
// that states it. Nodes with no path between them may run concurrently.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/state/fields.hpp"

namespace htmsph {

/// What a node sees of the step it runs in.
/// Physics a stage runs, as bits: a node tagged with some of these runs only in stages that
/// run all of its bits (a geostatic stage runs mechanics alone, a steady-flow stage no
/// mechanics).
enum PhysicsBit : std::uint32_t {
  physics_mechanics = 1u << 0,
  physics_fracture = 1u << 1,
  physics_seepage = 1u << 2,
  physics_heat = 1u << 3,
};

struct StepContext {
  std::int64_t step = 0;  // the step being taken (0-based, over the whole run)
  double time = 0;        // simulated time at the start of the step (s)
  double dt = 0;          // the step (s)
  std::uint32_t physics = ~0u;  // PhysicsBits of the stage
  std::size_t stage = 0;        // the stage's index
  // Subcycling: a node of `every` > 1 runs at the end of each window of `every` steps of
  // its stage (the stage's steps every - 1, 2 every - 1, ...) and at the stage's last step
  // (the window of the steps left), when `subcycle` holds; on every step otherwise (a
  // steady_flow stage: the fields advance in their own time).
  std::int64_t stage_step = -1;   // the step within its stage (0-based); -1: count `step`
  std::int64_t stage_steps = 0;   // the stage's planned steps (0: unbounded)
  bool subcycle = true;

  /// Whether `every` is due at this step.
  [[nodiscard]] bool due(std::int64_t every) const {
    if (every <= 1 || !subcycle) return true;
    if (stage_step < 0) return step % every == 0;
    return (stage_step + 1) % every == 0 || stage_step + 1 == stage_steps;
  }
  /// The steps an update of `every` due now stands for: `every`, the steps left at the
  /// stage's end, 1 where the stage does not subcycle.
  [[nodiscard]] std::int64_t window(std::int64_t every) const {
    if (every <= 1 || !subcycle) return 1;
    if (stage_step < 0) return every;
    const std::int64_t r = (stage_step + 1) % every;
    return r == 0 ? every : r;
  }
};

struct KernelNode {
  std::string name;
  std::vector<Field> reads;
  std::vector<Field> writes;
  std::int64_t every = 1;  // runs when StepContext::due(every) (subcycling)
  std::function<void(const StepContext&)> run;
  std::uint32_t physics = 0;  // PhysicsBits the node belongs to (0: runs in every stage)
};

/// A graph that cannot be assembled (conflicting declarations).
class GraphError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

class StepGraph {
 public:
  StepGraph();
  ~StepGraph();
  StepGraph(const StepGraph&) = delete;
  StepGraph& operator=(const StepGraph&) = delete;

  /// Add a node; only before compile().
  void add(KernelNode node);
  /// Check the declarations, derive and reduce the edges, build the tbb::flow nodes once.
  void compile();
  /// Fire the graph for one step and wait for it; rethrows the first exception of a node.
  void run(const StepContext& context);
  /// The same step with the nodes one after another in the order of add() (a topological
  /// order of the edges), `before` and `after` called around each node that runs: the
  /// check of the declarations (engine/sim/field_audit.hpp).
  void run_serial(const StepContext& context,
                  const std::function<void(const KernelNode&)>& before,
                  const std::function<void(const KernelNode&)>& after);

  [[nodiscard]] const std::vector<KernelNode>& nodes() const { return nodes_; }
  /// Edges (from, to) as node indices, transitively reduced; valid after compile().
  [[nodiscard]] const std::vector<std::pair<std::size_t, std::size_t>>& edges() const {
    return edges_;
  }
  /// Fields written by some node.
  [[nodiscard]] FieldSet written() const;
  /// The graph in Graphviz DOT: nodes with their reads/writes, edges labelled with the
  /// fields that order them.
  [[nodiscard]] std::string dot(const std::string& title = "step") const;

 private:
  struct Flow;
  std::vector<KernelNode> nodes_;
  std::vector<std::pair<std::size_t, std::size_t>> edges_;
  std::vector<std::vector<Field>> edge_fields_;
  std::unique_ptr<Flow> flow_;
  StepContext context_{};
};

}  // namespace htmsph
