#include "engine/sim/assemble.hpp"

#include <algorithm>

#include "engine/sim/active_coupling.hpp"
#include "engine/sim/fracture.hpp"
#include "engine/sim/mechanics/mechanics_model.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"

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
                          Field::piola, Field::stress, Field::prestress, Field::active}) {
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
  // The increments of the staggered coupling terms (engine/sim/active_coupling.hpp).
  if (physics.seepage && (physics.mechanics || physics.heat)) s |= Field::seepage_history;
  if (physics.heat && physics.mechanics) s |= Field::heat_history;
  return s;
}

std::uint32_t stage_physics(const Physics& physics, StageKind kind) {
  std::uint32_t bits = 0;
  if (physics.mechanics && kind != StageKind::steady_flow) bits |= physics_mechanics;
  if (physics.fracture && kind != StageKind::steady_flow) bits |= physics_fracture;
  if (physics.seepage && kind != StageKind::geostatic) bits |= physics_seepage;
  if (physics.heat && kind != StageKind::geostatic) bits |= physics_heat;
  return bits;
}

std::uint32_t stage_physics(const Scene& scene, std::size_t s) {
  return stage_physics(running_physics(scene), scene.stages[s].kind);
}

namespace {

using F = Field;

/// The time one step stands for in a field's clock at `c` (docs/SEEPAGE.md, "Time
/// mapping"): in a steady_flow stage the step's dt; else the stage's update time per `every`
/// steps (its seepage_dt / heat_dt, else the section's dt), or the step's dt.
double time_per_step(const DiffusionOptions& o, const std::optional<double>& stage_dt,
                     const StepContext& c) {
  if (!c.subcycle) return c.dt;
  const std::optional<double>& per_update = stage_dt ? stage_dt : o.dt;
  return per_update ? *per_update / static_cast<double>(o.every) : c.dt;
}

/// The time a seepage or heat update due at `c` advances: its window of steps
/// (StepContext::window: `every`, fewer at the stage's end) in the field's clock.
double update_dt(const DiffusionOptions& o, const std::optional<double>& stage_dt,
                 const StepContext& c) {
  return static_cast<double>(c.window(o.every)) * time_per_step(o, stage_dt, c);
}

/// Velocity Verlet's first half (kick-drift), F and the stress: kernels/integrate.hpp,
/// Sect. 2.2 of the paper.
void add_motion_and_stress(StepGraph& graph, MechanicsModel* m) {
  graph.add(KernelNode{"kick_drift",
                       {F::force, F::mass, F::velocity, F::displacement, F::active},
                       {F::velocity, F::displacement}, 1,
                       [m](const StepContext& c) { m->kick_drift(c.dt); }, physics_mechanics});
  graph.add(KernelNode{"deformation_gradient",
                       {F::position, F::displacement, F::link_geometry, F::link_state,
                        F::volume},
                       {F::deformation}, 1, [m](const StepContext&) { m->deformation(); },
                       physics_mechanics});
  graph.add(KernelNode{"stress",
                       {F::deformation, F::prestress, F::pore_pressure, F::temperature,
                        F::material, F::active},
                       {F::stress, F::piola}, 1,
                       [m](const StepContext& c) { m->stress(c.step); }, physics_mechanics});
}

/// Link failure (Sect. 2.3): between the stress and the forces it removes links from.
void add_link_failure(StepGraph& graph, FractureModel* fr, const MechanicsModel* m) {
  graph.add(KernelNode{"link_failure",
                       {F::stress, F::pore_pressure, F::position, F::displacement,
                        F::link_geometry, F::link_state, F::active, F::material},
                       {F::link_state}, 1,
                       [fr, m](const StepContext& c) {
                         fr->fail(c.step, m->pore_pressure_read());
                       },
                       physics_mechanics | physics_fracture});
  // The rows that lost links: their gradient correction, the release, the damage.
  graph.add(KernelNode{"link_recorrection",
                       {F::link_state, F::link_geometry, F::position, F::volume,
                        F::active, F::damage},
                       {F::link_state, F::link_geometry, F::damage}, 1,
                       [fr](const StepContext& c) { fr->recorrect(c.step); },
                       physics_mechanics | physics_fracture});
}

/// The force evaluation, one node per pass in the model's order (mechanics_model.hpp), then
/// velocity Verlet's second kick.
void add_forces_and_kick(StepGraph& graph, const Scene& scene, MechanicsModel* m) {
  for (const ForcePass& pass : MechanicsModel::force_passes(scene)) {
    const auto run = pass.run;
    graph.add(KernelNode{pass.name, pass.reads, pass.writes, 1,
                         [m, run](const StepContext& c) { (m->*run)(c.dt); },
                         physics_mechanics});
  }
  graph.add(KernelNode{"kick", {F::force, F::velocity, F::mass, F::active}, {F::velocity}, 1,
                       [m](const StepContext& c) { m->kick(c.dt); }, physics_mechanics});
}

/// Seepage in head form (Eqs. 1, 38-40; engine/sim/seepage.hpp), every [seepage] every
/// steps; after the mechanics, so that this step's damage raises the conductivity and
/// broken links carry the damage-domain conductivity and this step's volumetric strain
/// enters the storage term (Eqs. 16-17); before heat, whose temperature it takes from
/// the previous heat update (the staggered scheme, Sect. 2.4).
void add_seepage(StepGraph& graph, const Scene& scene, SeepageModel* sp) {
  graph.add(KernelNode{"seepage",
                       {F::pore_pressure, F::position, F::link_geometry, F::link_state,
                        F::damage, F::volume, F::material, F::active, F::stress, F::temperature,
                        F::deformation, F::seepage_history},
                       {F::pore_pressure, F::water_velocity, F::conductivity,
                        F::seepage_history},
                       scene.seepage.every,
                       [sp, &scene](const StepContext& c) {
                         sp->update(update_dt(scene.seepage, scene.stages[c.stage].seepage_dt, c),
                                    (c.physics & physics_mechanics) != 0);
                       },
                       physics_seepage});
}

/// Heat conduction (Eq. 16, second line; kernels/diffusion.hpp), every [heat] every
/// steps; after the mechanics, so that this step's link failures block conduction and
/// its volumetric strain enters the thermoelastic term; after seepage, whose Darcy
/// velocity advects heat (kernels/advection.hpp).
void add_heat(StepGraph& graph, const Scene& scene, ThermalModel* th) {
  graph.add(KernelNode{"heat",
                       {F::temperature, F::position, F::link_geometry, F::link_state,
                        F::damage, F::volume, F::material, F::active, F::water_velocity,
                        F::deformation, F::heat_history},
                       {F::temperature, F::heat_history}, scene.heat.every,
                       [th, &scene](const StepContext& c) {
                         const Stage& st = scene.stages[c.stage];
                         // the water moved in the seepage's clock over the same steps
                         const double window = static_cast<double>(c.window(scene.heat.every));
                         const double water_dt =
                             scene.physics.seepage
                                 ? window * time_per_step(scene.seepage, st.seepage_dt, c)
                                 : 0.0;
                         th->update(update_dt(scene.heat, st.heat_dt, c), water_dt);
                       },
                       physics_heat});
}

}  // namespace

