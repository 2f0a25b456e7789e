#pragma once
// Lane helpers of the run-time SIMD paths, one set per register width, for the templates of
// kernels/simd/*_rows.hpp (included only by kernels/simd/path_*.cpp, each compiled for one
// instruction set). Link sums run in "quads": lane l of a row's sum takes the links
// k0 + 4 b + l in order of b, the lanes past the row's end add +0, and the four lane sums are
// added ((s0 + s1) + s2) + s3; a W-wide register holds 4 / W of a quad's lanes (an
// eight-lane register would hold two quads, its lower four lanes added before its upper
// four: not built, no machine here to test it). The scalar
// references (kernels/*.cpp) sum in the same order with the same operations (no fused
// multiply-add), so that every path gives the same bits.
#include <xsimd/xsimd.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>

// A lambda of a row template inlined into its loop (GCC and Clang): called out of line, a
// lambda over batches passes them through memory. Not under the sanitizers, whose
// instrumentation of the forced inlining multiplies the units' compile time.
#if defined(__SANITIZE_ADDRESS__)
#define HTMSPH_LANES_INLINE
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HTMSPH_LANES_INLINE
#endif
#endif
#ifndef HTMSPH_LANES_INLINE
#define HTMSPH_LANES_INLINE __attribute__((always_inline))
#endif

namespace htmsph::simd {

/// Two lanes (SSE2, NEON): records by 2 x 2 transposes, masks through xsimd.
template <class A>
struct Lanes {
  using B = xsimd::batch<double, A>;
  using M = typename B::batch_bool_type;
  static constexpr std::uint32_t W = 2;
  static_assert(B::size == 2, "two doubles a register");

  /// out[c] holds rec[l][c] in lane l, c < 4 (records of four doubles).
  static void records(const double* const rec[2], B out[4]) {
    const B a0 = B::load_unaligned(rec[0]), b0 = B::load_unaligned(rec[1]);
    const B a1 = B::load_unaligned(rec[0] + 2), b1 = B::load_unaligned(rec[1] + 2);
    out[0] = xsimd::zip_lo(a0, b0);
    out[1] = xsimd::zip_hi(a0, b0);
    out[2] = xsimd::zip_lo(a1, b1);
    out[3] = xsimd::zip_hi(a1, b1);
  }
  /// out[c] holds rec[l][c] in lane l, c < 2.
  static void pairs(const double* const rec[2], B out[2]) {
    const B a = B::load_unaligned(rec[0]), b = B::load_unaligned(rec[1]);
    out[0] = xsimd::zip_lo(a, b);
    out[1] = xsimd::zip_hi(a, b);
  }
  /// Lanes l < count set.
  static M below(std::uint32_t count) {
    const bool m[2] = {count > 0, count > 1};
    return M::load_unaligned(m);
  }
  /// Lanes l < count whose flag f[l] is not 0 (f read only below count).
  static M flags(const std::uint8_t* f, std::uint32_t count) {
    const bool m[2] = {count > 0 && f[0] != 0, count > 1 && f[1] != 0};
    return M::load_unaligned(m);
  }
  /// v[l] in the lanes l < count, 0 in the others (v read only below count).
  static B load(const double* v, std::uint32_t count) {
    if (count >= 2) return B::load_unaligned(v);
    return B{count > 0 ? v[0] : 0.0, 0.0};
  }
  /// The same of float values, widened.
  static B load(const float* v, std::uint32_t count) {
    return B{count > 0 ? double{v[0]} : 0.0, count > 1 ? double{v[1]} : 0.0};
  }
  /// x[idx[l]] in the lanes l < count, 0 in the others (idx read only below count).
  static B gather(const double* x, const std::uint32_t* idx, std::uint32_t count) {
    return B{count > 0 ? x[idx[0]] : 0.0, count > 1 ? x[idx[1]] : 0.0};
  }
  /// Bit l set where lane l of m is.
  static unsigned bits(const M& m) {
    alignas(16) bool b[2];
    m.store_aligned(b);
    return (b[0] ? 1u : 0u) | (b[1] ? 2u : 0u);
  }
};

#if defined(__SSE2__) && !defined(__AVX2__)
/// Two lanes on SSE2: the masks from integer compares (a mask stored as bools and reloaded
/// waits on the store).
template <>
struct Lanes<xsimd::sse2> {
  using B = xsimd::batch<double, xsimd::sse2>;
  using M = B::batch_bool_type;
  static constexpr std::uint32_t W = 2;
  static void records(const double* const rec[2], B out[4]) {
    const __m128d a0 = _mm_loadu_pd(rec[0]), b0 = _mm_loadu_pd(rec[1]);
    const __m128d a1 = _mm_loadu_pd(rec[0] + 2), b1 = _mm_loadu_pd(rec[1] + 2);
    out[0] = B(_mm_unpacklo_pd(a0, b0));
    out[1] = B(_mm_unpackhi_pd(a0, b0));
    out[2] = B(_mm_unpacklo_pd(a1, b1));
    out[3] = B(_mm_unpackhi_pd(a1, b1));
  }
  static void pairs(const double* const rec[2], B out[2]) {
    const __m128d a = _mm_loadu_pd(rec[0]), b = _mm_loadu_pd(rec[1]);
    out[0] = B(_mm_unpacklo_pd(a, b));
    out[1] = B(_mm_unpackhi_pd(a, b));
  }
  static M mask(bool l0, bool l1) {
    return M(_mm_castsi128_pd(_mm_set_epi64x(-static_cast<long long>(l1),
                                             -static_cast<long long>(l0))));
  }
  static M below(std::uint32_t count) { return mask(count > 0, count > 1); }
  static M flags(const std::uint8_t* f, std::uint32_t count) {
    return mask(count > 0 && f[0] != 0, count > 1 && f[1] != 0);
  }
  static B load(const double* v, std::uint32_t count) {
    if (count >= 2) return B(_mm_loadu_pd(v));
    return B(_mm_set_sd(count > 0 ? v[0] : 0.0));
  }
  static B load(const float* v, std::uint32_t count) {
    if (count >= 2) {
      double two;  // the two floats as one 8-byte load
      std::memcpy(&two, v, sizeof two);
      return B(_mm_cvtps_pd(_mm_castpd_ps(_mm_set_sd(two))));
    }
    return B(_mm_set_sd(count > 0 ? double{v[0]} : 0.0));
  }
  static B gather(const double* x, const std::uint32_t* idx, std::uint32_t count) {
    if (count >= 2) return B(_mm_loadh_pd(_mm_load_sd(x + idx[0]), x + idx[1]));
    return B(_mm_set_sd(count > 0 ? x[idx[0]] : 0.0));
  }
  static unsigned bits(const M& m) { return static_cast<unsigned>(_mm_movemask_pd(m)); }
};
#endif

#if defined(__AVX2__)
/// Four lanes (AVX2): the records by one 4 x 4 transpose, masks from the flag bytes.
template <>
struct Lanes<xsimd::avx2> {
  using B = xsimd::batch<double, xsimd::avx2>;
  using M = B::batch_bool_type;
  static constexpr std::uint32_t W = 4;

