// Kernel-gradient correction, B_i = [sum_j V_j grad_i W_ij (x) (X_j - X_i)]^-1
// (see gradient_correction.hpp).
#include "kernels/gradient_correction.hpp"

#include <cmath>

namespace htmsph {

std::size_t correct_gradients(const GradientCorrectionInput& in,
                              const GradientCorrectionOutput& out, std::size_t begin,
                              std::size_t end) {
  const bool masked = !in.intact.empty();
  std::size_t singular = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t k0 = in.offsets[i];
    const std::size_t k1 = in.offsets[i + 1];
    const double xi = in.X[i];
    const double yi = in.Y[i];
    // M_ab = sum_j V_j g_a dX_b
    double mxx = 0, mxy = 0, myx = 0, myy = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      if (masked && in.intact[k] == 0) continue;
      const std::uint32_t j = in.neighbour[k];
      const double dx = in.X[j] - xi;
      const double dy = in.Y[j] - yi;
      const double vgx = in.area[j] * in.dWx[k];
      const double vgy = in.area[j] * in.dWy[k];
      mxx += vgx * dx;
      mxy += vgx * dy;
      myx += vgy * dx;
      myy += vgy * dy;
    }
    const double det = mxx * myy - mxy * myx;
    const double norm2 = mxx * mxx + mxy * mxy + myx * myx + myy * myy;
    double bxx = 1, bxy = 0, byx = 0, byy = 1;
    // A non-finite M (bad input) counts as singular too.
    if (std::isfinite(det) && std::abs(det) > in.singular_rel_det * norm2) {
      const double inv = 1.0 / det;
      bxx = myy * inv;
      bxy = -mxy * inv;
      byx = -myx * inv;
      byy = mxx * inv;
    } else {
      ++singular;
    }
    out.Bxx[i] = bxx;
    out.Bxy[i] = bxy;
    out.Byx[i] = byx;
    out.Byy[i] = byy;
    for (std::size_t k = k0; k < k1; ++k) {
      const double gx = in.dWx[k];
      const double gy = in.dWy[k];
      out.dWx[k] = bxx * gx + bxy * gy;
      out.dWy[k] = byx * gx + byy * gy;
    }
  }
  return singular;
}

}  // namespace htmsph
