#pragma once
// The domain's particles: its lattice points (engine/scene/domain_shape.hpp: a rectangle
// or disc minus holes, circles and arch-topped roadways) and the regions they belong to.
#include "engine/scene/domain_shape.hpp"
#include "engine/scene/scene.hpp"
#include "engine/state/particles.hpp"

namespace htmsph {

/// Particles of a scene: positions, volumes (their areas of engine/scene/fitted_points.hpp
/// x thickness: the lattice cell's on the lattice), masses from
/// the material density, material ids and group bitmasks. Fills `groups` with the
/// built-in regions ("all", "left", "right", "bottom", "top", "wall:H", "hole:H") and the
/// scene's [[region]]s. The sides of a rectangle: the particles within boundary_layers x dx
/// of that side. The sides of a disc: the particles within boundary_layers x dx of the
/// circle whose outward normal (from the centre) is within 45 degrees (inclusive) of -x,
/// +x, -y, +y: four quarter-rings, a particle on a diagonal in two of them.
Particles discretise(const Scene& scene, GroupTable& groups);

}  // namespace htmsph
