// The scene format, second half (docs/SCENE_FORMAT.md): boundary conditions, flaws,
// heterogeneity, initial state, monitors and output.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "engine/scene/domain_shape.hpp"
#include "engine/scene/toml_reader.hpp"

namespace htmsph::scene_detail {
namespace {

/// The scene's table [name], null when absent; present while the physics it configures is
/// off (physics.`flag` = false), an error naming both.
const toml::table* physics_table(const TableReader& top, const std::string& name,
                                 const std::string& flag, bool on, const std::string& why = "") {
  const toml::table* t = top.subtable(name);
  if (t != nullptr && !on) {
    top.context().fail(*t, name, "a [" + name + "] table with physics." + flag + " = false",
                       "[" + name + "] only with physics." + flag + " = true" + why);
  }
  return t;
}

enum class Needs { mechanics, seepage, heat, fracture };

bool has(const Physics& p, Needs n) {
  switch (n) {
    case Needs::mechanics: return p.mechanics;
    case Needs::seepage: return p.seepage;
    case Needs::heat: return p.heat;
    case Needs::fracture: return p.fracture;
  }
  return false;
}

const char* physics_key(Needs n) {
  switch (n) {
    case Needs::mechanics: return "physics.mechanics";
    case Needs::seepage: return "physics.seepage";
    case Needs::heat: return "physics.heat";
    case Needs::fracture: return "physics.fracture";
  }
  return "";
}

struct BcSpec {
  const char* name;
  BcField field;
  Dimension dimension;
  Needs needs;
};

constexpr std::array<BcSpec, 13> bc_specs{{
    {"displacement_x", BcField::displacement_x, dim::length, Needs::mechanics},
    {"displacement_y", BcField::displacement_y, dim::length, Needs::mechanics},
    {"normal_displacement", BcField::normal_displacement, dim::length, Needs::mechanics},
    {"velocity_x", BcField::velocity_x, dim::velocity, Needs::mechanics},
    {"velocity_y", BcField::velocity_y, dim::velocity, Needs::mechanics},
    {"traction_x", BcField::traction_x, dim::pressure, Needs::mechanics},
    {"traction_y", BcField::traction_y, dim::pressure, Needs::mechanics},
    {"normal_pressure", BcField::normal_pressure, dim::pressure, Needs::mechanics},
    {"pore_pressure", BcField::pore_pressure, dim::pressure, Needs::seepage},
    {"head", BcField::head, dim::length, Needs::seepage},
    {"temperature", BcField::temperature, dim::temperature, Needs::heat},
    {"water_flux", BcField::water_flux, dim::velocity, Needs::seepage},
    {"heat_flux", BcField::heat_flux, dim::heat_flux, Needs::heat},
}};

std::string fields_needing(Needs n) {
  std::vector<std::string> names;
  for (const auto& s : bc_specs) {
    if (s.needs == n) names.emplace_back(s.name);
  }
  return join(names);
}

/// Frame fields and monitor quantities, and the physics that produces each.
Needs needs_of_field(const std::string& f) {
  if (f == "p" || f == "vw" || f == "kappa") return Needs::seepage;
  if (f == "T") return Needs::heat;
  if (f == "D") return Needs::fracture;
  return Needs::mechanics;  // u v sigma active x
}
Needs needs_of_quantity(const std::string& q) {
  if (q == "p") return Needs::seepage;
  if (q == "T") return Needs::heat;
  if (q == "D") return Needs::fracture;
  return Needs::mechanics;  // u_x u_y v_x v_y sigma_xx .. sigma_zz sigma_1 sigma_2 tau_max
}

}  // namespace

// ---------------------------------------------------------------- [[boundary]]

std::vector<Boundary> read_boundaries(const TableReader& top, const std::vector<std::string>& regions,
                                      const std::vector<Stage>& stages, const Physics& physics,
                                      const Domain& domain) {
  const Context& ctx = top.context();
  std::vector<std::string> field_names;
  for (const auto& s : bc_specs) field_names.emplace_back(s.name);
  std::vector<std::string> stage_names;
  for (const auto& s : stages) stage_names.push_back(s.name);

  std::vector<Boundary> out;
  const auto tables = top.table_array("boundary");
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const std::string path = index_path("boundary", i);
    const TableReader r(ctx, *tables[i], path, {"region", "field", "value", "stages", "at"});
    Boundary b;
    b.where = r.where();
    b.region = r.required_string("region", "a known region: " + join(regions));
    if (!contains(regions, b.region)) {
      r.fail("region", unknown_name(b.region, regions), "a known region: " + join(regions));
    }
    const auto field = r.choice("field", field_names);
    if (!field) r.missing("field", "one of " + join(field_names));
    const BcSpec& spec = bc_specs[*field];
    b.field = spec.field;
    if (!has(physics, spec.needs)) {
      r.fail("field", quote(spec.name) + " with " + physics_key(spec.needs) + " = false",
             std::string(physics_key(spec.needs)) + " = true for " + fields_needing(spec.needs));
    }
    const Range range = spec.dimension == dim::temperature ? at_least(-273.15) : any_value();
    b.value = r.required_quantity("value", spec.dimension, range);
    if (auto names = r.strings("stages")) {
      for (std::size_t j = 0; j < names->size(); ++j) {
        if (!contains(stage_names, (*names)[j])) {
          ctx.fail(r.element("stages", j), path + ".stages", unknown_name((*names)[j], stage_names),
                   "names of stages: " + join(stage_names));
        }
      }
      b.stages = std::move(*names);
    }
    if (auto at = r.choice("at", {"row", "wall"})) b.at_wall = *at == 1;
    if (b.at_wall) {
      const std::string allowed =
          "at = \"wall\" for a temperature, pore_pressure or head, or a heat_flux or water_flux "
          "of 0 (an insulated wall), on wall:HOLE, in stages where the hole is open, or on a side "
          "(left, right, bottom, top) of a rectangular domain; for displacement_x or "
          "displacement_y on a [[region]] box of held particles; \"row\" (the default) otherwise";
      const bool held = b.field == BcField::temperature || b.field == BcField::pore_pressure ||
                        b.field == BcField::head;
      const bool insulated =
          (b.field == BcField::heat_flux || b.field == BcField::water_flux) && b.value == 0;
      const bool clamp = b.field == BcField::displacement_x || b.field == BcField::displacement_y;
      const Hole* hole = nullptr;
      for (const Hole& h : domain.holes) {
        if ("wall:" + h.name == b.region) hole = &h;
      }
      const bool side = b.region == "left" || b.region == "right" || b.region == "bottom" ||
                        b.region == "top";
      if (clamp) {
        // the region's particles stand beyond the wall as the rock's mirror images
        // (engine/sim/mechanics/wall_ghosts.hpp): a region of held particles, not a side
        if (hole != nullptr || side || b.region == "all") {
          r.fail("at", "\"wall\" for " + quote(spec.name) + " on " + quote(b.region) +
                           ", which has no particles beyond its wall",
                 "at = \"wall\" for displacement_x or displacement_y on a [[region]] box of held "
                 "particles, the wall its sides that face the rock; \"row\" on sides and hole walls");
        }
        out.push_back(std::move(b));
        continue;
      }
      if (!held && !insulated) {
        r.fail("at", "\"wall\" for field " + quote(spec.name) +
                         (b.field == BcField::heat_flux || b.field == BcField::water_flux
                              ? " with a value other than 0"
                              : ""),
               allowed);
      }
      if (side && domain.shape != DomainShape::rectangle) {
        r.fail("at", "\"wall\" on the side " + quote(b.region) + " of a disc", allowed);
      }
      if (hole == nullptr && !side) r.fail("at", "\"wall\" on region " + quote(b.region), allowed);
      if (hole != nullptr && !hole->excavate_at.empty()) {
        // the mirror's ghosts stand in for the hole's particles: none may be rock meanwhile
        const auto opens = static_cast<std::size_t>(
            std::find(stage_names.begin(), stage_names.end(), hole->excavate_at) -
            stage_names.begin());
        const std::string found = "\"wall\" on " + quote(hole->name) + ", excavated at stage " +
                                  quote(hole->excavate_at);
        if (b.stages.empty()) {
          r.fail("at", found + ", in every stage",
                 allowed + " (stages = [...] from " + quote(hole->excavate_at) + " on)");
        }
        for (const std::string& name : b.stages) {
          const auto at = static_cast<std::size_t>(
              std::find(stage_names.begin(), stage_names.end(), name) - stage_names.begin());
          if (at < opens) {
            r.fail("at", found + ", in the earlier stage " + quote(name),
                   allowed + " (stages from " + quote(hole->excavate_at) + " on)");
          }
        }
      }
    }
    out.push_back(std::move(b));
  }
  return out;
}

