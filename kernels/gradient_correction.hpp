#pragma once
// Kernel-gradient correction in the reference configuration (first-order consistency):
//   M_i = sum_j V_j grad_i W_ij (x) (X_j - X_i)          (2x2, dimensionless)
//   B_i = M_i^-1,   gradtilde_i W_ij = B_i grad_i W_ij    (1/m^3)
// so that sum_j V_j (phi_j - phi_i) gradtilde_i W_ij = grad phi exactly for a linear phi,
// and F_i of Eq. 14 is exactly I for x = X. For a radial raw gradient, grad_i W_ij is
// parallel to X_j - X_i, so M_i is symmetric and the order of the outer product is moot.
// Pure function over spans and a particle range; no engine header, no threads.
#include <cstddef>
#include <cstdint>
#include <span>

namespace htmsph {

struct GradientCorrectionInput {
  std::span<const std::uint32_t> offsets;    // n + 1, CSR rows
  std::span<const std::uint32_t> neighbour;  // per link k of row i: j
  std::span<const double> X, Y;              // reference positions, per particle (m)
  std::span<const double> area;              // V_j, per particle, per unit thickness (m^2)
  std::span<const double> dWx, dWy;          // raw grad_i W_ij, per link (1/m^3)
  std::span<const std::uint8_t> intact;      // per link f_k; empty: every link counts
  double singular_rel_det;                   // kSingularRelDet, or stricter (kDamagedRelDet)
};

struct GradientCorrectionOutput {
  std::span<double> dWx, dWy;            // corrected, per link; may alias the input's
  std::span<double> Bxx, Bxy, Byx, Byy;  // B_i, per particle
};

/// Relative singularity threshold: M_i counts as singular when
/// |det M_i| <= singular_rel_det * |M_i|_F^2 (kSingularRelDet: a condition number beyond about 1e9), or
/// when it is not finite. Such a particle (isolated, or with collinear neighbours) gets
/// B_i = I and keeps its raw gradients.
inline constexpr double kSingularRelDet = 1e-9;
/// The threshold for a particle that has lost links (recorrection): a condition number
/// beyond about 100 means its remaining links no longer span the plane well, and an
/// inverse of that M would amplify every error along the weak direction; such a particle
/// keeps its raw gradients instead (docs/FRACTURE.md).
inline constexpr double kDamagedRelDet = 1e-2;

/// Writes B_i and the corrected gradients of rows [begin, end). Only links with
/// f_k = 1 enter M_i; every link of the row is written (broken ones are masked by f_k
/// downstream). Each row is read fully before it is written, so in-place use is safe.
/// Returns the number of particles in [begin, end) whose M_i was singular.
std::size_t correct_gradients(const GradientCorrectionInput& in,
                              const GradientCorrectionOutput& out, std::size_t begin,
                              std::size_t end);

}  // namespace htmsph
