#pragma once
// The particles' positions and areas: the lattice of [discretisation] lattice, or with
// walls = "fitted" body-fitted layers along every curved wall (docs/SCENE_FORMAT.md,
// "Fitted walls"). Pure functions of the scene model, deterministic, single-threaded.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"

namespace htmsph {

struct ParticlePoints {
  std::vector<Vec2> points;
  std::vector<double> area;  // m^2 per point (times the thickness: its volume)
  // 0: a lattice point; 1 + k: a point of the k-th fitted layer of a wall (k = 0 nearest
  // it); the lattice points the blend moved are lattice points
  std::vector<int> layer;
  // whose layer: the hole's index in Domain::holes (either side of it), -2 the disc's
  // outline, -1 a lattice point
  std::vector<int> owner;
  // 1: a point of the layers inside a hole excavated later (by construction, not by the
  // rounding of its coordinates)
  std::vector<std::uint8_t> inside;
};

/// The points of the scene's discretisation: the lattice (areas dx x the row spacing) or,
/// with walls = fitted, the lattice outside `fitted_layers` spacings of every wall (hole
/// outlines on both sides of a hole excavated later, the disc's outline), the fitted
/// layers inside that band (points evenly spaced at arc-length spacing about dx along the
/// wall's offset curves at (k + 1/2) dx, k < fitted_layers, each with its band's area
/// shared equally) and the lattice points next to the band relaxed towards a uniform
/// distribution, their areas their Voronoi cells' (sampled). The areas tile the rock.
ParticlePoints particle_points(const Domain& domain, const Discretisation& disc);

/// Why walls = fitted cannot fit this domain ("" when it can): a wall's band and blend too
/// close to another wall or to the domain rectangle's edge.
std::string fitted_walls_problem(const Domain& domain, const Discretisation& disc);

/// The rock's area (m^2): the outline's (rectangle or disc) minus the holes open from the
/// start (exact for circles and roadways inside the outline).
double rock_area(const Domain& domain);

}  // namespace htmsph
