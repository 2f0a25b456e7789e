#pragma once
// Particle state as structure of arrays. The always-present arrays describe the reference
// configuration; the physics arrays exist only when allocate() is given their Field.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/state/fields.hpp"

namespace htmsph {

/// Region names and their bit in Particles::groups. Bit order is the order of
/// registration: the built-in regions first, then the scene's [[region]]s.
struct GroupTable {
  std::vector<std::string> names;
  /// The bit of `name`, or -1.
  [[nodiscard]] int bit(std::string_view name) const;
  /// Register `name` (once) and return its bit. At most 64 regions.
  int add(std::string_view name);
};

struct Particles {
  std::size_t n = 0;
  FieldSet present;  // which optional fields are allocated

  // reference configuration (always present)
  std::vector<double> X, Y;          // m
  std::vector<double> volume;        // m^3
  std::vector<double> mass;          // kg (0 where no density is known)
  std::vector<std::uint64_t> groups; // bitmask over GroupTable
  std::vector<std::uint16_t> material;

  // mechanics
  std::vector<double> ux, uy, vx, vy, fx, fy;
  std::vector<double> Fxx, Fxy, Fyx, Fyy;
  std::vector<double> Pxx, Pxy, Pyx, Pyy;
  std::vector<double> sxx, syy, sxy, szz;
  std::vector<double> s0xx, s0yy, s0xy, s0zz;  // prestress: the stress at zero displacement
  std::vector<std::uint8_t> active;            // 1 in the rock, 0 once excavated
  // seepage and heat
  std::vector<double> p, T, vwx, vwy, kappa;
  // coupling history (the staggered scheme's increments, docs/SEEPAGE.md, docs/HEAT.md):
  // eps_kk = det F - 1 and T at the latest seepage update, eps_kk at the latest heat update
  std::vector<double> seep_ekk, seep_T, heat_ekk;
  // fracture
  std::vector<double> D;

  /// Allocate the optional arrays of `fields` (zero-initialised; F to the identity).
  void allocate(const FieldSet& fields);
  [[nodiscard]] bool in_group(std::size_t i, int bit) const {
    return bit >= 0 && ((groups[i] >> bit) & 1u) != 0;
  }
  /// Bytes held by all allocated arrays.
  [[nodiscard]] std::size_t bytes() const;
};

/// One array of Particles and its name, for code that handles every array alike (checkpoints
/// save each allocated one). Names exist for I/O only.
struct ParticleArray {
  std::string_view name;
  std::variant<std::vector<double>*, std::vector<std::uint64_t>*, std::vector<std::uint16_t>*,
               std::vector<std::uint8_t>*>
      array;
};
/// Every array of `p`, allocated or not. A new array of Particles goes into this list too
/// (a static_assert in particles.cpp counts the arrays and stops the build until it does).
std::vector<ParticleArray> particle_arrays(Particles& p);

}  // namespace htmsph
