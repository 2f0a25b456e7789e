#pragma once
// The check of the step graph's declarations (engine/graph/step_graph.hpp): around each
// node, every field the node does not declare is poisoned (floating-point arrays with a NaN
// pattern, flags with 0) and restored after it, and every field it does not declare as a
// write is compared before and after. A node that writes an undeclared field, or one it
// declares as read only, fails with a GraphError naming both; one that reads an undeclared
// field computes from the poison, which a comparison with an ordinary run shows
// (tests/test_graph_audit.cpp runs every shipped scene both ways).
#include <cstddef>
#include <span>
#include <vector>

#include "engine/graph/step_graph.hpp"
#include "engine/sim/sim_state.hpp"

namespace htmsph {

class FieldAudit {
 public:
  explicit FieldAudit(SimState& state) : state_(state) {}
  /// Before `node` runs: keep every field's bytes, poison the undeclared ones.
  void before(const KernelNode& node);
  /// After it: check what it wrote against its declarations (GraphError), then restore the
  /// poisoned fields.
  void after(const KernelNode& node);

 private:
  enum class Poison { none, nan64, nan32, zero };
  struct Array {
    std::span<std::byte> bytes;
    Poison poison;
  };
  [[nodiscard]] std::vector<Array> arrays(Field f) const;

  SimState& state_;
  std::vector<std::vector<std::byte>> saved_;  // per field, all its arrays' bytes
};

}  // namespace htmsph
