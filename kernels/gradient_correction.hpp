#pragma once
// Kernel-gradient correction in the reference configuration (first-order consistency):
//   M_i = sum_j V_j grad_i W_ij (x) (X_j - X_i)          (2x2, dimensionless)
//   B_i = M_i^-1,   gradtilde_i W_ij = B_i grad_i W_ij    (1/m^3)
// so that sum_j V_j (phi_j - phi_i) gradtilde_i W_ij = grad phi exactly for a linear phi,
// and F_i of Eq. 14 is exactly I for x = X. For a radial raw gradient, grad_i W_ij is
// parallel to X_j - X_i, so M_i is symmetric and the order of the outer product is moot.
// Pure function over spans and a particle range; no engine header, no threads.
#include <cmath>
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

/// The moment of a row's links in their weakest direction: the smallest eigenvalue of M_i
/// (symmetric), from B_i = M_i^-1 as 1 / its largest eigenvalue. About 1 for a full
/// interior row of a normalised kernel, 1/2 at a straight free surface.
inline double weakest_moment(double bxx, double bxy, double byx, double byy) {
  const double h = 0.5 * (bxx + byy), d = 0.5 * (bxx - byy), o = 0.5 * (bxy + byx);
  return 1.0 / (h + std::sqrt(d * d + o * o));
}

/// A particle that has lost links is released (docs/FRACTURE.md, "Release") when the
/// weakest direction of its remaining links holds less than this moment. On a square
/// lattice with the support at 3.015 dx, one link holds along its weak direction 0.13
/// (dx), 0.078 (dx, dx), 0.09 (2 dx), 0.012 (2 dx, dx), 2e-3 (2 dx, 2 dx) and 2e-5 (3 dx):
/// below the threshold a row has only the support's outer ring along some direction, and
/// its F would read far neighbours through an inverse amplified by 1 / weakest.
inline constexpr double kReleaseMoment = 0.01;

/// Writes B_i and the corrected gradients of rows [begin, end). Only links with
/// f_k = 1 enter M_i; every link of the row is written (broken ones are masked by f_k
/// downstream). Each row is read fully before it is written, so in-place use is safe.
/// Returns the number of particles in [begin, end) whose M_i was singular.
std::size_t correct_gradients(const GradientCorrectionInput& in,
                              const GradientCorrectionOutput& out, std::size_t begin,
                              std::size_t end);

// ---------------------------------------------------------------------------------------
// Quadratic (second-order) correction at free surfaces ([mechanics] surface = "consistent").
// With the raw gradient r_ij = w_ij X_ij (w_ij = -W'(|X_ij|) / |X_ij| > 0, X_ij = X_j - X_i)
// and the monomials p_ij = (X_ij, q_ij), q_ij = (dX^2, dX dY, dY^2) / l:
//   M5_i = sum_j f_k V_j w_ij p_ij (x) p_ij                     (5x5, symmetric)
//   [A_i | C_i] = rows 0-1 of M5_i^-1                             (2x2 | 2x3)
//   gradtilde_i W_ij = A_i r_ij + w_ij C_i q_ij
// so that sum_j V_j (phi_j - phi_i) gradtilde_i W_ij = grad phi exactly for every quadratic
// phi: F of a bending field is exact at a one-sided (truncated) neighbourhood too. The
// upper-left block of M5 is M_i, so where the neighbourhood is point-symmetric (the odd
// moments sum_j V_j w X_ij (x) q_ij vanish: every interior lattice particle) C_i = 0 and
// A_i = B_i, and the gradient is the first-order one; only rows whose odd moments are not
// negligible (free surfaces, hole walls, corners) get A_i, C_i. Since q_ij = q_ji and
// r_ji = -r_ij, gradtilde_j W_ji = -A_j r_ij + w_ij C_j q_ij: a link's two gradients come
// from per-particle matrices and the row's own raw gradient, as the momentum kernel needs.

/// The odd-moment threshold: a row gets the quadratic correction when
/// |O_i|_F > kSurfaceOddMoment sqrt(|M11|_F |M22|_F), O the odd (2x3) block of M5.
inline constexpr double kSurfaceOddMoment = 1e-6;
/// The conditioning threshold: every pivot of the Cholesky factorisation of M5_i must keep
/// this fraction of its diagonal entry, else the row keeps its first-order gradients.
inline constexpr double kQuadraticRelPivot = 1e-4;

struct QuadraticCorrectionInput {
  std::span<const std::uint32_t> offsets;    // n + 1, CSR rows
  std::span<const std::uint32_t> neighbour;  // per link k of row i: j
  std::span<const double> X, Y;              // reference positions, per particle (m)
  std::span<const double> area;              // V_j, per particle, per unit thickness (m^2)
  std::span<const double> dWx, dWy;          // first-order corrected gradients, per link (1/m^3)
  std::span<const double> Bxx, Bxy, Byx, Byy;  // the B_i those gradients carry
  std::span<const std::uint8_t> intact;      // per link f_k; empty: every link counts
  double length;                             // l (m): the scale of q, e.g. the spacing
};

struct QuadraticCorrectionOutput {
  std::span<std::uint8_t> on;            // per particle: 1 where the row got A_i, C_i
  std::span<double> Axx, Axy, Ayx, Ayy;  // A_i (dimensionless); B_i where off
  std::span<double> Cx0, Cx1, Cx2, Cy0, Cy1, Cy2;  // C_i (dimensionless); 0 where off
};

/// Writes on, A_i and C_i of rows [begin, end) (links with f_k = 0 left out). Returns the
/// number of rows that got the quadratic correction.
std::size_t quadratic_correction(const QuadraticCorrectionInput& in,
                                 const QuadraticCorrectionOutput& out, std::size_t begin,
                                 std::size_t end);

/// The per-particle quadratic correction as the deformation-gradient and momentum kernels read it.
struct QuadraticView {
  std::span<const std::uint8_t> on;      // per particle; empty: no row has it
  std::span<const double> X, Y;          // reference positions (m)
  std::span<const double> Axx, Axy, Ayx, Ayy;
  std::span<const double> Cx0, Cx1, Cx2, Cy0, Cy1, Cy2;
  double inv_length = 0;                 // 1 / l (1/m)
};

/// The raw gradient r and weight w of link (i -> j) from its first-order corrected
/// gradient g = B_i r: r = B_i^-1 g, w = r . X_ij / |X_ij|^2.
struct RawLink {
  double rx, ry, w;
  double q0, q1, q2;  // q_ij (m)
};
inline RawLink raw_link(double mxx, double mxy, double myx, double myy, double gx, double gy,
                        double dX, double dY, double inv_length) {
  RawLink r{};
  r.rx = mxx * gx + mxy * gy;
  r.ry = myx * gx + myy * gy;
  r.w = (r.rx * dX + r.ry * dY) / (dX * dX + dY * dY);
  r.q0 = dX * dX * inv_length;
  r.q1 = dX * dY * inv_length;
  r.q2 = dY * dY * inv_length;
  return r;
}

}  // namespace htmsph
