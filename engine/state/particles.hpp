#pragma once
// Particle state as structure of arrays. The always-present arrays describe the reference
// configuration; the physics arrays exist only when allocate() is given their Field.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/state/column.hpp"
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

/// The owning arrays of Particles: one std::vector per scalar component, one block per
/// field of several components that clients read as an (n, k) array (the Columns of
/// Particles view into the blocks; see column.hpp).
struct ParticleStorage {
  std::size_t n = 0;
  FieldSet present;  // which optional fields are allocated

  // storage of the block fields, component-major (2 n or 4 n values; empty: not allocated)
  std::vector<double> position_block;        // X, Y
  std::vector<double> displacement_block;    // ux, uy
  std::vector<double> velocity_block;        // vx, vy
  std::vector<double> stress_block;          // sxx, syy, sxy, szz
  std::vector<double> water_velocity_block;  // vwx, vwy

  // reference configuration (always present; X, Y in Particles)
  std::vector<double> volume;        // m^3
  std::vector<double> mass;          // kg (0 where no density is known)
  std::vector<std::uint64_t> groups; // bitmask over GroupTable
  std::vector<std::uint16_t> material;

  // mechanics (u, v and sigma in Particles)
  std::vector<double> fx, fy;
  std::vector<double> Fxx, Fxy, Fyx, Fyy;
  std::vector<double> Pxx, Pxy, Pyx, Pyy;
  std::vector<double> s0xx, s0yy, s0xy, s0zz;  // prestress: the stress at zero displacement
  std::vector<std::uint8_t> active;            // 1 in the rock, 0 once excavated
  // seepage and heat (vw in Particles)
  std::vector<double> p, T, kappa;
  // coupling history (the staggered scheme's increments, docs/SEEPAGE.md, docs/HEAT.md):
  // eps_kk = det F - 1 and T at the latest seepage update, eps_kk at the latest heat update
  std::vector<double> seep_ekk, seep_T, heat_ekk;
  // fracture
  std::vector<double> D;
};

struct Particles : ParticleStorage {
  // the block fields (column.hpp): X, Y in m, u in m, v in m/s, sigma in Pa (tension
  // positive), vw (Darcy velocity) in m/s
  Column X, Y;
  Column ux, uy, vx, vy;
  Column sxx, syy, sxy, szz;
  Column vwx, vwy;

  Particles() = default;
  Particles(const Particles& o) : ParticleStorage(o) { bind(); }
  Particles(Particles&& o) noexcept : ParticleStorage(std::move(o)) { bind(); o.bind(); }
  Particles& operator=(const Particles& o);
  Particles& operator=(Particles&& o) noexcept;
  ~Particles() = default;

  /// n particles at the reference positions (x, y) (m): sets n and the position block; the
  /// other always-present arrays are the caller's to fill.
  void set_positions(std::span<const double> x, std::span<const double> y);
  /// Allocate the optional arrays of `fields` (zero-initialised; F to the identity).
  void allocate(const FieldSet& fields);
  [[nodiscard]] bool in_group(std::size_t i, int bit) const {
    return bit >= 0 && ((groups[i] >> bit) & 1u) != 0;
  }
  /// Bytes held by all allocated arrays.
  [[nodiscard]] std::size_t bytes() const;

 private:
  void bind();  // point the Columns into the blocks
};

/// One array of Particles and its name, for code that handles every array alike (checkpoints
/// save each allocated one). Names exist for I/O only.
struct ParticleArray {
  std::string_view name;
  std::variant<std::vector<double>*, Column*, std::vector<std::uint64_t>*,
               std::vector<std::uint16_t>*, std::vector<std::uint8_t>*>
      array;
};
/// Every array of `p`, allocated or not. A new array of Particles goes into this list too
/// (a static_assert in particles.cpp counts the arrays and stops the build until it does).
std::vector<ParticleArray> particle_arrays(Particles& p);

}  // namespace htmsph
