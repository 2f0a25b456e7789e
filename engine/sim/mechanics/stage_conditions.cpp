#include "engine/sim/mechanics/stage_conditions.hpp"

#include <algorithm>
#include <cmath>

#include "engine/geometry/domain.hpp"
#include "engine/io/checkpoint_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/boundary.hpp"

namespace htmsph {

namespace {

/// Minus the gradient of the distance to the hole's outline at p, by central differences.
std::array<double, 2> wall_normal(const Hole& h, const Vec2& p, double dx) {
  const double e = 1e-4 * dx;
  const double gx = distance_to_hole(h, {p[0] + e, p[1]}) - distance_to_hole(h, {p[0] - e, p[1]});
  const double gy = distance_to_hole(h, {p[0], p[1] + e}) - distance_to_hole(h, {p[0], p[1] - e});
  const double n = std::hypot(gx, gy);
  if (!(n > 0)) return {0, 0};
  return {-gx / n, -gy / n};
}

std::string where_of(const Scene& scene, const SourceRef& w) {
  return w.file.empty() ? scene.source_path : w.file;
}

bool is_load(BcField f) {
  return f == BcField::normal_pressure || f == BcField::traction_x || f == BcField::traction_y;
}

bool is_kinematic(BcField f) {
  return f == BcField::displacement_x || f == BcField::displacement_y ||
         f == BcField::velocity_x || f == BcField::velocity_y ||
         f == BcField::normal_displacement;
}

/// Whether a load on `region` acts before every hole is open: only on outer sides and on
/// the walls of holes open from the start or excavated so far.
bool wall_is_open(const Scene& scene, const std::string& region,
                  std::span<const std::string> opened) {
  if (region.rfind("wall:", 0) != 0) return true;
  const std::string name = region.substr(5);
  bool open = std::find(opened.begin(), opened.end(), name) != opened.end();
  for (const Hole& h : scene.domain.holes) open = open || (h.name == name && h.excavate_at.empty());
  return open;
}

}  // namespace

std::array<double, 2> region_normal(const Scene& scene, const std::string& region,
                                    const Hole* hole, double x, double y) {
  std::array<double, 2> side{0, 0};
  if (region == "left") side = {-1, 0};
  else if (region == "right") side = {1, 0};
  else if (region == "bottom") side = {0, -1};
  else if (region == "top") side = {0, 1};
  if (hole) return wall_normal(*hole, {x, y}, scene.discretisation.spacing);
  // a quarter-arc of a disc: the normal is radial at each particle
  if (scene.domain.shape == DomainShape::disc && (side[0] != 0 || side[1] != 0)) {
    const Vec2 c = disc_centre(scene.domain);
    const double rx = x - c[0], ry = y - c[1], r = std::hypot(rx, ry);
    if (r > 0) return {rx / r, ry / r};
  }
  return side;
}

void StageConditions::set(const Scene& scene, const SimState& state, std::size_t s,
                          std::span<const std::string> opened, bool opened_walls_only) {
  const Stage& stage = scene.stages[s];
  const Particles& P = state.particles;
  const double t = scene.discretisation.thickness;
  constraints_.clear();
  load_particle_.clear();
  load_x_.clear();
  load_y_.clear();
  std::vector<double> lx(P.n, 0.0), ly(P.n, 0.0);
  std::vector<std::uint8_t> loaded(P.n, 0);

  for (const Boundary& b : scene.boundaries) {
    if (!applies_in(b, stage.name)) continue;
    const bool normal = b.field == BcField::normal_displacement || b.field == BcField::normal_pressure;
    const bool load = is_load(b.field);
    if (!load && !is_kinematic(b.field)) continue;  // a seepage or heat condition
    if (opened_walls_only && load && !wall_is_open(scene, b.region, opened)) continue;
    const Hole* hole = nullptr;
    for (const Hole& h : scene.domain.holes) {
      if ("wall:" + h.name == b.region) hole = &h;
    }
    const double length = boundary_length(scene, b.region);
    if ((normal || load) && length == 0) {
      throw SceneError(where_of(scene, b.where), b.where.line, "boundary.field",
                       std::string(normal ? "a normal" : "a traction") + " condition on region '" +
                           b.region + "', which has no outward normal or length",
                       "displacement_x, displacement_y, velocity_x or velocity_y on this region; "
                       "normal and traction conditions on left, right, bottom, top or wall:HOLE");
    }
    const int bit = state.groups.bit(b.region);
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.in_group(i, bit)) members.push_back(static_cast<std::uint32_t>(i));
    }
    if (members.empty()) continue;
    const double tributary = length * t / static_cast<double>(members.size());  // m^2 each
    for (const std::uint32_t i : members) {
      const std::array<double, 2> n = region_normal(scene, b.region, hole, P.X[i], P.Y[i]);
      switch (b.field) {
        case BcField::displacement_x: constraints_.push_back({i, 1, 0, b.value, false}); break;
        case BcField::displacement_y: constraints_.push_back({i, 0, 1, b.value, false}); break;
        case BcField::velocity_x: constraints_.push_back({i, 1, 0, b.value, true}); break;
        case BcField::velocity_y: constraints_.push_back({i, 0, 1, b.value, true}); break;
        case BcField::normal_displacement:
          constraints_.push_back({i, n[0], n[1], b.value, false});
          break;
        case BcField::normal_pressure:
          lx[i] -= b.value * n[0] * tributary;
          ly[i] -= b.value * n[1] * tributary;
          loaded[i] = 1;
          break;
        case BcField::traction_x: lx[i] += b.value * tributary; loaded[i] = 1; break;
        case BcField::traction_y: ly[i] += b.value * tributary; loaded[i] = 1; break;
        default: break;
      }
    }
  }
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!loaded[i]) continue;
    load_particle_.push_back(static_cast<std::uint32_t>(i));
    load_x_.push_back(lx[i]);
    load_y_.push_back(ly[i]);
  }
}

