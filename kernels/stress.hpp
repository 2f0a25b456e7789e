#pragma once
// The constitutive law (Eqs. 21-24), plane strain with sigma_zz kept, tension positive:
//   euler_almansi (the paper, Eq. 23):  e = (I - F^-T F^-1) / 2
//       sigma = sigma0 + lambda tr(e) I + 2 G e - [alpha (p - p0) + 3 K beta (T - T0)] I
//       P = J sigma F^-T                                                        (Eq. 21)
//   green_lagrange (St Venant-Kirchhoff): E = (F^T F - I) / 2                    (Eq. 24)
//       S = sigma0 + lambda tr(E) I + 2 G E - [alpha (p - p0) + 3 K beta (T - T0)] I
//       P = F S,  sigma = F S F^T / J
// p is the pore pressure, positive in compression of the fluid, so that a rise in p at
// fixed strain makes the total stress more compressive (Biot: sigma' = sigma + alpha p I);
// beta is the skeleton's linear thermal expansion and 3K = E / (1 - 2 nu), so that a
// heated, confined particle goes into compression. sigma0 is the prestress (the
// geostatic state), taken as the stress at F = I, p = p0, T = T0.
// Pure function over spans and a particle range; the material constants are a small
// table indexed by each particle's material id.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace htmsph {

/// Elastic and coupling constants of one material, derived once from E, nu, alpha, beta.
struct ElasticConstants {
  double lambda = 0;       // Lame's first parameter (Pa)
  double shear = 0;        // G (Pa)
  double biot = 0;         // alpha (-)
  double thermal = 0;      // 3 K beta (Pa/K)
  double density = 0;      // rho (kg/m^3)
  double wave_speed = 0;   // c_p = sqrt((lambda + 2G) / rho) (m/s)
  double youngs = 0;       // E (Pa), scales the zero-energy-mode control

  /// From Young's modulus E, Poisson's ratio nu (in (-1, 0.5)), density, Biot coefficient
  /// and linear thermal expansion.
  static ElasticConstants from(double E, double nu, double rho, double biot, double beta);
};

enum class StrainKind { euler_almansi, green_lagrange };

struct StressInput {
  std::span<const double> Fxx, Fxy, Fyx, Fyy;
  std::span<const double> s0xx, s0yy, s0xy, s0zz;  // prestress
  std::span<const std::uint16_t> material;
  std::span<const ElasticConstants> constants;      // per material
  std::span<const double> p;  // pore pressure (Pa); empty: p = p0 everywhere
  std::span<const double> T;  // temperature (degC); empty: T = T0 everywhere
  double p0 = 0;              // reference pore pressure (Pa)
  double T0 = 0;              // reference temperature (degC)
  std::span<const std::uint8_t> active;  // empty: all active; inactive rows get zero stress
};

struct StressOutput {
  std::span<double> sxx, syy, sxy, szz;  // Cauchy
  std::span<double> Pxx, Pxy, Pyx, Pyy;  // first Piola-Kirchhoff
};

/// What stress() found wrong, if anything: the first particle (lowest index) of the range
/// with det F <= 0 or a non-finite stress.
struct StressStatus {
  static constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  std::size_t particle = none;
  double det_F = 1;  // its det F
  [[nodiscard]] bool ok() const { return particle == none; }
};

/// Writes sigma and P of rows [begin, end). A bad row gets its values written too (they may
/// be NaN); the caller decides to stop.
/// On the run-time SIMD path (kernels/simd.hpp), bitwise equal to stress_reference.
StressStatus stress(const StressInput& in, const StressOutput& out, StrainKind strain,
                    std::size_t begin, std::size_t end);

/// The scalar reference of stress().
StressStatus stress_reference(const StressInput& in, const StressOutput& out, StrainKind strain,
                              std::size_t begin, std::size_t end);

}  // namespace htmsph
