#pragma once
// Boundary conditions shared by the physics models: which stages a condition applies in,
// the length a load or flux on a region is spread over, and fluxes into a source term.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"

namespace htmsph {

/// Whether boundary condition `b` applies in the stage named `stage` (no stages: all).
bool applies_in(const Boundary& b, const std::string& stage);

/// The length (m) over which a flux condition on `region` is spread: an outer side (a
/// quarter of the circumference on a disc) or a hole wall's perimeter; 0 for any other
/// region (no outward normal). Shared by the heat and water fluxes.
double boundary_length(const Scene& scene, const std::string& region);

/// Add the flux condition `b` (per unit area, outward positive: a loss) to `source` over
/// `members`, the particles of its region: the region's length x thickness shared equally,
/// source_i -= value x tributary. Throws SceneError naming the boundary when the region has no
/// length; `field` names the flux ("heat_flux") and `fixed` the conditions allowed on any
/// region ("temperature"), for the message.
void add_boundary_flux(const Scene& scene, const Boundary& b,
                       const std::vector<std::uint32_t>& members, const std::string& field,
                       const std::string& fixed, std::vector<double>& source);

}  // namespace htmsph
