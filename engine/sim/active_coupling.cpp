#include "engine/sim/active_coupling.hpp"

namespace htmsph {

ActiveCoupling active_coupling(const Scene& scene) {
  const Physics& p = scene.physics;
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
