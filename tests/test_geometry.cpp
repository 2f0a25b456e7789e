// Geometry and discretisation: lattices, holes, built-in and scene regions, materials.
// Scenes are built as C++ literals so that these tests do not depend on the parser.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/geometry/domain.hpp"
#include "engine/scene/fitted_points.hpp"
#include <iostream>
#include <map>

namespace htmsph {
namespace {

// Scene pieces, field by field (designated initialisers would have to name every field).
Domain rect(Vec2 origin, double width, double height) {
  Domain d;
  d.origin = origin;
  d.width = width;
  d.height = height;
  return d;
}

Hole circle_hole(const std::string& name, Vec2 c, double r, const std::string& stage = "") {
  Hole h;
  h.name = name;
  h.shape = HoleShape::circle;
  h.centre = c;
  h.radius = r;
  h.excavate_at = stage;
  return h;
}

Hole roadway_hole(const std::string& name, Vec2 floor_centre, double w, double wall, double R,
                  const std::string& stage = "") {
  Hole h;
  h.name = name;
  h.shape = HoleShape::roadway;
  h.centre = floor_centre;
  h.width = w;
  h.wall_height = wall;
  h.arch_radius = R;
  h.excavate_at = stage;
  return h;
}

Discretisation disc_of(double dx, Lattice lattice = Lattice::square, int layers = 1,
                       double thickness = 1.0) {
  Discretisation d;
  d.spacing = dx;
  d.lattice = lattice;
  d.thickness = thickness;
  d.boundary_layers = layers;
  return d;
}

Material material(const std::string& name, const std::string& region,
                  std::optional<double> density) {
  Material m;
  m.name = name;
  m.region = region;
  m[Prop::density] = density;
  return m;
}

Region box_region(const std::string& name, Vec2 min, Vec2 max) {
  Region r;
  r.name = name;
  r.shape = RegionShape::box;
  r.min = min;
  r.max = max;
  return r;
}

Region circle_region(const std::string& name, Vec2 centre, double radius) {
  Region r;
  r.name = name;
  r.shape = RegionShape::circle;
  r.centre = centre;
  r.radius = radius;
  return r;
}

// ---------------------------------------------------------------- brute-force references

/// A closed outline as a function of a parameter s in [0, 1).
using Curve = std::function<Vec2(double)>;

Curve circle_curve(const Hole& h) {
  return [h](double s) {
    const double t = 2 * std::numbers::pi * s;
    return Vec2{h.centre[0] + h.radius * std::cos(t), h.centre[1] + h.radius * std::sin(t)};
  };
}

/// Floor, right wall, arch (right to left through the apex), left wall; written from the
/// shape's definition, independent of the implementation.
Curve roadway_curve(const Hole& h) {
  return [h](double s) {
    const double a = h.width / 2, R = h.arch_radius, x0 = h.centre[0], y0 = h.centre[1];
    const double y1 = y0 + h.wall_height, yc = y1 - std::sqrt(R * R - a * a);
    const double t0 = std::atan2(y1 - yc, a);  // angle of the right wall top
    const double u = 4 * s;
    if (u < 1) return Vec2{x0 - a + 2 * a * u, y0};
    if (u < 2) return Vec2{x0 + a, y0 + h.wall_height * (u - 1)};
    if (u < 3) {
      const double t = t0 + (std::numbers::pi - 2 * t0) * (u - 2);
      return Vec2{x0 + R * std::cos(t), yc + R * std::sin(t)};
    }
    return Vec2{x0 - a, y1 - h.wall_height * (u - 3)};
  };
}

double dist(const Vec2& p, const Vec2& q) { return std::hypot(p[0] - q[0], p[1] - q[1]); }

/// Distance from p to a curve: the best of n samples, refined by a ternary search between
/// its neighbouring samples (the distance is unimodal there once the sampling is fine).
double sampled_distance(const Curve& c, const Vec2& p, int n = 4000) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    const double d = dist(p, c(static_cast<double>(k) / n));
    if (d < best_d) { best_d = d; best = k; }
  }
  // the curve pieces meet at corners: refine on each side of the best sample separately
  auto wrap = [](double s) { return s - std::floor(s); };
  for (const int side : {-1, 1}) {
    double lo = static_cast<double>(best) / n, hi = static_cast<double>(best + side) / n;
    if (lo > hi) std::swap(lo, hi);
    for (int it = 0; it < 200; ++it) {
      const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
      if (dist(p, c(wrap(m1))) < dist(p, c(wrap(m2)))) hi = m2; else lo = m1;
    }
    best_d = std::min(best_d, dist(p, c(wrap(0.5 * (lo + hi)))));
  }
  return best_d;
}

/// The square lattice of a rectangle, by the definition, with a keep predicate.
std::vector<Vec2> square_points(const Domain& d, double dx, const std::function<bool(Vec2)>& keep) {
  std::vector<Vec2> out;
  for (int j = 0; (j + 0.5) * dx <= d.height; ++j) {
    for (int i = 0; (i + 0.5) * dx <= d.width; ++i) {
      const Vec2 p{d.origin[0] + (i + 0.5) * dx, d.origin[1] + (j + 0.5) * dx};
      if (keep(p)) out.push_back(p);
    }
  }
  return out;
}

// ---------------------------------------------------------------- lattices

TEST(GeometryLattice, SquareCountAndTotalVolume) {
  Scene scene;
  scene.domain = rect({-20, -20}, 40, 40);
  scene.discretisation = disc_of(0.2, Lattice::square, 1, 0.5);
  scene.materials = {material("rock", "all", 2600)};
  EXPECT_EQ(count_lattice_points(scene.domain, scene.discretisation), 40000u);
  GroupTable groups;
  const Particles P = discretise(scene, groups);
  ASSERT_EQ(P.n, 40000u);
  double volume = 0, mass = 0;
  for (std::size_t i = 0; i < P.n; ++i) { volume += P.volume[i]; mass += P.mass[i]; }
  const double expected = 40.0 * 40.0 * 0.5;
  EXPECT_NEAR(volume, expected, 1e-9 * expected);
  EXPECT_NEAR(mass, 2600 * expected, 1e-9 * 2600 * expected);
}

