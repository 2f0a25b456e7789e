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
  // the arrays as local pointers: the stores to offdiag would otherwise make the compiler
  // reload every span of op at every link (they might alias)
  const std::uint32_t* nb = op.neighbour.data();
  const std::uint8_t* intact = op.intact.data();
  const double *X = op.X.data(), *Y = op.Y.data(), *area = op.area.data(),
               *radial = op.radial.data();
  double* off = offdiag.data();
  const bool all_active = op.active.empty();
  constexpr double cone2 = kUpwindCosine * kUpwindCosine;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint32_t k0 = op.offsets[i], k1 = op.offsets[i + 1];
    diag[i] = 0;
    const double speed = std::sqrt(op.vx[i] * op.vx[i] + op.vy[i] * op.vy[i]);
    if (!takes_part(op.active, i) || !(speed > 0)) {
      for (std::uint32_t k = k0; k < k1; ++k) off[k] = 0;
      continue;
    }
    const double ex = op.vx[i] / speed, ey = op.vy[i] / speed;
    const double Xi = X[i], Yi = Y[i];
    // Pass 1: w_k and the normalisation sum_up w_ij (-e . d_ij); pass 2: the scale.
    double norm = 0, sum_w = 0;
    for (std::uint32_t k = k0; k < k1; ++k) {
      const std::uint32_t j = nb[k];
      const double dx = X[j] - Xi, dy = Y[j] - Yi;
      const double up = -(ex * dx + ey * dy);
      // Upstream within the cone: a link nearly across the flow (up -> 0, a rounding sign
      // of a velocity along a lattice line) would divide the row's rate by ~up.
      // (up > kUpwindCosine |d|, squared: no hypot per link.) A select, not a branch: half
      // the links are upstream, a branch on it is mispredicted every other link; the links
      // left out add 0.
      const bool live = intact[k] != 0 && (all_active || op.active[j] != 0);
      const bool keep = live & (up > 0) & (up * up > cone2 * (dx * dx + dy * dy));
      const double w = keep ? area[j] * radial[k] * up : 0.0;
      norm += w * up;
      sum_w += w;
      off[k] = w;
    }
    if (!(norm > 0)) {
      for (std::uint32_t k = k0; k < k1; ++k) off[k] = 0;
      continue;
    }
    const double scale = op.heat_capacity_w[i] * speed / norm;  // W/K per unit w
    for (std::uint32_t k = k0; k < k1; ++k) off[k] *= scale;
    diag[i] = -scale * sum_w;
  }
}

}  // namespace htmsph
