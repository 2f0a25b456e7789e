#pragma once
// fail_links' rows on a run-time SIMD path (slacks of mean strengths, no critical stretch):
// per row, W links to neighbours above it at a time, the intact flags and the neighbours'
// interleaved slacks (one 16-byte record each) tested together; the links the screen leaves
// go to fail_link_read in link order, exactly as the reference's loop reaches them, so the
// same pairs break in the same order. Included by kernels/simd/path_*.cpp only.
#include <algorithm>
#include <bit>

#include "kernels/link_failure.hpp"
#include "kernels/simd/lanes.hpp"

namespace htmsph::simd {

/// failure_bounds' rows for one strength rule, with or without sigma_zz: the reference's
/// operations per lane (its std::max(a, b) as the select b where a < b, the same for NaN);
/// the rows past the last whole register by the reference.
template <class A, bool OutOfPlane, bool Minimum>
inline void bounds_lanes(const LinkFailureInput& in, double* bounds, std::size_t begin,
                         std::size_t end) {
  using B = typename Lanes<A>::B;
  constexpr std::size_t W = Lanes<A>::W;
  const bool one_material = in.sin_phi.size() == 1;
  const B half(0.5), quarter(0.25), margin(0.5e-10);
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const B sxx = B::load_unaligned(in.sxx.data() + i), syy = B::load_unaligned(in.syy.data() + i);
    const B sxy = B::load_unaligned(in.sxy.data() + i);
    B sp(in.sin_phi[0]), cp(in.cos_phi[0]);
    if (!one_material) {
      alignas(64) double a[2][W];
      for (std::size_t l = 0; l < W; ++l) {
        a[0][l] = in.sin_phi[in.material[i + l]];
        a[1][l] = in.cos_phi[in.material[i + l]];
      }
      sp = B::load_aligned(a[0]);
      cp = B::load_aligned(a[1]);
    }
    const B centre = half * (sxx + syy);
    const B hd = half * (sxx - syy);
    const B radius = xsimd::sqrt(hd * hd + sxy * sxy);
    B s1 = centre + radius;
    B g = radius + sp * centre;
    if constexpr (OutOfPlane) {
      const B z = B::load_unaligned(in.szz.data() + i), w = z - centre;
      const B out = xsimd::abs(w) - radius;
      const B q = quarter + xsimd::copysign(quarter * sp, w);
      g = g + (out + xsimd::abs(out)) * q;
      s1 = xsimd::select(s1 < z, z, s1);
    }
    alignas(64) double t[W], s[W];
    if constexpr (Minimum) {
      s1.store_aligned(t);
      g.store_aligned(s);
    } else {
      const B ft = B::load_unaligned(in.tensile.data() + i);
      const B c = B::load_unaligned(in.cohesion.data() + i);
      const B m = margin * (xsimd::abs(s1) + xsimd::abs(g) + xsimd::abs(ft) + xsimd::abs(c));
      (half * (s1 - ft) + m).store_aligned(t);
      (half * (g - c * cp) + m).store_aligned(s);
    }
    for (std::size_t l = 0; l < W; ++l) {
      bounds[2 * (i + l)] = t[l];
      bounds[2 * (i + l) + 1] = s[l];
    }
  }
  if (i < end) failure_bounds_reference(in, std::span<double>(bounds, 2 * end), i, end);
}

template <class A>
inline void failure_bounds_rows(const LinkFailureInput& in, std::span<double> bounds,
                                std::size_t begin, std::size_t end) {
  const bool out_of_plane = !in.szz.empty() && !in.link_plane;
  double* b = bounds.data();
  if (out_of_plane) {
    in.minimum ? bounds_lanes<A, true, true>(in, b, begin, end)
               : bounds_lanes<A, true, false>(in, b, begin, end);
  } else {
    in.minimum ? bounds_lanes<A, false, true>(in, b, begin, end)
               : bounds_lanes<A, false, false>(in, b, begin, end);
  }
}

template <class A>
inline std::size_t fail_links_rows(const LinkFailureInput& in, const LinkFailureOutput& out,
                                   std::int32_t step, std::size_t begin, std::size_t end) {
  using L = Lanes<A>;
  using B = typename L::B;
  using M = typename L::M;
  constexpr std::uint32_t W = L::W;
  std::size_t broken = 0;
  const bool all_active = in.active.empty();
  const bool one_material = in.sin_phi.size() == 1;
  const bool out_of_plane = !in.szz.empty() && !in.link_plane;
  const double* bounds = in.bounds.data();
  const std::uint32_t* neighbour = in.neighbour.data();
  const B zero(0.0);
  for (std::size_t i = begin; i < end; ++i) {
    if (!all_active && in.active[i] == 0) continue;
    const std::uint16_t mi = in.material[i];
    const B ti(bounds[2 * i]), si(bounds[2 * i + 1]);
    const double zi = out_of_plane ? in.szz[i] : 0.0;
    const std::uint32_t k1 = in.offsets[i + 1];
    for (std::uint32_t k = first_upper_link(in.offsets, in.neighbour, i); k < k1; k += W) {
      const std::uint32_t count = std::min(W, k1 - k);
      const M intact = L::flags(out.intact.data() + k, count);
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) {
        rec[l] = bounds + 2 * (l < count ? std::size_t{neighbour[k + l]} : i);
      }
      B b[2];  // the neighbours' bound_t, bound_s
      L::pairs(rec, b);
      unsigned far = L::bits(((ti + b[0]) < zero) & ((si + b[1]) < zero));
      if (!one_material) {
        unsigned same = 0;
        for (std::uint32_t l = 0; l < count; ++l) {
          same |= in.material[neighbour[k + l]] == mi ? 1u << l : 0u;
        }
        far &= same;
      }
      for (unsigned left = L::bits(intact) & ~far; left != 0; left &= left - 1) {
        broken += fail_link_read(in, out, step, i, k + std::countr_zero(left), zi);
      }
    }
  }
  return broken;
}

}  // namespace htmsph::simd