TEST(GeometryLattice, SquareRowMajorOrder) {
  const Domain d = rect({1, 2}, 1, 0.5);
  const auto pts = lattice_points(d, disc_of(0.25));
  ASSERT_EQ(pts.size(), 8u);
  EXPECT_DOUBLE_EQ(pts[0][0], 1.125);
  EXPECT_DOUBLE_EQ(pts[0][1], 2.125);
  EXPECT_DOUBLE_EQ(pts[3][0], 1.875);
  EXPECT_DOUBLE_EQ(pts[4][0], 1.125);
  EXPECT_DOUBLE_EQ(pts[4][1], 2.375);
}

TEST(GeometryLattice, CircularHoleRemovesInsidePoints) {
  Domain d = rect({0, 0}, 10, 8);
  d.holes = {circle_hole("c", {4.3, 3.9}, 1.7)};
  const double dx = 0.1;
  const auto expected = square_points(d, dx, [](Vec2 p) {
    return std::pow(p[0] - 4.3, 2) + std::pow(p[1] - 3.9, 2) >= 1.7 * 1.7;
  });
  const auto pts = lattice_points(d, disc_of(dx));
  ASSERT_EQ(pts.size(), expected.size());
  EXPECT_LT(pts.size(), 100u * 80u);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    EXPECT_DOUBLE_EQ(pts[k][0], expected[k][0]);
    EXPECT_DOUBLE_EQ(pts[k][1], expected[k][1]);
  }
}

TEST(GeometryLattice, HoleExcavatedLaterKeepsItsPoints) {
  Domain d = rect({0, 0}, 10, 8);
  const std::size_t full = count_lattice_points(d, disc_of(0.1));
  d.holes = {circle_hole("c", {5, 4}, 2, "excavate")};
  EXPECT_EQ(count_lattice_points(d, disc_of(0.1)), full);
}

TEST(GeometryLattice, HexagonalNearestNeighbourDistanceIsDx) {
  const Domain d = rect({-1, 0.5}, 3, 2.5);
  const double dx = 0.2, dy = dx * std::sqrt(3.0) / 2;
  const auto pts = lattice_points(d, disc_of(dx, Lattice::hexagonal));
  ASSERT_GT(pts.size(), 100u);
  // rows and their shift, as defined
  EXPECT_DOUBLE_EQ(pts[0][0], -1 + 0.5 * dx);
  EXPECT_DOUBLE_EQ(pts[0][1], 0.5 + 0.5 * dy);
  int interior = 0;
  for (std::size_t a = 0; a < pts.size(); ++a) {
    const Vec2& p = pts[a];
    EXPECT_TRUE(inside_rectangle(d, p));
    const bool is_interior = p[0] - d.origin[0] > 1.5 * dx && d.origin[0] + d.width - p[0] > 1.5 * dx &&
                             p[1] - d.origin[1] > 1.5 * dx && d.origin[1] + d.height - p[1] > 1.5 * dx;
    if (!is_interior) continue;
    ++interior;
    double nearest = std::numeric_limits<double>::infinity();
    int at_dx = 0;
    for (std::size_t b = 0; b < pts.size(); ++b) {
      if (a == b) continue;
      const double r = dist(p, pts[b]);
      nearest = std::min(nearest, r);
      if (std::abs(r - dx) < 1e-9) ++at_dx;
    }
    EXPECT_NEAR(nearest, dx, 1e-12);
    EXPECT_EQ(at_dx, 6);
  }
  EXPECT_GT(interior, 50);
}

TEST(GeometryLattice, HexagonalCellVolume) {
  Scene scene;
  scene.domain = rect({0, 0}, 2, 2);
  scene.discretisation = disc_of(0.1, Lattice::hexagonal, 1, 2.0);
  GroupTable groups;
  const Particles P = discretise(scene, groups);
  ASSERT_GT(P.n, 0u);
  EXPECT_DOUBLE_EQ(P.volume[0], 0.1 * 0.1 * std::sqrt(3.0) / 2 * 2.0);
  EXPECT_EQ(P.mass[0], 0.0);  // no material, no density
}

TEST(GeometryLattice, CountEqualsPointsSize) {
  Domain plain = rect({-3, 1}, 7.3, 5.1);
  Domain with_circle = plain;
  with_circle.holes = {circle_hole("c", {0.5, 3.5}, 1.2)};
  Domain with_roadway = plain;
  with_roadway.holes = {roadway_hole("r", {0.5, 2.0}, 2.4, 1.5, 1.6)};
  Domain with_both = plain;
  with_both.holes = {roadway_hole("r", {-1.5, 1.5}, 2.0, 1.0, 1.0),
                     circle_hole("c", {2.5, 4.0}, 0.8), circle_hole("later", {2.5, 2.0}, 0.6, "s2")};
  for (const Domain* d : {&plain, &with_circle, &with_roadway, &with_both}) {
    for (const Lattice l : {Lattice::square, Lattice::hexagonal}) {
      for (const double dx : {0.1, 0.13, 0.25}) {
        const auto disc = disc_of(dx, l);
        EXPECT_EQ(count_lattice_points(*d, disc), lattice_points(*d, disc).size());
      }
    }
  }
  // the holes do remove points
  EXPECT_LT(count_lattice_points(with_roadway, disc_of(0.1)), count_lattice_points(plain, disc_of(0.1)));
}

TEST(GeometryLattice, HexagonalShiftedRowsReachTheFarEdge) {
  // width a multiple of dx: the shifted rows end exactly on the right edge and are kept
  const Domain d = rect({0, 0}, 0.3, 1);
  const auto pts = lattice_points(d, disc_of(0.1, Lattice::hexagonal));
  std::size_t row0 = 0, row1 = 0;
  for (const Vec2& p : pts) {
    if (p[1] == pts.front()[1]) ++row0;
    if (std::abs(p[1] - pts.front()[1] - 0.1 * std::sqrt(3.0) / 2) < 1e-12) ++row1;
  }
  EXPECT_EQ(row0, 3u);
  EXPECT_EQ(row1, 3u);
  EXPECT_THROW(lattice_points(d, disc_of(0.0)), std::invalid_argument);
}

// ---------------------------------------------------------------- disc domains

Domain disc_domain(Vec2 origin, double diameter) {
  Domain d = rect(origin, diameter, diameter);
  d.shape = DomainShape::disc;
  return d;
}

