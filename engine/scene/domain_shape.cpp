#include "engine/scene/domain_shape.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace htmsph {
namespace {

double hypot2(double x, double y) { return std::sqrt(x * x + y * y); }


}  // namespace

RoadwayOutline roadway_outline(const Hole& h) {
  const double a = 0.5 * h.width;
  const double R = h.arch_radius;
  // arch_radius < width/2 cannot reach the wall tops; discretise() refuses it, and the
  // clamp keeps the geometry queries defined (a semicircle) meanwhile.
  const double rise = std::sqrt(std::max(0.0, R * R - a * a));
  const double y1 = h.centre[1] + h.wall_height;
  return {h.centre[0], h.centre[1], y1, a, std::max(R, a), y1 - rise};
}

namespace {

// Lattice rows and columns. Offsets are measured from the domain origin; a point is kept
// when its offset is at most the rectangle's extent plus a rounding tolerance, so that a
// point that lies on the far edge in exact arithmetic (the shifted hexagonal rows when the
// width is a multiple of dx) is kept whatever the rounding.
constexpr double edge_tolerance = 1e-9;  // relative to dx

/// Number of k >= 0 with first + k * step <= extent (+ tolerance).
std::size_t count_steps(double first, double step, double extent) {
  const double limit = extent + edge_tolerance * step;
  if (first > limit) return 0;
  auto n = static_cast<std::size_t>(std::floor((limit - first) / step)) + 1;
  // The division may round either way; settle on the points as they will be computed.
  while (n > 0 && first + static_cast<double>(n - 1) * step > limit) --n;
  while (first + static_cast<double>(n) * step <= limit) ++n;
  return n;
}

struct LatticeShape {
  double dx, dy;          // column and row spacing (m)
  std::size_t rows;
  std::size_t cols_even;  // points in rows 0, 2, 4, ...
  std::size_t cols_odd;   // points in rows 1, 3, 5, ...
  double shift_odd;       // x shift of odd rows (m)
};

LatticeShape lattice_shape(const Domain& domain, const Discretisation& disc) {
  const double dx = disc.spacing;
  if (!(dx > 0) || !std::isfinite(dx)) {
    throw std::invalid_argument("discretisation spacing must be positive and finite, got " +
                                std::to_string(dx));
  }
  if (!(domain.width >= 0) || !(domain.height >= 0)) {
    throw std::invalid_argument("domain width and height must not be negative");
  }
  LatticeShape s{};
  s.dx = dx;
  s.dy = lattice_row_spacing(disc);
  s.shift_odd = disc.lattice == Lattice::hexagonal ? 0.5 * dx : 0.0;
  s.rows = count_steps(0.5 * s.dy, s.dy, domain.height);
  s.cols_even = count_steps(0.5 * dx, dx, domain.width);
  s.cols_odd = count_steps(0.5 * dx + s.shift_odd, dx, domain.width);
  return s;
}

/// inside_material() without the rectangle test: in the disc (for shape = disc) and
/// outside the holes open from the start.
bool inside_disc_and_rock(const Domain& domain, const Vec2& p) {
  if (domain.shape == DomainShape::disc) {
    const Vec2 c = disc_centre(domain);
    const double R = disc_radius(domain);
    const double ex = p[0] - c[0], ey = p[1] - c[1];
    if (!(ex * ex + ey * ey <= R * R)) return false;
  }
  for (const Hole& h : domain.holes) {
    if (h.excavate_at.empty() && inside_hole(h, p)) return false;
  }
  return true;
}

/// Calls f(point) for every lattice point of the rectangle in the outline (the disc) and
/// outside the holes open from the start, row by row (bottom to top), left to right within
/// a row.
template <class F>
void for_each_lattice_point(const Domain& domain, const Discretisation& disc, F&& f) {
  const LatticeShape s = lattice_shape(domain, disc);
  for (std::size_t j = 0; j < s.rows; ++j) {
    const double y = domain.origin[1] + (static_cast<double>(j) + 0.5) * s.dy;
    const bool odd = (j % 2) == 1;
    const std::size_t cols = odd ? s.cols_odd : s.cols_even;
    const double x0 = 0.5 * s.dx + (odd ? s.shift_odd : 0.0);
    for (std::size_t i = 0; i < cols; ++i) {
      const Vec2 p{domain.origin[0] + x0 + static_cast<double>(i) * s.dx, y};
      // In the rectangle by construction (up to the edge tolerance): the disc and holes.
      if (inside_disc_and_rock(domain, p)) f(p);
    }
  }
}


}  // namespace

