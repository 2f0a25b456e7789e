#include "engine/scene/fitted_points.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

#include "engine/scene/domain_shape.hpp"
#include "engine/scene/toml_reader.hpp"

namespace htmsph {
namespace {

constexpr double pi = std::numbers::pi;
using scene_detail::format_number;
using scene_detail::quote;

double norm(double x, double y) { return std::sqrt(x * x + y * y); }


/// A curved wall the fitted layers follow: a hole's outline seen from the rock around it
/// (side +1), from the rock inside a hole excavated later (side -1), or the disc outline
/// seen from inside (side -1). "Outward" is away from the outline's interior.
struct Wall {
  const Hole* hole = nullptr;  // null: the disc outline
  Vec2 centre{};               // the disc's
  double radius = 0;
  int side = 1;
  std::string name;  // for messages
  // The layers: layer k at the offset (k + 1/2) dx owns the band from k dx to (k + 1) dx;
  // the last band ends at `band` (m).
  double band = 0;

  [[nodiscard]] bool roadway() const { return hole != nullptr && hole->shape == HoleShape::roadway; }
  [[nodiscard]] bool inside(const Vec2& p) const {  // strictly inside the outline
    if (hole != nullptr) return inside_hole(*hole, p);
    return norm(p[0] - centre[0], p[1] - centre[1]) < radius;
  }
  /// True when p is on the wall's rock side (the closed side for the rock outside).
  [[nodiscard]] bool on_side(const Vec2& p) const { return side > 0 ? !inside(p) : inside(p) || distance(p) == 0; }
  /// Unsigned distance from p to the outline (m).
  [[nodiscard]] double distance(const Vec2& p) const {
    if (hole != nullptr) return distance_to_outline(*hole, p);
    return std::abs(norm(p[0] - centre[0], p[1] - centre[1]) - radius);
  }
  /// The outline's bounding box: {xmin, ymin, xmax, ymax}.
  [[nodiscard]] std::array<double, 4> box() const {
    if (roadway()) {
      const RoadwayOutline o = roadway_outline(*hole);
      return {o.cx - o.a, o.y0, o.cx + o.a, o.yc + o.R};
    }
    const Vec2 c = hole != nullptr ? hole->centre : centre;
    const double r = hole != nullptr ? hole->radius : radius;
    return {c[0] - r, c[1] - r, c[0] + r, c[1] + r};
  }
};

std::vector<Wall> walls_of(const Domain& domain) {
  std::vector<Wall> walls;
  if (domain.shape == DomainShape::disc) {
    Wall w;
    w.centre = disc_centre(domain);
    w.radius = disc_radius(domain);
    w.side = -1;
    w.name = "the disc's outline";
    walls.push_back(w);
  }
  for (const Hole& h : domain.holes) {
    Wall w;
    w.hole = &h;
    w.name = "hole " + quote(h.name);
    walls.push_back(w);
    if (!h.excavate_at.empty()) {
      w.side = -1;
      w.name += " (inside, excavated later)";
      walls.push_back(w);
    }
  }
  return walls;
}

/// A point of the outline and its outward normal.
struct Sample {
  Vec2 p;
  Vec2 n;
};

/// The outline of a roadway, counter-clockwise from the floor centre, sampled about every
/// `step` along its pieces, with fans of normals at its corners (an outward offset of a
/// corner is a circular arc about it).
std::vector<Sample> outline_samples(const RoadwayOutline& w, double step) {
  std::vector<Sample> s;
  auto segment = [&](Vec2 a, Vec2 b, Vec2 n) {
    const double len = norm(b[0] - a[0], b[1] - a[1]);
    const int m = std::max(1, static_cast<int>(std::ceil(len / step)));
    if (len == 0) return;
    for (int i = 0; i < m; ++i) {
      const double f = static_cast<double>(i) / m;
      s.push_back({{a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])}, n});
    }
  };
  auto arc = [&](Vec2 c, double r, double t0, double t1) {  // r = 0: a fan at c
    const int m = std::max(8, static_cast<int>(std::ceil(std::max(r, 8 * step) * std::abs(t1 - t0) / step)));
    if (std::abs(t1 - t0) < 1e-12) return;
    for (int i = 0; i < m; ++i) {
      const double t = t0 + (t1 - t0) * static_cast<double>(i) / m;
      s.push_back({{c[0] + r * std::cos(t), c[1] + r * std::sin(t)}, {std::cos(t), std::sin(t)}});
    }
  };
  const double t1 = std::atan2(w.y1 - w.yc, w.a);  // the arch normal's angle at the right wall top
  segment({w.cx, w.y0}, {w.cx + w.a, w.y0}, {0, -1});
  arc({w.cx + w.a, w.y0}, 0, -0.5 * pi, 0);
  segment({w.cx + w.a, w.y0}, {w.cx + w.a, w.y1}, {1, 0});
  arc({w.cx + w.a, w.y1}, 0, 0, t1);
  arc({w.cx, w.yc}, w.R, t1, pi - t1);
  arc({w.cx - w.a, w.y1}, 0, pi - t1, pi);
  segment({w.cx - w.a, w.y1}, {w.cx - w.a, w.y0}, {-1, 0});
  arc({w.cx - w.a, w.y0}, 0, pi, 1.5 * pi);
  segment({w.cx - w.a, w.y0}, {w.cx, w.y0}, {0, -1});
  return s;
}