// The disc inscribed in the rectangle: exactly the rectangle's lattice points within the
// closed circle (a reference written from the definition), about pi R^2 / cell area of
// them (within 2%; the Gauss circle error at R/dx = 25 is well under 1%), and
// count_lattice_points, lattice_points and inside_material agree.
TEST(GeometryDisc, LatticePointsInsideTheCircle) {
  const double D = 0.05, dx = 0.001, R = D / 2;
  const Domain d = disc_domain({0.1, -0.2}, D);
  const Vec2 c{0.1 + R, -0.2 + R};
  EXPECT_DOUBLE_EQ(disc_centre(d)[0], c[0]);
  EXPECT_DOUBLE_EQ(disc_centre(d)[1], c[1]);
  EXPECT_DOUBLE_EQ(disc_radius(d), R);
  const auto expected = square_points(d, dx, [&](Vec2 p) {
    return (p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) <= R * R;
  });
  const auto pts = lattice_points(d, disc_of(dx));
  ASSERT_EQ(pts.size(), expected.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    EXPECT_DOUBLE_EQ(pts[k][0], expected[k][0]);
    EXPECT_DOUBLE_EQ(pts[k][1], expected[k][1]);
    EXPECT_TRUE(inside_material(d, pts[k]));
  }
  EXPECT_NEAR(static_cast<double>(pts.size()) / (std::numbers::pi * R * R / (dx * dx)), 1.0, 0.02);
  // the rectangle's points outside the circle are not material
  Domain full = d;
  full.shape = DomainShape::rectangle;
  std::size_t outside = 0;
  for (const Vec2& p : lattice_points(full, disc_of(dx))) outside += inside_material(d, p) ? 0 : 1;
  EXPECT_EQ(outside + pts.size(), count_lattice_points(full, disc_of(dx)));
  EXPECT_FALSE(inside_material(d, {0.1 + 0.001, -0.2 + 0.001}));  // a corner of the rectangle
  EXPECT_TRUE(inside_material(d, {c[0] + R, c[1]}));              // on the circle: closed
  EXPECT_FALSE(inside_outline(d, {c[0] + R * (1 + 1e-9), c[1]}));
  EXPECT_TRUE(inside_rectangle(d, {0.1 + 0.001, -0.2 + 0.001}));
}

TEST(GeometryDisc, CountAgreesOnBothLatticesAndWithHoles) {
  Domain plain = disc_domain({-1, 2}, 3.0);
  Domain holed = plain;
  holed.holes = {circle_hole("c", {0.5, 3.5}, 0.4), circle_hole("later", {-0.2, 3.0}, 0.3, "s2")};
  for (const Domain* d : {&plain, &holed}) {
    for (const Lattice l : {Lattice::square, Lattice::hexagonal}) {
      for (const double dx : {0.05, 0.07, 0.1}) {
        const auto disc = disc_of(dx, l);
        const auto pts = lattice_points(*d, disc);
        EXPECT_EQ(count_lattice_points(*d, disc), pts.size());
        for (const Vec2& p : pts) EXPECT_TRUE(inside_material(*d, p));
        const double cell = l == Lattice::square ? dx * dx : dx * dx * std::sqrt(3.0) / 2;
        if (d == &plain) {
          EXPECT_NEAR(static_cast<double>(pts.size()) * cell / (std::numbers::pi * 1.5 * 1.5), 1.0, 0.02)
              << dx;
        }
      }
    }
  }
  EXPECT_LT(count_lattice_points(holed, disc_of(0.05)), count_lattice_points(plain, disc_of(0.05)));
}

// The sides of a disc: the ring within boundary_layers x dx of the circle, split into four
// quarters by the direction of the outward normal (within 45 degrees, inclusive, of -x, +x,
// -y, +y). By symmetry of the square lattice about the centre the four have equal counts.
TEST(GeometryDisc, SideRegionsAreQuarterRings) {
  for (const int layers : {1, 2}) {
    Scene s;
    s.domain = disc_domain({0, 0}, 0.05);
    s.discretisation = disc_of(0.001, Lattice::square, layers, 0.025);
    s.materials = {material("granite", "all", 2650)};
    GroupTable g;
    const Particles P = discretise(s, g);
    const double R = 0.025, reach = layers * 0.001 * (1 + 1e-9);
    std::size_t n[4] = {0, 0, 0, 0};
    double volume = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double ex = P.X[i] - R, ey = P.Y[i] - R, r = std::hypot(ex, ey);
      const bool ring = R - r <= reach;
      const double a = std::atan2(ey, ex);  // the outward normal's angle
      const double pi = std::numbers::pi, q = pi / 4 + 1e-12;
      const bool in[4] = {ring && std::abs(std::abs(a) - pi) <= q, ring && std::abs(a) <= q,
                          ring && std::abs(a + pi / 2) <= q, ring && std::abs(a - pi / 2) <= q};
      const char* names[4] = {"left", "right", "bottom", "top"};
      for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(P.in_group(i, g.bit(names[k])), in[k]) << names[k] << " " << P.X[i] << "," << P.Y[i];
        n[k] += in[k];
      }
      volume += P.volume[i];
    }
    EXPECT_GT(n[0], static_cast<std::size_t>(layers) * 35u);  // a quarter of 2 pi R / dx ~ 39 per layer
    EXPECT_EQ(n[0], n[1]);
    EXPECT_EQ(n[0], n[2]);
    EXPECT_EQ(n[0], n[3]);
    EXPECT_NEAR(volume / (std::numbers::pi * R * R * 0.025), 1.0, 0.02);
  }
}

TEST(GeometryDisc, RefusesANonSquareRectangle) {
  Scene s;
  s.domain = rect({0, 0}, 1, 2);
  s.domain.shape = DomainShape::disc;
  s.discretisation = disc_of(0.1);
  GroupTable g;
  EXPECT_THROW(discretise(s, g), std::invalid_argument);
}

// ---------------------------------------------------------------- holes

TEST(GeometryHole, CircleInsideIsStrict) {
  const Hole h = circle_hole("c", {1, 2}, 0.5);
  EXPECT_TRUE(inside_hole(h, {1, 2}));
  EXPECT_TRUE(inside_hole(h, {1.49, 2}));
  EXPECT_FALSE(inside_hole(h, {1.5, 2}));
  EXPECT_FALSE(inside_hole(h, {1, 2.5}));
  EXPECT_DOUBLE_EQ(distance_to_hole(h, {3, 2}), 1.5);
  EXPECT_EQ(distance_to_hole(h, {1.2, 2}), 0.0);
}

