#pragma once
// scalar_gradient's rows over the neighbours' records (pack_scalar_gradient: a_j, A_j or 0
// when inactive, b_j), one template for every register width (kernels/simd/lanes.hpp): per
// lane the reference's terms A_j (a_j - a_i) g_k (A_j 0 for a broken link too), summed in
// quads. Included by kernels/simd/path_*.cpp only.
#include <algorithm>

#include "kernels/deformation_gradient.hpp"
#include "kernels/simd/lanes.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph::simd {

template <class A>
inline void scalar_gradient_row(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                                std::size_t i, bool two) {
  using L = Lanes<A>;
  using B = typename L::B;
  using M = typename L::M;
  constexpr std::uint32_t W = L::W;
  constexpr std::uint32_t N = 4 / W;
  const LinkView& lv = in.links;
  const double* packed = in.packed.data();
  const B ai(in.a[i]), bi(two ? in.b[i] : 0.0), zero(0.0);
  B gx[N], gy[N], tx[N], ty[N];
  for (std::uint32_t h = 0; h < N; ++h) gx[h] = gy[h] = tx[h] = ty[h] = zero;
  // W links: records rec, flags intact, gradients (wx, wy), lanes `live` (the row's).
  const auto add = [&](std::uint32_t h, const double* const rec[W], const M& intact, const B& wx,
                       const B& wy, const M& live) HTMSPH_LANES_INLINE {
    B r[4];  // a_j, A_j (0 inactive), b_j, 0
    L::records(rec, r);
    const B Aj = xsimd::select(intact, r[1], zero);
    const B w = Aj * (r[0] - ai);
    gx[h] = gx[h] + xsimd::select(live, w * wx, zero);
    gy[h] = gy[h] + xsimd::select(live, w * wy, zero);
    if (two) {
      const B wt = Aj * (r[2] - bi);
      tx[h] = tx[h] + xsimd::select(live, wt * wx, zero);
      ty[h] = ty[h] + xsimd::select(live, wt * wy, zero);
    }
  };
  const std::uint32_t k0 = lv.offsets[i], k1 = lv.offsets[i + 1];
  std::uint32_t q = k0;
  const M all = L::below(W);
  for (; q + 4 <= k1; q += 4) {
    for (std::uint32_t h = 0; h < N; ++h) {
      const std::uint32_t k = q + h * W;
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) rec[l] = packed + 4 * std::size_t{lv.neighbour[k + l]};
      add(h, rec, L::flags(lv.intact.data() + k, W), B::load_unaligned(lv.dWx.data() + k),
          B::load_unaligned(lv.dWy.data() + k), all);
    }
  }
  if (q < k1) {
    for (std::uint32_t h = 0; h < N; ++h) {
      const std::uint32_t k = q + h * W;
      const std::uint32_t count = k >= k1 ? 0 : std::min(W, k1 - k);
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) {
        rec[l] = packed + 4 * (l < count ? std::size_t{lv.neighbour[k + l]} : i);
      }
      add(h, rec, L::flags(count > 0 ? lv.intact.data() + k : nullptr, count),
          L::load(count > 0 ? lv.dWx.data() + k : nullptr, count),
          L::load(count > 0 ? lv.dWy.data() + k : nullptr, count), L::below(count));
    }
  }
  out.ax[i] = quad_sum<A, N>(gx);
  out.ay[i] = quad_sum<A, N>(gy);
  if (two) {
    out.bx[i] = quad_sum<A, N>(tx);
    out.by[i] = quad_sum<A, N>(ty);
  }
}

template <class A>
inline void scalar_gradient_rows(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                                 std::size_t begin, std::size_t end) {
  const bool two = !in.b.empty();
  for (std::size_t i = begin; i < end; ++i) {
    if (!in.active.empty() && in.active[i] == 0) {
      out.ax[i] = out.ay[i] = 0.0;
      if (two) out.bx[i] = out.by[i] = 0.0;
      continue;
    }
    scalar_gradient_row<A>(in, out, i, two);
  }
}

}  // namespace htmsph::simd