// ---------------------------------------------------------------- [[flaw]]

std::vector<Flaw> read_flaws(const TableReader& top, const Domain& domain) {
  const Context& ctx = top.context();
  const std::string forms = "either start + end, or centre + length + angle";
  std::vector<Flaw> out;
  const auto tables = top.table_array("flaw");
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const std::string path = index_path("flaw", i);
    const TableReader r(ctx, *tables[i], path, {"start", "end", "centre", "length", "angle"});
    Flaw f;
    f.where = r.where();
    const bool ends = r.has("start") || r.has("end");
    const bool centred = r.has("centre") || r.has("length") || r.has("angle");
    if (ends && centred) {
      r.fail(r.has("centre") ? "centre" : r.has("length") ? "length" : "angle",
             "both forms (start/end and centre/length/angle)", forms);
    }
    if (!ends && !centred) r.missing("start", forms);
    std::string end_key = "end";
    if (ends) {
      f.start = r.required_vec2("start");
      f.end = r.required_vec2("end");
      if (f.start == f.end) r.fail("end", format_point(f.end) + ", the same point as start", "an end other than start");
    } else {
      const Vec2 c = r.required_vec2("centre");
      const double length = r.required_quantity("length", dim::length, positive());
      const auto angle = r.quantity("angle", dim::angle, any_value(),
                                    "an angle from +x, counter-clockwise (a bare number is rad; "
                                    "\"60 deg\" for degrees)");
      if (!angle) r.missing("angle", "an angle from +x, counter-clockwise (rad, or \"60 deg\")");
      const double hx = 0.5 * length * std::cos(*angle), hy = 0.5 * length * std::sin(*angle);
      f.start = {c[0] - hx, c[1] - hy};
      f.end = {c[0] + hx, c[1] + hy};
      end_key = "length";
    }
    for (const Vec2& p : {f.start, f.end}) {
      if (!inside_rectangle(domain, p)) {
        const std::string key = ends ? (p == f.start ? "start" : "end") : end_key;
        r.fail(key, "an end at " + format_point(p) + ", outside the domain",
               "flaw ends inside the domain rectangle, " + rectangle_text(domain));
      }
    }
    out.push_back(f);
  }
  return out;
}

