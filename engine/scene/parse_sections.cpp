// The scene format, section by section (docs/SCENE_FORMAT.md): typing the TOML tree into a
// Scene, with the checks across sections (regions, stages, holes, physics) and the geometry
// checks that need the domain.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "engine/scene/fitted_points.hpp"
#include "engine/scene/domain_shape.hpp"
#include "engine/scene/toml_reader.hpp"

namespace htmsph::scene_detail {
namespace {

// ---------------------------------------------------------------- [domain]

Hole read_hole(const Context& ctx, const toml::table& t, const std::string& path,
               const Domain& domain) {
  const TableReader h(ctx, t, path,
                      {"name", "shape", "centre", "radius", "width", "wall_height", "arch_radius"});
  Hole hole;
  hole.where = h.where();
  const std::string name_rule = "a name of letters, digits and underscores, unique among the holes";
  hole.name = h.required_string("name", name_rule);
  if (!is_identifier(hole.name)) h.fail("name", quote(hole.name), name_rule);
  const auto shape = h.choice("shape", {"circle", "roadway"});
  if (!shape) h.missing("shape", "one of \"circle\", \"roadway\"");
  hole.shape = *shape == 0 ? HoleShape::circle : HoleShape::roadway;
  hole.centre = h.required_vec2("centre");

  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // bounding box
  if (hole.shape == HoleShape::circle) {
    for (const char* k : {"width", "wall_height", "arch_radius"}) {
      if (h.has(k)) {
        h.fail(k, "a key of roadway holes in a circle hole",
               "for shape \"circle\": name, shape, centre, radius");
      }
    }
    hole.radius = h.required_quantity("radius", dim::length, positive());
    x0 = hole.centre[0] - hole.radius;
    x1 = hole.centre[0] + hole.radius;
    y0 = hole.centre[1] - hole.radius;
    y1 = hole.centre[1] + hole.radius;
  } else {
    if (h.has("radius")) {
      h.fail("radius", "a key of circle holes in a roadway hole",
             "for shape \"roadway\": name, shape, centre, width, wall_height, arch_radius");
    }
    hole.width = h.required_quantity("width", dim::length, positive());
    hole.wall_height = h.quantity_or("wall_height", dim::length, non_negative(), 0.0);
    const double half = hole.width / 2;
    hole.arch_radius = h.quantity_or("arch_radius", dim::length, positive(), half);
    if (hole.arch_radius < half) {
      h.fail("arch_radius", format_number(hole.arch_radius) + " m",
             "a length >= width / 2 = " + format_number(half) +
                 " m (the arch passes through both wall tops)");
    }
    const double rise =
        hole.arch_radius - std::sqrt(hole.arch_radius * hole.arch_radius - half * half);
    x0 = hole.centre[0] - half;
    x1 = hole.centre[0] + half;
    y0 = hole.centre[1];
    y1 = hole.centre[1] + hole.wall_height + rise;
  }
  const double tol = 1e-12 * std::max(domain.width, domain.height);
  if (x0 < domain.origin[0] - tol || x1 > domain.origin[0] + domain.width + tol ||
      y0 < domain.origin[1] - tol || y1 > domain.origin[1] + domain.height + tol) {
    h.fail("centre",
           "a hole reaching x in [" + format_number(x0) + ", " + format_number(x1) + "], y in [" +
               format_number(y0) + ", " + format_number(y1) + "]",
           "a hole inside the domain rectangle, " + rectangle_text(domain));
  }
  return hole;
}

/// The bounding box of a hole: x0, x1, y0, y1.
std::array<double, 4> hole_box(const Hole& h) {
  if (h.shape == HoleShape::circle) {
    return {h.centre[0] - h.radius, h.centre[0] + h.radius, h.centre[1] - h.radius,
            h.centre[1] + h.radius};
  }
  const double half = h.width / 2;
  const double rise = h.arch_radius - std::sqrt(h.arch_radius * h.arch_radius - half * half);
  return {h.centre[0] - half, h.centre[0] + half, h.centre[1], h.centre[1] + h.wall_height + rise};
}

/// True when two holes share interior: exact for two circles, otherwise a point of a
/// 128 x 128 grid over the common part of their bounding boxes inside both.
bool holes_overlap(const Hole& a, const Hole& b) {
  if (a.shape == HoleShape::circle && b.shape == HoleShape::circle) {
    return std::hypot(a.centre[0] - b.centre[0], a.centre[1] - b.centre[1]) < a.radius + b.radius;
  }
  const auto ba = hole_box(a), bb = hole_box(b);
  const double x0 = std::max(ba[0], bb[0]), x1 = std::min(ba[1], bb[1]);
  const double y0 = std::max(ba[2], bb[2]), y1 = std::min(ba[3], bb[3]);
  if (!(x0 < x1 && y0 < y1)) return false;
  constexpr int samples = 128;
  for (int i = 0; i < samples; ++i) {
    for (int j = 0; j < samples; ++j) {
      const Vec2 p{x0 + (x1 - x0) * (i + 0.5) / samples, y0 + (y1 - y0) * (j + 0.5) / samples};
      if (inside_hole(a, p) && inside_hole(b, p)) return true;
    }
  }
  return false;
}

Domain read_domain(const TableReader& top) {
  const Context& ctx = top.context();
  const toml::table* t = top.subtable("domain");
  if (t == nullptr) top.missing("domain", "a [domain] table with width and height");
  const TableReader r(ctx, *t, "domain", {"origin", "width", "height", "shape", "hole"});
  Domain d;
  d.where = r.where();
  d.origin = r.vec2("origin").value_or(Vec2{0, 0});
  d.width = r.required_quantity("width", dim::length, positive());
  d.height = r.required_quantity("height", dim::length, positive());
  if (auto c = r.choice("shape", {"rectangle", "disc"})) {
    d.shape = *c == 0 ? DomainShape::rectangle : DomainShape::disc;
  }
  if (d.shape == DomainShape::disc &&
      !(std::abs(d.width - d.height) <= 1e-12 * std::max(d.width, d.height))) {
    r.fail("shape",
           "\"disc\" in a " + format_number(d.width) + " m x " + format_number(d.height) +
               " m rectangle (width and height differ)",
           "shape = \"disc\" with width = height (the diameter: the disc is inscribed in the "
           "domain rectangle), or shape = \"rectangle\"");
  }
  const auto holes = r.table_array("hole");
  for (std::size_t i = 0; i < holes.size(); ++i) {
    const std::string path = index_path("domain.hole", i);
    Hole hole = read_hole(ctx, *holes[i], path, d);
    for (const auto& other : d.holes) {
      if (other.name == hole.name) {
        ctx.fail(*holes[i]->get("name"), path + ".name",
                 quote(hole.name) + ", the name of an earlier hole too",
                 "a name unique among the holes");
      }
      if (holes_overlap(other, hole)) {
        ctx.fail(*holes[i]->get("centre"), path + ".centre",
                 "a hole overlapping hole " + quote(other.name),
                 "holes that do not overlap (one outline per opening: a hole may not cut into "
                 "another)");
      }
    }
    d.holes.push_back(std::move(hole));
  }
  return d;
}

// ---------------------------------------------------------------- [discretisation]

Discretisation read_discretisation(const TableReader& top) {
  const Context& ctx = top.context();
  const toml::table* t = top.subtable("discretisation");
  if (t == nullptr) top.missing("discretisation", "a [discretisation] table with spacing");
  const TableReader r(ctx, *t, "discretisation",
                      {"spacing", "lattice", "kernel", "support_factor", "support_radius",
                       "gradient_correction", "precision", "link_precision", "thickness", "boundary_layers",
                       "walls", "fitted_layers"});
  Discretisation d;
  d.where = r.where();
  d.spacing = r.required_quantity("spacing", dim::length, positive());
  if (auto c = r.choice("lattice", {"square", "hexagonal"})) {
    d.lattice = *c == 0 ? Lattice::square : Lattice::hexagonal;
  }
  if (auto c = r.choice("kernel", {"cubic_spline", "wendland_c2"})) {
    d.kernel = *c == 0 ? KernelKind::cubic_spline : KernelKind::wendland_c2;
  }
  if (r.has("support_factor") && r.has("support_radius")) {
    r.fail("support_radius", "both support_factor and support_radius",
           "one of support_factor (a number >= 1, times the spacing) or support_radius (a "
           "length >= spacing)");
  }
  const auto factor = r.quantity("support_factor", dim::none, at_least(1.0));
  const auto radius =
      r.quantity("support_radius", dim::length, at_least(d.spacing),
                 "a length (m, mm, cm, km) >= spacing = " + format_number(d.spacing) + " m");
  d.support_radius = radius ? *radius : factor.value_or(3.015) * d.spacing;
  if (!(d.support_radius > d.spacing * (1 + 1e-9))) {
    // The kernel vanishes at its radius and the nearest lattice neighbour is one spacing
    // away: no particle would have a neighbour, hence no link, force, flow or heat.
    const char* key = radius ? "support_radius" : "support_factor";
    r.fail(key,
           (radius ? format_number(*radius) + " m" : format_number(*factor)) +
               " (a support radius equal to the spacing, " + format_number(d.spacing) +
               " m: no particle has a neighbour inside it)",
           "a support radius above the spacing: support_factor > 1 (3.015 by default) or "
           "support_radius > spacing");
  }
  d.gradient_correction = r.boolean("gradient_correction").value_or(true);
  if (auto c = r.choice("precision", {"double", "float"})) {
    d.precision = *c == 0 ? Precision::float64 : Precision::float32;
  }
  if (auto c = r.choice("link_precision", {"double", "float"})) {
    d.link_precision = *c == 0 ? Precision::float64 : Precision::float32;
  }
  d.thickness = r.quantity_or("thickness", dim::length, positive(), 1.0);
  d.boundary_layers = static_cast<int>(r.integer("boundary_layers", 1).value_or(1));
  if (auto c = r.choice("walls", {"lattice", "fitted"})) {
    d.walls = *c == 0 ? WallFit::lattice : WallFit::fitted;
  }
  d.fitted_layers = static_cast<int>(r.integer("fitted_layers", 1).value_or(4));
  if (d.fitted_layers > 16) {
    r.fail("fitted_layers", std::to_string(d.fitted_layers), "an integer from 1 to 16");
  }
  return d;
}

// ---------------------------------------------------------------- [physics]

Physics read_physics(const TableReader& top) {
  Physics p;
  const std::optional<TableReader> section = top.section("physics",
      {"mechanics", "fracture", "seepage", "heat", "run_uncoupled", "gravity", "coupling"});
  p.where = section ? section->where() : top.where();
  if (!section) return p;
  const TableReader& r = *section;
  p.mechanics = r.boolean("mechanics").value_or(false);
  p.fracture = r.boolean("fracture").value_or(false);
  p.seepage = r.boolean("seepage").value_or(false);
  p.heat = r.boolean("heat").value_or(false);
  p.run_uncoupled = r.boolean("run_uncoupled").value_or(false);
  p.gravity = r.vec2("gravity", dim::acceleration).value_or(Vec2{0, 0});
  if (p.fracture && !p.mechanics) {
    r.fail("fracture", "true with mechanics = false",
           "fracture = true only together with mechanics = true");
  }
  return p;
}

// ---------------------------------------------------------------- [coupling]

// `[physics] coupling` (the shorthand), then the [coupling] table's single terms.
Coupling read_coupling(const TableReader& top) {
  Coupling c;
  c.where = top.where();
  if (const toml::table* t = top.subtable("physics")) {
    const TableReader r(top.context(), *t, "physics",
                        {"mechanics", "fracture", "seepage", "heat", "run_uncoupled", "gravity", "coupling"});
    if (auto k = r.choice("coupling", {"none", "HM", "TM", "HT", "HTM"})) {
      c.where = r.where();
      const bool hm = *k == 1 || *k == 4, tm = *k == 2 || *k == 4, ht = *k == 3 || *k == 4;
      c.biot_stress = c.strain_storage = hm;
      c.thermal_stress = c.thermoelastic = tm;
      c.thermal_pressure = c.advection = c.thermal_permeability = ht;
    }
  }
  const toml::table* t = top.subtable("coupling");
  if (t == nullptr) return c;
  const TableReader r(top.context(), *t, "coupling",
                      {"biot_stress", "thermal_stress", "strain_storage", "thermal_pressure",
                       "advection", "thermoelastic", "thermal_permeability"});
  c.where = r.where();
  c.biot_stress = r.boolean("biot_stress").value_or(c.biot_stress);
  c.thermal_stress = r.boolean("thermal_stress").value_or(c.thermal_stress);
  c.strain_storage = r.boolean("strain_storage").value_or(c.strain_storage);
  c.thermal_pressure = r.boolean("thermal_pressure").value_or(c.thermal_pressure);
  c.advection = r.boolean("advection").value_or(c.advection);
  c.thermoelastic = r.boolean("thermoelastic").value_or(c.thermoelastic);
  c.thermal_permeability = r.boolean("thermal_permeability").value_or(c.thermal_permeability);
  return c;
}

// ---------------------------------------------------------------- [mechanics]

MechanicsOptions read_mechanics(const TableReader& top) {
  MechanicsOptions m;
  const std::optional<TableReader> section = top.section("mechanics",
      {"strain", "viscosity_alpha", "viscosity_beta", "hourglass", "surface"});
  m.where = section ? section->where() : top.where();
  if (!section) return m;
  const TableReader& r = *section;
  if (auto c = r.choice("strain", {"euler_almansi", "green_lagrange"})) {
    m.strain = *c == 0 ? StrainMeasure::euler_almansi : StrainMeasure::green_lagrange;
  }
  if (auto c = r.choice("surface", {kSurfaceTreatmentNames.begin(), kSurfaceTreatmentNames.end()})) {
    m.surface = static_cast<SurfaceTreatment>(*c);
  }
  m.viscosity_alpha = r.quantity_or("viscosity_alpha", dim::none, non_negative(), 1.0);
  m.viscosity_beta = r.quantity_or("viscosity_beta", dim::none, non_negative(), 0.0);
  m.hourglass = r.quantity_or("hourglass", dim::none, non_negative(), 0.0);
  return m;
}

// ---------------------------------------------------------------- [[region]]

const std::vector<std::string>& builtin_regions() {
  static const std::vector<std::string> names{"all", "left", "right", "bottom", "top"};
  return names;
}

std::vector<Region> read_regions(const TableReader& top) {
  const Context& ctx = top.context();
  std::vector<Region> regions;
  const auto tables = top.table_array("region");
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const std::string path = index_path("region", i);
    const TableReader r(ctx, *tables[i], path, {"name", "shape", "min", "max", "centre", "radius"});
    Region g;
    g.where = r.where();
    const std::string rule =
        "a name without ':', other than the built-in " + join(builtin_regions()) +
        ", unique among the regions";
    g.name = r.required_string("name", rule);
    if (g.name.empty() || g.name.find(':') != std::string::npos ||
        contains(builtin_regions(), g.name)) {
      r.fail("name", quote(g.name), rule);
    }
    for (const auto& other : regions) {
      if (other.name == g.name) r.fail("name", quote(g.name) + ", the name of an earlier region too", rule);
    }
    const auto shape = r.choice("shape", {"box", "circle"});
    if (!shape) r.missing("shape", "one of \"box\", \"circle\"");
    g.shape = *shape == 0 ? RegionShape::box : RegionShape::circle;
    if (g.shape == RegionShape::box) {
      for (const char* k : {"centre", "radius"}) {
        if (r.has(k)) r.fail(k, "a key of circle regions in a box region", "for shape \"box\": name, shape, min, max");
      }
      g.min = r.required_vec2("min");
      g.max = r.required_vec2("max");
      if (!(g.min[0] < g.max[0] && g.min[1] < g.max[1])) {
        r.fail("max", format_point(g.max) + " with min = " + format_point(g.min),
               "max above min in both x and y");
      }
    } else {
      for (const char* k : {"min", "max"}) {
        if (r.has(k)) r.fail(k, "a key of box regions in a circle region", "for shape \"circle\": name, shape, centre, radius");
      }
      g.centre = r.required_vec2("centre");
      g.radius = r.required_quantity("radius", dim::length, positive());
    }
    regions.push_back(std::move(g));
  }
  return regions;
}

std::vector<std::string> known_regions(const Domain& d, const std::vector<Region>& regions) {
  std::vector<std::string> names = builtin_regions();
  for (const auto& h : d.holes) {
    names.push_back("wall:" + h.name);
    names.push_back("hole:" + h.name);
  }
  for (const auto& g : regions) names.push_back(g.name);
  return names;
}

// ---------------------------------------------------------------- [[stage]]

std::vector<Stage> read_stages(const TableReader& top, Domain& domain, const Physics& physics) {
  const Context& ctx = top.context();
  const auto tables = top.table_array("stage");
  if (tables.empty()) top.missing("stage", "at least one [[stage]] table");
  std::vector<std::string> hole_names;
  for (const auto& h : domain.holes) hole_names.push_back(h.name);
  const std::vector<std::string> kinds{"geostatic", "steady_flow", "excavation", "loading", "transient"};

  std::vector<Stage> stages;
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const std::string path = index_path("stage", i);
    const TableReader r(ctx, *tables[i], path,
                        {"name", "kind", "steps", "dt", "duration", "cfl", "reduce_dt", "stop",
                         "zero_displacement", "excavate", "relief_steps", "coupling_ramp_steps",
                         "output_every", "viscous_damping",
                         "local_damping", "kinetic_damping", "seepage_dt", "heat_dt"});
    Stage s;
    s.where = r.where();
    s.name = r.required_string("name", "a name unique among the stages");
    if (s.name.empty()) r.fail("name", "the empty string", "a name unique among the stages");
    for (const auto& other : stages) {
      if (other.name == s.name) {
        r.fail("name", quote(s.name) + ", the name of an earlier stage too",
               "a name unique among the stages");
      }
    }
    const auto kind = r.choice("kind", kinds);
    if (!kind) r.missing("kind", "one of \"" + join(kinds, "\", \"") + "\"");
    s.kind = static_cast<StageKind>(*kind);
    s.steps = r.integer("steps", 0).value_or(0);
    s.dt = r.quantity("dt", dim::time, positive());
    s.duration = r.quantity("duration", dim::time, positive());
    if (s.steps == 0 && !s.duration) {
      r.fail("steps", r.has("steps") ? std::string("0 and no duration") : std::string("neither steps nor duration"),
             "steps (an integer > 0) or duration (a time > 0), or both");
    }
    s.cfl = r.quantity_or("cfl", dim::none, interval(0, 1, true, false), 0.5);
    s.reduce_dt = r.boolean("reduce_dt").value_or(false);
    if (const toml::table* st = r.subtable("stop")) {
      const TableReader sr(ctx, *st, path + ".stop", {"residual", "kinetic_energy"});
      s.stop.residual = sr.quantity("residual", dim::none, positive());
      s.stop.kinetic_energy = sr.quantity("kinetic_energy", dim::none, positive());
    }
    s.zero_displacement = r.boolean("zero_displacement").value_or(false);
    s.relief_steps = r.integer("relief_steps", 0).value_or(0);
    s.coupling_ramp_steps = r.integer("coupling_ramp_steps", 0).value_or(0);
    if (s.coupling_ramp_steps > 0) {
      if (s.kind == StageKind::steady_flow) {
        r.fail("coupling_ramp_steps", "coupling_ramp_steps in a stage of kind \"steady_flow\"",
               "coupling_ramp_steps only in a stage that moves the rock (the mechanics does "
               "not run in a steady_flow stage)");
      }
      if (!physics.heat && !physics.seepage) {
        r.fail("coupling_ramp_steps", "coupling_ramp_steps with physics.heat and "
               "physics.seepage false", "coupling_ramp_steps only with a temperature or pore "
               "pressure to ramp");
      }
    }
    s.output_every = r.integer("output_every", 1);
    s.viscous_damping = r.quantity_or("viscous_damping", dim::inverse_time, non_negative(), 0.0);
    s.local_damping =
        r.quantity_or("local_damping", dim::none, interval(0, 1, false, true), 0.0);
    s.kinetic_damping = r.boolean("kinetic_damping").value_or(false);
    s.seepage_dt = r.quantity("seepage_dt", dim::time, positive());
    s.heat_dt = r.quantity("heat_dt", dim::time, positive());
    // The per-stage update time maps a field's time onto the stage's steps: not in a
    // steady_flow stage (each of its steps is one update of the stage's dt).
    for (const auto& [key, on, given] : {std::tuple{"seepage_dt", physics.seepage, s.seepage_dt.has_value()},
                                         std::tuple{"heat_dt", physics.heat, s.heat_dt.has_value()}}) {
      if (!given) continue;
      const std::string field = std::string(key).substr(0, std::string(key).find('_'));
      if (!on) {
        r.fail(key, std::string(key) + " with physics." + field + " = false",
               std::string(key) + " only with physics." + field + " = true");
      }
      if (!subcycles(s.kind)) {
        r.fail(key, std::string(key) + " in a stage of kind \"" +
                        kinds[static_cast<std::size_t>(s.kind)] + "\"",
               std::string(key) + " only in an excavation, loading or transient stage; in a "
               "steady_flow stage each step is one " + field + " update of the stage's dt (and "
               "nothing but the mechanics runs in a geostatic one)");
      }
    }
    if (auto ex = r.strings("excavate")) {
      // the excavation removes the rock from the mechanics' state (its particles and links)
      if (!physics.mechanics && !ex->empty()) {
        r.fail("excavate", "a hole excavated with physics.mechanics = false",
               "excavate only with physics.mechanics = true (the excavation takes the hole's "
               "rock out of the mechanics); a heat or seepage scene has its holes open from "
               "the start");
      }
      for (std::size_t j = 0; j < ex->size(); ++j) {
        const std::string& name = (*ex)[j];
        const auto hole = std::find_if(domain.holes.begin(), domain.holes.end(),
                                       [&](const Hole& h) { return h.name == name; });
        if (hole == domain.holes.end()) {
          ctx.fail(r.element("excavate", j), path + ".excavate", unknown_name(name, hole_names),
                   hole_names.empty() ? std::string("the name of a [[domain.hole]] (the scene has none)")
                                      : "names of holes: " + join(hole_names));
        }
        if (!hole->excavate_at.empty()) {
          ctx.fail(r.element("excavate", j), path + ".excavate",
                   quote(name) + ", which stage '" + hole->excavate_at + "' excavates already",
                   "each hole excavated by at most one stage");
        }
        hole->excavate_at = s.name;
        s.excavate.push_back(name);
      }
    }
    stages.push_back(std::move(s));
  }
  return stages;
}

