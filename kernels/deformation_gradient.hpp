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
};

struct TensorOutput {
  std::span<double> xx, xy, yx, yy;
};

/// Writes G_i (plus the identity when `add_identity`, giving F from u) for rows [begin, end).
void vector_gradient(const VectorGradientInput& in, const TensorOutput& out, bool add_identity,
                     std::size_t begin, std::size_t end);

}  // namespace htmsph
