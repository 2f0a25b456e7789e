#pragma once
// Which fields of a scene run and which coupling terms act (the [coupling] switches and the
// physics that runs), and the scene as the mechanics model sees it. The terms themselves are
// kernels of kernels/coupling_sources.hpp and kernels/advection.hpp, called by the seepage
// and heat models (engine/sim/seepage.cpp, engine/sim/thermal.cpp); the stress terms are
// those of kernels/stress.hpp.
#include "engine/scene/scene.hpp"

namespace htmsph {

/// The physics that runs: [physics] less a diffusion field that nothing running reads
/// (docs/SCENE_FORMAT.md, [coupling] "What runs"). Without mechanics, or with [physics]
/// run_uncoupled, every field [physics] turns on runs. With mechanics (what the scene is
/// for), the least fixed point of: seepage runs when the mechanics reads p (biot_stress) or
/// heat runs and reads the Darcy velocity (advection); heat runs when the mechanics reads T
/// (thermal_stress) or seepage runs and reads T (thermal_pressure, thermal_permeability
/// with the stress_temperature law, a material's soret_coefficient). Mechanics and fracture
/// run as given. The allocated fields, the step graph, the models, the stage plans and
/// active_coupling() all follow it; the scene itself keeps what the file asks.
Physics running_physics(const Scene& scene);

/// A coupling term acts when it is switched on and both of its fields run
/// (running_physics).
struct ActiveCoupling {
  bool biot_stress = false;       // mechanics and seepage
  bool thermal_stress = false;    // mechanics and heat
  bool strain_storage = false;    // mechanics and seepage
  bool thermal_pressure = false;  // seepage and heat
  bool advection = false;         // seepage and heat
  bool thermoelastic = false;     // mechanics and heat
  bool thermal_permeability = false;  // seepage and heat
};
ActiveCoupling active_coupling(const Scene& scene);

/// The scene for MechanicsModel: the same scene, with biot_coefficient = 0 in every
/// material when the Biot stress term is off and thermal_expansion = 0 when the thermal
/// stress term is off (the mechanics takes its coupling constants from these two
/// properties only; seepage and heat keep reading the scene itself).
Scene mechanics_view(const Scene& scene);

/// Absolute temperature of a level in degC (K).
inline constexpr double kelvin(double celsius) { return celsius + 273.15; }

}  // namespace htmsph
