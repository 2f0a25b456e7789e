#pragma once
// Link-based diffusion (heat conduction and seepage) on the CSR links: the SPH
// Laplacian of the paper's Eq. 18 (PAPER-NOTES: "x" there is a dot product, the link
// conductivity inside the sum):
//   (L phi)_i = sum_k f_k A_j 2 lambda_ij (phi_j - phi_i) (X_j - X_i) . g_ij / |X_j - X_i|^2
//             = sum_k f_k A_j lambda_ij c_k (phi_j - phi_i),      c_k = 2 (-W'(r)) / r > 0
// with g_ij = grad_i W_ij = W'(r) (X_i - X_j) / r the RAW (uncorrected) kernel gradient:
// (X_j - X_i) . g_ij = -r W'(r) > 0 (W' <= 0), so heat flows from hot to cold and every
// coefficient is positive (a maximum principle; an M-matrix for the implicit system).
// c_k is computed once per link from the kernel (radial_factors). f_k = 0 (a broken link,
// or a link of an excavated particle) conducts nothing. Since c_k, f_k and lambda_ij are
// symmetric in i and j, V_i (L phi)_i sums to zero over the particles: heat is conserved
// to round-off, and the system matrix below is symmetric.
//   Units: A_j = V_j / thickness (m^2), c_k (1/m^4), lambda (W/(m K)) -> L T in W/m^3.
// Pure functions over index ranges [begin, end); no engine header, no threads.
#include <cstddef>
#include <cstdint>
#include <span>

#include "kernels/link_mean.hpp"
#include "kernels/sph_kernel.hpp"