Vec2 nearest_on_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double ex = b[0] - a[0], ey = b[1] - a[1];
  const double len2 = ex * ex + ey * ey;
  double t = 0;
  if (len2 > 0) t = std::clamp(((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / len2, 0.0, 1.0);
  return {a[0] + t * ex, a[1] + t * ey};
}

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 q = nearest_on_segment(p, a, b);
  return hypot2(p[0] - q[0], p[1] - q[1]);
}

bool inside_hole(const Hole& hole, const Vec2& p) {
  if (hole.shape == HoleShape::circle) {
    const double ex = p[0] - hole.centre[0], ey = p[1] - hole.centre[1];
    return ex * ex + ey * ey < hole.radius * hole.radius;
  }
  const RoadwayOutline o = roadway_outline(hole);
  const double ex = p[0] - o.cx;
  if (!(std::abs(ex) < o.a) || !(p[1] > o.y0)) return false;
  if (p[1] <= o.y1) return true;  // the wall part; the wall-top line is interior to the union
  const double ey = p[1] - o.yc;
  return ex * ex + ey * ey < o.R * o.R;
}

double distance_to_outline(const Hole& hole, const Vec2& p) {
  if (hole.shape == HoleShape::circle) {
    return std::abs(hypot2(p[0] - hole.centre[0], p[1] - hole.centre[1]) - hole.radius);
  }
  const RoadwayOutline o = roadway_outline(hole);
  const Vec2 floor_l{o.cx - o.a, o.y0}, floor_r{o.cx + o.a, o.y0};
  const Vec2 top_l{o.cx - o.a, o.y1}, top_r{o.cx + o.a, o.y1};
  double d = std::min({distance_to_segment(p, floor_l, floor_r),
                       distance_to_segment(p, floor_l, top_l),
                       distance_to_segment(p, floor_r, top_r)});
  // The arch: the arc between the wall tops through the apex. A point whose direction from
  // the arch centre lies in the arc's sector is nearest to the arc along the radius;
  // otherwise the nearest arc point is a wall top, which the walls already cover.
  const double ex = p[0] - o.cx, ey = p[1] - o.yc;
  const double rise = o.y1 - o.yc;  // >= 0
  if (ey * o.a >= std::abs(ex) * rise) d = std::min(d, std::abs(hypot2(ex, ey) - o.R));
  return d;
}

namespace {

/// The outline point nearest p and the radius of curvature there (0: a straight part or a
/// corner).
struct OutlinePoint {
  Vec2 point;
  double radius;
};

OutlinePoint nearest_outline_point(const Hole& hole, const Vec2& p) {
  if (hole.shape == HoleShape::circle) {
    const double ex = p[0] - hole.centre[0], ey = p[1] - hole.centre[1], r = hypot2(ex, ey);
    return {r > 0 ? Vec2{hole.centre[0] + hole.radius * ex / r, hole.centre[1] + hole.radius * ey / r}
                  : Vec2{hole.centre[0] + hole.radius, hole.centre[1]},
            hole.radius};
  }
  const RoadwayOutline o = roadway_outline(hole);
  const Vec2 fl{o.cx - o.a, o.y0}, fr{o.cx + o.a, o.y0}, tl{o.cx - o.a, o.y1}, tr{o.cx + o.a, o.y1};
  OutlinePoint best{nearest_on_segment(p, fl, fr), 0.0};
  double d = hypot2(p[0] - best.point[0], p[1] - best.point[1]);
  for (const Vec2& q : {nearest_on_segment(p, fl, tl), nearest_on_segment(p, fr, tr)}) {
    if (const double e = hypot2(p[0] - q[0], p[1] - q[1]); e < d) d = e, best.point = q;
  }
  // The arch, where p's direction from its centre lies in the arc's sector (as above).
  const double ex = p[0] - o.cx, ey = p[1] - o.yc, rise = o.y1 - o.yc, r = hypot2(ex, ey);
  if (ey * o.a >= std::abs(ex) * rise && r > 0 && std::abs(r - o.R) < d) {
    best = {{o.cx + o.R * ex / r, o.yc + o.R * ey / r}, o.R};
  }
  return best;
}

}  // namespace

