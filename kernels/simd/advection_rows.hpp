#pragma once
// advection_entries' rows over the neighbours' records (pack_advection: X_j, Y_j, A_j or 0
// when inactive), one template for every register width (kernels/simd/lanes.hpp): per lane
// the reference's upstream weight (A_j c_k) up within the cone, the weights stored, the
// normalisation and the weight sum in quads. Included by kernels/simd/path_*.cpp only.
#include <algorithm>
#include <cmath>

#include "kernels/advection.hpp"
#include "kernels/simd/lanes.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph::simd {

template <class A>
inline void advection_row(const AdvectionOperator& op, std::span<double> diag,
                          std::span<double> offdiag, std::size_t i) {
  using L = Lanes<A>;
  using B = typename L::B;
  using M = typename L::M;
  constexpr std::uint32_t W = L::W;
  constexpr std::uint32_t N = 4 / W;
  const std::uint32_t k0 = op.offsets[i], k1 = op.offsets[i + 1];
  double* off = offdiag.data();
  diag[i] = 0;
  const double speed = std::sqrt(op.vx[i] * op.vx[i] + op.vy[i] * op.vy[i]);
  if ((!op.active.empty() && op.active[i] == 0) || !(speed > 0)) {
    for (std::uint32_t k = k0; k < k1; ++k) off[k] = 0;
    return;
  }
  const B ex(op.vx[i] / speed), ey(op.vy[i] / speed), Xi(op.X[i]), Yi(op.Y[i]), zero(0.0);
  const B cone2(kUpwindCosine * kUpwindCosine);
  const double* packed = op.packed.data();
  B norm[N], sum_w[N];
  for (std::uint32_t h = 0; h < N; ++h) norm[h] = sum_w[h] = zero;
  // The weights of W links (records rec, flags intact, factors c, lanes `live`), summed.
  const auto weights = [&](std::uint32_t h, const double* const rec[W], const M& live,
                           const B& c) HTMSPH_LANES_INLINE {
    B r[4];  // X_j, Y_j, A_j (0 inactive), 0
    L::records(rec, r);
    const B dx = r[0] - Xi, dy = r[1] - Yi;
    const B up = zero - (ex * dx + ey * dy);
    const B d2 = dx * dx + dy * dy;
    const auto keep = live && (up > zero) && (up * up > cone2 * d2);
    const B w = xsimd::select(keep, (r[2] * c) * up, zero);
    norm[h] = norm[h] + w * up;
    sum_w[h] = sum_w[h] + w;
    return w;
  };
  std::uint32_t q = k0;
  for (; q + 4 <= k1; q += 4) {
    for (std::uint32_t h = 0; h < N; ++h) {
      const std::uint32_t k = q + h * W;
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) rec[l] = packed + 4 * std::size_t{op.neighbour[k + l]};
      weights(h, rec, L::flags(op.intact.data() + k, W), B::load_unaligned(op.radial.data() + k))
          .store_unaligned(off + k);
    }
  }
  if (q < k1) {
    for (std::uint32_t h = 0; h < N; ++h) {
      const std::uint32_t k = q + h * W;
      const std::uint32_t count = k >= k1 ? 0 : std::min(W, k1 - k);
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) {
        rec[l] = packed + 4 * (l < count ? std::size_t{op.neighbour[k + l]} : i);
      }
      alignas(64) double w[W];
      weights(h, rec, L::flags(count > 0 ? op.intact.data() + k : nullptr, count),
              L::load(count > 0 ? op.radial.data() + k : nullptr, count))
          .store_unaligned(w);
      for (std::uint32_t l = 0; l < count; ++l) off[k + l] = w[l];
    }
  }
  const double n = quad_sum<A, N>(norm);
  if (!(n > 0)) {
    for (std::uint32_t k = k0; k < k1; ++k) off[k] = 0;
    return;
  }
  const double scale = op.heat_capacity_w[i] * speed / n;  // W/K per unit w
  for (std::uint32_t k = k0; k < k1; ++k) off[k] *= scale;
  diag[i] = -scale * quad_sum<A, N>(sum_w);
}

template <class A>
inline void advection_rows(const AdvectionOperator& op, std::span<double> diag,
                           std::span<double> offdiag, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) advection_row<A>(op, diag, offdiag, i);
}

}  // namespace htmsph::simd