/// The closed curve at distance s from a roadway outline on the wall's side, as a polyline:
/// the outline's samples moved by s along the normal towards that side, the ones nearer the
/// outline than s (an inward offset's swallowtails at the corners) left out.
std::vector<Vec2> roadway_offset(const Wall& w, const std::vector<Sample>& outline, double s) {
  std::vector<Vec2> out;
  const double t = w.side * s;
  for (const Sample& q : outline) {
    const Vec2 p{q.p[0] + t * q.n[0], q.p[1] + t * q.n[1]};
    if (s > 0 && w.side < 0 && (w.distance(p) < s * (1 - 1e-7) || !w.inside(p))) continue;
    out.push_back(p);
  }
  return out;
}

double polyline_length(const std::vector<Vec2>& c) {
  double L = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Vec2& a = c[i];
    const Vec2& b = c[(i + 1) % c.size()];
    L += norm(b[0] - a[0], b[1] - a[1]);
  }
  return L;
}

double polygon_area(const std::vector<Vec2>& c) {
  double A = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Vec2& a = c[i];
    const Vec2& b = c[(i + 1) % c.size()];
    A += a[0] * b[1] - b[0] * a[1];
  }
  return 0.5 * std::abs(A);
}

/// n points evenly spaced by arc length along a closed polyline, at (j + 1/2) L / n from
/// its first vertex.
std::vector<Vec2> resample(const std::vector<Vec2>& c, std::size_t n) {
  std::vector<Vec2> out;
  const double L = polyline_length(c);
  std::size_t seg = 0;
  double at = 0;  // arc length at the start of segment `seg`
  for (std::size_t j = 0; j < n; ++j) {
    const double target = (static_cast<double>(j) + 0.5) * L / static_cast<double>(n);
    for (;;) {
      const Vec2& a = c[seg];
      const Vec2& b = c[(seg + 1) % c.size()];
      const double len = norm(b[0] - a[0], b[1] - a[1]);
      if (at + len >= target || seg + 1 == c.size()) {
        const double f = len > 0 ? std::clamp((target - at) / len, 0.0, 1.0) : 0.0;
        out.push_back({a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])});
        break;
      }
      at += len;
      ++seg;
    }
  }
  return out;
}