/// At most max_lattice_points particles: a spacing too fine for the domain is refused
/// before anything is allocated.
void check_lattice_bound(const Context& ctx, const toml::table& root, const Scene& scene) {
  if (const double bound = lattice_points_bound(scene.domain, scene.discretisation);
      !(bound <= max_lattice_points)) {
    const toml::node* at = root.at_path("discretisation.spacing").node();
    std::ostringstream found;
    found << format_number(scene.discretisation.spacing) << " m on a "
          << format_number(scene.domain.width) << " m x " << format_number(scene.domain.height)
          << " m domain: up to " << bound << " particles";
    ctx.fail(at ? *at : static_cast<const toml::node&>(root), "discretisation.spacing",
             found.str(),
             "at most " + format_number(max_lattice_points) +
                 " particles (about 1.4 kB each with their links): a coarser spacing or a "
                 "smaller domain");
  }
}

/// At least one lattice point in the rock.
void check_some_particles(const Context& ctx, const toml::table& root, const Scene& scene) {
  if (count_lattice_points(scene.domain, scene.discretisation) == 0) {
    std::size_t open = 0;
    for (const auto& h : scene.domain.holes) open += h.excavate_at.empty() ? 1 : 0;
    ctx.fail(*root.get("domain"), "domain",
             "geometry leaves no particles (a " +
                 (scene.domain.shape == DomainShape::disc
                      ? "disc of diameter " + format_number(scene.domain.width) + " m"
                      : format_number(scene.domain.width) + " m x " +
                            format_number(scene.domain.height) + " m rectangle") +
                 " at spacing " +
                 format_number(scene.discretisation.spacing) + " m, minus " + std::to_string(open) +
                 " hole(s) open from the start)",
             "a domain with at least one lattice point in the rock");
  }
}

