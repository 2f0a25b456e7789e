#pragma once
// The momentum equation's link terms (Eqs. 26-27, 32), gathered per particle:
//   stress:      f_i  = V_i sum_k f_k A_j (P_i g_ij - P_j g_ji),   g_ij = gradtilde_i W_ij;
//                a pair's two contributions are equal and opposite, so momentum is
//                conserved to round-off. With g = B r (r the raw gradient of the link,
//                r_ji = -r_ij), g_ji = -B_j r_ij, so -P_j g_ji = (P_j B_j) r_ij: the kernel
//                recovers r = B_i^-1 g from the link's own gradient and reads Q_j = P_j B_j
//                (correct_piola) instead of the twin link's gradient, a scattered load.
//   viscosity:   Monaghan-Gingold (Eq. 27) on approaching pairs (v_ij . x_ij < 0):
//                mu = h v_ij . x_ij / (r^2 + 0.01 h^2),  Pi = (-a c mu + b mu^2) / rho_ij,
//                f_i -= m_i rho_j A_j Pi (g_ij - g_ji) / 2, g_ji = -B_j r_ij,
//                c the mean P-wave speed.
//   hourglass:   Ganzenmueller's zero-energy-mode control: with X_ij = X_j - X_i,
//                x_ij = x_j - x_i and r = |x_ij|,
//                delta = ((F_i + F_j) X_ij - 2 x_ij) . x_ij / r   (the pair's mean misfit x2),
//                f_i -= (gamma / 2) E V_i A_j W_ij / |X_ij|^2 delta x_ij / r.
//                An affine motion has delta = 0, so the control leaves it alone.
//   contact:     optional (MomentumOptions::contact), for links broken by tension or
//                shear and links across flaws: when the pair is closer than in the
//                reference configuration (overlap = |X_ij| - |x_ij| > 0) a penalty force
//                k overlap pushes it apart, k = (16/3) E V_i A_j W_ij / |X_ij|^2 (so that a
//                fully cracked, closed region under uniform compression is about as stiff
//                as the rock), with Coulomb friction against the sliding velocity,
//                regularised at critical damping of the contact spring and capped at
//                tan(phi) times the normal force. Off, broken links carry nothing (Eq. 32).
// Pure function over spans and a particle range.
#include <cstddef>
#include <cstdint>
#include <span>

#include "kernels/link_view.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

/// The contact stiffness factor (see above).
inline constexpr double kContactStiffness = 16.0 / 3.0;

struct MomentumInput {
  LinkView links;
  std::span<const double> X, Y;            // reference positions (m)
  std::span<const double> ux, uy;          // displacement (m)
  std::span<const double> vx, vy;          // velocity (m/s)
  std::span<const double> Fxx, Fxy, Fyx, Fyy;
  std::span<const double> Pxx, Pxy, Pyx, Pyy;
  std::span<const double> volume;          // V_i (m^3)
  std::span<const double> area;            // A_j = V_j / thickness (m^2)
  std::span<const double> mass;            // m_i (kg)
  std::span<const std::uint16_t> material;
  std::span<const ElasticConstants> constants;  // per material
  std::span<const std::uint8_t> mode;       // LinkFailureMode per link (contact only)
  std::span<const double> tan_phi;          // per material (contact only)
  std::span<const double> Bxx, Bxy, Byx, Byy;  // per particle gradient correction B_i
  std::span<const double> Qxx, Qxy, Qyx, Qyy;  // per particle P_i B_i (correct_piola)
  std::span<const double> density;             // per particle m / V (kg/m^3)
};

/// Q = P B over [begin, end), for the momentum kernel.
void correct_piola(std::span<const double> Pxx, std::span<const double> Pxy,
                   std::span<const double> Pyx, std::span<const double> Pyy,
                   std::span<const double> Bxx, std::span<const double> Bxy,
                   std::span<const double> Byx, std::span<const double> Byy,
                   std::span<double> Qxx, std::span<double> Qxy, std::span<double> Qyx,
                   std::span<double> Qyy, std::size_t begin, std::size_t end);

struct MomentumOptions {
  double viscosity_alpha = 0;  // Eq. 27 linear coefficient
  double viscosity_beta = 0;   // quadratic coefficient
  double h = 0;                // smoothing length (m), support radius / 2
  double hourglass = 0;        // gamma; 0: off
  bool contact = false;        // closed cracks carry compression and friction
};

/// Writes fx, fy (N) of rows [begin, end): the internal force, without external loads.
void momentum(const MomentumInput& in, const MomentumOptions& options, std::span<double> fx,
              std::span<double> fy, std::size_t begin, std::size_t end);

}  // namespace htmsph