void StageConditions::apply_velocities(Particles& P) const {
  for (const Constraint& c : constraints_) {
    const std::uint32_t i = c.particle;
    const double target = c.velocity ? c.value : 0.0;
    const double d = target - (P.vx[i] * c.nx + P.vy[i] * c.ny);
    P.vx[i] += d * c.nx;
    P.vy[i] += d * c.ny;
  }
}

void StageConditions::apply_displacements(Particles& P) const {
  for (const Constraint& c : constraints_) {
    if (c.velocity) continue;  // u advances with the prescribed velocity
    const std::uint32_t i = c.particle;
    const double d = c.value - (P.ux[i] * c.nx + P.uy[i] * c.ny);
    P.ux[i] += d * c.nx;
    P.uy[i] += d * c.ny;
  }
}

void StageConditions::add_loads(std::span<double> fx, std::span<double> fy) const {
  for (std::size_t k = 0; k < load_particle_.size(); ++k) {
    fx[load_particle_[k]] += load_x_[k];
    fy[load_particle_[k]] += load_y_[k];
  }
}

double StageConditions::add_power(const Particles& P, double power) const {
  for (std::size_t k = 0; k < load_particle_.size(); ++k) {
    const std::uint32_t i = load_particle_[k];
    power += load_x_[k] * P.vx[i] + load_y_[k] * P.vy[i];
  }
  for (const Constraint& c : constraints_) {
    if (!c.velocity) continue;  // a held component does not move
    const std::uint32_t i = c.particle;
    power -= (P.fx[i] * c.nx + P.fy[i] * c.ny) * (P.vx[i] * c.nx + P.vy[i] * c.ny);
  }
  return power;
}

double StageConditions::remove_constrained(const Particles& P, double unbalanced) const {
  for (const Constraint& c : constraints_) {
    const double fn = P.fx[c.particle] * c.nx + P.fy[c.particle] * c.ny;
    unbalanced -= fn * fn;
  }
  return unbalanced;
}

void StageConditions::save(StateRecord& out) const {
  out.put("load_x", load_x_);
  out.put("load_y", load_y_);
  out.put("load_particle", load_particle_);
  std::vector<std::uint32_t> cp;
  std::vector<double> cnx, cny, cval;
  std::vector<std::uint8_t> cvel;
  for (const Constraint& c : constraints_) {
    cp.push_back(c.particle);
    cnx.push_back(c.nx);
    cny.push_back(c.ny);
    cval.push_back(c.value);
    cvel.push_back(c.velocity ? 1 : 0);
  }
  out.put("constraint_particle", cp);
  out.put("constraint_nx", cnx);
  out.put("constraint_ny", cny);
  out.put("constraint_value", cval);
  out.put("constraint_velocity", cvel);
}

void StageConditions::load(const StateRecord& in) {
  load_x_ = in.get<double>("load_x");
  load_y_ = in.get<double>("load_y");
  load_particle_ = in.get<std::uint32_t>("load_particle");
  const auto& cp = in.get<std::uint32_t>("constraint_particle");
  const auto& cnx = in.get<double>("constraint_nx");
  const auto& cny = in.get<double>("constraint_ny");
  const auto& cval = in.get<double>("constraint_value");
  const auto& cvel = in.get<std::uint8_t>("constraint_velocity");
  if (cnx.size() != cp.size() || cny.size() != cp.size() || cval.size() != cp.size() ||
      cvel.size() != cp.size()) {
    throw CheckpointError("checkpoint section mechanics: constraint arrays of unequal length",
                          true);
  }
  constraints_.clear();
  for (std::size_t k = 0; k < cp.size(); ++k) {
    constraints_.push_back({cp[k], cnx[k], cny[k], cval[k], cvel[k] != 0});
  }
}

}  // namespace htmsph
