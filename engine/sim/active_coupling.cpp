#include "engine/sim/active_coupling.hpp"

namespace htmsph {

Physics running_physics(const Scene& scene) {
  const Physics& asked = scene.physics;
  if (!asked.mechanics || asked.run_uncoupled) return asked;
  const Coupling& c = scene.coupling;
  // What the seepage reads of the heat's T besides the thermal pressure: Eq. 6 with the
  // stress_temperature law, and thermo-osmosis (engine/sim/seepage.cpp).
  bool soret = false;
  for (const Material& m : scene.materials) {
    soret = soret || m[Prop::soret_coefficient].value_or(0.0) > 0;
  }
  const bool seepage_reads_T =
      c.thermal_pressure || soret ||
      (c.thermal_permeability &&
       scene.seepage.permeability_law == PermeabilityLawKind::stress_temperature);
  Physics run = asked;
  run.seepage = run.heat = false;
  // From none upwards: each round adds a field read by what runs; two fields, so at most
  // three rounds.
  for (bool changed = true; changed;) {
    const bool seepage = asked.seepage && (c.biot_stress || (run.heat && c.advection));
    const bool heat = asked.heat && (c.thermal_stress || (run.seepage && seepage_reads_T));
    changed = seepage != run.seepage || heat != run.heat;
    run.seepage = seepage;
    run.heat = heat;
  }
  return run;
}

ActiveCoupling active_coupling(const Scene& scene) {
  const Physics p = running_physics(scene);
  const Coupling& c = scene.coupling;
  ActiveCoupling a;
  a.biot_stress = c.biot_stress && p.mechanics && p.seepage;
  a.thermal_stress = c.thermal_stress && p.mechanics && p.heat;
  a.strain_storage = c.strain_storage && p.mechanics && p.seepage;
  a.thermal_pressure = c.thermal_pressure && p.seepage && p.heat;
  a.advection = c.advection && p.seepage && p.heat;
  a.thermoelastic = c.thermoelastic && p.mechanics && p.heat;
  a.thermal_permeability = c.thermal_permeability && p.seepage && p.heat;
  return a;
}

Scene mechanics_view(const Scene& scene) {
  Scene view = scene;
  for (Material& m : view.materials) {
    if (!scene.coupling.biot_stress) m[Prop::biot_coefficient] = 0.0;
    if (!scene.coupling.thermal_stress) m[Prop::thermal_expansion] = 0.0;
  }
  return view;
}

}  // namespace htmsph