Vec2 nearest_on_outline(const Hole& hole, const Vec2& p) {
  return nearest_outline_point(hole, p).point;
}

OutlineImage image_across_outline(const Hole& hole, const Vec2& p) {
  if (hole.shape == HoleShape::circle) {  // along the radius
    const double ex = p[0] - hole.centre[0], ey = p[1] - hole.centre[1], r = hypot2(ex, ey);
    const double s = r > 0 ? (2 * hole.radius - r) / r : 0.0;
    return {{hole.centre[0] + s * ex, hole.centre[1] + s * ey}, std::max(s, 0.0)};
  }
  const OutlinePoint q = nearest_outline_point(hole, p);
  const Vec2 image{2 * q.point[0] - p[0], 2 * q.point[1] - p[1]};
  if (q.radius == 0) return {image, 1.0};
  // on the arch: the parallel curves at distance delta have lengths in the ratio R -+ delta
  const double delta = hypot2(p[0] - q.point[0], p[1] - q.point[1]);
  return {image, std::max(q.radius - delta, 0.0) / (q.radius + delta)};
}

double distance_to_hole(const Hole& hole, const Vec2& p) {
  return inside_hole(hole, p) ? 0.0 : distance_to_outline(hole, p);
}

bool inside_rectangle(const Domain& domain, const Vec2& p) {
  return domain.origin[0] <= p[0] && p[0] <= domain.origin[0] + domain.width &&
         domain.origin[1] <= p[1] && p[1] <= domain.origin[1] + domain.height;
}

Vec2 disc_centre(const Domain& domain) {
  return {domain.origin[0] + 0.5 * domain.width, domain.origin[1] + 0.5 * domain.height};
}

double disc_radius(const Domain& domain) { return 0.5 * domain.width; }

bool inside_outline(const Domain& domain, const Vec2& p) {
  if (!inside_rectangle(domain, p)) return false;
  if (domain.shape == DomainShape::rectangle) return true;
  const Vec2 c = disc_centre(domain);
  const double R = disc_radius(domain);
  const double ex = p[0] - c[0], ey = p[1] - c[1];
  return ex * ex + ey * ey <= R * R;
}

bool inside_material(const Domain& domain, const Vec2& p) {
  return inside_rectangle(domain, p) && inside_disc_and_rock(domain, p);
}

std::vector<Vec2> lattice_points(const Domain& domain, const Discretisation& disc) {
  const LatticeShape s = lattice_shape(domain, disc);
  std::vector<Vec2> points;
  points.reserve(s.rows * std::max(s.cols_even, s.cols_odd));  // upper bound
  for_each_lattice_point(domain, disc, [&points](const Vec2& p) { points.push_back(p); });
  return points;
}

double lattice_points_bound(const Domain& domain, const Discretisation& disc) {
  const double dx = disc.spacing;
  const double dy = lattice_row_spacing(disc);
  if (!(dx > 0)) return INFINITY;
  return (std::max(domain.width, 0.0) / dx + 2) * (std::max(domain.height, 0.0) / dy + 2);
}

std::size_t count_lattice_points(const Domain& domain, const Discretisation& disc) {
  std::size_t n = 0;
  for_each_lattice_point(domain, disc, [&n](const Vec2&) { ++n; });
  return n;
}

bool inside_region(const Region& r, const Vec2& p) {
  if (r.shape == RegionShape::circle) {
    const double ex = p[0] - r.centre[0], ey = p[1] - r.centre[1];
    return ex * ex + ey * ey <= r.radius * r.radius;
  }
  return r.min[0] <= p[0] && p[0] <= r.max[0] && r.min[1] <= p[1] && p[1] <= r.max[1];
}

double lattice_row_spacing(const Discretisation& disc) {
  const double dx = disc.spacing;
  return disc.lattice == Lattice::hexagonal ? dx * std::sqrt(3.0) / 2 : dx;
}

}  // namespace htmsph
