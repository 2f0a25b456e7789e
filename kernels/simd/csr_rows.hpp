#pragma once
// csr_apply's rows (kernels/diffusion.hpp: y = diag x + offdiag x over the stored entries, the
// product every CG iteration of the implicit solves takes), one template for every register
// width (kernels/simd/lanes.hpp): lane l of a row's quad takes the entries k0 + 4 b + l, each
// offdiag_k x_j(k) multiplied and then added (no fused multiply-add), the lanes past the
// row's end add +0, the four lane sums in lane order; the scalar reference
// (csr_apply_reference) sums the same way. Included by kernels/simd/path_*.cpp only.
#include <algorithm>

#include "kernels/simd/lanes.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph::simd {

template <class A, class Entry>
inline double csr_rows(const CsrApplyArgs<Entry>& a, std::size_t begin, std::size_t end) {
  using L = Lanes<A>;
  using B = typename L::B;
  constexpr std::uint32_t W = L::W;
  constexpr std::uint32_t N = 4 / W;
  const B zero(0.0);
  const double* x = a.x.data();
  const std::uint32_t* nb = a.neighbour.data();
  const Entry* off = a.offdiag.data();
  double xy = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint32_t k0 = a.offsets[i], k1 = a.offsets[i + 1];
    B acc[N];
    for (B& s : acc) s = zero;
    std::uint32_t q = k0;
    for (; q + 4 <= k1; q += 4) {  // whole quads
      for (std::uint32_t h = 0; h < N; ++h) {
        const std::uint32_t k = q + h * W;
        acc[h] = acc[h] + L::load(off + k, W) * L::gather(x, nb + k, W);
      }
    }
    if (q < k1) {  // the last quad: its lanes past the row's end add +0
      for (std::uint32_t h = 0; h < N; ++h) {
        const std::uint32_t k = q + h * W;
        const std::uint32_t count = k >= k1 ? 0 : std::min(W, k1 - k);
        const B t = L::load(count > 0 ? off + k : off, count) *
                    L::gather(x, count > 0 ? nb + k : nb, count);
        acc[h] = acc[h] + xsimd::select(L::below(count), t, zero);
      }
    }
    const double yi = a.diag[i] * x[i] + quad_sum<A, N>(acc);
    a.y[i] = yi;
    xy += x[i] * yi;
  }
  return xy;
}

}  // namespace htmsph::simd
