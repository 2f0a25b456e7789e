// The step graph: declared reads/writes give the edges, conflicts are refused, subcycling,
// DOT output, exceptions from a node reach the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "engine/graph/step_graph.hpp"

using namespace htmsph;

namespace {

KernelNode node(std::string name, std::vector<Field> reads, std::vector<Field> writes,
                std::function<void(const StepContext&)> run = [](const StepContext&) {}) {
  return KernelNode{std::move(name), std::move(reads), std::move(writes), 1, std::move(run)};
}

bool has_edge(const StepGraph& g, std::size_t a, std::size_t b) {
  for (const auto& e : g.edges()) {
    if (e.first == a && e.second == b) return true;
  }
  return false;
}

}  // namespace

TEST(StepGraph, ReadAfterWriteOrdersNodes) {
  StepGraph g;
  g.add(node("deformation", {Field::displacement}, {Field::deformation}));
  g.add(node("stress", {Field::deformation}, {Field::stress}));
  g.add(node("forces", {Field::stress}, {Field::force}));
  g.compile();
  ASSERT_EQ(g.edges().size(), 2u);
  EXPECT_TRUE(has_edge(g, 0, 1));
  EXPECT_TRUE(has_edge(g, 1, 2));
}

TEST(StepGraph, WriteAfterReadOrdersNodes) {
  StepGraph g;
  g.add(node("reader", {Field::temperature}, {Field::conductivity}));
  g.add(node("heat", {}, {Field::temperature}));
  g.compile();
  EXPECT_TRUE(has_edge(g, 0, 1));
}

TEST(StepGraph, IndependentNodesHaveNoEdge) {
  StepGraph g;
  g.add(node("seepage", {Field::pore_pressure}, {Field::water_velocity}));
  g.add(node("heat_conduction", {Field::temperature}, {Field::conductivity}));
  g.compile();
  EXPECT_TRUE(g.edges().empty());
}

TEST(StepGraph, EdgesAreTransitivelyReduced) {
  StepGraph g;
  g.add(node("a", {}, {Field::displacement}));
  g.add(node("b", {Field::displacement}, {Field::deformation}));
  g.add(node("c", {Field::displacement, Field::deformation}, {Field::stress}));
  g.compile();
  EXPECT_TRUE(has_edge(g, 0, 1));
  EXPECT_TRUE(has_edge(g, 1, 2));
  EXPECT_FALSE(has_edge(g, 0, 2));  // implied by a -> b -> c
}

TEST(StepGraph, BlindDoubleWriteIsRejected) {
  StepGraph g;
  g.add(node("integrate", {Field::force}, {Field::velocity}));
  g.add(node("boundary", {}, {Field::velocity}));
  try {
    g.compile();
    FAIL() << "expected a GraphError";
  } catch (const GraphError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'integrate'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'boundary'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'velocity'"), std::string::npos) << msg;
  }
}

TEST(StepGraph, UpdateAfterWriteIsOrdered) {
  StepGraph g;
  g.add(node("integrate", {Field::force}, {Field::velocity}));
  g.add(node("boundary", {Field::velocity}, {Field::velocity}));
  ASSERT_NO_THROW(g.compile());
  EXPECT_TRUE(has_edge(g, 0, 1));
}

TEST(StepGraph, RejectsBadNodes) {
  StepGraph g;
  g.add(node("a", {}, {}));
  EXPECT_THROW(g.add(node("a", {}, {})), GraphError);
  KernelNode bad = node("b", {}, {});
  bad.every = 0;
  EXPECT_THROW(g.add(bad), GraphError);
  KernelNode empty{"c", {}, {}, 1, nullptr};
  EXPECT_THROW(g.add(empty), GraphError);
  g.compile();
  EXPECT_THROW(g.add(node("d", {}, {})), GraphError);
}

TEST(StepGraph, RunsInDependencyOrderEveryStep) {
  std::mutex m;
  std::vector<std::string> log;
  auto logger = [&](const char* name) {
    return [&, name](const StepContext&) {
      std::lock_guard<std::mutex> lock(m);
      log.emplace_back(name);
    };
  };
  StepGraph g;
  g.add(node("first", {}, {Field::displacement}, logger("first")));
  g.add(node("second", {Field::displacement}, {Field::deformation}, logger("second")));
  g.add(node("third", {Field::deformation}, {Field::stress}, logger("third")));
  g.compile();
  for (int step = 0; step < 50; ++step) g.run(StepContext{step, 0.0, 1.0});
  ASSERT_EQ(log.size(), 150u);
  for (std::size_t s = 0; s < 50; ++s) {
    EXPECT_EQ(log[3 * s], "first");
    EXPECT_EQ(log[3 * s + 1], "second");
    EXPECT_EQ(log[3 * s + 2], "third");
  }
}

TEST(StepGraph, SubcycledNodeRunsEveryNSteps) {
  int runs = 0;
  std::vector<std::int64_t> steps;
  StepGraph g;
  KernelNode heat = node("heat", {}, {Field::temperature}, [&](const StepContext& c) {
    ++runs;
    steps.push_back(c.step);
  });
  heat.every = 4;
  g.add(heat);
  for (std::int64_t s = 0; s < 10; ++s) g.run(StepContext{s, 0.0, 1.0});
  EXPECT_EQ(runs, 3);
  EXPECT_EQ(steps, (std::vector<std::int64_t>{0, 4, 8}));
}

TEST(StepGraph, IndependentNodesMayRunConcurrently) {
  // Two independent nodes that wait for each other finish only if run concurrently; with a
  // single worker they would deadlock, so bound the wait and only assert both ran.
  std::atomic<int> started{0};
  auto body = [&](const StepContext&) {
    started.fetch_add(1);
    for (int i = 0; i < 2000 && started.load() < 2; ++i) std::this_thread::yield();
  };
  StepGraph g;
  g.add(node("left", {}, {Field::pore_pressure}, body));
  g.add(node("right", {}, {Field::temperature}, body));
  g.run(StepContext{});
  EXPECT_EQ(started.load(), 2);
}

TEST(StepGraph, ExceptionInNodeReachesCallerAndGraphStaysUsable) {
  int calls = 0;
  StepGraph g;
  g.add(node("fails_at_3", {}, {Field::clock}, [&](const StepContext& c) {
    ++calls;
    if (c.step == 3) throw std::runtime_error("boom at step 3");
  }));
  for (std::int64_t s = 0; s < 3; ++s) g.run(StepContext{s, 0.0, 1.0});
  EXPECT_THROW(g.run(StepContext{3, 0.0, 1.0}), std::runtime_error);
  g.run(StepContext{4, 0.0, 1.0});
  EXPECT_EQ(calls, 5);
}

TEST(StepGraph, DotListsNodesFieldsAndEdges) {
  StepGraph g;
  g.add(node("deformation", {Field::displacement}, {Field::deformation}));
  KernelNode heat = node("heat", {Field::deformation}, {Field::temperature});
  heat.every = 10;
  g.add(heat);
  g.compile();
  const std::string dot = g.dot("test");
  EXPECT_NE(dot.find("digraph \"test\""), std::string::npos);
  EXPECT_NE(dot.find("deformation\\nreads: displacement\\nwrites: deformation"), std::string::npos)
      << dot;
  EXPECT_NE(dot.find("heat (every 10)"), std::string::npos) << dot;
  EXPECT_NE(dot.find("n0 -> n1 [label=\"deformation\"]"), std::string::npos) << dot;
  EXPECT_EQ(dot.back(), '\n');
}