void assemble_step(StepGraph& graph, SimState& state, const Scene& scene,
                   MechanicsModel* mechanics, FractureModel* fracture,
                   ThermalModel* thermal, SeepageModel* seepage) {
  // The step in its order; each node declares its reads and writes, from which the graph
  // derives its edges (engine/graph/step_graph.hpp). The clock advances last. Only what
  // runs: a diffusion field nothing reads has no node (running_physics).
  const Physics run = running_physics(scene);
  if (run.mechanics) {
    add_motion_and_stress(graph, mechanics);
    if (run.fracture) add_link_failure(graph, fracture, mechanics);
    add_forces_and_kick(graph, scene, mechanics);
  }
  if (run.seepage) add_seepage(graph, scene, seepage);
  if (run.heat) add_heat(graph, scene, thermal);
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
  const Physics run = running_physics(scene);
  check(run.mechanics, "mechanics", Field::stress);
  check(run.fracture, "fracture", Field::link_state);
  check(run.seepage, "seepage", Field::pore_pressure);
  check(run.heat, "heat", Field::temperature);
  return out;
}

std::vector<std::string> idle_physics(const Scene& scene) {
  const Physics run = running_physics(scene);
  std::vector<std::string> out;
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t k = 0; k < v.size(); ++k) s += (k == 0 ? "" : ", ") + v[k];
    return s;
  };
  // `fields`, `quantity`: the [output] fields and the monitor quantity of the field.
  auto note = [&](bool idle, const char* name, const char* reads,
                  std::initializer_list<const char*> fields, const char* quantity) {
    if (!idle) return;
    std::vector<std::string> written, monitors;
    for (const std::string& f : scene.output.fields) {
      for (const char* g : fields) {
        if (f == g) written.push_back(f);
      }
    }
    for (const Monitor& m : scene.monitors) {
      if (std::find(m.quantities.begin(), m.quantities.end(), quantity) != m.quantities.end()) {
        monitors.push_back(m.name);
      }
    }
    std::string line = std::string("physics.") + name + " is on, but nothing that runs reads " +
                       reads + " under this [coupling]: " + name + " does not run";
    if (!written.empty()) line += "; [output] fields " + list(written) + " are not written";
    if (!monitors.empty()) {
      line += "; monitors " + list(monitors) + " read NaN for " + quantity;
    }
    out.push_back(line + " ([physics] run_uncoupled = true runs it)");
  };
  note(scene.physics.seepage && !run.seepage, "seepage", "the pore pressure",
       {"p", "vw", "kappa"}, "p");
  note(scene.physics.heat && !run.heat, "heat", "the temperature", {"T"}, "T");
  return out;
}

}  // namespace htmsph
