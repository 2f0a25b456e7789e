#pragma once
// Which coupling terms of a scene act (the [coupling] switches and the physics that runs),
// and the scene as the mechanics model sees it. The terms themselves are kernels of
// kernels/coupling_sources.hpp and kernels/advection.hpp, called by the seepage and heat
// models (engine/sim/seepage.cpp, engine/sim/thermal.cpp); the stress terms are those of
// kernels/stress.hpp.
#include "engine/scene/scene.hpp"

namespace htmsph {

/// A coupling term acts when it is switched on and both of its fields run.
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
