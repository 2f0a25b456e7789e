#pragma once
// The fields of the simulation state, known at compile time. Kernels declare the fields
// they read and write (engine/graph); names exist for I/O and for the DOT graph only.
#include <bitset>
#include <cstdint>
#include <string_view>

namespace htmsph {

enum class Field : std::uint8_t {
  // particle fields (structure of arrays; tensors as one array per component)
  position,        // X, Y reference positions (m)
  volume,          // V (m^3 per unit thickness times thickness)
  mass,            // m (kg)
  group,           // region bitmask
  material,        // material index
  displacement,    // ux, uy (m)
  velocity,        // vx, vy (m/s)
  force,           // fx, fy (N), assembled per step
  deformation,     // Fxx, Fxy, Fyx, Fyy (-)
  piola,           // Pxx, Pxy, Pyx, Pyy first Piola-Kirchhoff stress (Pa)
  stress,          // sxx, syy, sxy, szz Cauchy stress (Pa, tension positive)
  prestress,       // s0xx, s0yy, s0xy, s0zz initial (geostatic) stress (Pa)
  active,          // 1 in the rock, 0 once excavated
  pore_pressure,   // p (Pa)
  temperature,     // T (degC)
  damage,          // D (-)
  water_velocity,  // vwx, vwy Darcy velocity (m/s)
  conductivity,    // kappa hydraulic conductivity (m/s)
  seepage_history, // seep_ekk, seep_T: eps_kk (-) and T (degC) at the latest seepage update
  heat_history,    // heat_ekk: eps_kk (-) at the latest heat update
  // link fields (CSR, indexed by link id)
  link_geometry,   // reference kernel values and (corrected) gradients
  link_state,      // f_k (Eq. 29)
  contact_slip,    // the closed cracks' tangential springs (kernels/contact.hpp)
  // global
  clock,           // step counter and simulated time
  count
};
inline constexpr int field_count = static_cast<int>(Field::count);

using FieldSet = std::bitset<field_count>;

inline FieldSet& operator|=(FieldSet& s, Field f) { return s.set(static_cast<int>(f)); }
inline bool has(const FieldSet& s, Field f) { return s.test(static_cast<int>(f)); }

constexpr std::string_view field_name(Field f) {
  constexpr std::string_view names[] = {
      "position", "volume",   "mass",          "group",        "material",
      "displacement", "velocity", "force",     "deformation",  "piola",
      "stress",   "prestress", "active", "pore_pressure", "temperature", "damage",    "water_velocity",
      "conductivity", "seepage_history", "heat_history", "link_geometry", "link_state", "contact_slip", "clock"};
  static_assert(std::size(names) == field_count);
  return names[static_cast<int>(f)];
}

}  // namespace htmsph
