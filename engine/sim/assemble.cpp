#include "engine/sim/assemble.hpp"

namespace htmsph {

FieldSet fields_needed(const Physics& physics) {
  FieldSet s;
  s |= Field::position;
  s |= Field::volume;
  s |= Field::mass;
  s |= Field::group;
  s |= Field::material;
  s |= Field::link_geometry;
  s |= Field::clock;
  if (physics.mechanics) {
    for (const Field f : {Field::displacement, Field::velocity, Field::force, Field::deformation,
                          Field::piola, Field::stress}) {
      s |= f;
    }
  }
  if (physics.fracture) {
    s |= Field::link_state;
    s |= Field::damage;
  }
  if (physics.seepage) {
    s |= Field::pore_pressure;
    s |= Field::water_velocity;
    s |= Field::conductivity;
  }
  if (physics.heat) s |= Field::temperature;
  return s;
}

void assemble_step(StepGraph& graph, SimState& state, const Scene& /*scene*/) {
  // The physics kernels join here as they land (mechanics, fracture, seepage, heat), each
  // declaring its reads and writes; the clock advances last.
  graph.add(KernelNode{"advance_clock", {Field::clock}, {Field::clock}, 1,
                       [&state](const StepContext& c) {
                         state.time = c.time + c.dt;
                         state.step = c.step + 1;
                       }});
}

std::vector<std::string> unscheduled_physics(const Scene& scene, const StepGraph& graph) {
  const FieldSet written = graph.written();
  std::vector<std::string> out;
  auto check = [&](bool on, const char* name, Field produces) {
    if (on && !has(written, produces)) {
      out.push_back(std::string("physics.") + name + " is on, but this build schedules no " +
                    name + " kernel yet: its fields stay at their initial values");
    }
  };
  check(scene.physics.mechanics, "mechanics", Field::stress);
  check(scene.physics.fracture, "fracture", Field::link_state);
  check(scene.physics.seepage, "seepage", Field::pore_pressure);
  check(scene.physics.heat, "heat", Field::temperature);
  return out;
}

}  // namespace htmsph