TEST(GeometryHole, RoadwaySemicircleInsideOutside) {
  // floor at y = 1 around x = 0, 4 m wide, walls 3 m, arch radius 2: apex at y = 6
  const Hole h = roadway_hole("r", {0, 1}, 4, 3, 2);
  const double e = 1e-9;
  EXPECT_TRUE(inside_hole(h, {0, 1 + e}));     // just above the floor
  EXPECT_FALSE(inside_hole(h, {0, 1}));        // on the floor
  EXPECT_FALSE(inside_hole(h, {0, 1 - e}));    // below the floor
  EXPECT_FALSE(inside_hole(h, {2, 2.5}));      // on the right wall
  EXPECT_FALSE(inside_hole(h, {-2, 2.5}));     // on the left wall
  EXPECT_TRUE(inside_hole(h, {2 - e, 2.5}));   // just inside the wall
  EXPECT_FALSE(inside_hole(h, {2 + e, 2.5}));  // just outside the wall
  EXPECT_TRUE(inside_hole(h, {0, 4}));         // the wall-top line is inside the union
  EXPECT_TRUE(inside_hole(h, {1.9, 4}));
  EXPECT_TRUE(inside_hole(h, {0, 6 - e}));     // below the apex
  EXPECT_FALSE(inside_hole(h, {0, 6}));        // the apex itself
  EXPECT_FALSE(inside_hole(h, {0, 6 + e}));    // above the apex
  const double c45 = 2 / std::sqrt(2.0);
  EXPECT_TRUE(inside_hole(h, {c45 * (1 - 1e-6), 4 + c45 * (1 - 1e-6)}));
  EXPECT_FALSE(inside_hole(h, {c45 * (1 + 1e-6), 4 + c45 * (1 + 1e-6)}));  // just outside the arch
  for (const Vec2 corner : {Vec2{-2, 1}, Vec2{2, 1}, Vec2{-2, 4}, Vec2{2, 4}}) {
    EXPECT_FALSE(inside_hole(h, corner)) << corner[0] << "," << corner[1];
  }
  EXPECT_TRUE(inside_hole(h, {-2 + e, 1 + e}));
  EXPECT_TRUE(inside_hole(h, {2 - e, 4 - e}));
  EXPECT_FALSE(inside_hole(h, {2 - e, 4 + 1e-3}));  // above a wall top, beside the arch foot
}

TEST(GeometryHole, RoadwayFlatterArch) {
  // arch radius 3 > width/2 = 2: arch centre at y = 4 - sqrt(5), apex at 4 + 3 - sqrt(5)
  const Hole h = roadway_hole("r", {0, 1}, 4, 3, 3);
  const double apex = 4 + 3 - std::sqrt(5.0), e = 1e-9;
  EXPECT_TRUE(inside_hole(h, {0, apex - e}));
  EXPECT_FALSE(inside_hole(h, {0, apex}));
  EXPECT_FALSE(inside_hole(h, {0, apex + e}));
  EXPECT_TRUE(inside_hole(h, {0, 4.5}));
  // inside a semicircular arch of the same width, outside this one
  EXPECT_FALSE(inside_hole(h, {1.9, 4.3}));
  EXPECT_TRUE(inside_hole(roadway_hole("s", {0, 1}, 4, 3, 2), {1.9, 4.3}));
  // only the part above the wall tops belongs to the arch: below, the walls bound the hole
  EXPECT_FALSE(inside_hole(h, {2.5, 3.5}));
  EXPECT_FALSE(inside_hole(h, {0, 0.5}));
  EXPECT_TRUE(inside_hole(h, {1.99, 4.0}));
  EXPECT_TRUE(inside_hole(h, {1.99, 1.01}));
  EXPECT_DOUBLE_EQ(distance_to_hole(h, {0, apex + 1}), 1.0);
  EXPECT_DOUBLE_EQ(distance_to_hole(h, {0, -1}), 2.0);
  EXPECT_DOUBLE_EQ(distance_to_hole(h, {3, 2}), 1.0);
}