// ---------------------------------------------------------------- [fracture]

FractureOptions read_fracture(const TableReader& top, const Physics& physics) {
  FractureOptions f;
  f.where = top.where();
  const toml::table* t = physics_table(top, "fracture", "fracture", physics.fracture);
  if (t == nullptr) return f;
  const Context& ctx = top.context();
  const TableReader r(ctx, *t, "fracture", {"plane", "recorrect", "release", "contact", "stress",
                                              "critical_stretch", "contact_shear_stiffness",
                                              "out_of_plane_stress"});
  f.where = r.where();
  if (auto c = r.choice("plane", {"principal", "link"})) {
    f.plane = *c == 0 ? FailurePlane::principal : FailurePlane::link;
  }
  f.recorrect = r.boolean("recorrect").value_or(true);
  f.release = r.boolean("release").value_or(true);
  f.critical_stretch =
      r.quantity_or("critical_stretch", dim::none, Range{0.0, std::nullopt, true, false}, 0.0);
  f.contact = r.boolean("contact").value_or(false);
  f.contact_shear_stiffness = r.quantity_or("contact_shear_stiffness", dim::none,
                                            Range{0.0, 10.0, false, false}, 0.5);
  if (auto c = r.choice("stress", {"effective", "total"})) f.effective_stress = *c == 0;
  if (auto c = r.choice("out_of_plane_stress", {"included", "ignored"})) {
    f.out_of_plane_stress = *c == 0;
  }
  return f;
}

// ---------------------------------------------------------------- [heat], [seepage]

