// The upwind advection operator (see advection.hpp for the equations).
#include "kernels/advection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "kernels/diffusion.hpp"  // takes_part
#include "kernels/simd.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph {

void advection_entries_reference(const AdvectionOperator& op, std::span<double> diag,
                                 std::span<double> offdiag, std::size_t begin,
                                 std::size_t end) {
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
    // Pass 1: w_k and the normalisation sum_up w_ij (-e . d_ij), in quads as the SIMD paths
    // (kernels/simd/lanes.hpp); pass 2: the scale.
    double norm4[4] = {0, 0, 0, 0}, sum4[4] = {0, 0, 0, 0};
    for (std::uint32_t k = k0; k < k1; ++k) {
      const std::uint32_t j = nb[k];
      const double dx = X[j] - Xi, dy = Y[j] - Yi;
      const double up = 0.0 - (ex * dx + ey * dy);
      // Upstream within the cone: a link nearly across the flow (up -> 0, a rounding sign
      // of a velocity along a lattice line) would divide the row's rate by ~up.
      // (up > kUpwindCosine |d|, squared: no hypot per link.) A select, not a branch: half
      // the links are upstream, a branch on it is mispredicted every other link; the links
      // left out add 0.
      const bool live = intact[k] != 0;  // an inactive j: A_j 0, as in its record
      const bool keep = live & (up > 0) & (up * up > cone2 * (dx * dx + dy * dy));
      const double Aj = all_active || op.active[j] != 0 ? area[j] : 0.0;
      const double w = keep ? (Aj * radial[k]) * up : 0.0;
      norm4[(k - k0) % 4] += w * up;
      sum4[(k - k0) % 4] += w;
      off[k] = w;
    }
    for (std::uint32_t l = (k1 - k0) % 4; l != 0 && l < 4; ++l) {
      norm4[l] += 0.0;
      sum4[l] += 0.0;
    }
    const double norm = ((norm4[0] + norm4[1]) + norm4[2]) + norm4[3];
    const double sum_w = ((sum4[0] + sum4[1]) + sum4[2]) + sum4[3];
    if (!(norm > 0)) {
      for (std::uint32_t k = k0; k < k1; ++k) off[k] = 0;
      continue;
    }
    const double scale = op.heat_capacity_w[i] * speed / norm;  // W/K per unit w
    for (std::uint32_t k = k0; k < k1; ++k) off[k] *= scale;
    diag[i] = -scale * sum_w;
  }
}

void pack_advection(const AdvectionOperator& op, std::span<double> packed, std::size_t begin,
                    std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    double* r = packed.data() + 4 * i;
    r[0] = op.X[i];
    r[1] = op.Y[i];
    r[2] = takes_part(op.active, i) ? op.area[i] : 0.0;
    r[3] = 0.0;
  }
}

void advection_entries(const AdvectionOperator& op, std::span<double> diag,
                       std::span<double> offdiag, std::size_t begin, std::size_t end) {
  const std::size_t n = op.offsets.size() - 1;
  if (op.packed.size() >= 4 * n) {
    if (const simd::Kernels* k = simd::kernels())
      return k->advection_entries(op, diag, offdiag, begin, end);
  }
  advection_entries_reference(op, diag, offdiag, begin, end);
}

}  // namespace htmsph