namespace htmsph {

/// The gradient-correction matrices B_i (Links::Bxx...), for the corrected variant of the
/// radial factor; empty spans: the raw factor.
struct CorrectionView {
  std::span<const double> xx, xy, yx, yy;
};

/// c_k = 2 (-W'(r)) / r for the links of rows [begin, end), r = |X_j - X_i| (reference).
/// With `B` given (the option [heat] correction = true), c_k is scaled by
/// (e.B_i.e + e.B_j.e) / 2, e = (X_j - X_i) / r: the Brookshaw form with the corrected
/// gradient B_i g_ij, symmetrised so that conservation holds; B_i = M_i^-1 with M_i =
/// sum_j A_j (-W'/r) X_ji (x) X_ji symmetric positive definite, so c_k stays > 0. It
/// restores the second moment where the support is truncated (insulated sides, next to a
/// fixed-temperature row): a particle with half its neighbours missing conducts as a full
/// one along the boundary.
void radial_factors(std::span<const std::uint32_t> offsets,
                    std::span<const std::uint32_t> neighbour, std::span<const double> X,
                    std::span<const double> Y, const SphKernel& kernel, std::span<double> c,
                    std::size_t begin, std::size_t end, const CorrectionView& B = {});

/// The operator's data. `active` may be empty (every particle takes part); a link with an
/// inactive end conducts nothing, and an inactive row is 0.
struct DiffusionOperator {
  std::span<const std::uint32_t> offsets;    // n + 1
  std::span<const std::uint32_t> neighbour;  // per link
  std::span<const std::uint8_t> intact;      // f_k
  std::span<const double> radial;            // c_k (1/m^4), from radial_factors
  std::span<const double> area;              // A_j (m^2)
  std::span<const double> conductivity;      // lambda_i (W/(m K)), per particle
  std::span<const std::uint8_t> active;      // 1: takes part; empty: all
  LinkMean mean = LinkMean::arithmetic;
  /// Per particle: the conductivity a BROKEN link (f_k = 0: tension, shear, a flaw) carries,
  /// as the link mean of the two ends' values (seepage: the damage-domain kappa_d, flow
  /// through cracks). Empty: broken links conduct nothing (heat).
  std::span<const double> broken_conductivity = {};
};

/// Whether particle i takes part (`active` empty: every particle).
[[nodiscard]] inline bool takes_part(std::span<const std::uint8_t> active, std::size_t i) {
  return active.empty() || active[i] != 0;
}

/// lambda_ij of link k (i -> j): the link mean of the ends' conductivities; for a broken
/// link that of the broken-link conductivity, 0 where broken links carry nothing.
[[nodiscard]] inline double link_lambda(const DiffusionOperator& op, std::size_t i,
                                        std::uint32_t k) {
  const std::uint32_t j = op.neighbour[k];
  if (op.intact[k] == 0) {
    if (op.broken_conductivity.empty()) return 0.0;
    return link_conductivity(op.mean, op.broken_conductivity[i], op.broken_conductivity[j]);
  }
  return link_conductivity(op.mean, op.conductivity[i], op.conductivity[j]);
}

/// out_i = (L phi)_i for rows [begin, end).
void diffusion_apply(const DiffusionOperator& op, std::span<const double> phi,
                     std::span<double> out, std::size_t begin, std::size_t end);

/// The records of particles [begin, end) for diffusion_explicit's SIMD path, 4 doubles a
/// particle (particle i at 4 i; `packed` 32-byte aligned): phi_i, A_i (0 for an inactive
/// particle: its links conduct nothing), lambda_i and the broken-link conductivity (0
/// without one). Written before each explicit step (phi changes).
void pack_diffusion(const DiffusionOperator& op, std::span<const double> phi,
                    std::span<double> packed, std::size_t begin, std::size_t end);

/// One forward-Euler step: out_i = phi_i + dt (V_i (L phi)_i + source_i) / capacity_i for
/// free rows; out_i = phi_i for fixed (Dirichlet) and inactive rows. capacity_i = rho c V
/// (J/K), volume V_i (m^3), source_i (W, heat into the particle). `out` must not alias phi.
/// With `packed` (pack_diffusion of the same op and phi) the rows run on the run-time SIMD
/// path (kernels/simd.hpp, kernels/simd/diffusion_rows.hpp); every path gives
/// diffusion_explicit_reference's bits (tests/test_heat.cpp), for any split of the rows.
void diffusion_explicit(const DiffusionOperator& op, std::span<const double> phi,
                        std::span<const double> volume, std::span<const double> capacity,
                        std::span<const double> source, std::span<const std::uint8_t> fixed,
                        double dt, std::span<double> out, std::size_t begin, std::size_t end,
                        std::span<const double> packed = {});

/// The same step, one link at a time in the paths' order (quads): the scalar reference.
void diffusion_explicit_reference(const DiffusionOperator& op, std::span<const double> phi,
                                  std::span<const double> volume,
                                  std::span<const double> capacity,
                                  std::span<const double> source,
                                  std::span<const std::uint8_t> fixed, double dt,
                                  std::span<double> out, std::size_t begin, std::size_t end);

/// The symmetric positive (semi-)definite system of backward Euler and of the steady state,
///   M x = b,   (M x)_i = d_i x_i + V_i sum_k f_k A_j lambda_ij c_k (x_i - [j free] x_j)
/// for free rows (d_i = capacity_i / dt, 0 for the steady state), (M x)_i = x_i for fixed
/// rows (Dirichlet; inactive rows count as fixed). Fixed neighbours' values go to b.
/// A wall held by mirror values (engine/sim/wall_mirror.hpp) adds, for a free row i,
/// wall_diag_i x_i + sum_k wall_off_k x_j over its free neighbours j to (M x)_i (both empty:
/// none); its values go to b through the source.
struct DiffusionSystem {
  DiffusionOperator op;
  std::span<const double> volume;       // V_i (m^3)
  std::span<const double> diagonal;     // d_i (W/K)
  std::span<const std::uint8_t> fixed;  // 1: Dirichlet row (value in x, b)
  std::span<const double> wall_diag{};  // W/K per row
  std::span<const double> wall_off{};   // W/K per link
};

/// y = M x over rows [begin, end).
void diffusion_system_apply(const DiffusionSystem& s, std::span<const double> x,
                            std::span<double> y, std::size_t begin, std::size_t end);

/// b_i = d_i phi_i + source_i + V_i sum_k [j fixed] f_k A_j lambda_ij c_k phi_j (free rows),
/// b_i = phi_i (fixed rows); phi holds the old values and the Dirichlet values.
void diffusion_system_rhs(const DiffusionSystem& s, std::span<const double> phi,
                          std::span<const double> source, std::span<double> b,
                          std::size_t begin, std::size_t end);

/// The entries of M for rows [begin, end), for a direct solver: diag_i = M_ii (1 for fixed
/// and inactive rows) and, per link k of row i, offdiag_k = M_ij = -V_i f_k A_j lambda_ij c_k
/// (+ wall_off_k) for a free row i and a free neighbour j, 0 otherwise (fixed neighbours go
/// to b); wall_diag_i joins a free row's diagonal. A free row with no diagonal (an isolated
/// particle of a steady solve) gets diag_i = 0.
void diffusion_system_entries(const DiffusionSystem& s, std::span<double> diag,
                              std::span<double> offdiag, std::size_t begin, std::size_t end);

/// y_i = diag_i x_i + sum_k offdiag_k x_j(k) over rows [begin, end), with the entries of
/// diffusion_system_entries: M x of the assembled matrix (one streamed value and one gathered
/// per link, where diffusion_system_apply recomputes each link's weight from five gathered
/// values and its mean). Returns sum_i x_i y_i over the rows, in row order.
double csr_apply(std::span<const std::uint32_t> offsets, std::span<const std::uint32_t> neighbour,
                 std::span<const double> diag, std::span<const double> offdiag,
                 std::span<const double> x, std::span<double> y, std::size_t begin,
                 std::size_t end);

/// The same with the off-diagonal entries stored in single precision (8 bytes streamed per
/// link instead of 12; the products and sums in double): `[discretisation] precision =
/// "float"` for the implicit solves' matrix (docs/HEAT.md, "Solvers").
double csr_apply(std::span<const std::uint32_t> offsets, std::span<const std::uint32_t> neighbour,
                 std::span<const double> diag, std::span<const float> offdiag,
                 std::span<const double> x, std::span<double> y, std::size_t begin,
                 std::size_t end);

}  // namespace htmsph