namespace {

// The keys [heat] and [seepage] share, in the order their tables list them.
std::vector<std::string> diffusion_keys(std::initializer_list<std::string> own) {
  std::vector<std::string> keys{"method", "link_mean", "dt",    "every",
                                "tolerance", "correction", "normalise", "solver"};
  keys.insert(keys.end(), own);
  return keys;
}

void read_diffusion_keys(const TableReader& r, DiffusionOptions& h) {
  h.where = r.where();
  if (auto c = r.choice("method", {"explicit", "implicit", "steady"})) {
    h.method = *c == 0 ? DiffusionMethod::explicit_euler
                       : (*c == 1 ? DiffusionMethod::implicit_euler : DiffusionMethod::steady);
  }
  if (auto c = r.choice("link_mean", {"arithmetic", "harmonic"})) {
    h.link_mean = *c == 0 ? LinkMean::arithmetic : LinkMean::harmonic;
  }
  h.dt = r.quantity("dt", dim::time, positive());
  h.every = r.integer("every", 1).value_or(1);
  h.tolerance = r.quantity_or("tolerance", dim::none, interval(0.0, 1.0, true, true), 1e-10);
  h.correction = r.boolean("correction").value_or(false);
  h.normalise = r.boolean("normalise").value_or(false);
  if (auto c = r.choice("solver", {"cg", "cg_jacobi", "direct"})) {
    h.solver = *c == 0   ? DiffusionSolver::cg
               : *c == 1 ? DiffusionSolver::cg_jacobi
                         : DiffusionSolver::direct;
  }
}

}  // namespace

HeatOptions read_heat(const TableReader& top, const Physics& physics) {
  HeatOptions h;
  h.where = top.where();
  const toml::table* t = physics_table(top, "heat", "heat", physics.heat);
  if (t == nullptr) return h;
  const Context& ctx = top.context();
  const TableReader r(ctx, *t, "heat", diffusion_keys({}));
  read_diffusion_keys(r, h);
  return h;
}

namespace {

// The material keys of the stress_temperature law (docs/SEEPAGE.md, "Permeability laws").
bool aperture_form_storage(const Material& m) {
  return m[Prop::fracture_aperture] && m[Prop::fracture_density];
}

// The permeability keys per material (both laws), the law's requirements, and the law-only
// key refused with the constant law.
// `at` is the [seepage] table (or the root when there is none); failures name
// seepage.permeability_law and the material.
void check_permeability_law(const Context& ctx, const toml::node& at, const SeepageOptions& h,
                            const std::vector<Material>& materials, const Physics& physics) {
  const std::string key = "seepage.permeability_law";
  const bool law = h.permeability_law == PermeabilityLawKind::stress_temperature;
  for (const Material& m : materials) {
    const std::string who = "material '" + m.name + "'";
    if (!law && m[Prop::permeability_stress_coupling]) {
      ctx.fail(at, key,
               "permeability_law = \"constant\" (the default) with "
               "permeability_stress_coupling in " + who,
               "permeability_stress_coupling only with [seepage] permeability_law = "
               "\"stress_temperature\"");
    }
    const bool given = m[Prop::hydraulic_conductivity] || m[Prop::permeability];
    if (given && m[Prop::fracture_density]) {
      ctx.fail(at, key,
               who + " with both a conductivity (hydraulic_conductivity or permeability) and "
                     "fracture_density: two values of the storage domain",
               "one of them: with hydraulic_conductivity and fracture_aperture the density is "
               "lambda = 24 u kappa_s / (g b0^3) (Eq. 4); fracture_density with "
               "fracture_aperture and no conductivity gives kappa_s = g lambda b0^3 / (24 u)");
    }
    if (m[Prop::fracture_density] && !m[Prop::fracture_aperture]) {
      ctx.fail(at, key, who + " with fracture_density and no fracture_aperture",
               "fracture_aperture b0 (m) with fracture_density (Eq. 4: g lambda b0^3 / (24 u))");
    }
    if (m[Prop::damaged_hydraulic_conductivity] && m[Prop::fracture_aperture]) {
      ctx.fail(at, key,
               who + " with both damaged_hydraulic_conductivity and fracture_aperture: two "
                     "values of the damage domain",
               "one of them: fracture_aperture gives kappa_d = g b0^2 / (12 u) (Eq. 4)");
    }
    if (!given && !aperture_form_storage(m)) {
      ctx.fail(at, key,
               "physics.seepage = true and " + who +
                   " has neither hydraulic_conductivity / permeability nor fracture_aperture "
                   "with fracture_density",
               "each material with hydraulic_conductivity or permeability (at "
               "reference_temperature), or fracture_aperture and fracture_density (Eq. 4)");
    }
    // The aperture form needs u (Eq. 5) at a stated temperature under the constant law;
    // the law's reference values need theirs.
    const bool needs_reference = law ? given || m[Prop::damaged_hydraulic_conductivity]
                                     : static_cast<bool>(m[Prop::fracture_aperture]);
    if (needs_reference && !m[Prop::reference_temperature]) {
      ctx.fail(at, key,
               std::string(law ? "permeability_law = \"stress_temperature\" and " + who +
                                     " gives a conductivity"
                               : who + " gives fracture_aperture") +
                   " without reference_temperature",
               "reference_temperature (degC, in [0, 100]) in " + who +
                   ": the temperature at which its hydraulic_conductivity, permeability or "
                   "damaged_hydraulic_conductivity hold (Eq. 6), and of the water viscosity "
                   "u of the aperture form (Eq. 5)");
    }
    if (!law) continue;
    if (m[Prop::permeability_stress_coupling].value_or(0.0) > 0) {
      if (!physics.mechanics) {
        ctx.fail(at, key,
                 "permeability_stress_coupling > 0 in " + who + " with physics.mechanics = false",
                 "permeability_stress_coupling > 0 only with physics.mechanics = true (the "
                 "stress of Eq. 4 comes from the mechanics)");
      }
      if (!m[Prop::youngs_modulus] || !m[Prop::poisson_ratio]) {
        ctx.fail(at, key,
                 "permeability_stress_coupling > 0 in " + who +
                     " without youngs_modulus and poisson_ratio",
                 "youngs_modulus and poisson_ratio in " + who +
                     " (H' = E / (3 (1 - 2 nu)) of Eq. 4)");
      }
    }
  }
  if (law && h.method == DiffusionMethod::explicit_euler) {
    ctx.fail(at, key, "permeability_law = \"stress_temperature\" with method = \"explicit\"",
             "method = \"implicit\" or \"steady\" with the stress_temperature law (the "
             "conductivity changes during the run, so no explicit step limit holds)");
  }
}

}  // namespace

