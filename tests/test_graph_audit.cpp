// The step graph's declarations against what the node bodies touch (engine/sim/field_audit.hpp):
// every shipped scene, a few steps a stage, run once as usual and once with each node's
// undeclared fields poisoned around it. A node that writes an undeclared field (or one it
// declares as read only) stops the audited run with a GraphError; one that reads an
// undeclared field computes from the poison, and the two runs' states then differ. Equal to
// the bit is the pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <type_traits>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include "engine/graph/step_graph.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/field_audit.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/simulation.hpp"
#include "sim_test_support.hpp"

namespace htmsph {
namespace {

namespace fs = std::filesystem;

/// The shipped scenes (not the sweep files), relative to scenarios/.
std::vector<std::string> shipped_scenes() {
  std::vector<std::string> out;
  const fs::path root = fs::path(HTMSPH_SOURCE_DIR) / "scenarios";
  for (const test::ShippedFile& f : test::shipped_files()) {
    if (!f.sweep) out.push_back(fs::relative(f.path, root).string());
  }
  return out;
}

/// Three steps a stage, no frames but the stages' last; `extra` overrides after those.
std::unique_ptr<Simulation> reduced(const fs::path& file, const std::vector<std::string>& extra = {}) {
  const Scene full = load_scene(file);
  std::vector<std::string> set{"output.every=1000000"};
  for (std::size_t k = 0; k < full.stages.size(); ++k) {
    set.push_back("stage[" + std::to_string(k) + "].steps=3");
  }
  set.insert(set.end(), extra.begin(), extra.end());
  return std::make_unique<Simulation>(load_scene(file, set));
}

template <class A>
bool same(const A& a, const A& b) {  // a std::vector or a Column, bitwise
  using T = std::remove_cvref_t<decltype(a[0])>;
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

class GraphAudit : public ::testing::TestWithParam<std::string> {};

// The audit itself: a node that writes a field it does not declare, or one it declares as a
// read only, is named with the field; a node sees the fields it does not declare as NaN
// and every field as it was once it has run.
TEST(FieldAudit, NamesTheNodeAndTheFieldOfAnUndeclaredWrite) {
  SimState st;
  st.particles.n = 4;
  FieldSet velocity;
  velocity |= Field::velocity;
  st.particles.allocate(velocity);
  std::fill(st.particles.vx.begin(), st.particles.vx.end(), 1.0);
  st.particles.fx.assign(4, 2.0);
  FieldAudit audit(st);
  auto run = [&](KernelNode node) {
    audit.before(node);
    node.run(StepContext{});
    audit.after(node);
  };
  double seen = 0;
  run(KernelNode{"reader", {Field::velocity}, {}, 1,
                 [&](const StepContext&) { seen = st.particles.fx[0]; }});
  EXPECT_TRUE(std::isnan(seen));                // force was poisoned around the node
  EXPECT_EQ(st.particles.fx[0], 2.0);           // and is back afterwards
  try {
    run(KernelNode{"sneaky", {Field::velocity}, {Field::velocity}, 1,
                   [&](const StepContext&) { st.particles.fx[1] = 0; }});
    ADD_FAILURE() << "an undeclared write passed";
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("'sneaky' writes field 'force'"), std::string::npos) << e.what();
  }
  try {
    run(KernelNode{"reads_only", {Field::velocity, Field::force}, {}, 1,
                   [&](const StepContext&) { st.particles.vx[2] = 5; }});
    ADD_FAILURE() << "a write to a field declared as read only passed";
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("'reads_only' writes field 'velocity', which it declares as a read only"),
              std::string::npos) << e.what();
  }
  // A declared write passes.
  run(KernelNode{"writer", {}, {Field::velocity}, 1, [&](const StepContext&) { st.particles.vx[3] = 7; }});
  EXPECT_EQ(st.particles.vx[3], 7.0);
}

/// The names of the particle arrays in which the audited run's state differs from the plain
/// one's (and "links" for the link state).
std::vector<std::string> differences(Simulation& plain, Simulation& audited) {
  std::vector<std::string> out;
  const auto arrays_a = particle_arrays(plain.mutable_state().particles);
  const auto arrays_b = particle_arrays(audited.mutable_state().particles);
  for (std::size_t k = 0; k < arrays_a.size(); ++k) {
    const bool equal = std::visit(
        [&](auto* va) { return same(*va, *std::get<std::decay_t<decltype(va)>>(arrays_b[k].array)); },
        arrays_a[k].array);
    if (!equal) out.emplace_back(arrays_a[k].name);
  }
  if (!same(plain.state().links.intact, audited.state().links.intact) ||
      !same(plain.state().links.mode, audited.state().links.mode)) {
    out.emplace_back("links");
  }
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// The audit of one scene; returns the plain run's simulation.
std::unique_ptr<Simulation> audit_scene(const fs::path& file, const std::vector<std::string>& extra) {
  auto plain = reduced(file, extra);
  RunOptions o;
  o.threads = 2;
  o.out_dir = test::fresh_dir("plain");
  plain->run(o);
  auto audited_run = [&](const std::string& only) {
    auto sim = reduced(file, extra);
    sim->audit_declarations(true, only);
    o.out_dir = test::fresh_dir("audited");
    try {
      sim->run(o);
    } catch (const RunError& e) {  // a node computed from the poison
      return std::vector<std::string>{std::string("the run failed: ") + e.what()};
    }
    return differences(*plain, *sim);
  };
  try {
    const std::vector<std::string> diff = audited_run("");
    if (diff.empty()) return plain;
    // A node reads a field it does not declare: find which, one node audited at a time.
    std::string culprits;
    for (const KernelNode& n : plain->graph().nodes()) {
      const std::vector<std::string> d = audited_run(n.name);
      if (!d.empty()) culprits += "\n  " + n.name + " (then differ: " + joined(d) + ")";
    }
    ADD_FAILURE() << "the audited run differs in " << joined(diff)
                  << "; nodes that read a field they do not declare:" << culprits;
  } catch (const GraphError& e) {
    ADD_FAILURE() << e.what();
  }
  return plain;
}

TEST_P(GraphAudit, NodesTouchOnlyWhatTheyDeclare) {
  // The largest scenes at a coarser spacing: the same nodes on fewer particles.
  std::vector<std::string> coarser;
  if (GetParam().rfind("roadway", 0) == 0) coarser = {"discretisation.spacing=\"0.8 m\""};
  if (GetParam().rfind("daqiang", 0) == 0) coarser = {"discretisation.spacing=\"0.32 m\""};
  if (GetParam().rfind("borehole", 0) == 0) coarser = {"discretisation.spacing=\"0.02 m\""};
  audit_scene(fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / GetParam(), coarser);
}

// The fracture nodes at work: the roadway with strengths far below its in-situ stress, so
// that links break from the first step (recorrection, release, contact of closed cracks).
TEST(GraphAudit, FailingRockTouchesOnlyWhatItDeclares) {
  auto plain = audit_scene(fs::path(HTMSPH_SOURCE_DIR) / "scenarios/roadway_htm.toml",
                           {"discretisation.spacing=\"0.4 m\"",
                            "materials.rock.tensile_strength=\"20 kPa\"",
                            "materials.rock.cohesion=\"50 kPa\""});
  std::size_t failed = 0;  // by tension or shear (modes 1 and 2), not excavated
  for (const std::uint8_t m : plain->state().links.mode) failed += m == 1 || m == 2;
  EXPECT_GT(failed, 1000u) << "the scene should break many links";
}

// The roadway under the coupling conditions that leave fields out (running_physics): none
// (mechanics and fracture alone), TM (no seepage), HM (no heat). The nodes that declare a
// read of a field that does not run (the stress and link failure of p and T) find it
// unallocated.
TEST(GraphAudit, CouplingConditionsTouchOnlyWhatTheyDeclare) {
  for (const std::string c : {"none", "TM", "HM"}) {
    SCOPED_TRACE(c);
    audit_scene(fs::path(HTMSPH_SOURCE_DIR) / "scenarios/roadway_htm.toml",
                {"discretisation.spacing=\"0.8 m\"", "physics.coupling=" + c});
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedScenes, GraphAudit, ::testing::ValuesIn(shipped_scenes()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string name = param.param.substr(0, param.param.size() - 5);
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace htmsph
