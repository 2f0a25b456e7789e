// The coupling sources of the staggered scheme (see coupling.hpp for the equations).
#include "kernels/coupling.hpp"

#include <cmath>

namespace htmsph {

namespace {

inline bool takes_part(std::span<const std::uint8_t> active, std::size_t i) {
  return active.empty() || active[i] != 0;
}

}  // namespace

void volumetric_strain(std::span<const double> Fxx, std::span<const double> Fxy,
                       std::span<const double> Fyx, std::span<const double> Fyy,
                       std::span<double> e, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    e[i] = Fxx[i] * Fyy[i] - Fxy[i] * Fyx[i] - 1.0;
  }
}

void increment_source(const IncrementSource& in, double dt, std::span<double> out,
                      std::size_t begin, std::size_t end) {
  const bool with_x = !in.a.empty() && !in.x.empty() && !in.x_previous.empty();
  const bool with_y = !in.b.empty() && !in.y.empty() && !in.y_previous.empty();
  for (std::size_t i = begin; i < end; ++i) {
    double s = 0;
    if (with_x) s += in.a[i] * (in.x[i] - in.x_previous[i]);
    if (with_y) s += in.b[i] * (in.y[i] - in.y_previous[i]);
    out[i] = s / dt;
  }
}

void advection_entries(const AdvectionOperator& op, std::span<double> diag,
                       std::span<double> offdiag, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint32_t k0 = op.offsets[i], k1 = op.offsets[i + 1];
    for (std::uint32_t k = k0; k < k1; ++k) offdiag[k] = 0;
    diag[i] = 0;
    const double speed = std::hypot(op.vx[i], op.vy[i]);
    if (!takes_part(op.active, i) || !(speed > 0)) continue;
    const double ex = op.vx[i] / speed, ey = op.vy[i] / speed;
    // Pass 1: w_k and the normalisation sum_up w_ij (-e . d_ij); pass 2: the scale.
    double norm = 0, sum_w = 0;
    for (std::uint32_t k = k0; k < k1; ++k) {
      const std::uint32_t j = op.neighbour[k];
      if (op.intact[k] == 0 || !takes_part(op.active, j)) continue;
      const double dx = op.X[j] - op.X[i], dy = op.Y[j] - op.Y[i];
      const double up = -(ex * dx + ey * dy);
      // Upstream within the cone: a link nearly across the flow (up -> 0, a rounding sign
      // of a velocity along a lattice line) would divide the row's rate by ~up.
      // (up > kUpwindCosine |d|, squared: no hypot per link)
      if (!(up > 0) || !(up * up > kUpwindCosine * kUpwindCosine * (dx * dx + dy * dy))) continue;
      const double w = op.area[j] * op.radial[k] * up;
      norm += w * up;
      sum_w += w;
      offdiag[k] = w;
    }
    if (!(norm > 0)) continue;
    const double scale = op.heat_capacity_w[i] * speed / norm;  // W/K per unit w
    for (std::uint32_t k = k0; k < k1; ++k) offdiag[k] *= scale;
    diag[i] = -scale * sum_w;
  }
}

}  // namespace htmsph