SeepageOptions read_seepage(const TableReader& top, const Physics& physics,
                            const std::vector<Material>& materials) {
  SeepageOptions h;
  h.where = top.where();
  const toml::table* t = physics_table(top, "seepage", "seepage", physics.seepage);
  const Context& ctx = top.context();
  if (t == nullptr) {
    if (physics.seepage) check_permeability_law(ctx, top.table(), h, materials, physics);
    return h;
  }
  const TableReader r(ctx, *t, "seepage", diffusion_keys({"permeability_law", "resolve", "split"}));
  read_diffusion_keys(r, h);
  if (auto c = r.choice("permeability_law", {"constant", "stress_temperature"})) {
    h.permeability_law =
        *c == 0 ? PermeabilityLawKind::constant : PermeabilityLawKind::stress_temperature;
  }
  if (auto c = r.choice("resolve", {"once", "on_damage"})) {
    h.resolve = *c == 0 ? SteadyResolve::once : SteadyResolve::on_damage;
    if (h.resolve == SteadyResolve::on_damage && h.method != DiffusionMethod::steady) {
      r.fail("resolve", "resolve = \"on_damage\" with a method other than \"steady\"",
             "resolve = \"on_damage\" only with method = \"steady\" (the other methods "
             "follow the conductivity at every update)");
    }
  }
  if (auto c = r.choice("split", {"fixed_strain", "fixed_stress"})) {
    h.fixed_stress = *c == 1;
    if (h.fixed_stress && (h.method != DiffusionMethod::implicit_euler || !physics.mechanics)) {
      r.fail("split", "split = \"fixed_stress\" without mechanics or with a method other than "
                      "\"implicit\"",
             "split = \"fixed_stress\" only with method = \"implicit\" and physics.mechanics = "
             "true (it adds the drained skeleton's storage to the implicit update)");
    }
  }
  const toml::node* law_at = r.get("permeability_law");
  check_permeability_law(ctx, law_at != nullptr ? *law_at : static_cast<const toml::node&>(*t), h,
                         materials, physics);
  return h;
}

// ---------------------------------------------------------------- [heterogeneity]