/// walls = "fitted" needs room around every hole for its layers and blend.
void check_fitted_walls(const Context& ctx, const toml::table& root, const Scene& scene) {
  const std::string why = fitted_walls_problem(scene.domain, scene.discretisation);
  if (why.empty()) return;
  const toml::table* d = root.get("discretisation")->as_table();
  const toml::node* at = d != nullptr && d->get("walls") != nullptr ? d->get("walls") : root.get("discretisation");
  ctx.fail(*at, "discretisation.walls", "\"fitted\", but " + why,
           "\"fitted\" where every hole has fitted_layers + 6 spacings of rock to the domain's "
           "edge and twice that to the next hole, else \"lattice\"");
}

/// A [[region]] that holds no particle (outside the domain, in a hole open from the start,
/// or a box between lattice points) is a mistake: whatever names it would act on nothing.
void check_regions_hold_particles(const Context& ctx, const toml::table& root,
                                  const Scene& scene) {
  if (scene.regions.empty()) return;
  const std::vector<Vec2> points = lattice_points(scene.domain, scene.discretisation);
  const toml::array* tables = root.get("region")->as_array();
  for (std::size_t i = 0; i < scene.regions.size(); ++i) {
    const Region& g = scene.regions[i];
    const bool any = std::any_of(points.begin(), points.end(), [&](const Vec2& p) {
      if (g.shape == RegionShape::circle) {
        const double ex = p[0] - g.centre[0], ey = p[1] - g.centre[1];
        return ex * ex + ey * ey <= g.radius * g.radius;
      }
      return g.min[0] <= p[0] && p[0] <= g.max[0] && g.min[1] <= p[1] && p[1] <= g.max[1];
    });
    if (!any) {
      const toml::node* t = tables != nullptr ? tables->get(i) : nullptr;
      const toml::node* at = t != nullptr && t->as_table() != nullptr ? t->as_table()->get("name") : t;
      ctx.fail(at != nullptr ? *at : *root.get("region"), index_path("region", i),
               "region " + quote(g.name) + ", which holds no particle at spacing " +
                   format_number(scene.discretisation.spacing) + " m",
               "a region holding at least one particle of the rock (inside the domain, "
               "outside the holes open from the start)");
    }
  }
}

}  // namespace

