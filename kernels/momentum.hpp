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
//   broken:      a broken link carries nothing here (Eq. 32); the contact of closed
//                cracks is kernels/contact.hpp, which the caller adds.
//   surface:     rows with the quadratic surface correction ([mechanics] surface =
//                "consistent", kernels/gradient_correction.hpp) have g_ij = A_i r + w C_i q,
//                so -P_j g_ji = (P_j A_j) r - w (P_j C_j) q for such a j: the rows flagged in
//                `surface` (the row or a neighbour has the correction) add the C terms, read
//                Q_j = P_j A_j and R_j = P_j C_j (surface_piola), and stay equal and opposite
//                pair by pair. Viscosity keeps the first-order gradients (antisymmetric too).
//                Other rows run the plain loop.
// Pure function over spans and a particle range.
#include <cstddef>
#include <cstdint>
#include <span>

#include "kernels/gradient_correction.hpp"
#include "kernels/link_view.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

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
  std::span<const double> Bxx, Bxy, Byx, Byy;  // per particle gradient correction B_i
  std::span<const double> Qxx, Qxy, Qyx, Qyy;  // per particle P_i B_i (correct_piola)
  std::span<const double> density;             // per particle m / V (kg/m^3)
  // quadratic surface correction (all empty: none)
  QuadraticView quad{};
  std::span<const std::uint8_t> surface{};       // per row: 1 when i or a neighbour has it
  std::span<const double> Rx0{}, Rx1{}, Rx2{}, Ry0{}, Ry1{}, Ry2{};  // P_j C_j (Pa), 0 where off
  // pack_momentum's records of every particle, packed_stride doubles each (the SIMD path);
  // empty, or a stride without the hourglass values where the control is on: momentum runs
  // the reference loop
  std::span<const double> packed{};
  std::size_t packed_stride = 0;
};

/// The layout of pack_momentum's record of particle j: what a link i -> j reads of j, in one
/// or two cache lines (positions in doubles; kStrideHourglass with hourglass control).
namespace momentum_pack {
inline constexpr std::size_t kA = 0, kQxx = 1, kQxy = 2, kQyx = 3, kQyy = 4, kx = 5, ky = 6,
                             kvx = 7, kvy = 8, krho = 9, kBxx = 10, kBxy = 11, kByx = 12,
                             kByy = 13, kc = 14, kE = 15, kX = 16, kY = 17, kFxx = 18,
                             kFxy = 19, kFyx = 20, kFyy = 21;
inline constexpr std::size_t kStride = 16, kStrideHourglass = 24;
}  // namespace momentum_pack

/// Doubles per record: 16, 24 with hourglass control.
std::size_t momentum_pack_stride(bool hourglass);

/// Whether momentum takes a SIMD path on the run-time path (any but scalar).
bool momentum_has_simd_path();

/// The records of particles [begin, end) into packed (momentum_pack_stride(hourglass) doubles
/// each, particle i at i * stride): area, Q = P B, current position x = X + u, velocity,
/// density, B, the material's P-wave speed and Young's modulus; with hourglass control also
/// X and F. Run after correct_piola / surface_piola, before momentum, at every force
/// evaluation (the values change every step).
void pack_momentum(const MomentumInput& in, bool hourglass, std::span<double> packed,
                   std::size_t begin, std::size_t end);

/// Q = P B over [begin, end), for the momentum kernel.
void correct_piola(std::span<const double> Pxx, std::span<const double> Pxy,
                   std::span<const double> Pyx, std::span<const double> Pyy,
                   std::span<const double> Bxx, std::span<const double> Bxy,
                   std::span<const double> Byx, std::span<const double> Byy,
                   std::span<double> Qxx, std::span<double> Qxy, std::span<double> Qyx,
                   std::span<double> Qyy, std::size_t begin, std::size_t end);

/// Where surface_piola writes: Q = P A and R = P C of the rows with the quadratic correction.
struct SurfacePiola {
  std::span<double> Qxx, Qxy, Qyx, Qyy;
  std::span<double> Rx0, Rx1, Rx2, Ry0, Ry1, Ry2;
};

/// Over the rows of [begin, end) that have the quadratic correction (q.on): Q = P A (over
/// the P B of correct_piola) and R = P C. Other rows are left as they are (R stays 0).
void surface_piola(std::span<const double> Pxx, std::span<const double> Pxy,
                   std::span<const double> Pyx, std::span<const double> Pyy,
                   const QuadraticView& q, const SurfacePiola& out, std::size_t begin,
                   std::size_t end);

/// The surface-consistency force ([mechanics] surface = "consistent"): with
///   e_i = V_i sum_k f_k A_j (g_ij - g_ji)
/// a uniform P gives f_i = P e_i, which the tractions balance only in sum over the
/// boundary rows (the discrete divergence theorem fails there). With c_i = e_i + n_i l_i t
/// (n_i l_i t: the outward normal times the tributary area of a surface particle, 0 for the
/// rows beneath) the force
///   f_i -= Pbar_i c_i,   Pbar_i = (V_i P_i + sum_k f_k V_j P_j) / (V_i + sum_k f_k V_j)
/// makes every uniform stress an exact equilibrium of its tractions, row by row
/// (variationally consistent integration: Chen, Hillman and Rueter 2013, Int. J. Numer.
/// Meth. Eng. 95, 387-418, with the constant test-gradient correction). Zero wherever
/// c_i = 0: in the interior e_i = 0 and the row is not listed.
struct ConsistencyInput {
  LinkView links;
  std::span<const double> volume;              // V (m^3)
  std::span<const double> Pxx, Pxy, Pyx, Pyy;  // Pa
  std::span<const std::uint32_t> rows;         // the rows with c_i != 0
  std::span<const double> cx, cy;              // c_i per listed row (m^2), same order
};

/// Adds -Pbar_i c_i to (fx, fy) for rows[begin, end) of the list.
void consistency_force(const ConsistencyInput& in, std::span<double> fx, std::span<double> fy,
                       std::size_t begin, std::size_t end);

struct MomentumOptions {
  double viscosity_alpha = 0;  // Eq. 27 linear coefficient
  double viscosity_beta = 0;   // quadratic coefficient
  double h = 0;                // smoothing length (m), support radius / 2
  double hourglass = 0;        // gamma; 0: off
};

/// Writes fx, fy (N) of rows [begin, end): the internal force, without external loads.
/// With in.packed (pack_momentum, the stride of options.hourglass) the rows without the
/// surface correction run on the run-time SIMD path (kernels/simd.hpp,
/// kernels/simd/momentum_rows.hpp); every path gives momentum_reference's bits
/// (tests/test_mechanics_kernels), for any split of the rows. Without records: the
/// reference. With the links' float copies (LinkView::dWxf) those rows read the gradients and
/// W in float, widened to double (the arithmetic stays double); the surface rows read the
/// doubles.
void momentum(const MomentumInput& in, const MomentumOptions& options, std::span<double> fx,
              std::span<double> fy, std::size_t begin, std::size_t end);

/// The same forces, one link at a time: the scalar reference of momentum (the rows without
/// the surface correction in the SIMD paths' order and arithmetic: links in quads, each
/// link's force complete, the viscous term from one division).
void momentum_reference(const MomentumInput& in, const MomentumOptions& options,
                        std::span<double> fx, std::span<double> fy, std::size_t begin,
                        std::size_t end);

}  // namespace htmsph
