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

/// The particle fields a physics needs; only these are allocated. A simulation passes
/// running_physics(scene) (engine/sim/active_coupling.hpp): the fields of what runs, which
/// are those the nodes of assemble_step read and write.
FieldSet fields_needed(const Physics& physics);

class MechanicsModel;
class FractureModel;
class ThermalModel;
class SeepageModel;

/// Add the step's kernel nodes for `scene` to `graph`, those of running_physics(scene); the
/// node bodies work on `state` and the physics models (which may be null when the graph is
/// only drawn).
void assemble_step(StepGraph& graph, SimState& state, const Scene& scene,
                   MechanicsModel* mechanics, FractureModel* fracture,
                   ThermalModel* thermal = nullptr, SeepageModel* seepage = nullptr);

/// The PhysicsBits of `physics` that a stage of `kind` runs: mechanics in every kind but
/// steady_flow; seepage and heat in every kind but geostatic; fracture where mechanics runs.
std::uint32_t stage_physics(const Physics& physics, StageKind kind);
/// Those of stage `s` of the scene as it runs (running_physics).
std::uint32_t stage_physics(const Scene& scene, std::size_t s);

/// Physics that runs for which the assembled graph schedules no kernel yet, one line each
/// (empty when the build covers the scene).
std::vector<std::string> unscheduled_physics(const Scene& scene, const StepGraph& graph);

/// The fields [physics] turns on that do not run (running_physics), one line each: which
/// field, why, which of the scene's outputs it leaves out, and the key that runs it.
std::vector<std::string> idle_physics(const Scene& scene);

}  // namespace htmsph
