#include "engine/geometry/domain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace htmsph {
namespace {

void check_holes(const Domain& domain) {
  for (const Hole& h : domain.holes) {
    if (h.shape == HoleShape::circle) {
      if (!(h.radius > 0)) throw std::invalid_argument("hole '" + h.name + "': radius must be positive");
    } else if (!(h.width > 0) || !(h.wall_height >= 0) || !(h.arch_radius >= 0.5 * h.width)) {
      throw std::invalid_argument("hole '" + h.name +
                                  "': a roadway needs width > 0, wall_height >= 0 and "
                                  "arch_radius >= width/2");
    }
  }
}

}  // namespace

Particles discretise(const Scene& scene, GroupTable& groups) {
  const Domain& domain = scene.domain;
  const Discretisation& disc = scene.discretisation;
  check_holes(domain);
  if (disc.boundary_layers < 1) throw std::invalid_argument("boundary_layers must be at least 1");
  if (!(disc.thickness > 0)) throw std::invalid_argument("thickness must be positive");
  if (scene.materials.size() > std::numeric_limits<std::uint16_t>::max()) {
    throw std::invalid_argument("too many materials");
  }

  const std::vector<Vec2> points = lattice_points(domain, disc);

  // Built-in regions first, in the documented order, then the scene's.
  const int all = groups.add("all");
  const int left = groups.add("left");
  const int right = groups.add("right");
  const int bottom = groups.add("bottom");
  const int top = groups.add("top");
  std::vector<int> wall_bit, hole_bit;
  for (const Hole& h : domain.holes) {
    wall_bit.push_back(groups.add("wall:" + h.name));
    hole_bit.push_back(groups.add("hole:" + h.name));
  }
  std::vector<int> region_bit;
  for (const Region& r : scene.regions) region_bit.push_back(groups.add(r.name));

  std::vector<int> material_bit;
  std::vector<double> density;
  for (const Material& m : scene.materials) {
    const int b = groups.bit(m.region);
    if (b < 0) {
      throw std::invalid_argument("material '" + m.name + "': unknown region '" + m.region + "'");
    }
    material_bit.push_back(b);
    density.push_back(m[Prop::density].value_or(0.0));
  }

  // A boundary layer holds the particles within boundary_layers x dx of the edge, the edge
  // distance included: on the hexagonal lattice the shifted rows start exactly dx from the
  // left edge, and every row needs its first particle in `left`.
  const double layer = disc.boundary_layers * disc.spacing * (1 + 1e-9);  // m
  const double x_max = domain.origin[0] + domain.width, y_max = domain.origin[1] + domain.height;
  const bool is_disc = domain.shape == DomainShape::disc;
  if (is_disc && !(std::abs(domain.width - domain.height) <= 1e-12 * std::max(domain.width, domain.height))) {
    throw std::invalid_argument("a disc domain needs width = height");
  }
  const Vec2 centre = disc_centre(domain);
  const double radius = disc_radius(domain);
  const double volume = disc.spacing * lattice_row_spacing(disc) * disc.thickness;  // m^3

  Particles P;
  P.n = points.size();
  P.X.resize(P.n);
  P.Y.resize(P.n);
  P.volume.assign(P.n, volume);
  P.mass.resize(P.n);
  P.groups.resize(P.n);
  P.material.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    const Vec2& p = points[i];
    P.X[i] = p[0];
    P.Y[i] = p[1];
    std::uint64_t g = std::uint64_t{1} << all;
    auto set = [&g](int b) { g |= std::uint64_t{1} << b; };
    if (!is_disc) {
      if (p[0] - domain.origin[0] <= layer) set(left);
      if (x_max - p[0] <= layer) set(right);
      if (p[1] - domain.origin[1] <= layer) set(bottom);
      if (y_max - p[1] <= layer) set(top);
    } else {
      // The ring within `layer` of the circle, split by the direction of the outward
      // normal (p - centre): within 45 degrees of -x, +x, -y, +y, the diagonals in both.
      const double ex = p[0] - centre[0], ey = p[1] - centre[1];
      // A tolerance on the diagonal ties, so that the four rings are mirror images of each
      // other whatever the rounding of the lattice coordinates.
      const double tie = 1e-9 * radius;
      if (radius - std::sqrt(ex * ex + ey * ey) <= layer) {
        if (-ex >= std::abs(ey) - tie) set(left);
        if (ex >= std::abs(ey) - tie) set(right);
        if (-ey >= std::abs(ex) - tie) set(bottom);
        if (ey >= std::abs(ex) - tie) set(top);
      }
    }
    for (std::size_t h = 0; h < domain.holes.size(); ++h) {
      const Hole& hole = domain.holes[h];
      if (inside_hole(hole, p)) {
        if (!hole.excavate_at.empty()) set(hole_bit[h]);
      } else if (distance_to_hole(hole, p) < layer) {
        set(wall_bit[h]);
      }
    }
    for (std::size_t r = 0; r < scene.regions.size(); ++r) {
      if (inside_region(scene.regions[r], p)) set(region_bit[r]);
    }
    P.groups[i] = g;

    std::size_t mat = 0;
    for (std::size_t m = 0; m < material_bit.size(); ++m) {
      if (((g >> material_bit[m]) & 1u) != 0) mat = m;
    }
    P.material[i] = static_cast<std::uint16_t>(mat);
    P.mass[i] = density.empty() ? 0.0 : volume * density[mat];
  }
  return P;
}

}  // namespace htmsph