Heterogeneity read_heterogeneity(const TableReader& top, const Physics& physics,
                                 std::uint64_t seed) {
  Heterogeneity h;
  h.seed = seed;
  h.where = top.where();
  const toml::table* t = physics_table(top, "heterogeneity", "fracture", physics.fracture,
                                      " (it draws the link strengths)");
  if (t == nullptr) return h;
  const Context& ctx = top.context();
  const TableReader r(ctx, *t, "heterogeneity",
                      {"modulus", "given", "tensile_strength", "link_rule", "seed"});
  h.enabled = true;
  h.where = r.where();
  h.modulus = r.required_quantity("modulus", dim::none, positive());
  if (auto c = r.choice("given", {"mean", "scale"})) {
    h.given = *c == 0 ? WeibullParameter::mean : WeibullParameter::scale;
  }
  h.tensile_strength = r.boolean("tensile_strength").value_or(false);
  if (auto c = r.choice("link_rule", {"mean", "minimum"})) {
    h.link_rule = *c == 0 ? LinkStrengthRule::mean : LinkStrengthRule::minimum;
  }
  if (auto s = r.integer("seed", 0)) h.seed = static_cast<std::uint64_t>(*s);
  return h;
}

// ---------------------------------------------------------------- [initial]

Initial read_initial(const TableReader& top) {
  Initial init;
  const std::optional<TableReader> section = top.section("initial",
      {"vertical_stress", "lateral_coefficient", "stress", "pore_pressure", "temperature",
       "balance"});
  init.where = section ? section->where() : top.where();
  if (!section) return init;
  const TableReader& r = *section;
  if (r.has("stress") && r.has("vertical_stress")) {
    r.fail("stress", "both stress and vertical_stress",
           "one of vertical_stress (+ lateral_coefficient) or stress = [sxx, syy, sxy]");
  }
  if (r.has("stress") && r.has("lateral_coefficient")) {
    r.fail("lateral_coefficient", "lateral_coefficient together with stress",
           "lateral_coefficient only with vertical_stress");
  }
  init.vertical_stress = r.quantity("vertical_stress", dim::pressure, non_negative());
  init.lateral_coefficient = r.quantity_or("lateral_coefficient", dim::none, non_negative(), 1.0);
  if (auto s = r.quantities("stress", dim::pressure, 3, "sxx, syy, sxy (tension positive)")) {
    init.stress = std::array<double, 3>{(*s)[0], (*s)[1], (*s)[2]};
  }
  init.pore_pressure = r.quantity_or("pore_pressure", dim::pressure, any_value(), 0.0);
  init.temperature = r.quantity_or("temperature", dim::temperature, at_least(-273.15), 20.0);
  init.balance = r.boolean("balance").value_or(true);
  return init;
}

// ---------------------------------------------------------------- [[monitor]]

