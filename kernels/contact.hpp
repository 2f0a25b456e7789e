#pragma once
// Contact on closed cracks (docs/FRACTURE.md, "Contact on closed cracks"), an extension of
// the paper's Eq. 32: a link broken by tension, shear or release, or across a flaw, whose
// pair is closer than in the reference configuration (overlap = |X_ij| - |x_ij| > 0) is a
// closed contact:
//   normal:      f_n = k_n overlap pushes the pair apart, k_n = (16/3) E V_i A_j W_ij / |X_ij|^2
//                (so that a fully cracked, closed region under uniform compression is about
//                as stiff as the rock);
//   tangential:  Coulomb friction. With tangential springs (shear_stiffness = k_t / k_n > 0)
//                each closed link k keeps s_k, the tangential displacement of j relative to i
//                since the contact closed (Cundall and Strack 1979): every step it is turned
//                into the current tangent plane, grows by the step's tangential relative
//                displacement (v_j - v_i) dt, and is cut back to |k_t s_k| <= tan(phi) f_n
//                (sliding); the force on i is k_t s_k plus the dashpot 2 sqrt(k_t m_ij) v_t
//                (critical damping of the tangential spring), at most tan(phi) f_n in all.
//                So a closed crack holds a shear load below its friction at rest. Without
//                them (shear_stiffness = 0) the friction is a dashpot alone, 2 sqrt(k_n m_ij)
//                v_t capped at tan(phi) f_n: it resists sliding but holds no load at rest,
//                which then creeps at f_t / (2 sqrt(k_n m_ij)).
//   An open link (overlap <= 0) carries nothing and forgets its s_k.
// Both terms of a pair are equal and opposite (to round-off: each row evaluates its own link
// and its s_k, the twin's being its negative). Pure function over spans and a particle range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "kernels/link_view.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

/// The contact stiffness factor (see above).
inline constexpr double kContactStiffness = 16.0 / 3.0;

struct ContactInput {
  LinkView links;
  std::span<const double> X, Y;      // reference positions (m)
  std::span<const double> ux, uy;    // displacement (m)
  std::span<const double> vx, vy;    // velocity (m/s)
  std::span<const double> volume;    // V_i (m^3)
  std::span<const double> area;      // A_j = V_j / thickness (m^2)
  std::span<const double> mass;      // m_i (kg)
  std::span<const std::uint16_t> material;
  std::span<const ElasticConstants> constants;  // per material
  std::span<const std::uint8_t> mode;           // LinkFailureMode per link
  std::span<const double> tan_phi;              // per material
  std::span<const std::uint8_t> active;         // 0: the row is skipped (excavated)
};

struct ContactOptions {
  double shear_stiffness = 0;  // k_t / k_n of the tangential springs; 0: the dashpot alone
  double dt = 0;               // advance the springs by this step (s); 0: read them only
};

/// Link modes that can carry contact: broken by tension (1), shear (2), across a flaw (4),
/// released (5); not intact (0) or excavated (3).
inline bool contact_mode(std::uint8_t m) { return m == 1 || m == 2 || m == 4 || m == 5; }

/// A closed contact of link k (row i, neighbour j).
struct ClosedPair {
  std::uint32_t j = 0;
  double nx = 0, ny = 0;  // unit vector from i to j, current configuration
  double kn = 0;          // normal stiffness (N/m)
  double fn = 0;          // normal force (N), > 0
  double mu = 0;          // friction coefficient tan(phi), the pair's mean
};

/// Whether link k of row i is a closed contact; fills c when it is.
inline bool closed_pair(const ContactInput& in, std::size_t i, std::uint32_t k, ClosedPair& c) {
  if (!contact_mode(in.mode[k])) return false;
  const std::uint32_t j = in.links.neighbour[k];
  const double Xx = in.X[j] - in.X[i], Xy = in.Y[j] - in.Y[i];
  const double R = std::sqrt(Xx * Xx + Xy * Xy);
  double nx = Xx + in.ux[j] - in.ux[i], ny = Xy + in.uy[j] - in.uy[i];  // x_j - x_i
  const double r = std::sqrt(nx * nx + ny * ny);
  const double overlap = R - r;
  if (overlap <= 0) return false;  // open
  const std::uint16_t mi = in.material[i], mj = in.material[j];
  const double E = 0.5 * (in.constants[mi].youngs + in.constants[mj].youngs);
  c.j = j;
  c.nx = nx / r;
  c.ny = ny / r;
  c.kn = kContactStiffness * E * in.volume[i] * in.area[j] * in.links.W[k] / (R * R);
  c.fn = c.kn * overlap;
  c.mu = 0.5 * (in.tan_phi[mi] + in.tan_phi[mj]);
  return true;
}

/// Adds the contact forces (N) of rows [begin, end) to fx, fy. With shear_stiffness > 0,
/// slip holds (s_x, s_y) of every link (2 per link, m; 0 for links that are not closed
/// contacts): options.dt > 0 advances them by the step first (once per step: after the link
/// failure, in.ux, uy at the step's end, in.vx, vy the drift's velocities), 0 reads them.
/// Each row writes only its own links and forces, so any split of the rows gives the same
/// values. Skips the links of a row eight at a time where none is broken. On the run-time
/// SIMD path (kernels/simd.hpp), bitwise equal to contact_forces_reference.
void contact_forces(const ContactInput& in, const ContactOptions& options, std::span<double> slip,
                    std::span<double> fx, std::span<double> fy, std::size_t begin, std::size_t end);

/// The scalar reference of contact_forces.
void contact_forces_reference(const ContactInput& in, const ContactOptions& options,
                              std::span<double> slip, std::span<double> fx, std::span<double> fy,
                              std::size_t begin, std::size_t end);

}  // namespace htmsph
