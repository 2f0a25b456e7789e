#pragma once
// Heat advection by the pore water (the paper's Eq. 16, second line: -rho_w c_w v_w . grad T),
//   R_i = -rho_w c_w V_i sum_up b_ij (T_i - T_j)                                         (W)
// as an upwind operator on the links, built once per heat update and applied in explicit
// substeps by the heat model (engine/sim/thermal.cpp).
//
// Upwind along the links: for particle i with Darcy velocity v (|v| > 0,
// e = v / |v|), the upstream links are those with -e . d_ij > 0.2 |d_ij| (d_ij = X_j - X_i,
// reference configuration: within 78 deg of straight upstream; a link nearly across the
// flow would make b_ij ~ 1 / (-e . d_ij) unbounded), and
//   b_ij = |v| w_ij / sum_up w_ij (-e . d_ij),   w_ij = A_j c_k (-e . d_ij) >= 0,
// c_k = 2 (-W'(r)) / r the radial link factor of kernels/diffusion.hpp. Every b_ij >= 0, so
// an explicit step within dt sum_up b_ij rho_w c_w V_i / (rho c V_i) <= 1 is a convex
// combination of upstream values (a maximum principle); the normalisation makes it exact for
// a temperature linear along the flow at every particle with an upstream link, boundaries
// included (a row with none, an inflow boundary or a flaw's downstream face, gets 0), and
// sum_up b_ij <= |v| / (0.2 r_min). First order
// (numerical diffusion about |v| times a fraction of the support radius).
// Pure functions over index ranges [begin, end); no engine header, no threads.
#include <cstddef>
#include <cstdint>
#include <span>

namespace htmsph {

/// The least cosine between a link and the upstream direction for the link to count as
/// upstream (advection_entries).
inline constexpr double kUpwindCosine = 0.2;

/// The links and data of the upwind advection.
struct AdvectionOperator {
  std::span<const std::uint32_t> offsets;    // n + 1
  std::span<const std::uint32_t> neighbour;  // per link
  std::span<const std::uint8_t> intact;      // f_k: broken links carry nothing
  std::span<const double> radial;            // c_k (1/m^4), from radial_factors
  std::span<const double> area;              // A_j (m^2)
  std::span<const double> X, Y;              // reference positions (m)
  std::span<const double> vx, vy;            // Darcy velocity (m/s)
  std::span<const double> heat_capacity_w;   // rho_w c_w V_i (J/K); b_ij is in 1/s
  std::span<const std::uint8_t> active;      // empty: all
  // the SIMD path's records (pack_advection: X, Y, A or 0 when inactive, 0 per particle,
  // 32-byte aligned); empty: advection_entries is the reference
  std::span<const double> packed = {};
};

/// The records of particles [begin, end) for advection_entries' SIMD path (4 doubles a
/// particle, particle i at 4 i).
void pack_advection(const AdvectionOperator& op, std::span<double> packed, std::size_t begin,
                    std::size_t end);

/// The upwind advection as a matrix for rows [begin, end): the rate
///   rate_i = -rho_w c_w V_i sum_up b_ij (T_i - T_j) (W) = csr_apply(diag, offdiag, T)
/// (kernels/diffusion.hpp) with diag_i = -rho_w c_w V_i sum_up b_ij (W/K; 0 for inactive
/// rows and rows at rest) and, per link k of row i, offdiag_k = rho_w c_w V_i b_ij for an
/// upwind neighbour j, 0 otherwise. Built once per heat update (the velocity is held over
/// it), it makes each explicit substep one streamed value and one gather per link.
/// With op.packed and AVX2 the rows run four links at a time (advection.cpp); they agree
/// with advection_entries_reference to round-off (tests/test_coupling.cpp) and for any split
/// of the rows.
void advection_entries(const AdvectionOperator& op, std::span<double> diag,
                       std::span<double> offdiag, std::size_t begin, std::size_t end);

/// The same entries, one link at a time: the scalar reference.
void advection_entries_reference(const AdvectionOperator& op, std::span<double> diag,
                                 std::span<double> offdiag, std::size_t begin,
                                 std::size_t end);

}  // namespace htmsph