std::vector<Monitor> read_monitors(const TableReader& top, const Domain& domain,
                                   const Physics& physics) {
  const Context& ctx = top.context();
  const std::vector<std::string>& known = monitor_quantity_names();
  const std::string name_rule = "a name of letters, digits and underscores, unique among the monitors";
  const std::string forms = "one of point = [x, y] or line = { start = [x, y], end = [x, y], points = N }";
  std::vector<Monitor> out;
  const auto tables = top.table_array("monitor");
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const std::string path = index_path("monitor", i);
    const TableReader r(ctx, *tables[i], path,
                        {"name", "point", "line", "quantities", "every", "sampling"});
    Monitor m;
    m.where = r.where();
    m.name = r.required_string("name", name_rule);
    if (!is_identifier(m.name)) r.fail("name", quote(m.name), name_rule);
    for (const auto& other : out) {
      if (other.name == m.name) r.fail("name", quote(m.name) + ", the name of an earlier monitor too", name_rule);
    }
    if (r.has("point") && r.has("line")) r.fail("line", "both point and line", forms);
    if (!r.has("point") && !r.has("line")) r.missing("point", forms);
    const std::string inside =
        domain.shape == DomainShape::disc
            ? "a point inside the disc of centre " + format_point(disc_centre(domain)) +
                  " and radius " + format_number(disc_radius(domain)) + " m"
            : "a point inside the domain rectangle, " + rectangle_text(domain);
    if (r.has("point")) {
      m.kind = MonitorKind::point;
      m.point = r.required_vec2("point");
      if (!inside_outline(domain, m.point)) {
        r.fail("point", format_point(m.point) + ", outside the domain", inside);
      }
      for (const auto& h : domain.holes) {
        if (h.excavate_at.empty() && inside_hole(h, m.point)) {
          r.fail("point", format_point(m.point) + ", inside hole '" + h.name + "' (open from the start)",
                 "a point in the rock, outside the holes open from the start");
        }
      }
    } else {
      m.kind = MonitorKind::line;
      const toml::table* lt = r.subtable("line");
      const TableReader lr(ctx, *lt, path + ".line", {"start", "end", "points"});
      m.start = lr.required_vec2("start");
      m.end = lr.required_vec2("end");
      m.points = static_cast<int>(lr.integer("points", 2).value_or(2));
      for (const char* k : {"start", "end"}) {
        const Vec2& p = std::string_view(k) == "start" ? m.start : m.end;
        if (!inside_outline(domain, p)) lr.fail(k, format_point(p) + ", outside the domain", inside);
      }
    }
    const std::string allowed = "a non-empty array of " + join(known);
    const auto q = r.strings("quantities");
    if (!q) r.missing("quantities", allowed);
    if (q->empty()) r.fail("quantities", "an empty array", allowed);
    std::vector<std::string> names;
    for (std::size_t j = 0; j < q->size(); ++j) {
      const std::string name = canonical_quantity((*q)[j]);
      if (!contains(known, name)) {
        ctx.fail(r.element("quantities", j), path + ".quantities", unknown_name(name, known), allowed);
      }
      const Needs n = needs_of_quantity(name);
      if (!has(physics, n)) {
        ctx.fail(r.element("quantities", j), path + ".quantities",
                 quote(name) + " with " + physics_key(n) + " = false",
                 "quantities that the scene's physics computes (" + std::string(physics_key(n)) +
                     " = true for " + quote(name) + ")");
      }
      if (contains(names, name)) {
        ctx.fail(r.element("quantities", j), path + ".quantities", quote((*q)[j]) + " twice",
                 "each quantity once");
      }
      names.push_back(name);
    }
    m.quantities = std::move(names);
    m.every = r.integer("every", 1).value_or(1);
    if (auto c = r.choice("sampling", {"nearest", "kernel"})) {
      m.sampling = *c == 0 ? MonitorSampling::nearest : MonitorSampling::kernel;
    }
    out.push_back(std::move(m));
  }
  return out;
}

// ---------------------------------------------------------------- [output]

Output read_output(const TableReader& top, const Physics& physics) {
  Output o;
  o.where = top.where();
  const toml::table* t = top.subtable("output");
  const std::vector<std::string>& known = frame_field_names();
  if (t == nullptr || t->get("fields") == nullptr) {
    if (physics.mechanics) o.fields = {"u", "v", "sigma"};
    if (physics.seepage) o.fields.emplace_back("p");
    if (physics.heat) o.fields.emplace_back("T");
    if (physics.fracture) o.fields.emplace_back("D");
  }
  if (t == nullptr) return o;
  const Context& ctx = top.context();
  const TableReader r(ctx, *t, "output", {"fields", "every", "xdmf"});
  o.where = r.where();
  if (auto f = r.strings("fields")) {
    const std::string allowed = "an array of " + join(known);
    for (std::size_t j = 0; j < f->size(); ++j) {
      const std::string& name = (*f)[j];
      if (!contains(known, name)) {
        ctx.fail(r.element("fields", j), "output.fields", unknown_name(name, known), allowed);
      }
      const Needs n = needs_of_field(name);
      if (!has(physics, n)) {
        ctx.fail(r.element("fields", j), "output.fields",
                 quote(name) + " with " + physics_key(n) + " = false",
                 "fields that the scene's physics produces (" + std::string(physics_key(n)) +
                     " = true for " + quote(name) + ")");
      }
      if (std::count(f->begin(), f->begin() + static_cast<std::ptrdiff_t>(j), name) > 0) {
        ctx.fail(r.element("fields", j), "output.fields", quote(name) + " twice", "each field once");
      }
    }
    o.fields = std::move(*f);
  }
  o.every = r.integer("every", 1).value_or(100);
  o.xdmf = r.boolean("xdmf").value_or(true);
  return o;
}

}  // namespace htmsph::scene_detail