/// The layers of one wall: points and their areas.
void add_layers(const Wall& w, int owner, double dx, int layers, ParticlePoints& out) {
  auto push = [&](const Vec2& p, double area, int k) {
    out.points.push_back(p);
    out.area.push_back(area);
    out.layer.push_back(1 + k);
    out.owner.push_back(owner);
    out.inside.push_back(w.side < 0 && w.hole != nullptr ? 1 : 0);
  };
  if (!w.roadway()) {
    // Rings at r = R + side (k + 1/2) dx, n = round(2 pi r / dx) points at the angles
    // (j + 1/2) 2 pi / n (mirror-symmetric about the x axis). The counts are not rounded to
    // the lattice's symmetry: rings of a multiple of four points line up radially along the
    // axes and diagonals, the links between them point there, and so do the cracks
    // (docs/FRACTURE.md, "Cracks without lattice directions").
    const Vec2 c = w.hole != nullptr ? w.hole->centre : w.centre;
    const double R = w.hole != nullptr ? w.hole->radius : w.radius;
    for (int k = 0; k < layers; ++k) {
      const double r = R + w.side * (k + 0.5) * dx;
      if (r < dx) break;  // the inside of a small hole: the lattice fills the rest
      const double band = pi * std::abs(std::pow(R + w.side * (k + 1.0) * dx, 2) -
                                        std::pow(R + w.side * static_cast<double>(k) * dx, 2));
      const auto n = static_cast<std::size_t>(std::max<long>(6, std::lround(2 * pi * r / dx)));
      for (std::size_t j = 0; j < n; ++j) {
        const double t = (static_cast<double>(j) + 0.5) * 2 * pi / static_cast<double>(n);
        push({c[0] + r * std::cos(t), c[1] + r * std::sin(t)}, band / static_cast<double>(n), k);
      }
    }
    return;
  }
  const std::vector<Sample> outline = outline_samples(roadway_outline(*w.hole), dx / 64);
  double area_inner = polygon_area(roadway_offset(w, outline, 0.0));
  for (int k = 0; k < layers; ++k) {
    const double s = (k + 0.5) * dx;
    const std::vector<Vec2> mid = roadway_offset(w, outline, s);
    const std::vector<Vec2> outer = roadway_offset(w, outline, (k + 1.0) * dx);
    if (mid.size() < 16 || outer.size() < 16) break;
    const double L = polyline_length(mid);
    if (L < 4 * dx) break;
    const double area_outer = polygon_area(outer);
    const double band = std::abs(area_outer - area_inner);
    const auto n = static_cast<std::size_t>(std::max<long>(3, std::lround(L / dx)));
    for (const Vec2& p : resample(mid, n)) {
      // Onto the offset curve: the polyline's chords cut the corners' arcs by up to 1e-3 dx.
      const Vec2 q = nearest_on_outline(*w.hole, p);
      const double e = norm(p[0] - q[0], p[1] - q[1]);
      push(e > 0 ? Vec2{q[0] + s * (p[0] - q[0]) / e, q[1] + s * (p[1] - q[1]) / e} : p,
           band / static_cast<double>(n), k);
    }
    area_inner = area_outer;
  }
}

/// How far p lies beyond the fitted band of the nearest wall on whose side it lies (m; < 0:
/// in a band; +inf: no wall).
double beyond_band(const std::vector<Wall>& walls, const Vec2& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls) {
    if (w.on_side(p)) d = std::min(d, w.distance(p) - w.band);
  }
  return d;
}

/// A uniform grid of points for nearest-point and neighbour queries.
class PointGrid {
 public:
  PointGrid(const std::vector<Vec2>& pts, const std::vector<std::size_t>& ids, double cell)
      : pts_(pts), cell_(cell) {
    for (const std::size_t i : ids) cells_[key(pts[i])].push_back(i);
  }
  template <class F>
  void for_near(const Vec2& p, int reach, F&& f) const {
    const auto [cx, cy] = index(p);
    for (std::int64_t y = cy - reach; y <= cy + reach; ++y) {
      for (std::int64_t x = cx - reach; x <= cx + reach; ++x) {
        const auto it = cells_.find(pack(x, y));
        if (it == cells_.end()) continue;
        for (const std::size_t j : it->second) f(j);
      }
    }
  }

 private:
  [[nodiscard]] std::pair<std::int64_t, std::int64_t> index(const Vec2& p) const {
    return {static_cast<std::int64_t>(std::floor(p[0] / cell_)),
            static_cast<std::int64_t>(std::floor(p[1] / cell_))};
  }
  static std::uint64_t pack(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(x) << 32) ^ (static_cast<std::uint64_t>(y) & 0xffffffffu);
  }
  [[nodiscard]] std::uint64_t key(const Vec2& p) const {
    const auto [x, y] = index(p);
    return pack(x, y);
  }
  const std::vector<Vec2>& pts_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

/// dW/dr / r of the 2D cubic spline with h = dx (support 2 dx), times dx^4: the
/// relaxation's repulsion per unit separation vector, dimensionless.
double spline_gradient_over_r(double r, double dx) {
  const double q = r / dx;
  constexpr double sigma = 10.0 / (7.0 * pi);
  double dfdq = 0;
  if (q < 1) {
    dfdq = -3 * q + 2.25 * q * q;
  } else if (q < 2) {
    dfdq = -0.75 * (2 - q) * (2 - q);
  }
  return q > 0 ? sigma * dfdq / q : 0.0;  // (dx^3 dW/dr) / (r / dx)
}

}  // namespace

double rock_area(const Domain& domain) {
  double A = domain.shape == DomainShape::disc ? pi * std::pow(disc_radius(domain), 2)
                                               : domain.width * domain.height;
  for (const Hole& h : domain.holes) {
    if (!h.excavate_at.empty()) continue;
    if (h.shape == HoleShape::circle) {
      A -= pi * h.radius * h.radius;
    } else {
      const double a = 0.5 * h.width, R = std::max(h.arch_radius, a);
      const double alpha = 2 * std::asin(std::min(1.0, a / R));  // the arch's central angle
      A -= 2 * a * h.wall_height + 0.5 * R * R * (alpha - std::sin(alpha));
    }
  }
  return A;
}

