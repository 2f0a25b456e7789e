#pragma once
// Material gradient of a 2-vector field over the reference links (Eqs. 14-15, 25):
//   G_i = sum_k f_k A_j (a_j - a_i) (x) gradtilde_i W_ij,    G_ab = d a_a / d X_b
// With a = u this is the displacement gradient L (Eq. 25) and F = I + L (Eq. 14); with
// a = v it is the rate dF/dt (Eq. 15). Broken links (f_k = 0) carry nothing (Eq. 32).
// With corrected gradients an affine field gives its gradient exactly (the patch test).
// Rows with the quadratic surface correction (`quad`, kernels/gradient_correction.hpp) use
// gradtilde_i W_ij = A_i r_ij + w_ij C_i q_ij instead of the stored first-order gradient, and
// give the gradient of every quadratic field exactly.
// With the links' float copies (LinkView::dWxf, dWyf) the first-order rows read those; the
// sums run in double either way. Quadratic rows read the double masters.
// Pure function over spans and a particle range [begin, end); writes rows of that range only.
#include <cstddef>
#include <span>

#include "kernels/gradient_correction.hpp"
#include "kernels/link_view.hpp"

namespace htmsph {

struct VectorGradientInput {
  LinkView links;
  std::span<const double> area;    // A_j = V_j / thickness (m^2)
  std::span<const double> ax, ay;  // the field, per particle
  QuadraticView quad{};            // empty `on`: first-order everywhere
  std::span<const double> Bxx{}, Bxy{}, Byx{}, Byy{};  // B_i, with `quad` only
  // the SIMD paths' records (pack_vector_gradient: area, a_x, a_y, 0 per particle); empty:
  // vector_gradient is the reference
  std::span<const double> packed{};
};

struct TensorOutput {
  std::span<double> xx, xy, yx, yy;
};

/// Particles [begin, end)'s records for the SIMD path into packed (4 doubles a particle,
/// particle i at 4 i): A_i, a_x, a_y, 0. Run before vector_gradient, whenever a changes.
void pack_vector_gradient(const VectorGradientInput& in, std::span<double> packed,
                          std::size_t begin, std::size_t end);

/// Writes G_i (plus the identity when `add_identity`, giving F from u) for rows [begin, end).
/// With in.packed the first-order rows run on the run-time SIMD path (kernels/simd.hpp,
/// kernels/simd/vector_gradient_rows.hpp: one record of the neighbour a lane; gathers of the
/// three values were slower than the scalar loop); every path gives
/// vector_gradient_reference's bits (tests/test_mechanics_kernels), for any split of rows.
void vector_gradient(const VectorGradientInput& in, const TensorOutput& out, bool add_identity,
                     std::size_t begin, std::size_t end);

/// The same, one link at a time in the paths' order (quads): the scalar reference.
void vector_gradient_reference(const VectorGradientInput& in, const TensorOutput& out,
                               bool add_identity, std::size_t begin, std::size_t end);

/// Whether vector_gradient takes a SIMD path on the run-time path (any but scalar).
bool vector_gradient_has_simd_path();

// ---------------------------------------------------------------- scalar gradients
// The gradient of a scalar field over the intact links to neighbours in the rock:
//   grad a_i = sum_k f_k [j active] A_j (a_j - a_i) gradtilde_i W_ij
// (the Darcy velocity's grad H, and grad T for the thermal-osmosis term). With `b` the same
// sums of a second field in the same pass. An inactive row gets 0. The double gradients of
// the links are read.
struct ScalarGradientInput {
  LinkView links;
  std::span<const double> area;              // A_j (m^2)
  std::span<const double> a;                 // the field
  std::span<const double> b = {};            // a second field (empty: none)
  std::span<const std::uint8_t> active = {};  // empty: all in the rock
  // the SIMD path's records (pack_scalar_gradient: a, A or 0 when inactive, b or 0, 0 per
  // particle, 32-byte aligned); empty: scalar_gradient is the reference
  std::span<const double> packed = {};
};

struct ScalarGradientOutput {
  std::span<double> ax, ay;        // grad a
  std::span<double> bx = {}, by = {};  // grad b (with in.b)
};

/// The records of particles [begin, end) for scalar_gradient's SIMD path (4 doubles a
/// particle, particle i at 4 i). Run before scalar_gradient, whenever a or b changes.
void pack_scalar_gradient(const ScalarGradientInput& in, std::span<double> packed,
                          std::size_t begin, std::size_t end);

/// The gradients of rows [begin, end). With in.packed on the run-time SIMD path
/// (kernels/simd.hpp, kernels/simd/gradient_rows.hpp); every path gives
/// scalar_gradient_reference's bits (tests/test_mechanics_kernels), for any split of rows.
void scalar_gradient(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                     std::size_t begin, std::size_t end);

/// The same, one link at a time in the paths' order (quads): the scalar reference.
void scalar_gradient_reference(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                               std::size_t begin, std::size_t end);

}  // namespace htmsph