Scene read_scene(const Context& ctx, const toml::table& root) {
  const TableReader top(ctx, root, "",
                        {"title", "seed", "domain", "discretisation", "materials", "physics",
                         "coupling", "mechanics", "region", "boundary", "flaw", "heterogeneity", "fracture", "heat", "seepage", "initial",
                         "stage", "monitor", "output", "checkpoint", "guards"});
  Scene scene;
  scene.title = top.string("title").value_or("");
  scene.seed = static_cast<std::uint64_t>(top.integer("seed", 0).value_or(0));
  scene.domain = read_domain(top);
  scene.discretisation = read_discretisation(top);
  check_lattice_bound(ctx, root, scene);
  scene.physics = read_physics(top);
  scene.coupling = read_coupling(top);
  scene.mechanics = read_mechanics(top);
  scene.regions = read_regions(top);
  const std::vector<std::string> regions = known_regions(scene.domain, scene.regions);
  scene.materials = read_materials(top, regions, scene.physics);
  scene.stages = read_stages(top, scene.domain, scene.physics);
  scene.boundaries = read_boundaries(top, regions, scene.stages, scene.physics, scene.domain);
  scene.flaws = read_flaws(top, scene.domain);
  scene.heterogeneity = read_heterogeneity(top, scene.physics, scene.seed);
  scene.fracture = read_fracture(top, scene.physics);
  scene.heat = read_heat(top, scene.physics);
  scene.seepage = read_seepage(top, scene.physics, scene.materials);
  scene.initial = read_initial(top);
  scene.monitors = read_monitors(top, scene.domain, scene.physics);
  scene.output = read_output(top, scene.physics);
  scene.checkpoint = read_checkpoint_options(top);
  scene.guards = read_guards(top);

  check_some_particles(ctx, root, scene);
  check_fitted_walls(ctx, root, scene);
  check_regions_hold_particles(ctx, root, scene);
  return scene;
}

}  // namespace htmsph::scene_detail
