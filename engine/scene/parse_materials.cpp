// [materials.NAME] of the scene format (docs/SCENE_FORMAT.md): the properties, their
// dimensions and ranges, the base material (region = "all") the others inherit from, and what
// each physics needs of it.
#include <algorithm>
#include <array>
#include <cstdint>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "engine/scene/toml_reader.hpp"

namespace htmsph::scene_detail {
namespace {

struct PropSpec {
  Prop prop;
  const char* name;
  Dimension dimension;
  Range range;
};

const std::array<PropSpec, prop_count>& prop_specs() {
  static const std::array<PropSpec, prop_count> specs{{
      {Prop::density, "density", dim::density, positive()},
      {Prop::youngs_modulus, "youngs_modulus", dim::pressure, positive()},
      {Prop::poisson_ratio, "poisson_ratio", dim::none, interval(-1, 0.5, true, true)},
      {Prop::porosity, "porosity", dim::none, interval(0, 1, false, true)},
      {Prop::biot_coefficient, "biot_coefficient", dim::none, interval(0, 1, false, false)},
      {Prop::thermal_expansion, "thermal_expansion", dim::inverse_temperature, any_value()},
      {Prop::tensile_strength, "tensile_strength", dim::pressure, non_negative()},
      {Prop::cohesion, "cohesion", dim::pressure, non_negative()},
      {Prop::friction_angle, "friction_angle", dim::angle, any_value()},  // checked below
      {Prop::permeability, "permeability", dim::area, non_negative()},
      {Prop::hydraulic_conductivity, "hydraulic_conductivity", dim::velocity, non_negative()},
      {Prop::damaged_hydraulic_conductivity, "damaged_hydraulic_conductivity", dim::velocity,
       non_negative()},
      {Prop::thermal_conductivity, "thermal_conductivity", dim::conductivity, positive()},
      {Prop::specific_heat, "specific_heat", dim::specific_heat, positive()},
      {Prop::thermal_diffusivity, "thermal_diffusivity", dim::diffusivity, positive()},
      {Prop::water_density, "water_density", dim::density, positive()},
      {Prop::water_compressibility, "water_compressibility", dim::inverse_pressure,
       non_negative()},
      {Prop::water_thermal_expansion, "water_thermal_expansion", dim::inverse_temperature,
       any_value()},
      {Prop::water_viscosity, "water_viscosity", dim::viscosity, positive()},
      {Prop::water_thermal_conductivity, "water_thermal_conductivity", dim::conductivity,
       positive()},
      {Prop::water_specific_heat, "water_specific_heat", dim::specific_heat, positive()},
      {Prop::damage_lower, "damage_lower", dim::none, interval(0, 1, false, false)},
      {Prop::damage_upper, "damage_upper", dim::none, interval(0, 1, false, false)},
      {Prop::reference_temperature, "reference_temperature", dim::temperature,
       interval(0, 100, false, false)},
      {Prop::fracture_aperture, "fracture_aperture", dim::length, positive()},
      {Prop::fracture_density, "fracture_density", dim::inverse_length, positive()},
      {Prop::permeability_stress_coupling, "permeability_stress_coupling", dim::none,
       non_negative()},
      {Prop::damaged_thermal_conductivity, "damaged_thermal_conductivity", dim::conductivity,
       non_negative()},
      {Prop::soret_coefficient, "soret_coefficient", dim::thermo_osmosis, non_negative()},
      {Prop::grain_bulk_modulus, "grain_bulk_modulus", dim::pressure, positive()},
  }};
  return specs;
}

const PropSpec& spec_of(Prop p) { return prop_specs()[static_cast<std::size_t>(p)]; }

struct MaterialEntry {
  Material material;
  const toml::table* table;
};

Material read_material(const Context& ctx, const toml::table& t, const std::string& name,
                       const std::vector<std::string>& regions) {
  std::vector<std::string> keys{"region"};
  for (const auto& s : prop_specs()) keys.emplace_back(s.name);
  const TableReader r(ctx, t, "materials." + name, keys);
  Material m;
  m.name = name;
  m.where = r.where();
  m.region = r.string("region").value_or("all");
  if (!contains(regions, m.region)) {
    r.fail("region", unknown_name(m.region, regions), "a known region: " + join(regions));
  }
  for (const auto& s : prop_specs()) {
    if (s.prop != Prop::friction_angle) {
      m[s.prop] = r.quantity(s.name, s.dimension, s.range);
      continue;
    }
    const std::string angle_rule = "an angle in [0, 90 deg) (a bare number is rad)";
    const auto v = r.quantity(s.name, dim::angle, any_value(), angle_rule);
    if (v && !(*v >= 0 && *v < std::numbers::pi / 2)) {
      const toml::node& n = *r.get(s.name);
      if (n.is_number()) {
        r.fail(s.name, format_number(*v) + " (a bare number is rad)",
               "an angle in [0, 90 deg): for degrees write \"" + format_number(*v) + " deg\"");
      }
      r.fail(s.name, Context::describe(n) + " (= " + format_number(*v) + " rad)", angle_rule);
    }
    m[s.prop] = v;
  }
  return m;
}

[[noreturn]] void missing_property(const Context& ctx, const MaterialEntry& base, Prop p,
                                   const std::string& found) {
  const PropSpec& s = spec_of(p);
  ctx.fail(*base.table, "materials." + base.material.name + "." + s.name, found,
           std::string(s.name) + " = " + Context::allowed_quantity(s.dimension, s.range) +
               " in the base material '" + base.material.name + "' (region = \"all\")");
}

void check_requirements(const Context& ctx, const MaterialEntry& base, const Physics& physics) {
  const Material& m = base.material;
  const auto need = [&](Prop p, const char* physics_key) {
    if (!m[p]) {
      missing_property(ctx, base, p,
                       std::string("no ") + spec_of(p).name + " (physics." + physics_key +
                           " = true needs it)");
    }
  };
  if (physics.mechanics) {
    for (Prop p : {Prop::density, Prop::youngs_modulus, Prop::poisson_ratio}) need(p, "mechanics");
  }
  if (physics.fracture) {
    for (Prop p : {Prop::tensile_strength, Prop::cohesion, Prop::friction_angle}) need(p, "fracture");
  }
  if (physics.seepage) {
    need(Prop::porosity, "seepage");
    if (!m[Prop::hydraulic_conductivity] && !m[Prop::permeability] &&
        !(m[Prop::fracture_aperture] && m[Prop::fracture_density])) {
      missing_property(ctx, base, Prop::hydraulic_conductivity,
                       "neither hydraulic_conductivity nor permeability (physics.seepage = true "
                       "needs one of them, or fracture_aperture with fracture_density, Eq. 4)");
    }
  }
  if (physics.heat && !m[Prop::thermal_diffusivity]) {
    for (Prop p : {Prop::thermal_conductivity, Prop::specific_heat, Prop::density}) {
      if (!m[p]) {
        missing_property(ctx, base, p,
                         std::string("no ") + spec_of(p).name +
                             " and no thermal_diffusivity (physics.heat = true needs "
                             "thermal_conductivity, specific_heat and density, or "
                             "thermal_diffusivity)");
      }
    }
  }
}

/// The [materials.NAME] tables of `t` in file order (by line, what --set made last), each
/// read and checked on its own.
std::vector<MaterialEntry> read_entries(const Context& ctx, const toml::table& t,
                                        const std::vector<std::string>& regions) {
  std::vector<std::pair<std::string, const toml::node*>> order;
  for (const auto& [k, v] : t) order.emplace_back(std::string(k.str()), &v);
  const auto rank = [&ctx](const toml::node* n) {
    const SourceRef w = ctx.where(*n);
    return w.line == 0 ? std::int64_t{1} << 40 : std::int64_t{w.line};
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](const auto& a, const auto& b) { return rank(a.second) < rank(b.second); });

