#include "engine/sim/mechanics/wall_ghosts.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <unordered_map>

#include "engine/scene/load.hpp"
#include "engine/sim/boundary.hpp"
#include <sstream>

namespace htmsph {

namespace {

struct Clamp {
  const Boundary* x = nullptr;  // displacement_x at the wall
  const Boundary* y = nullptr;  // displacement_y at the wall
  const Region* box = nullptr;
};

std::string quote(const std::string& s) { return "'" + s + "'"; }

std::string format_point(const Vec2& p) {
  std::ostringstream o;
  o << "(" << p[0] << ", " << p[1] << ") m";
  return o.str();
}

std::string file_of(const Scene& scene, const Boundary& b) {
  return b.where.file.empty() ? scene.source_path : b.where.file;
}

/// The particles within `tol` of a point, by buckets of one spacing.
class Buckets {
 public:
  Buckets(const Particles& P, std::span<const std::uint8_t> take, double dx) : dx_(dx) {
    for (std::size_t i = 0; i < P.n; ++i) {
      if (take[i]) cells_[key(P.X[i], P.Y[i])].push_back(static_cast<std::uint32_t>(i));
    }
  }
  /// The particle nearest (x, y) within tol, or -1.
  [[nodiscard]] long find(const Particles& P, double x, double y, double tol) const {
    long best = -1;
    double best_d = tol;
    const auto cx = static_cast<std::int64_t>(std::floor(x / dx_));
    const auto cy = static_cast<std::int64_t>(std::floor(y / dx_));
    for (std::int64_t a = cx - 1; a <= cx + 1; ++a) {
      for (std::int64_t b = cy - 1; b <= cy + 1; ++b) {
        const auto it = cells_.find(pack(a, b));
        if (it == cells_.end()) continue;
        for (const std::uint32_t j : it->second) {
          const double d = std::hypot(P.X[j] - x, P.Y[j] - y);
          if (d <= best_d) best = static_cast<long>(j), best_d = d;
        }
      }
    }
    return best;
  }

