#pragma once
// Explicit velocity Verlet (kick-drift-kick) for the particles and the damping of
// quasi-static stages. Per step:
//   v += dt/2 f/m;  u += dt v;  [F, sigma, P, f from u and v];  damp f;  v += dt/2 f/m
// Damping (all optional, applied to the force before the kicks):
//   viscous:  f -= c m v                         (c in 1/s)
//   local:    f -= a |f| sign(v), per component  (Cundall; a in [0, 1))
//   kinetic:  v = 0 when the kinetic energy passes a peak (dynamic relaxation; the caller
//             decides from kinetic_energy()).
// Inactive (excavated) particles are left alone. Pure functions over spans and a range.
#include <cstddef>
#include <cstdint>
#include <span>

namespace htmsph {

struct KickInput {
  std::span<const double> fx, fy;   // N
  std::span<const double> mass;     // kg
  std::span<const std::uint8_t> active;  // empty: all active
};

/// v += dt f / m over [begin, end).
void kick(const KickInput& in, double dt, std::span<double> vx, std::span<double> vy,
          std::size_t begin, std::size_t end);

/// u += dt v over [begin, end).
void drift(std::span<const double> vx, std::span<const double> vy, double dt,
           std::span<const std::uint8_t> active, std::span<double> ux, std::span<double> uy,
           std::size_t begin, std::size_t end);

struct DampingOptions {
  double viscous = 0;  // c (1/s)
  double local = 0;    // a (-)
};

/// Damp the forces of [begin, end) with the velocities.
void damp(const DampingOptions& o, std::span<const double> mass, std::span<const double> vx,
          std::span<const double> vy, std::span<double> fx, std::span<double> fy,
          std::size_t begin, std::size_t end);

/// Sum over [begin, end) of m |v|^2 / 2 (J), in index order.
double kinetic_energy(std::span<const double> mass, std::span<const double> vx,
                      std::span<const double> vy, std::span<const std::uint8_t> active,
                      std::size_t begin, std::size_t end);

/// Sums over [begin, end) for the residual-force stop rule, in index order:
/// unbalanced = sum |f_i|^2 over free particles (N^2), scale = sum (|sigma_i|_F V_i / dx)^2,
/// the square of a typical internal force of each particle.
struct ResidualSums {
  double unbalanced = 0;
  double scale = 0;
  friend ResidualSums operator+(const ResidualSums& a, const ResidualSums& b) {
    return {a.unbalanced + b.unbalanced, a.scale + b.scale};
  }
};
ResidualSums residual_sums(std::span<const double> fx, std::span<const double> fy,
                           std::span<const double> sxx, std::span<const double> syy,
                           std::span<const double> sxy, std::span<const double> volume,
                           double dx, std::span<const std::uint8_t> free,
                           std::size_t begin, std::size_t end);

}  // namespace htmsph
