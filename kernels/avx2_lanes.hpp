#pragma once
// AVX2 helpers for the link loops that run four links a batch (momentum.cpp,
// deformation_gradient.cpp, diffusion.cpp, advection.cpp): lane masks from a row's `intact`
// bytes and its length, the link arrays' values in double or float (widened), masked at a
// row's end without reading past an array's end, the neighbours' records transposed into
// one register per value, and the sum of the lanes. For kernels/*.cpp built with AVX2 only.
#if defined(__AVX2__)
#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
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

/// The four doubles at offset g of each lane's record, one register per value: out[c] holds
/// rec[l][g + c] in lane l (four 32-byte loads and a 4 x 4 transpose). The records are
/// 32-byte aligned when g is a multiple of 4.
inline void load_transposed(const double* const rec[4], std::size_t g, __m256d out[4]) {
  const __m256d r0 = _mm256_loadu_pd(rec[0] + g), r1 = _mm256_loadu_pd(rec[1] + g);
  const __m256d r2 = _mm256_loadu_pd(rec[2] + g), r3 = _mm256_loadu_pd(rec[3] + g);
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/// Links [k, k + count) of row i (count <= 4) for a record path: the lanes' neighbour
/// records (records + stride j; the lanes past count read the row's own record, to be
/// masked), which of them are intact (lanes past count: not), and which are in the row.
struct LaneRecords {
  const double* rec[4];
  __m256d intact;
  __m256d in_row;
};

inline LaneRecords lane_records(const double* records, std::size_t stride,
                                std::span<const std::uint32_t> neighbour,
                                std::span<const std::uint8_t> intact, std::size_t i,
                                std::uint32_t k, std::uint32_t count) {
  LaneRecords r;
  std::uint32_t bytes = 0;
  if (count == 4) {
    std::memcpy(&bytes, &intact[k], 4);
    for (std::uint32_t l = 0; l < 4; ++l) r.rec[l] = records + stride * std::size_t{neighbour[k + l]};
    r.in_row = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  } else {
    for (std::uint32_t l = 0; l < 4; ++l) {
      const bool in = l < count;
      r.rec[l] = records + stride * (in ? std::size_t{neighbour[k + l]} : i);
      if (in) bytes |= std::uint32_t{intact[k + l]} << (8 * l);
    }
    r.in_row = _mm256_castsi256_pd(lanes_below(count));
  }
  r.intact = lanes_intact(bytes);
  return r;
}

/// The sum of the lanes, in lane order.
inline double lane_sum(__m256d b) {
  alignas(32) double v[4];
  _mm256_store_pd(v, b);
  return ((v[0] + v[1]) + v[2]) + v[3];
}

}  // namespace htmsph::avx2
#endif
