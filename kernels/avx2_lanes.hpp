#pragma once
// AVX2 helpers for the link loops that run four links a lane batch (momentum.cpp,
// deformation_gradient.cpp): lane masks from a row's `intact` bytes and its length, the link
// arrays' values in double or float (widened), masked at a row's end without reading past
// an array's end, and the sum of the lanes. For kernels/*.cpp built with AVX2 only.
#if defined(__AVX2__)
#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <span>

namespace htmsph::avx2 {

/// The lanes whose byte of `bytes` (lane l at bits 8l..8l+7: four `intact` flags) is not 0,
/// all bits set.
inline __m256d lanes_intact(std::uint32_t bytes) {
  const __m256i on = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(static_cast<int>(bytes)));
  return _mm256_castsi256_pd(_mm256_cmpgt_epi64(on, _mm256_setzero_si256()));
}

/// The lanes l < count set (all bits), the others clear.
inline __m256i lanes_below(std::uint32_t count) {
  return _mm256_cmpgt_epi64(_mm256_set1_epi64x(count), _mm256_set_epi64x(3, 2, 1, 0));
}

/// v[k + l] in the lanes l < count (count < 4), 0 in the others: a masked load where the
/// four values lie within v, element by element at its end.
inline __m256d masked_load(std::span<const double> v, std::uint32_t k, std::uint32_t count) {
  if (std::size_t{k} + 4 <= v.size()) return _mm256_maskload_pd(v.data() + k, lanes_below(count));
  return _mm256_setr_pd(count > 0 ? v[k] : 0.0, count > 1 ? v[k + 1] : 0.0,
                        count > 2 ? v[k + 2] : 0.0, 0.0);
}

/// The same for the links' float copies, widened to double.
inline __m256d masked_load(std::span<const float> v, std::uint32_t k, std::uint32_t count) {
  if (std::size_t{k} + 4 <= v.size()) {
    const __m128i lanes = _mm_cmpgt_epi32(_mm_set1_epi32(static_cast<int>(count)),
                                          _mm_setr_epi32(0, 1, 2, 3));
    return _mm256_cvtps_pd(_mm_maskload_ps(v.data() + k, lanes));
  }
  return _mm256_setr_pd(count > 0 ? v[k] : 0.0, count > 1 ? v[k + 1] : 0.0,
                        count > 2 ? v[k + 2] : 0.0, 0.0);
}

/// Four consecutive link values from v on, as doubles.
inline __m256d load4(const double* v) { return _mm256_loadu_pd(v); }
inline __m256d load4(const float* v) { return _mm256_cvtps_pd(_mm_loadu_ps(v)); }

/// The sum of the lanes, in lane order.
inline double lane_sum(__m256d b) {
  alignas(32) double v[4];
  _mm256_store_pd(v, b);
  return ((v[0] + v[1]) + v[2]) + v[3];
}

}  // namespace htmsph::avx2
#endif
