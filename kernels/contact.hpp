#pragma once
// Contact on closed cracks (docs/FRACTURE.md, "Contact on closed cracks"): the pair geometry
// the momentum kernel's contact force and the tangential springs' update share, and that
// update.
//
// A link broken by tension, shear or release, or across a flaw, whose pair is closer than in
// the reference configuration (overlap = |X_ij| - |x_ij| > 0) is a closed contact:
//   normal:      f_n = k_n overlap pushes the pair apart, k_n = (16/3) E V_i A_j W_ij / |X_ij|^2;
//   tangential:  Coulomb friction. With tangential springs (shear_stiffness = k_t / k_n > 0)
//                each closed link k keeps s_k, the tangential displacement of j relative to i
//                since the contact closed (Cundall and Strack 1979): every step it is turned
//                into the current tangent plane, grows by the step's tangential relative
//                displacement (v_j - v_i) dt, and is cut back to |k_t s_k| <= tan(phi) f_n
//                (sliding); the force on i is k_t s_k plus the dashpot 2 sqrt(k_n m_ij) v_t
//                (critical damping of the normal spring), at most tan(phi) f_n in all. So a
//                closed crack holds a shear load below its friction at rest. Without them
//                (shear_stiffness = 0) the friction is the dashpot alone, capped at tan(phi)
//                f_n: it resists sliding but cannot hold a load, which then creeps at
//                f_t / (2 sqrt(k_n m_ij)).
//   An open link (overlap <= 0) carries nothing and forgets its s_k.
// Pure functions over spans and a particle range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "kernels/momentum.hpp"

namespace htmsph {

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
inline bool closed_pair(const MomentumInput& in, std::size_t i, std::uint32_t k, ClosedPair& c) {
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

/// Advances the tangential springs of rows [begin, end) by one step of dt (s): slip holds
/// (s_x, s_y) of every link (2 per link, m), 0 for links that are not closed contacts; each
/// row writes only its own links, so any split of the rows gives the same values.
/// shear_stiffness = k_t / k_n (> 0). Run once per step, after the link failure and before
/// the forces (in.ux, uy at the step's end, in.vx, vy the drift's velocities).
void advance_contact_slip(const MomentumInput& in, double shear_stiffness, double dt,
                          std::span<double> slip, std::size_t begin, std::size_t end);

}  // namespace htmsph