std::string fitted_walls_problem(const Domain& domain, const Discretisation& disc) {
  if (disc.walls != WallFit::fitted) return "";
  const std::vector<Wall> walls = walls_of(domain);
  const double reach = (disc.fitted_layers + 6) * disc.spacing;  // band, blend and areas
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const Wall& w = walls[i];
    if (w.side < 0 || w.hole == nullptr) continue;
    const auto b = w.box();
    if (b[0] - reach < domain.origin[0] || b[1] - reach < domain.origin[1] ||
        b[2] + reach > domain.origin[0] + domain.width || b[3] + reach > domain.origin[1] + domain.height) {
      return w.name + " lies within " + format_number(reach) +
             " m of the domain's edge (fitted_layers + 6 spacings: the fitted layers, the blend and "
             "their areas)";
    }
    if (domain.shape == DomainShape::disc) {
      const Vec2 c = disc_centre(domain);
      const double far = std::max({norm(b[0] - c[0], b[1] - c[1]), norm(b[2] - c[0], b[1] - c[1]),
                                   norm(b[0] - c[0], b[3] - c[1]), norm(b[2] - c[0], b[3] - c[1])});
      if (far + 2 * reach > disc_radius(domain)) {
        return w.name + " lies within " + format_number(2 * reach) + " m of the disc's outline";
      }
    }
    for (std::size_t j = i + 1; j < walls.size(); ++j) {
      const Wall& v = walls[j];
      if (v.side < 0 || v.hole == nullptr) continue;
      const auto c = v.box();
      const double gap = std::max({c[0] - b[2], b[0] - c[2], c[1] - b[3], b[1] - c[3]});
      if (gap < 2 * reach) {
        return w.name + " and " + v.name + " are less than " + format_number(2 * reach) +
               " m apart (their bounding boxes): their fitted layers and blends would overlap";
      }
    }
  }
  return "";
}

