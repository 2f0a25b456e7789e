#pragma once
// The shapes of a scene's domain: points in holes, the outline and regions, and the lattice
// points of a discretisation. Pure functions of the scene model, so that the parser checks a
// scene with them before particles exist (engine/geometry/domain.hpp makes the particles).
#include <cstddef>
#include <vector>

#include "engine/scene/scene.hpp"

namespace htmsph {

/// The pieces of a roadway outline: floor at y0, wall tops at y1, half width a, arch circle
/// of radius R centred at (cx, yc) with yc <= y1.
struct RoadwayOutline {
  double cx, y0, y1, a, R, yc;
};
RoadwayOutline roadway_outline(const Hole& hole);

/// The point of the segment a-b nearest p, and its distance from p (m).
Vec2 nearest_on_segment(const Vec2& p, const Vec2& a, const Vec2& b);
double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b);
/// True when p lies strictly inside the hole's outline.
bool inside_hole(const Hole& hole, const Vec2& p);
/// Distance from p, inside or outside, to the hole's outline (m).
double distance_to_outline(const Hole& hole, const Vec2& p);
/// The point of the hole's outline nearest p (a circle: along the radius).
Vec2 nearest_on_outline(const Hole& hole, const Vec2& p);
/// The mirror image of p (outside the hole, near its outline) across the outline: 2q - p for
/// the outline point q nearest p (a circle: along the radius), and the ratio of the area
/// elements at the image and at p, (R - delta) / (R + delta) for a circle or arch of radius R
/// at the distance delta, 1 on the straight parts and for a point nearest a corner.
struct OutlineImage {
  Vec2 point;
  double area_ratio;
};
OutlineImage image_across_outline(const Hole& hole, const Vec2& p);
/// Distance from p (outside the hole) to the hole's outline (m); 0 inside.
double distance_to_hole(const Hole& hole, const Vec2& p);
/// True when p lies in the domain rectangle (closed).
bool inside_rectangle(const Domain& domain, const Vec2& p);
/// True when p lies in the domain's outline (closed): the rectangle, or for
/// shape = disc the disc inscribed in it.
bool inside_outline(const Domain& domain, const Vec2& p);
/// The centre and radius of a disc domain (origin + (width, height) / 2, width / 2).
Vec2 disc_centre(const Domain& domain);
double disc_radius(const Domain& domain);
/// True when p is in the outline and outside every hole open from the start.
bool inside_material(const Domain& domain, const Vec2& p);
/// True when p lies in the region (closed box or disc).
bool inside_region(const Region& region, const Vec2& p);

/// The distance between lattice rows (m): dx, or dx sqrt(3)/2 on the hexagonal lattice.
double lattice_row_spacing(const Discretisation& disc);

/// Lattice points of the rectangle (square: cell centres at dx/2 from the edges;
/// hexagonal: rows dx*sqrt(3)/2 apart, every other row shifted by dx/2) that lie in the
/// outline (for a disc: within the closed disc), minus the holes open from the start.
/// Particles of holes excavated later are kept. The points p of the rectangle's lattice
/// with inside_material(domain, p), except that a point on a far side of the rectangle in
/// exact arithmetic is kept whatever its rounding (a tolerance of 1e-9 dx).
std::vector<Vec2> lattice_points(const Domain& domain, const Discretisation& disc);
/// The number of particles lattice_points() would give, without storing them.
std::size_t count_lattice_points(const Domain& domain, const Discretisation& disc);
/// An upper bound of the rectangle's lattice points, in O(1) and in floating point (no
/// overflow: +inf for a spacing far below the extent); check it before counting them.
double lattice_points_bound(const Domain& domain, const Discretisation& disc);
/// Most lattice points a scene may have: the engine's state for more would not fit in
/// memory on any machine it targets (about 1.4 kB a particle with its ~28 links).
inline constexpr double max_lattice_points = 2e7;

}  // namespace htmsph