void expect_distance_matches_sampling(const Hole& h, const Curve& c, Vec2 lo, Vec2 hi) {
  int checked = 0;
  for (int j = 0; j <= 30; ++j) {
    for (int i = 0; i <= 30; ++i) {
      const Vec2 p{lo[0] + (hi[0] - lo[0]) * i / 30.0 + 1e-3 * j, lo[1] + (hi[1] - lo[1]) * j / 30.0};
      if (inside_hole(h, p)) {
        EXPECT_EQ(distance_to_hole(h, p), 0.0);
        continue;
      }
      ++checked;
      EXPECT_NEAR(distance_to_hole(h, p), sampled_distance(c, p), 1e-6) << p[0] << "," << p[1];
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(GeometryHole, DistanceMatchesSampledOutline) {
  const Hole circle = circle_hole("c", {1, -1}, 1.5);
  expect_distance_matches_sampling(circle, circle_curve(circle), {-2, -4}, {4, 2});
  const Hole semi = roadway_hole("s", {0, 0}, 4, 2.5, 2);
  expect_distance_matches_sampling(semi, roadway_curve(semi), {-4, -2}, {4, 7});
  const Hole flat = roadway_hole("f", {1, -1}, 5, 2, 4);
  expect_distance_matches_sampling(flat, roadway_curve(flat), {-3, -3}, {5, 4});
  // an arch centre below the floor: short walls under a flat arch
  const Hole low = roadway_hole("l", {0, 0}, 4, 0.5, 6);
  expect_distance_matches_sampling(low, roadway_curve(low), {-3, -7}, {3, 3});
}

// The mirror image across an outline (the ghosts of [[boundary]] at = "wall"): 2 q - p for the
// nearest outline point q, at the same distance on the other side, with the ratio of the
// area elements: (R - d) / (R + d) on a circle or arch, 1 on straight walls and at corners.
TEST(GeometryHole, ImageAcrossTheOutline) {
  const auto expect_image = [](const OutlineImage& g, Vec2 point, double ratio) {
    EXPECT_NEAR(g.point[0], point[0], 1e-12);
    EXPECT_NEAR(g.point[1], point[1], 1e-12);
    EXPECT_NEAR(g.area_ratio, ratio, 1e-12);
  };
  const Hole circle = circle_hole("c", {1, -1}, 1.5);
  // r = 2 at 0 deg and 90 deg: the image at r' = 1, ratio (2a - r) / r = 0.5
  expect_image(image_across_outline(circle, {3, -1}), {2, -1}, 0.5);
  expect_image(image_across_outline(circle, {1, 1}), {1, 0}, 0.5);
  const Hole road = roadway_hole("s", {0, 0}, 4, 2.5, 2);  // walls at x = +-2, arch centre (0, 2.5)
  expect_image(image_across_outline(road, {2.3, 1.0}), {1.7, 1.0}, 1.0);   // the right wall
  expect_image(image_across_outline(road, {-0.5, -0.2}), {-0.5, 0.2}, 1.0);  // the floor
  expect_image(image_across_outline(road, {0, 4.9}), {0, 4.1}, (2 - 0.4) / (2 + 0.4));  // crown
  expect_image(image_across_outline(road, {2.3, -0.4}), {1.7, 0.4}, 1.0);  // past a floor corner
  // the image lies inside the hole, at the point's distance from the outline (past a corner
  // nearer: the corner's quadrant of the hole is nearer a wall or the floor)
  for (const Vec2 p : {Vec2{2.3, 1.0}, Vec2{1.6, 4.0}, Vec2{-1.3, 4.2}, Vec2{0.3, -0.25}}) {
    const OutlineImage g = image_across_outline(road, p);
    EXPECT_TRUE(inside_hole(road, g.point)) << p[0] << ", " << p[1];
    EXPECT_NEAR(distance_to_outline(road, g.point), distance_to_outline(road, p), 1e-12);
  }
  const OutlineImage corner = image_across_outline(road, {-2.1, -0.1});
  EXPECT_TRUE(inside_hole(road, corner.point));
  EXPECT_NEAR(distance_to_outline(road, corner.point), 0.1, 1e-12);
}

// ---------------------------------------------------------------- regions and materials

Scene box_scene(int layers) {
  Scene s;
  s.domain = rect({-2, 1}, 4, 3);
  s.discretisation = disc_of(0.25, Lattice::square, layers);
  s.materials = {material("rock", "all", 2500)};
  return s;
}

TEST(GeometryRegions, BuiltInRegistrationOrder) {
  Scene s = box_scene(1);
  s.domain.holes = {circle_hole("a", {0, 2.5}, 0.5), roadway_hole("b", {1, 1.5}, 0.6, 0.3, 0.3, "st")};
  s.regions = {circle_region("zone", {0, 0}, 1)};
  GroupTable g;
  discretise(s, g);
  const std::vector<std::string> expected{"all", "left", "right", "bottom", "top", "wall:a",
                                          "hole:a", "wall:b", "hole:b", "zone"};
  EXPECT_EQ(g.names, expected);
}

TEST(GeometryRegions, OuterBoundaryLayers) {
  for (const int layers : {1, 2}) {
    GroupTable g;
    const Particles P = discretise(box_scene(layers), g);
    ASSERT_EQ(P.n, 16u * 12u);
    const int left = g.bit("left"), right = g.bit("right"), bottom = g.bit("bottom"),
              top = g.bit("top"), all = g.bit("all");
    std::size_t n_left = 0, n_right = 0, n_bottom = 0, n_top = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      const std::size_t col = i % 16, row = i / 16;  // row-major
      EXPECT_TRUE(P.in_group(i, all));
      EXPECT_EQ(P.in_group(i, left), col < static_cast<std::size_t>(layers)) << i;
      EXPECT_EQ(P.in_group(i, right), col >= 16u - static_cast<std::size_t>(layers)) << i;
      EXPECT_EQ(P.in_group(i, bottom), row < static_cast<std::size_t>(layers)) << i;
      EXPECT_EQ(P.in_group(i, top), row >= 12u - static_cast<std::size_t>(layers)) << i;
      n_left += P.in_group(i, left);
      n_right += P.in_group(i, right);
      n_bottom += P.in_group(i, bottom);
      n_top += P.in_group(i, top);
    }
    EXPECT_EQ(n_left, 12u * layers);
    EXPECT_EQ(n_right, 12u * layers);
    EXPECT_EQ(n_bottom, 16u * layers);
    EXPECT_EQ(n_top, 16u * layers);
  }
}

TEST(GeometryRegions, HexagonalBoundaryLayersByDistance) {
  // the rule on any lattice: distance to the edge <= boundary_layers * dx
  for (const int layers : {1, 2, 3}) {
    Scene s = box_scene(layers);
    s.discretisation.lattice = Lattice::hexagonal;
    GroupTable g;
    const Particles P = discretise(s, g);
    const double reach = layers * 0.25 * (1 + 1e-9);
    std::size_t n_bottom = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      EXPECT_EQ(P.in_group(i, g.bit("left")), P.X[i] - (-2.0) <= reach);
      EXPECT_EQ(P.in_group(i, g.bit("right")), 2.0 - P.X[i] <= reach);
      EXPECT_EQ(P.in_group(i, g.bit("bottom")), P.Y[i] - 1.0 <= reach);
      EXPECT_EQ(P.in_group(i, g.bit("top")), 4.0 - P.Y[i] <= reach);
      n_bottom += P.in_group(i, g.bit("bottom"));
    }
    // rows at (j + 1/2) dx sqrt(3)/2: boundary_layers 1 to 3 take that many rows
    EXPECT_EQ(n_bottom, 16u * static_cast<std::size_t>(layers));
  }
  // the odd rows start exactly dx from the left edge: with one layer every row still has
  // its first point in "left", so a boundary condition reaches every row
  GroupTable g;
  Scene s = box_scene(1);
  s.discretisation.lattice = Lattice::hexagonal;
  const Particles P = discretise(s, g);
  EXPECT_TRUE(P.in_group(0, g.bit("left")));
  EXPECT_TRUE(P.in_group(16, g.bit("left")));  // first point of row 1 (16 points in row 0)
  EXPECT_DOUBLE_EQ(P.X[16], -2.0 + 0.25);
  EXPECT_FALSE(P.in_group(17, g.bit("left")));
}

TEST(GeometryRegions, HoleWallLayer) {
  Scene s;
  s.domain = rect({0, 0}, 12, 8);
  s.discretisation = disc_of(0.1);
  const Hole c = circle_hole("c", {3, 4}, 1.3);
  const Hole r = roadway_hole("r", {8, 2.5}, 3, 2, 2.2);
  s.domain.holes = {c, r};
  GroupTable g;
  const Particles P = discretise(s, g);
  const double dx = 0.1;
  for (const auto& [hole, curve] : {std::pair{c, circle_curve(c)}, std::pair{r, roadway_curve(r)}}) {
    const int wall = g.bit("wall:" + hole.name);
    ASSERT_GE(wall, 0);
    // the outline's bounding box, grown by dx: particles beyond it are far from the wall
    Vec2 lo{1e30, 1e30}, hi{-1e30, -1e30};
    for (int k = 0; k < 1000; ++k) {
      const Vec2 q = curve(k / 1000.0);
      for (int a = 0; a < 2; ++a) { lo[a] = std::min(lo[a], q[a] - dx); hi[a] = std::max(hi[a], q[a] + dx); }
    }
    std::size_t members = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      const Vec2 p{P.X[i], P.Y[i]};
      EXPECT_FALSE(inside_hole(hole, p));
      const bool near = p[0] > lo[0] && p[0] < hi[0] && p[1] > lo[1] && p[1] < hi[1];
      if (!near) {
        EXPECT_FALSE(P.in_group(i, wall));
        continue;
      }
      const double d = sampled_distance(curve, p, 2000);
      if (P.in_group(i, wall)) {
        ++members;
        EXPECT_LT(d, dx + 1e-9);
      }
      if (d < 0.5 * dx) {
        EXPECT_TRUE(P.in_group(i, wall)) << hole.name << " " << p[0] << "," << p[1];
      }
    }
    EXPECT_GT(members, 50u);
  }
}