  std::vector<MaterialEntry> entries;
  for (const auto& [name, node] : order) {
    const std::string key = "materials." + name;
    const auto* mt = node->as_table();
    if (mt == nullptr) {
      ctx.fail(*node, key, Context::describe(*node),
               "a material table [" + key + "] (materials are tables of properties)");
    }
    if (!is_identifier(name)) {
      ctx.fail(*node, key, "the material name " + quote(name),
               "a name of letters, digits and underscores");
    }
    entries.push_back({read_material(ctx, *mt, name, regions), mt});
  }
  return entries;
}

/// Move the one material with region = "all" (the base) to the front.
void base_first(const Context& ctx, const toml::table& t, std::vector<MaterialEntry>& entries,
                const std::string& one_base) {
  std::size_t base = entries.size();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].material.region != "all") continue;
    if (base != entries.size()) {
      const toml::table& mt = *entries[i].table;
      const toml::node* at = mt.get("region");
      ctx.fail(at != nullptr ? at->source() : mt.source(), "materials." + entries[i].material.name + ".region",
               "a second material with region \"all\" (material '" + entries[base].material.name +
                   "' is the base already)",
               one_base);
    }
    base = i;
  }
  if (base == entries.size()) ctx.fail(t, "materials", "no material with region \"all\"", one_base);
  std::rotate(entries.begin(), entries.begin() + static_cast<std::ptrdiff_t>(base),
              entries.begin() + static_cast<std::ptrdiff_t>(base) + 1);
}

