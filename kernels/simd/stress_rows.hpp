#pragma once
// stress()'s rows on a run-time SIMD path: W particles a register, the law of
// kernels/stress_law.hpp on batches (the reference's operations in its order), the material
// constants broadcast for one material and loaded per lane for several, inactive lanes
// zeroed, the rows past the last whole register by stress_reference. Included by
// kernels/simd/path_*.cpp only: a unit built for one instruction set calls no inline function
// of another unit that is not a template over its architecture (the linker keeps one copy of
// such a function, and it may be this unit's, with this set's instructions).
#include "kernels/simd/lanes.hpp"
#include "kernels/stress_law.hpp"

namespace htmsph::simd {

template <class A, bool EulerAlmansi>
inline StressStatus stress_lanes(const StressInput& in, const StressOutput& out,
                                 std::size_t begin, std::size_t end) {
  using L = Lanes<A>;
  using B = typename L::B;
  using M = typename L::M;
  constexpr std::size_t W = L::W;
  StressStatus status;
  const bool one = in.constants.size() == 1, has_p = !in.p.empty(), has_T = !in.T.empty();
  const bool has_active = !in.active.empty();
  const B zero(0.0), p0(in.p0), T0(in.T0);
  const ElasticConstants& c0 = in.constants[0];
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    B lambda(c0.lambda), shear(c0.shear), biot(c0.biot), thermal(c0.thermal);
    if (!one) {
      alignas(64) double c[4][W];
      for (std::size_t l = 0; l < W; ++l) {
        const ElasticConstants& m = in.constants[in.material[i + l]];
        c[0][l] = m.lambda;
        c[1][l] = m.shear;
        c[2][l] = m.biot;
        c[3][l] = m.thermal;
      }
      lambda = B::load_aligned(c[0]);
      shear = B::load_aligned(c[1]);
      biot = B::load_aligned(c[2]);
      thermal = B::load_aligned(c[3]);
    }
    const B dp = has_p ? B::load_unaligned(in.p.data() + i) - p0 : zero;
    const B dT = has_T ? B::load_unaligned(in.T.data() + i) - T0 : zero;
    const B coupling = biot * dp + thermal * dT;
    const B F[4] = {B::load_unaligned(in.Fxx.data() + i), B::load_unaligned(in.Fxy.data() + i),
                    B::load_unaligned(in.Fyx.data() + i), B::load_unaligned(in.Fyy.data() + i)};
    const B s0[4] = {B::load_unaligned(in.s0xx.data() + i), B::load_unaligned(in.s0yy.data() + i),
                     B::load_unaligned(in.s0xy.data() + i), B::load_unaligned(in.s0zz.data() + i)};
    B s[4], P[4];
    const B J = stress_law<EulerAlmansi>(F, s0, lambda, shear, coupling, s, P);
    M bad = !((J > zero) & xsimd::isfinite(P[0] + P[1] + P[2] + P[3] + s[3]));
    if (has_active) {
      const M on = L::flags(in.active.data() + i, static_cast<std::uint32_t>(W));
      for (B& v : s) v = xsimd::select(on, v, zero);
      for (B& v : P) v = xsimd::select(on, v, zero);
      bad = bad & on;
    }
    s[0].store_unaligned(out.sxx.data() + i);
    s[1].store_unaligned(out.syy.data() + i);
    s[2].store_unaligned(out.sxy.data() + i);
    s[3].store_unaligned(out.szz.data() + i);
    P[0].store_unaligned(out.Pxx.data() + i);
    P[1].store_unaligned(out.Pxy.data() + i);
    P[2].store_unaligned(out.Pyx.data() + i);
    P[3].store_unaligned(out.Pyy.data() + i);
    if (status.ok() && xsimd::any(bad)) {
      alignas(64) double det[W];
      alignas(64) bool flag[W];
      J.store_aligned(det);
      bad.store_aligned(flag);
      for (std::size_t l = 0; l < W; ++l) {
        if (flag[l]) {
          status.particle = i + l;
          status.det_F = det[l];
          break;
        }
      }
    }
  }
  if (i < end) {  // the rest by the reference, compiled outside this unit (see the header)
    const StressStatus tail = stress_reference(
        in, out, EulerAlmansi ? StrainKind::euler_almansi : StrainKind::green_lagrange, i, end);
    if (status.ok()) status = tail;
  }
  return status;
}

template <class A>
inline StressStatus stress_rows(const StressInput& in, const StressOutput& out, StrainKind strain,
                                std::size_t begin, std::size_t end) {
  return strain == StrainKind::euler_almansi ? stress_lanes<A, true>(in, out, begin, end)
                                             : stress_lanes<A, false>(in, out, begin, end);
}

}  // namespace htmsph::simd
