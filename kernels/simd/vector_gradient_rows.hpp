#pragma once
// vector_gradient's first-order rows over the neighbours' records (pack_vector_gradient:
// A_j, a_x, a_y), one template for every register width (kernels/simd/lanes.hpp) and both
// gradient types (the double masters or their float copies, widened): per lane the
// reference's terms A_j (a_j - a_i) g_k (A_j 0 for a broken link), summed in quads. Rows with
// the quadratic correction run the reference's row. Included by kernels/simd/path_*.cpp only.
#include <algorithm>

#include "kernels/deformation_gradient.hpp"
#include "kernels/simd/lanes.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph::simd {

template <class A, typename G>
inline void vector_gradient_row(const VectorGradientInput& in, const TensorOutput& out, double id,
                                const G* gxs, const G* gys, std::size_t i) {
  using L = Lanes<A>;
  using B = typename L::B;
  using M = typename L::M;
  constexpr std::uint32_t W = L::W;
  constexpr std::uint32_t N = 4 / W;
  const LinkView& lv = in.links;
  const double* packed = in.packed.data();
  const B axi(in.ax[i]), ayi(in.ay[i]), zero(0.0);
  B sxx[N], sxy[N], syx[N], syy[N];
  for (std::uint32_t h = 0; h < N; ++h) sxx[h] = sxy[h] = syx[h] = syy[h] = zero;
  const auto add = [&](std::uint32_t h, const double* const rec[W], const M& intact, const B& wx,
                       const B& wy, const M& live) HTMSPH_LANES_INLINE {
    B r[4];  // A_j, a_x, a_y, 0
    L::records(rec, r);
    const B Aj = xsimd::select(intact, r[0], zero);
    const B dax = Aj * (r[1] - axi), day = Aj * (r[2] - ayi);
    sxx[h] = sxx[h] + xsimd::select(live, dax * wx, zero);
    sxy[h] = sxy[h] + xsimd::select(live, dax * wy, zero);
    syx[h] = syx[h] + xsimd::select(live, day * wx, zero);
    syy[h] = syy[h] + xsimd::select(live, day * wy, zero);
  };
  const std::uint32_t k0 = lv.offsets[i], k1 = lv.offsets[i + 1];
  std::uint32_t q = k0;
  const M all = L::below(W);
  for (; q + 4 <= k1; q += 4) {
    for (std::uint32_t h = 0; h < N; ++h) {
      const std::uint32_t k = q + h * W;
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) rec[l] = packed + 4 * std::size_t{lv.neighbour[k + l]};
      add(h, rec, L::flags(lv.intact.data() + k, W), L::load(gxs + k, W), L::load(gys + k, W), all);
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
          L::load(count > 0 ? gxs + k : static_cast<const G*>(nullptr), count),
          L::load(count > 0 ? gys + k : static_cast<const G*>(nullptr), count), L::below(count));
    }
  }
  out.xx[i] = id + quad_sum<A, N>(sxx);
  out.xy[i] = quad_sum<A, N>(sxy);
  out.yx[i] = quad_sum<A, N>(syx);
  out.yy[i] = id + quad_sum<A, N>(syy);
}

template <class A>
inline void vector_gradient_rows(const VectorGradientInput& in, const TensorOutput& out,
                                 bool add_identity, std::size_t begin, std::size_t end) {
  const double id = add_identity ? 1.0 : 0.0;
  const LinkView& lv = in.links;
  const bool single = lv.float_gradients();
  for (std::size_t i = begin; i < end; ++i) {
    if (!in.quad.on.empty() && in.quad.on[i]) {
      vector_gradient_reference(in, out, add_identity, i, i + 1);  // the quadratic row
    } else if (single) {
      vector_gradient_row<A>(in, out, id, lv.dWxf.data(), lv.dWyf.data(), i);
    } else {
      vector_gradient_row<A>(in, out, id, lv.dWx.data(), lv.dWy.data(), i);
    }
  }
}

}  // namespace htmsph::simd