TEST(GeometryRegions, HoleOfLaterExcavation) {
  Scene s;
  s.domain = rect({0, 0}, 10, 6);
  s.discretisation = disc_of(0.1);
  s.domain.holes = {circle_hole("open", {2, 3}, 1), circle_hole("later", {6.05, 2.95}, 1.25, "excavation"),
                    roadway_hole("tunnel", {8.5, 1}, 1.6, 1, 0.8, "excavation")};
  GroupTable g;
  const Particles P = discretise(s, g);
  const int open = g.bit("hole:open"), later = g.bit("hole:later"), tunnel = g.bit("hole:tunnel");
  std::size_t n_later = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double x = P.X[i], y = P.Y[i];
    EXPECT_GE(std::pow(x - 2, 2) + std::pow(y - 3, 2), 1.0);  // the open hole has no particles
    EXPECT_FALSE(P.in_group(i, open));
    const bool in_later = std::pow(x - 6.05, 2) + std::pow(y - 2.95, 2) < 1.25 * 1.25;
    EXPECT_EQ(P.in_group(i, later), in_later);
    n_later += in_later;
    const bool in_tunnel = std::abs(x - 8.5) < 0.8 && y > 1 &&
                           (y <= 2 || std::pow(x - 8.5, 2) + std::pow(y - 2, 2) < 0.64);
    EXPECT_EQ(P.in_group(i, tunnel), in_tunnel);
  }
  EXPECT_GT(n_later, 400u);
}

TEST(GeometryRegions, BoxAndCircleMembership) {
  Scene s = box_scene(1);
  // lattice x and y are (k + 1/2) * 0.25 from the origin, exactly representable: boundaries
  // placed on lattice points test the closed comparisons
  s.regions = {box_region("box", {-1.375, 1.625}, {0.125, 2.375}),
               circle_region("disc", {0.125, 2.625}, 0.75)};
  GroupTable g;
  const Particles P = discretise(s, g);
  const int box = g.bit("box"), disc = g.bit("disc");
  std::size_t n_box = 0, n_disc = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double x = P.X[i], y = P.Y[i];
    const bool in_box = x >= -1.375 && x <= 0.125 && y >= 1.625 && y <= 2.375;
    const bool in_disc = (x - 0.125) * (x - 0.125) + (y - 2.625) * (y - 2.625) <= 0.75 * 0.75;
    EXPECT_EQ(P.in_group(i, box), in_box);
    EXPECT_EQ(P.in_group(i, disc), in_disc);
    n_box += in_box;
    n_disc += in_disc;
  }
  EXPECT_EQ(n_box, 7u * 4u);  // boundaries included
  EXPECT_EQ(n_disc, 29u);  // integer offsets (a, b) with a^2 + b^2 <= 3^2
}

TEST(GeometryRegions, MaterialByRegionAndMass) {
  Scene s = box_scene(1);
  s.discretisation.thickness = 2.0;
  s.regions = {box_region("weak", {-2, 1}, {0, 4}),
               circle_region("core", {0, 2.5}, 0.6)};
  s.materials = {material("rock", "all", 2500), material("soft", "weak", 1800),
                 material("void", "core", std::nullopt), material("skin", "bottom", 3000)};
  GroupTable g;
  const Particles P = discretise(s, g);
  const double volume = 0.25 * 0.25 * 2.0;
  std::vector<std::size_t> used(4, 0);
  for (std::size_t i = 0; i < P.n; ++i) {
    const double x = P.X[i], y = P.Y[i];
    std::uint16_t m = 0;
    if (x <= 0) m = 1;
    if (x * x + (y - 2.5) * (y - 2.5) <= 0.36) m = 2;
    if (y - 1 < 0.25) m = 3;
    ASSERT_EQ(P.material[i], m) << x << "," << y;
    const double rho[] = {2500, 1800, 0, 3000};
    EXPECT_DOUBLE_EQ(P.volume[i], volume);
    EXPECT_DOUBLE_EQ(P.mass[i], rho[m] * volume);
    ++used[m];
  }
  for (const std::size_t u : used) EXPECT_GT(u, 0u);
}

TEST(GeometryRegions, RefusesBadInput) {
  Scene s = box_scene(1);
  s.materials.push_back(material("x", "nowhere", 1000));
  GroupTable g;
  EXPECT_THROW(discretise(s, g), std::invalid_argument);
  Scene r = box_scene(1);
  r.domain.holes = {roadway_hole("r", {0, 2}, 2, 1, 0.5)};  // arch narrower than the roadway
  GroupTable g2;
  EXPECT_THROW(discretise(r, g2), std::invalid_argument);
}


// ---------------------------------------------------------------- fitted walls

/// The scenes' hole geometries with walls = "fitted": the Kirsch plate's excavated circle,
/// the borehole's open one, the deep roadway open and excavated, the Daqiang roadway and
/// the Brazilian disc.
struct FittedCase {
  std::string name;
  Domain domain;
  double dx;
};

