#include "engine/graph/step_graph.hpp"

#include <tbb/flow_graph.h>

#include <algorithm>
#include <sstream>

namespace htmsph {

namespace {

bool contains(const std::vector<Field>& fields, Field f) {
  return std::find(fields.begin(), fields.end(), f) != fields.end();
}

/// The fields that order `a` before `b` (a added earlier): b reads what a writes, b writes
/// what a reads, or b updates what a writes.
std::vector<Field> ordering_fields(const KernelNode& a, const KernelNode& b) {
  std::vector<Field> out;
  for (int i = 0; i < field_count; ++i) {
    const auto f = static_cast<Field>(i);
    const bool raw = contains(a.writes, f) && (contains(b.reads, f) || contains(b.writes, f));
    const bool war = contains(a.reads, f) && contains(b.writes, f);
    if (raw || war) out.push_back(f);
  }
  return out;
}

std::string join(const std::vector<Field>& fields) {
  std::string s;
  for (const Field f : fields) {
    if (!s.empty()) s += ", ";
    s += field_name(f);
  }
  return s;
}

}  // namespace

struct StepGraph::Flow {
  tbb::flow::graph graph;
  tbb::flow::broadcast_node<tbb::flow::continue_msg> start{graph};
  std::vector<std::unique_ptr<tbb::flow::continue_node<tbb::flow::continue_msg>>> nodes;
};

StepGraph::StepGraph() = default;
StepGraph::~StepGraph() = default;

void StepGraph::add(KernelNode node) {
  if (flow_) throw GraphError("kernel '" + node.name + "' added after the graph was compiled");
  if (node.name.empty()) throw GraphError("a kernel node needs a name");
  if (node.every < 1) {
    throw GraphError("kernel '" + node.name + "': every = " + std::to_string(node.every) +
                     " (allowed: >= 1)");
  }
  if (!node.run) throw GraphError("kernel '" + node.name + "' has no body");
  for (const auto& other : nodes_) {
    if (other.name == node.name) throw GraphError("two kernels are named '" + node.name + "'");
  }
  nodes_.push_back(std::move(node));
}

void StepGraph::compile() {
  if (flow_) return;
  const std::size_t n = nodes_.size();

  // Write-write: allowed only as an update (the later node reads what it writes).
  for (std::size_t b = 0; b < n; ++b) {
    for (std::size_t a = 0; a < b; ++a) {
      for (const Field f : nodes_[b].writes) {
        if (contains(nodes_[a].writes, f) && !contains(nodes_[b].reads, f)) {
          throw GraphError("kernels '" + nodes_[a].name + "' and '" + nodes_[b].name +
                           "' both write field '" + std::string(field_name(f)) +
                           "'; the later one must also read it (an update) or one must go");
        }
      }
    }
  }

  // All ordering pairs, then a transitive reduction: an edge a->b is dropped when b is
  // reachable from a through another node. Nodes are in topological order by construction.
  std::vector<std::vector<char>> order(n, std::vector<char>(n, 0));
  std::vector<std::vector<std::vector<Field>>> why(n, std::vector<std::vector<Field>>(n));
  for (std::size_t b = 0; b < n; ++b) {
    for (std::size_t a = 0; a < b; ++a) {
      why[a][b] = ordering_fields(nodes_[a], nodes_[b]);
      order[a][b] = why[a][b].empty() ? 0 : 1;
    }
  }
  // reach[a][b]: a path a -> ... -> b of length >= 1.
  std::vector<std::vector<char>> reach = order;
  for (std::size_t a = n; a-- > 0;) {
    for (std::size_t m = a + 1; m < n; ++m) {
      if (!order[a][m]) continue;
      for (std::size_t b = m + 1; b < n; ++b) {
        if (reach[m][b]) reach[a][b] = 1;
      }
    }
  }
  edges_.clear();
  edge_fields_.clear();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      if (!order[a][b]) continue;
      bool indirect = false;
      for (std::size_t m = a + 1; m < b && !indirect; ++m) {
        indirect = reach[a][m] && reach[m][b];
      }
      if (!indirect) {
        edges_.emplace_back(a, b);
        edge_fields_.push_back(why[a][b]);
      }
    }
  }

  flow_ = std::make_unique<Flow>();
  for (std::size_t i = 0; i < n; ++i) {
    KernelNode* node = &nodes_[i];
    const StepContext* ctx = &context_;
    flow_->nodes.push_back(std::make_unique<tbb::flow::continue_node<tbb::flow::continue_msg>>(
        flow_->graph, [node, ctx](const tbb::flow::continue_msg&) {
          if (ctx->due(node->every) && (node->physics & ctx->physics) == node->physics) {
            node->run(*ctx);
          }
          return tbb::flow::continue_msg();
        }));
  }
  std::vector<char> has_pred(n, 0);
  for (const auto& [a, b] : edges_) {
    tbb::flow::make_edge(*flow_->nodes[a], *flow_->nodes[b]);
    has_pred[b] = 1;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!has_pred[i]) tbb::flow::make_edge(flow_->start, *flow_->nodes[i]);
  }
}

void StepGraph::run(const StepContext& context) {
  if (!flow_) compile();
  context_ = context;
  flow_->start.try_put(tbb::flow::continue_msg());
  try {
    flow_->graph.wait_for_all();
  } catch (...) {
    flow_->graph.reset();
    throw;
  }
}

void StepGraph::run_serial(const StepContext& context,
                           const std::function<void(const KernelNode&)>& before,
                           const std::function<void(const KernelNode&)>& after) {
  if (!flow_) compile();
  for (const KernelNode& node : nodes_) {
    if (!context.due(node.every) || (node.physics & context.physics) != node.physics) {
      continue;
    }
    before(node);
    node.run(context);
    after(node);
  }
}

FieldSet StepGraph::written() const {
  FieldSet s;
  for (const auto& node : nodes_) {
    for (const Field f : node.writes) s |= f;
  }
  return s;
}

std::string StepGraph::dot(const std::string& title) const {
  std::ostringstream out;
  out << "digraph \"" << title << "\" {\n"
      << "  rankdir=TB;\n  node [shape=box, fontname=\"Helvetica\", fontsize=10];\n"
      << "  edge [fontname=\"Helvetica\", fontsize=8];\n";
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const auto& node = nodes_[i];
    out << "  n" << i << " [label=\"" << node.name;
    if (node.every > 1) out << " (every " << node.every << ")";
    if (node.physics != 0) {  // the stages it runs in
      const char* names[] = {"mechanics", "fracture", "seepage", "heat"};
      out << " [";
      bool first = true;
      for (int b = 0; b < 4; ++b) {
        if ((node.physics >> b) & 1u) {
          out << (first ? "" : "+") << names[b];
          first = false;
        }
      }
      out << "]";
    }
    out << "\\nreads: " << (node.reads.empty() ? "-" : join(node.reads))
        << "\\nwrites: " << (node.writes.empty() ? "-" : join(node.writes)) << "\"];\n";
  }
  // Edges exist once compile() has run.
  if (flow_) {
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      out << "  n" << edges_[e].first << " -> n" << edges_[e].second << " [label=\""
          << join(edge_fields_[e]) << "\"];\n";
    }
  }
  out << "}\n";
  return out.str();
}

}  // namespace htmsph
