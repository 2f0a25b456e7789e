#include "engine/geometry/domain.hpp"

#include "engine/scene/fitted_points.hpp"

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

/// The bits of the built-in regions, in the documented order, then the scene's.
struct GroupBits {
  int all, left, right, bottom, top;
  std::vector<int> wall, hole, region;
};

GroupBits add_groups(const Scene& scene, GroupTable& groups) {
  GroupBits b{};
  b.all = groups.add("all");
  b.left = groups.add("left");
  b.right = groups.add("right");
  b.bottom = groups.add("bottom");
  b.top = groups.add("top");
  for (const Hole& h : scene.domain.holes) {
    b.wall.push_back(groups.add("wall:" + h.name));
    b.hole.push_back(groups.add("hole:" + h.name));
  }
  for (const Region& r : scene.regions) b.region.push_back(groups.add(r.name));
  return b;
}

/// The regions a point belongs to, as a bitmask of GroupTable bits. A fitted layer's point
/// (engine/scene/fitted_points.hpp) is in its wall's boundary region when its layer is one of
/// the first boundary_layers; a lattice point when it lies within boundary_layers x dx.
class PointGroups {
 public:
  PointGroups(const Scene& scene, const GroupBits& bits) : scene_(scene), domain_(scene.domain), bits_(bits) {
    const Discretisation& disc = scene.discretisation;
    // A boundary layer holds the particles within boundary_layers x dx of the edge, the edge
    // distance included: on the hexagonal lattice the shifted rows start exactly dx from the
    // left edge, and every row needs its first particle in `left`.
    layer_ = disc.boundary_layers * disc.spacing * (1 + 1e-9);  // m
    layers_ = disc.boundary_layers;
    x_max_ = domain_.origin[0] + domain_.width;
    y_max_ = domain_.origin[1] + domain_.height;
    is_disc_ = domain_.shape == DomainShape::disc;
    if (is_disc_ && !(std::abs(domain_.width - domain_.height) <= 1e-12 * std::max(domain_.width, domain_.height))) {
      throw std::invalid_argument("a disc domain needs width = height");
    }
    centre_ = disc_centre(domain_);
    radius_ = disc_radius(domain_);
  }

  [[nodiscard]] std::uint64_t operator()(const Vec2& p, int layer = 0, int owner = -1, bool inside = false) const {
    const bool fitted_boundary = layer > 0 && layer <= layers_;
    std::uint64_t g = std::uint64_t{1} << bits_.all;
    auto set = [&g](int b) { g |= std::uint64_t{1} << b; };
    if (!is_disc_) {
      if (p[0] - domain_.origin[0] <= layer_) set(bits_.left);
      if (x_max_ - p[0] <= layer_) set(bits_.right);
      if (p[1] - domain_.origin[1] <= layer_) set(bits_.bottom);
      if (y_max_ - p[1] <= layer_) set(bits_.top);
    } else {
      // The ring within `layer` of the circle, split by the direction of the outward
      // normal (p - centre): within 45 degrees of -x, +x, -y, +y, the diagonals in both.
      const double ex = p[0] - centre_[0], ey = p[1] - centre_[1];
      // A tolerance on the diagonal ties, so that the four rings are mirror images of each
      // other whatever the rounding of the lattice coordinates.
      const double tie = 1e-9 * radius_;
      const bool ring = owner == -2 ? fitted_boundary : owner == -1 && radius_ - std::sqrt(ex * ex + ey * ey) <= layer_;
      if (ring) {
        if (-ex >= std::abs(ey) - tie) set(bits_.left);
        if (ex >= std::abs(ey) - tie) set(bits_.right);
        if (-ey >= std::abs(ex) - tie) set(bits_.bottom);
        if (ey >= std::abs(ex) - tie) set(bits_.top);
      }
    }
    for (std::size_t h = 0; h < domain_.holes.size(); ++h) {
      const Hole& hole = domain_.holes[h];
      // A fitted point's side is its layer's (a point on the wall may round either way).
      if (owner == static_cast<int>(h) ? inside : inside_hole(hole, p)) {
        if (!hole.excavate_at.empty()) set(bits_.hole[h]);
      } else if (owner == static_cast<int>(h) ? fitted_boundary : owner == -1 && distance_to_hole(hole, p) < layer_) {
        set(bits_.wall[h]);
      }
    }
    for (std::size_t r = 0; r < scene_.regions.size(); ++r) {
      if (inside_region(scene_.regions[r], p)) set(bits_.region[r]);
    }
    return g;
  }

 private:
  const Scene& scene_;
  const Domain& domain_;
  const GroupBits& bits_;
  double layer_ = 0, x_max_ = 0, y_max_ = 0, radius_ = 0;
  int layers_ = 1;
  bool is_disc_ = false;
  Vec2 centre_{};
};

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

  const ParticlePoints fitted = particle_points(domain, disc);
  const std::vector<Vec2>& points = fitted.points;
  const GroupBits bits = add_groups(scene, groups);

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

  const PointGroups groups_of(scene, bits);

  Particles P;
  {
    std::vector<double> x(points.size()), y(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      x[i] = points[i][0];
      y[i] = points[i][1];
    }
    P.set_positions(x, y);
  }
  P.volume.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) P.volume[i] = fitted.area[i] * disc.thickness;  // m^3
  P.mass.resize(P.n);
  P.groups.resize(P.n);
  P.material.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    const Vec2& p = points[i];
    const std::uint64_t g = groups_of(p, fitted.layer[i], fitted.owner[i], fitted.inside[i] != 0);
    P.groups[i] = g;
    // The last material whose region holds the particle, the base (0) where none does.
    std::size_t mat = 0;
    for (std::size_t m = 0; m < material_bit.size(); ++m) {
      if (((g >> material_bit[m]) & 1u) != 0) mat = m;
    }
    P.material[i] = static_cast<std::uint16_t>(mat);
    P.mass[i] = density.empty() ? 0.0 : P.volume[i] * density[mat];
  }
  return P;
}

}  // namespace htmsph
