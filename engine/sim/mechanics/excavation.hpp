#pragma once
// Excavation of a hole (a stage's `excavate`, the paper's Sect. 3.2.1): its particles leave
// the rock and their links break with mode "excavated"; the neighbours' gradient
// corrections are computed again over the links they keep.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"

namespace htmsph {

/// Excavate the active particles of region `hole:NAME`: inactive, at rest, their intact
/// links (and twins) broken at the current step; the rows that kept links to them are
/// re-corrected. Returns those rows (active neighbours of the removed particles).
std::vector<std::uint32_t> excavate_hole(const Scene& scene, SimState& state,
                                         const std::string& hole, std::span<const double> area);

}  // namespace htmsph