ParticlePoints particle_points(const Domain& domain, const Discretisation& disc) {
  const std::vector<Vec2> lattice = lattice_points(domain, disc);
  const double dx = disc.spacing;
  const double lattice_area = dx * lattice_row_spacing(disc);
  ParticlePoints out;
  if (disc.walls != WallFit::fitted || (domain.holes.empty() && domain.shape != DomainShape::disc)) {
    out.points = lattice;
    out.area.assign(lattice.size(), lattice_area);
    out.layer.assign(lattice.size(), 0);
    out.owner.assign(lattice.size(), -1);
    out.inside.assign(lattice.size(), 0);
    return out;
  }
  if (const std::string why = fitted_walls_problem(domain, disc); !why.empty()) {
    throw std::invalid_argument("discretisation.walls = \"fitted\": " + why);
  }
  std::vector<Wall> walls = walls_of(domain);
  const int K = disc.fitted_layers;
  for (Wall& w : walls) {
    w.band = K * dx;
  }

  // The fitted layers, then the lattice outside the bands, each with its depth beyond them.
  for (const Wall& w : walls) {
    const int owner = w.hole != nullptr ? static_cast<int>(w.hole - domain.holes.data()) : -2;
    add_layers(w, owner, dx, K, out);
  }
  const std::size_t fitted = out.points.size();
  std::vector<double> dist(fitted, 0.0);  // beyond the band (m)
  for (const Vec2& p : lattice) {
    const double d = beyond_band(walls, p);
    if (d < -1e-9 * dx) continue;
    out.points.push_back(p);
    out.area.push_back(lattice_area);
    out.layer.push_back(0);
    out.owner.push_back(-1);
    out.inside.push_back(0);
    dist.push_back(d);
  }
  const std::size_t n = out.points.size();

  // The blend: the lattice points within two spacings of the band, relaxed towards a
  // uniform distribution by the repulsion of the kernel gradient (its sum vanishes on a
  // uniform arrangement), the layers and the lattice further out held.
  std::vector<std::size_t> near, movable;
  for (std::size_t i = 0; i < n; ++i) {
    if (i < fitted || dist[i] < 8 * dx) near.push_back(i);
    if (i >= fitted && dist[i] < 2 * dx) movable.push_back(i);
  }
  {
    std::vector<Vec2> step(movable.size());
    for (int iter = 0; iter < 60; ++iter) {
      const PointGrid grid(out.points, near, 2 * dx);
      for (std::size_t m = 0; m < movable.size(); ++m) {
        const std::size_t i = movable[m];
        const Vec2& p = out.points[i];
        double gx = 0, gy = 0;
        grid.for_near(p, 1, [&](std::size_t j) {
          if (j == i) return;
          const double ex = p[0] - out.points[j][0], ey = p[1] - out.points[j][1];
          const double g = spline_gradient_over_r(norm(ex, ey), dx);
          gx += g * ex;
          gy += g * ey;
        });
        // -grad W points away from the neighbours; the step is a fraction of a spacing.
        double sx = -0.1 * gx, sy = -0.1 * gy;
        const double len = norm(sx, sy);
        if (len > 0.05 * dx) sx *= 0.05 * dx / len, sy *= 0.05 * dx / len;
        step[m] = {sx, sy};
      }
      for (std::size_t m = 0; m < movable.size(); ++m) {
        Vec2& p = out.points[movable[m]];
        const Vec2 q{p[0] + step[m][0], p[1] + step[m][1]};
        // Stays out of the band and in the rock.
        if (beyond_band(walls, q) >= -0.25 * dx && inside_material(domain, q)) p = q;
      }
    }
  }

  // Areas of the lattice points near the band: their Voronoi cells among the lattice and
  // blend points, clipped to the rock outside the band, sampled on a grid of dx / 16. The
  // lattice points 3.5 spacings or more beyond the band keep the lattice cell (no point
  // within 1.5 spacings of them moved, so that is their Voronoi cell).
  {
    std::vector<std::size_t> candidates;
    for (std::size_t i = fitted; i < n; ++i) {
      if (dist[i] < 6 * dx) candidates.push_back(i);
    }
    const PointGrid grid(out.points, candidates, dx);
    std::vector<double> count(n, 0.0);
    const double h = dx / 16;
    std::vector<std::array<double, 4>> boxes;
    for (const Wall& w : walls) {
      auto b = w.box();
      const double r = w.side > 0 ? w.band + 5 * dx : 0.0;  // the box holds the samples below
      boxes.push_back({b[0] - r, b[1] - r, b[2] + r, b[3] + r});
    }
    for (std::size_t bi = 0; bi < boxes.size(); ++bi) {
      const auto& b = boxes[bi];
      const auto nx = static_cast<std::int64_t>(std::ceil((b[2] - b[0]) / h));
      const auto ny = static_cast<std::int64_t>(std::ceil((b[3] - b[1]) / h));
      for (std::int64_t y = 0; y < ny; ++y) {
        for (std::int64_t x = 0; x < nx; ++x) {
          const Vec2 q{b[0] + (static_cast<double>(x) + 0.5) * h, b[1] + (static_cast<double>(y) + 0.5) * h};
          bool earlier = false;  // each sample once: in the first box that holds it
          for (std::size_t a = 0; a < bi && !earlier; ++a) {
            earlier = boxes[a][0] <= q[0] && q[0] < boxes[a][2] && boxes[a][1] <= q[1] && q[1] < boxes[a][3];
          }
          if (earlier || !inside_material(domain, q)) continue;
          const double d = beyond_band(walls, q);
          if (d < 0 || d >= 4.5 * dx) continue;
          std::size_t best = n;
          double best_r2 = std::numeric_limits<double>::infinity();
          grid.for_near(q, 2, [&](std::size_t j) {
            const double ex = q[0] - out.points[j][0], ey = q[1] - out.points[j][1];
            const double r2 = ex * ex + ey * ey;
            if (r2 < best_r2 || (r2 == best_r2 && j < best)) best_r2 = r2, best = j;
          });
          if (best < n) count[best] += 1;
        }
      }
    }
    for (std::size_t i = fitted; i < n; ++i) {
      if (dist[i] < 3.5 * dx) out.area[i] = count[i] * h * h;
    }
  }

  // Row-major order (rows of one spacing, x within a row), as the lattice's.
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto row = [&](std::size_t i) { return std::floor((out.points[i][1] - domain.origin[1]) / dx); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    const double ri = row(i), rj = row(j);
    return ri != rj ? ri < rj : out.points[i][0] < out.points[j][0];
  });
  ParticlePoints sorted;
  sorted.points.reserve(n);
  for (const std::size_t i : order) {
    sorted.points.push_back(out.points[i]);
    sorted.area.push_back(out.area[i]);
    sorted.layer.push_back(out.layer[i]);
    sorted.owner.push_back(out.owner[i]);
    sorted.inside.push_back(out.inside[i]);
  }
  return sorted;
}

}  // namespace htmsph