std::vector<FittedCase> fitted_cases() {
  std::vector<FittedCase> c;
  Domain kirsch = rect({-12, -12}, 24, 24);
  kirsch.holes = {circle_hole("hole", {0, 0}, 1, "excavation")};
  c.push_back({"kirsch", kirsch, 0.1});
  Domain bore = rect({-0.8, -0.8}, 1.6, 1.6);
  bore.holes = {circle_hole("bore", {0, 0}, 0.1)};
  c.push_back({"borehole", bore, 0.01});
  Domain road = rect({-20, -20}, 40, 40);
  road.holes = {roadway_hole("roadway", {0, -2.5}, 6, 2, 3)};
  c.push_back({"roadway_open", road, 0.4});
  road.holes = {roadway_hole("roadway", {0, -2.5}, 6, 2, 3, "excavation")};
  c.push_back({"roadway_excavated", road, 0.4});
  Domain daqiang = rect({0, 0}, 24, 16);
  daqiang.holes = {roadway_hole("roadway", {12, 3.8}, 3.8, 2.6, 1.9, "excavation")};
  c.push_back({"daqiang", daqiang, 0.16});
  Domain disc = rect({0, 0}, 0.05, 0.05);
  disc.shape = DomainShape::disc;
  c.push_back({"disc", disc, 0.001});
  Domain arch = rect({-10, -10}, 20, 20);
  arch.holes = {roadway_hole("arch", {0, -2}, 4, 1, 3.5)};  // a flat arch: corners at its feet
  c.push_back({"flat_arch", arch, 0.2});
  return c;
}

/// Each point's nearest neighbour (m) and its Shepard sum sum_j A_j W(r_ij) with the 2D
/// cubic spline of the scenes' support, 3.015 dx (h = 1.5075 dx): 1 on a uniform arrangement.
struct Neighbourhoods {
  std::vector<double> nearest, shepard;
};

Neighbourhoods neighbourhoods(const ParticlePoints& pp, double dx) {
  const std::size_t n = pp.points.size();
  std::map<std::pair<long, long>, std::vector<std::size_t>> cells;
  auto key = [&](const Vec2& p) {
    return std::make_pair(std::lround(std::floor(p[0] / dx)), std::lround(std::floor(p[1] / dx)));
  };
  for (std::size_t i = 0; i < n; ++i) cells[key(pp.points[i])].push_back(i);
  Neighbourhoods nb{std::vector<double>(n, INFINITY), std::vector<double>(n, 0.0)};
  const double h = 1.5075 * dx;
  const double sigma = 10.0 / (7.0 * std::numbers::pi * h * h);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [kx, ky] = key(pp.points[i]);
    for (long y = ky - 4; y <= ky + 4; ++y) {
      for (long x = kx - 4; x <= kx + 4; ++x) {
        const auto it = cells.find({x, y});
        if (it == cells.end()) continue;
        for (const std::size_t j : it->second) {
          const double r = std::hypot(pp.points[i][0] - pp.points[j][0], pp.points[i][1] - pp.points[j][1]);
          const double q = r / h;
          const double w = q < 1 ? 1 - 1.5 * q * q + 0.75 * q * q * q : q < 2 ? 0.25 * std::pow(2 - q, 3) : 0.0;
          nb.shepard[i] += pp.area[j] * sigma * w;
          if (j != i) nb.nearest[i] = std::min(nb.nearest[i], r);
        }
      }
    }
  }
  return nb;
}

/// The smallest and largest Shepard sum of the rock's points at least a support (3.015 dx)
/// from every wall and edge: where the sum sees no surface.
std::pair<double, double> interior_shepard(const FittedCase& fc, const ParticlePoints& pp) {
  const Neighbourhoods nb = neighbourhoods(pp, fc.dx);
  const double s = 3.015 * fc.dx;
  double lo = INFINITY, hi = 0;
  for (std::size_t i = 0; i < pp.points.size(); ++i) {
    const Vec2& p = pp.points[i];
    bool interior = p[0] - fc.domain.origin[0] >= s && p[1] - fc.domain.origin[1] >= s &&
                    fc.domain.origin[0] + fc.domain.width - p[0] >= s &&
                    fc.domain.origin[1] + fc.domain.height - p[1] >= s;
    for (const Hole& h : fc.domain.holes) {
      // The rock that stays: not inside a hole.
      interior = interior && !inside_hole(h, p) && distance_to_hole(h, p) >= s;
    }
    if (fc.domain.shape == DomainShape::disc) {
      interior = interior && std::hypot(p[0] - 0.025, p[1] - 0.025) <= 0.025 - s;
    }
    if (!interior) continue;
    lo = std::min(lo, nb.shepard[i]);
    hi = std::max(hi, nb.shepard[i]);
  }
  return {lo, hi};
}

// walls = "fitted" on the scenes' geometries: the areas tile the rock (sum within 1e-4 of the
// exact area; measured 2.5e-8 to 1.8e-5, the sampled Voronoi cells of the blend), no two
// points closer than 0.65 dx (measured 0.70 dx, inside the excavated roadway's corners; the
// lattice: dx) nor a point further than 1.1 dx from its nearest (1.04 dx), areas within
// 0.75-1.25 dx^2 (0.79-1.20), and the Shepard sum at least a support from every wall within
// 2% of 1 (measured 0.990-1.017; the lattice's, printed beside it, is 1.0035 at every such
// point, the discrete sum's bias, and is cut by the staircase nearer the wall).
TEST(FittedWalls, AreasTileTheRockAndNeighbourhoodsStayUniform) {
  for (const FittedCase& fc : fitted_cases()) {
    Discretisation d = disc_of(fc.dx);
    d.walls = WallFit::fitted;
    const ParticlePoints pp = particle_points(fc.domain, d);
    ASSERT_EQ(pp.area.size(), pp.points.size());
    double area = 0;
    for (const double a : pp.area) area += a;
    const double exact = rock_area(fc.domain);
    EXPECT_NEAR(area, exact, 1e-4 * exact) << fc.name;
    const Neighbourhoods nb = neighbourhoods(pp, fc.dx);
    const double dx2 = fc.dx * fc.dx;
    for (std::size_t i = 0; i < pp.points.size(); ++i) {
      EXPECT_GE(nb.nearest[i], 0.65 * fc.dx) << fc.name << " point " << i;
      EXPECT_LE(nb.nearest[i], 1.1 * fc.dx) << fc.name << " point " << i;
      EXPECT_GE(pp.area[i], 0.75 * dx2) << fc.name << " point " << i;
      EXPECT_LE(pp.area[i], 1.25 * dx2) << fc.name << " point " << i;
    }
    const auto [lo, hi] = interior_shepard(fc, pp);
    d.walls = WallFit::lattice;
    const auto [lattice_lo, lattice_hi] = interior_shepard(fc, particle_points(fc.domain, d));
    std::cout << fc.name << ": " << pp.points.size() << " points, area " << area << " m^2 ("
              << (area - exact) / exact << " off), Shepard sum " << lo << " to " << hi
              << " (lattice " << lattice_lo << " to " << lattice_hi << ")\n";
    EXPECT_GT(lo, 0.98) << fc.name;
    EXPECT_LT(hi, 1.02) << fc.name;
    EXPECT_NEAR(lattice_lo, lattice_hi, 1e-9) << fc.name;
  }
}