  static void records(const double* const rec[4], B out[4]) {
    const __m256d r0 = _mm256_loadu_pd(rec[0]), r1 = _mm256_loadu_pd(rec[1]);
    const __m256d r2 = _mm256_loadu_pd(rec[2]), r3 = _mm256_loadu_pd(rec[3]);
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
    out[0] = B(_mm256_permute2f128_pd(t0, t2, 0x20));
    out[1] = B(_mm256_permute2f128_pd(t1, t3, 0x20));
    out[2] = B(_mm256_permute2f128_pd(t0, t2, 0x31));
    out[3] = B(_mm256_permute2f128_pd(t1, t3, 0x31));
  }
  /// Two values a record: four 16-byte loads, two inserts and two unpacks.
  static void pairs(const double* const rec[4], B out[2]) {
    const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(rec[0])),
                                           _mm_loadu_pd(rec[2]), 1);  // r0 | r2
    const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(rec[1])),
                                           _mm_loadu_pd(rec[3]), 1);  // r1 | r3
    out[0] = B(_mm256_unpacklo_pd(a, b));
    out[1] = B(_mm256_unpackhi_pd(a, b));
  }
  static __m256i below_bits(std::uint32_t count) {
    return _mm256_cmpgt_epi64(_mm256_set1_epi64x(count), _mm256_set_epi64x(3, 2, 1, 0));
  }
  static M below(std::uint32_t count) { return M(_mm256_castsi256_pd(below_bits(count))); }
  static M flags(const std::uint8_t* f, std::uint32_t count) {
    std::uint32_t bytes = 0;
    if (count >= 4) {
      std::memcpy(&bytes, f, 4);
    } else {
      for (std::uint32_t l = 0; l < count; ++l) bytes |= std::uint32_t{f[l]} << (8 * l);
    }
    const __m256i on = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(static_cast<int>(bytes)));
    return M(_mm256_castsi256_pd(_mm256_cmpgt_epi64(on, _mm256_setzero_si256())));
  }
  static B load(const double* v, std::uint32_t count) {
    if (count >= 4) return B::load_unaligned(v);
    return B(_mm256_maskload_pd(v, below_bits(count)));  // reads only the lanes below count
  }
  static B load(const float* v, std::uint32_t count) {
    if (count >= 4) return B(_mm256_cvtps_pd(_mm_loadu_ps(v)));
    const __m128i lanes = _mm_cmpgt_epi32(_mm_set1_epi32(static_cast<int>(count)),
                                          _mm_setr_epi32(0, 1, 2, 3));
    return B(_mm256_cvtps_pd(_mm_maskload_ps(v, lanes)));
  }
  /// Four scalar loads into two halves: the hardware gather (vgatherdpd) is microcoded on the
  /// AMD cores this runs on and took 1.7x the scalar product's time.
  static B gather(const double* x, const std::uint32_t* idx, std::uint32_t count) {
    if (count >= 4) {
      const __m128d lo = _mm_loadh_pd(_mm_load_sd(x + idx[0]), x + idx[1]);
      const __m128d hi = _mm_loadh_pd(_mm_load_sd(x + idx[2]), x + idx[3]);
      return B(_mm256_insertf128_pd(_mm256_castpd128_pd256(lo), hi, 1));
    }
    alignas(32) double v[4] = {0, 0, 0, 0};
    for (std::uint32_t l = 0; l < count; ++l) v[l] = x[idx[l]];
    return B(_mm256_load_pd(v));
  }
  static unsigned bits(const M& m) { return static_cast<unsigned>(_mm256_movemask_pd(m)); }
};
#endif

/// The lanes' sums of a quad's accumulators, added in lane order.
template <class A, std::size_t N>
inline double quad_sum(const xsimd::batch<double, A> (&acc)[N]) {
  alignas(64) double s[4];
  for (std::size_t h = 0; h < N; ++h) acc[h].store_unaligned(s + h * xsimd::batch<double, A>::size);
  return ((s[0] + s[1]) + s[2]) + s[3];
}

}  // namespace htmsph::simd
