#pragma once
// The one place that states which kernels make up a step and in which order they were
// declared; the graph derives the rest from their reads and writes.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/graph/step_graph.hpp"
#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"
#include "engine/state/fields.hpp"

namespace htmsph {

/// The particle fields a scene's physics needs; only these are allocated.
FieldSet fields_needed(const Physics& physics);

class MechanicsModel;
class FractureModel;
class ThermalModel;
class SeepageModel;

/// Add the step's kernel nodes for `scene` to `graph`; the node bodies work on `state` and
/// the physics models (which may be null when the graph is only drawn).
void assemble_step(StepGraph& graph, SimState& state, const Scene& scene,
                   MechanicsModel* mechanics, FractureModel* fracture,
                   ThermalModel* thermal = nullptr, SeepageModel* seepage = nullptr);

/// The PhysicsBits that stage `s` runs: mechanics in every kind but steady_flow; seepage
/// and heat in every kind but geostatic; fracture where mechanics runs.
std::uint32_t stage_physics(const Scene& scene, std::size_t s);

/// Physics the scene switches on for which the assembled graph schedules no kernel yet,
/// one line each (empty when the build covers the scene).
std::vector<std::string> unscheduled_physics(const Scene& scene, const StepGraph& graph);

}  // namespace htmsph