// The first layer lies on the offset curve at dx / 2 from its wall (rock side), the next at
// 3 dx / 2; a roadway's points keep its mirror symmetry about the axis, the rings of a circle
// theirs about the x axis (not the lattice's others, whose directions the links would then
// follow: BoreholeCase.FittedWallsCrackWithoutLatticeDirections); the same input gives the
// same points bitwise.
TEST(FittedWalls, LayersFollowTheWallsAndKeepTheirSymmetries) {
  for (const FittedCase& fc : fitted_cases()) {
    if (fc.domain.shape == DomainShape::disc) continue;
    Discretisation d = disc_of(fc.dx);
    d.walls = WallFit::fitted;
    const ParticlePoints pp = particle_points(fc.domain, d);
    const Hole& h = fc.domain.holes.at(0);
    std::size_t first = 0;
    for (std::size_t i = 0; i < pp.points.size(); ++i) {
      if (pp.layer[i] != 1 && pp.layer[i] != 2) continue;
      const Vec2& p = pp.points[i];
      if (pp.inside[i] != 0) continue;  // the inside layers of a hole excavated later
      const double want = (pp.layer[i] - 0.5) * fc.dx;
      EXPECT_NEAR(distance_to_hole(h, p), want, 1e-9 * fc.dx) << fc.name << " point " << i;
      first += pp.layer[i] == 1 ? 1 : 0;
    }
    EXPECT_GT(first, 20u) << fc.name;
    std::vector<std::array<double, 2>> pts;
    for (std::size_t i = 0; i < pp.points.size(); ++i) {
      if (pp.layer[i] > 0) pts.push_back({pp.points[i][0] - h.centre[0], pp.points[i][1] - h.centre[1]});
    }
    auto same_set = [](std::vector<std::array<double, 2>> a, std::vector<std::array<double, 2>> b) {
      auto snap = [](std::vector<std::array<double, 2>>& v) {
        for (auto& p : v) p = {std::round(p[0] * 1e7) / 1e7 + 0.0, std::round(p[1] * 1e7) / 1e7 + 0.0};
        std::sort(v.begin(), v.end());
      };
      snap(a);
      snap(b);
      return a == b;
    };
    auto mapped = [&](auto f) {
      std::vector<std::array<double, 2>> out;
      for (const auto& p : pts) out.push_back(f(p));
      return out;
    };
    if (h.shape == HoleShape::circle) {
      EXPECT_TRUE(same_set(pts, mapped([](auto p) { return std::array<double, 2>{p[0], -p[1]}; }))) << fc.name;
    } else {
      EXPECT_TRUE(same_set(pts, mapped([](auto p) { return std::array<double, 2>{-p[0], p[1]}; }))) << fc.name;
    }
    const ParticlePoints again = particle_points(fc.domain, d);
    EXPECT_TRUE(again.points == pp.points && again.area == pp.area) << fc.name;
  }
}

// A scene's particles with walls = "fitted": their volumes the points' areas times the
// thickness, masses from them, the wall region the first layer (with boundary_layers = 2
// the first two), a disc's four sides its first layer; the lattice
// without holes unchanged.
TEST(FittedWalls, DiscretiseUsesTheFittedPoints) {
  for (const int layers : {1, 2}) {
  Scene scene;
  scene.domain = rect({-12, -12}, 24, 24);
  scene.domain.holes = {circle_hole("hole", {0, 0}, 1)};
  scene.discretisation = disc_of(0.2, Lattice::square, layers, 0.5);
  scene.discretisation.walls = WallFit::fitted;
  scene.materials = {material("rock", "all", 2600)};
  GroupTable groups;
  const Particles P = discretise(scene, groups);
  const ParticlePoints pp = particle_points(scene.domain, scene.discretisation);
  ASSERT_EQ(P.n, pp.points.size());
  const int wall = groups.bit("wall:hole");
  std::size_t on_wall = 0, first = 0;
  double volume = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    EXPECT_EQ(P.X[i], pp.points[i][0]);
    EXPECT_DOUBLE_EQ(P.volume[i], 0.5 * pp.area[i]);
    EXPECT_DOUBLE_EQ(P.mass[i], 2600 * P.volume[i]);
    volume += P.volume[i];
    on_wall += P.in_group(i, wall) ? 1 : 0;
    first += pp.layer[i] >= 1 && pp.layer[i] <= layers ? 1 : 0;
    if (P.in_group(i, wall)) {
      EXPECT_GE(pp.layer[i], 1) << i;
      EXPECT_LE(pp.layer[i], layers) << i;
    }
  }
  EXPECT_EQ(on_wall, first);
  EXPECT_NEAR(volume, 0.5 * rock_area(scene.domain), 1e-4 * volume);
  Scene round;
  round.domain = rect({0, 0}, 0.05, 0.05);
  round.domain.shape = DomainShape::disc;
  round.discretisation = disc_of(0.001, Lattice::square, layers);
  round.discretisation.walls = WallFit::fitted;
  round.materials = {material("rock", "all", 2600)};
  GroupTable round_groups;
  const Particles D = discretise(round, round_groups);
  const ParticlePoints dp = particle_points(round.domain, round.discretisation);
  std::size_t sides = 0, ring = 0;
  for (std::size_t i = 0; i < D.n; ++i) {
    bool any = false;
    for (const char* side : {"left", "right", "bottom", "top"}) any = any || D.in_group(i, round_groups.bit(side));
    sides += any ? 1 : 0;
    ring += dp.layer[i] >= 1 && dp.layer[i] <= layers ? 1 : 0;
    if (any) {
      EXPECT_GE(dp.layer[i], 1) << i;
      EXPECT_LE(dp.layer[i], layers) << i;
    }
  }
  EXPECT_EQ(sides, ring);
  }
  Domain plain = rect({0, 0}, 3, 2);
  Discretisation d = disc_of(0.25);
  d.walls = WallFit::fitted;
  const ParticlePoints lattice = particle_points(plain, d);
  EXPECT_EQ(lattice.points, lattice_points(plain, d));
}

}  // namespace
}  // namespace htmsph