 private:
  static std::int64_t pack(std::int64_t a, std::int64_t b) { return a * 4194304 + b; }
  [[nodiscard]] std::int64_t key(double x, double y) const {
    return pack(static_cast<std::int64_t>(std::floor(x / dx_)),
                static_cast<std::int64_t>(std::floor(y / dx_)));
  }
  double dx_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

/// The points of the box's four sides nearest p, nearest first.
std::array<Vec2, 4> nearest_on_sides(const Region& r, const Vec2& p) {
  const double x = std::clamp(p[0], r.min[0], r.max[0]), y = std::clamp(p[1], r.min[1], r.max[1]);
  std::array<Vec2, 4> q{Vec2{r.min[0], y}, Vec2{r.max[0], y}, Vec2{x, r.min[1]}, Vec2{x, r.max[1]}};
  std::sort(q.begin(), q.end(), [&](const Vec2& a, const Vec2& b) {
    return std::hypot(a[0] - p[0], a[1] - p[1]) < std::hypot(b[0] - p[0], b[1] - p[1]);
  });
  return q;
}

}  // namespace

void WallGhosts::set(const Scene& scene, const SimState& state, std::size_t s) {
  ghost_.clear();
  mirror_.clear();
  clamped_.clear();
  value_x_.clear();
  value_y_.clear();
  const Stage& stage = scene.stages[s];
  std::vector<std::pair<std::string, Clamp>> clamps;  // by region, in the scene's order
  for (const Boundary& b : scene.boundaries) {
    const bool x = b.field == BcField::displacement_x, y = b.field == BcField::displacement_y;
    if (!b.at_wall || !(x || y) || !applies_in(b, stage.name)) continue;
    auto it = std::find_if(clamps.begin(), clamps.end(), [&](const auto& c) { return c.first == b.region; });
    if (it == clamps.end()) it = clamps.insert(clamps.end(), {b.region, Clamp{}});
    (x ? it->second.x : it->second.y) = &b;
  }
  if (clamps.empty()) return;

  const Particles& P = state.particles;
  const double dx = scene.discretisation.spacing;
  std::vector<std::uint8_t> held(P.n, 0);
  for (auto& [name, c] : clamps) {
    const Boundary& b = c.x ? *c.x : *c.y;
    const std::string allowed =
        "at = \"wall\" for both displacement_x and displacement_y of a [[region]] box in the "
        "same stages (a clamp), in a scene without fracture and without surface = "
        "\"consistent\"; \"row\" otherwise";
    auto fail = [&](const std::string& found) {
      throw SceneError(file_of(scene, b), b.where.line, "boundary.at", found, allowed);
    };
    if (!c.x || !c.y) {
      fail(std::string("\"wall\" for displacement_") + (c.x ? "x" : "y") + " of region " +
           quote(name) + " in stage " + quote(stage.name) + " but not for displacement_" +
           (c.x ? "y" : "x"));
    }
    if (scene.physics.fracture) fail("\"wall\" for a displacement with [physics] fracture = true");
    if (scene.mechanics.surface == SurfaceTreatment::consistent) {
      fail("\"wall\" for a displacement with [mechanics] surface = \"consistent\"");
    }
    for (const Region& r : scene.regions) {
      if (r.name == name) c.box = &r;
    }
    if (c.box == nullptr || c.box->shape != RegionShape::box) {
      fail("\"wall\" for a displacement on region " + quote(name) + ", which is not a box");
    }
    const int bit = state.groups.bit(name);
    for (std::size_t i = 0; i < P.n; ++i) held[i] = held[i] || (P.active[i] && P.in_group(i, bit));
  }

  std::vector<std::uint8_t> rock(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    rock[i] = P.active[i] && !held[i];
    if (held[i]) clamped_.push_back(static_cast<std::uint32_t>(i));
  }
  const Buckets near(P, rock, dx);
  const Links& L = state.links;
  std::vector<std::uint8_t> taken(P.n, 0);
  for (const auto& [name, c] : clamps) {
    const int bit = state.groups.bit(name);
    for (std::size_t i = 0; i < P.n; ++i) {
      if (!P.active[i] || !P.in_group(i, bit) || taken[i]) continue;
      bool linked = false;
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1] && !linked; ++k) {
        linked = rock[L.neighbour[k]] != 0;
      }
      if (!linked) continue;  // beyond the rock's reach: it stays a plain held particle
      long m = -1;
      Vec2 image{0, 0};
      for (const Vec2& q : nearest_on_sides(*c.box, {P.X[i], P.Y[i]})) {
        image = {2 * q[0] - P.X[i], 2 * q[1] - P.Y[i]};
        m = near.find(P, image[0], image[1], 1e-3 * dx);
        if (m >= 0) break;
      }
      if (m < 0) {
        const Boundary& b = *c.x;
        throw SceneError(
            file_of(scene, b), b.where.line, "boundary.at",
            "\"wall\" on region " + quote(name) + ": its particle at " +
                format_point({P.X[i], P.Y[i]}) + ", linked to the rock, has no rock particle at "
                "its image across the box's sides (nearest " + format_point(image) + ")",
            "a box whose sides facing the rock lie midway between particle rows of the lattice "
            "(the images of its held particles are then particles), or at = \"row\"");
      }
      taken[i] = 1;
      ghost_.push_back(static_cast<std::uint32_t>(i));
      mirror_.push_back(static_cast<std::uint32_t>(m));
      value_x_.push_back(c.x->value);
      value_y_.push_back(c.y->value);
    }
  }
}

WallGhosts::Kinematics WallGhosts::images(const Particles& P) {
  if (ghost_.empty()) return {P.ux, P.uy, P.vx, P.vy};
  ux_.assign(P.ux.begin(), P.ux.end());
  uy_.assign(P.uy.begin(), P.uy.end());
  vx_.assign(P.vx.begin(), P.vx.end());
  vy_.assign(P.vy.begin(), P.vy.end());
  for (std::size_t k = 0; k < ghost_.size(); ++k) {
    const std::uint32_t g = ghost_[k], m = mirror_[k];
    ux_[g] = 2 * value_x_[k] - P.ux[m];
    uy_[g] = 2 * value_y_[k] - P.uy[m];
    vx_[g] = -P.vx[m];
    vy_[g] = -P.vy[m];
  }
  return {ux_, uy_, vx_, vy_};
}

void WallGhosts::rigid(Particles& P) const {
  for (const std::uint32_t g : clamped_) {
    P.Fxx[g] = P.Fyy[g] = 1;
    P.Fxy[g] = P.Fyx[g] = 0;
  }
}

void WallGhosts::unload(Particles& P) const {
  for (const std::uint32_t g : clamped_) P.Pxx[g] = P.Pxy[g] = P.Pyx[g] = P.Pyy[g] = 0;
}

void WallGhosts::fold(std::span<double> fx, std::span<double> fy) const {
  for (std::size_t k = 0; k < ghost_.size(); ++k) {
    const std::uint32_t g = ghost_[k], m = mirror_[k];
    fx[m] -= fx[g];
    fy[m] -= fy[g];
    fx[g] = fy[g] = 0;
  }
}

}  // namespace htmsph
