#pragma once
// diffusion_explicit's rows over the neighbours' records (pack_diffusion), one template for
// every register width (kernels/simd/lanes.hpp): the scalar reference's link weights per lane
// (A_j 0 for an inactive j; a broken link the broken conductivity's mean, or nothing) in its
// operation order, summed in quads. Included by kernels/simd/path_*.cpp only.
#include <algorithm>

#include "kernels/diffusion.hpp"
#include "kernels/simd/lanes.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph::simd {

/// link_conductivity (kernels/link_mean.hpp) of the lanes.
template <class B>
inline B lane_conductivity(LinkMean mean, const B& li, const B& lj) {
  const B s = li + lj;
  if (mean == LinkMean::arithmetic) return B(0.5) * s;
  return xsimd::select(s > B(0.0), B(2.0) * li * lj / s, B(0.0));
}

template <class A>
inline double diffusion_row_sum(const DiffusionOperator& op, const double* packed, std::size_t i,
                                double pi, bool broken) {
  using L = Lanes<A>;
  using B = typename L::B;
  using M = typename L::M;
  constexpr std::uint32_t W = L::W;
  constexpr std::uint32_t N = 4 / W;
  const B phi_i(pi), li(op.conductivity[i]), zero(0.0);
  const B bi(broken ? op.broken_conductivity[i] : 0.0);
  B acc[N];
  for (B& a : acc) a = zero;
  // The term of W links whose records are rec, flags intact and factors c.
  const auto term = [&](const double* const rec[W], const M& intact, const B& c) HTMSPH_LANES_INLINE {
    B r[4];  // phi_j, A_j, lambda_j, broken lambda_j
    L::records(rec, r);
    B lam = lane_conductivity(op.mean, li, r[2]);
    lam = broken ? xsimd::select(intact, lam, lane_conductivity(op.mean, bi, r[3]))
                 : xsimd::select(intact, lam, zero);
    return ((r[1] * lam) * c) * (r[0] - phi_i);
  };
  const std::uint32_t k0 = op.offsets[i], k1 = op.offsets[i + 1];
  std::uint32_t q = k0;
  for (; q + 4 <= k1; q += 4) {  // whole quads
    for (std::uint32_t h = 0; h < N; ++h) {
      const std::uint32_t k = q + h * W;
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) rec[l] = packed + 4 * std::size_t{op.neighbour[k + l]};
      acc[h] = acc[h] + term(rec, L::flags(op.intact.data() + k, W),
                             B::load_unaligned(op.radial.data() + k));
    }
  }
  if (q < k1) {  // the last quad: its lanes past the row's end read the row's own record, add +0
    for (std::uint32_t h = 0; h < N; ++h) {
      const std::uint32_t k = q + h * W;
      const std::uint32_t count = k >= k1 ? 0 : std::min(W, k1 - k);
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) {
        rec[l] = packed + 4 * (l < count ? std::size_t{op.neighbour[k + l]} : i);
      }
      const B t = term(rec, L::flags(count > 0 ? op.intact.data() + k : nullptr, count),
                       L::load(count > 0 ? op.radial.data() + k : nullptr, count));
      acc[h] = acc[h] + xsimd::select(L::below(count), t, zero);
    }
  }
  return quad_sum<A, N>(acc);
}

template <class A>
inline void diffusion_explicit_rows(const DiffusionExplicitArgs& a, std::size_t begin,
                                    std::size_t end) {
  const DiffusionOperator& op = a.op;
  const bool broken = !op.broken_conductivity.empty();
  for (std::size_t i = begin; i < end; ++i) {
    const double pi = a.phi[i];
    if (a.fixed[i] != 0 || (!op.active.empty() && op.active[i] == 0)) {
      a.out[i] = pi;
      continue;
    }
    const double s = diffusion_row_sum<A>(op, a.packed.data(), i, pi, broken);
    a.out[i] = pi + a.dt * (a.volume[i] * s + a.source[i]) / a.capacity[i];
  }
}

}  // namespace htmsph::simd