/// Properties the material leaves unset from the base; the checks across its properties.
void inherit_and_check(const Context& ctx, MaterialEntry& e, const Material& base) {
  Material& m = e.material;
  for (int p = 0; p < prop_count; ++p) {
    if (!m.value[static_cast<std::size_t>(p)]) {
      m.value[static_cast<std::size_t>(p)] = base.value[static_cast<std::size_t>(p)];
    }
  }
  if (m[Prop::damage_lower] && m[Prop::damage_upper] &&
      *m[Prop::damage_lower] > *m[Prop::damage_upper]) {
    const toml::node* at = e.table->get("damage_lower");
    if (at == nullptr) at = e.table->get("damage_upper");
    if (at == nullptr) at = e.table;
    ctx.fail(*at, "materials." + m.name + ".damage_lower",
             "damage_lower = " + format_number(*m[Prop::damage_lower]) + " above damage_upper = " +
                 format_number(*m[Prop::damage_upper]),
             "damage_lower <= damage_upper, both in [0, 1]");
  }
  // The grains' storage (alpha - n) / K_s: alpha = 1 - K / K_s >= n for any skeleton.
  if (m[Prop::grain_bulk_modulus] &&
      m[Prop::biot_coefficient].value_or(1.0) < m[Prop::porosity].value_or(0.0)) {
    const toml::node* at = e.table->get("grain_bulk_modulus");
    if (at == nullptr) at = e.table->get("biot_coefficient");
    if (at == nullptr) at = e.table;
    ctx.fail(*at, "materials." + m.name + ".grain_bulk_modulus",
             "grain_bulk_modulus with biot_coefficient = " +
                 format_number(m[Prop::biot_coefficient].value_or(1.0)) + " below porosity = " +
                 format_number(m[Prop::porosity].value_or(0.0)),
             "biot_coefficient >= porosity with grain_bulk_modulus (the storage (alpha - n) / "
             "K_s is not negative)");
  }
}

}  // namespace

std::vector<Material> read_materials(const TableReader& top, const std::vector<std::string>& regions,
                                     const Physics& physics) {
  const Context& ctx = top.context();
  const std::string one_base =
      "exactly one material with region = \"all\" (the base, which the others inherit from)";
  const toml::table* t = top.subtable("materials");
  if (t == nullptr || t->empty()) {
    if (t == nullptr) top.missing("materials", "[materials.NAME] tables, " + one_base);
    ctx.fail(*t, "materials", "no material", "[materials.NAME] tables, " + one_base);
  }
  std::vector<MaterialEntry> entries = read_entries(ctx, *t, regions);
  base_first(ctx, *t, entries, one_base);
  check_requirements(ctx, entries[0], physics);
  const Material base = entries[0].material;
  std::vector<Material> out;
  for (auto& e : entries) {
    inherit_and_check(ctx, e, base);
    out.push_back(std::move(e.material));
  }
  return out;
}

}  // namespace htmsph::scene_detail
