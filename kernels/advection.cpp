// The upwind advection operator (see advection.hpp for the equations).
#include "kernels/advection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "kernels/avx2_lanes.hpp"
#include "kernels/simd.hpp"

namespace htmsph {

namespace {

inline bool takes_part(std::span<const std::uint8_t> active, std::size_t i) {
  return active.empty() || active[i] != 0;
}

}  // namespace

void advection_entries_reference(const AdvectionOperator& op, std::span<double> diag,
                                 std::span<double> offdiag, std::size_t begin,
                                 std::size_t end) {
  // the arrays as local pointers: the stores to offdiag would otherwise make the compiler
  // reload every span of op at every link (they might alias)
  const std::uint32_t* nb = op.neighbour.data();
  const std::uint8_t* intact = op.intact.data();
  const double *X = op.X.data(), *Y = op.Y.data(), *area = op.area.data(),
               *radial = op.radial.data();
  double* off = offdiag.data();
  const bool all_active = op.active.empty();
  constexpr double cone2 = kUpwindCosine * kUpwindCosine;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint32_t k0 = op.offsets[i], k1 = op.offsets[i + 1];
    diag[i] = 0;
    const double speed = std::sqrt(op.vx[i] * op.vx[i] + op.vy[i] * op.vy[i]);
    if (!takes_part(op.active, i) || !(speed > 0)) {
      for (std::uint32_t k = k0; k < k1; ++k) off[k] = 0;
      continue;
    }
    const double ex = op.vx[i] / speed, ey = op.vy[i] / speed;
    const double Xi = X[i], Yi = Y[i];
    // Pass 1: w_k and the normalisation sum_up w_ij (-e . d_ij); pass 2: the scale.
    double norm = 0, sum_w = 0;
    for (std::uint32_t k = k0; k < k1; ++k) {
      const std::uint32_t j = nb[k];
      const double dx = X[j] - Xi, dy = Y[j] - Yi;
      const double up = -(ex * dx + ey * dy);
      // Upstream within the cone: a link nearly across the flow (up -> 0, a rounding sign
      // of a velocity along a lattice line) would divide the row's rate by ~up.
      // (up > kUpwindCosine |d|, squared: no hypot per link.) A select, not a branch: half
      // the links are upstream, a branch on it is mispredicted every other link; the links
      // left out add 0.
      const bool live = intact[k] != 0 && (all_active || op.active[j] != 0);
      const bool keep = live & (up > 0) & (up * up > cone2 * (dx * dx + dy * dy));
      const double w = keep ? area[j] * radial[k] * up : 0.0;
      norm += w * up;
      sum_w += w;
      off[k] = w;
    }
    if (!(norm > 0)) {
      for (std::uint32_t k = k0; k < k1; ++k) off[k] = 0;
      continue;
    }
    const double scale = op.heat_capacity_w[i] * speed / norm;  // W/K per unit w
    for (std::uint32_t k = k0; k < k1; ++k) off[k] *= scale;
    diag[i] = -scale * sum_w;
  }
}

void pack_advection(const AdvectionOperator& op, std::span<double> packed, std::size_t begin,
                    std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    double* r = packed.data() + 4 * i;
    r[0] = op.X[i];
    r[1] = op.Y[i];
    r[2] = takes_part(op.active, i) ? op.area[i] : 0.0;
    r[3] = 0.0;
  }
}

#if defined(__AVX2__)
namespace {

/// Row i of the upwind operator, four links a batch from the neighbours' records: each lane
/// the reference's weight (an inactive neighbour's area is 0 in its record), the lanes past
/// the row's end 0; the weights stored, the two sums per lane added in lane order.
void simd_advection_row(const AdvectionOperator& op, std::span<double> diag,
                        std::span<double> offdiag, std::size_t i) {
  const std::uint32_t k0 = op.offsets[i], k1 = op.offsets[i + 1];
  double* off = offdiag.data();
  diag[i] = 0;
  const double speed = std::sqrt(op.vx[i] * op.vx[i] + op.vy[i] * op.vy[i]);
  if (!takes_part(op.active, i) || !(speed > 0)) {
    for (std::uint32_t k = k0; k < k1; ++k) off[k] = 0;
    return;
  }
  const __m256d ex = _mm256_set1_pd(op.vx[i] / speed), ey = _mm256_set1_pd(op.vy[i] / speed);
  const __m256d Xi = _mm256_set1_pd(op.X[i]), Yi = _mm256_set1_pd(op.Y[i]);
  const __m256d zero = _mm256_setzero_pd();
  const __m256d cone2 = _mm256_set1_pd(kUpwindCosine * kUpwindCosine);
  const double* base = op.packed.data();
  __m256d norm = zero, sum_w = zero;
  const auto batch = [&](const double* const rec[4], __m256d live, __m256d c) {
    __m256d r[4];  // X_j, Y_j, A_j (0 inactive)
    avx2::load_transposed(rec, 0, r);
    const __m256d dx = _mm256_sub_pd(r[0], Xi), dy = _mm256_sub_pd(r[1], Yi);
    const __m256d up = _mm256_sub_pd(zero, _mm256_add_pd(_mm256_mul_pd(ex, dx),
                                                         _mm256_mul_pd(ey, dy)));
    const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const __m256d keep = _mm256_and_pd(
        live, _mm256_and_pd(_mm256_cmp_pd(up, zero, _CMP_GT_OQ),
                            _mm256_cmp_pd(_mm256_mul_pd(up, up), _mm256_mul_pd(cone2, d2),
                                          _CMP_GT_OQ)));
    const __m256d w = _mm256_and_pd(_mm256_mul_pd(_mm256_mul_pd(r[2], c), up), keep);
    norm = _mm256_add_pd(norm, _mm256_mul_pd(w, up));
    sum_w = _mm256_add_pd(sum_w, w);
    return w;
  };
  std::uint32_t k = k0;
  for (; k + 4 <= k1; k += 4) {
    const avx2::LaneRecords lr = avx2::lane_records(base, 4, op.neighbour, op.intact, i, k, 4);
    _mm256_storeu_pd(off + k, batch(lr.rec, lr.intact, avx2::load4(&op.radial[k])));
  }
  if (k < k1) {
    const std::uint32_t count = k1 - k;
    const avx2::LaneRecords lr = avx2::lane_records(base, 4, op.neighbour, op.intact, i, k, count);
    alignas(32) double w[4];
    _mm256_store_pd(w, batch(lr.rec, lr.intact, avx2::masked_load(op.radial, k, count)));
    for (std::uint32_t l = 0; l < count; ++l) off[k + l] = w[l];
  }
  const double n = avx2::lane_sum(norm);
  if (!(n > 0)) {
    for (std::uint32_t q = k0; q < k1; ++q) off[q] = 0;
    return;
  }
  const double scale = op.heat_capacity_w[i] * speed / n;  // W/K per unit w
  for (std::uint32_t q = k0; q < k1; ++q) off[q] *= scale;
  diag[i] = -scale * avx2::lane_sum(sum_w);
}

}  // namespace
#endif

void advection_entries(const AdvectionOperator& op, std::span<double> diag,
                       std::span<double> offdiag, std::size_t begin, std::size_t end) {
#if defined(__AVX2__)
  const std::size_t n = op.offsets.size() - 1;
  const bool aligned = reinterpret_cast<std::uintptr_t>(op.packed.data()) % 32 == 0;
  if (op.packed.size() >= 4 * n && aligned && simd_allows(SimdPath::avx2)) {
    for (std::size_t i = begin; i < end; ++i) simd_advection_row(op, diag, offdiag, i);
    return;
  }
#endif
  advection_entries_reference(op, diag, offdiag, begin, end);
}

}  // namespace htmsph
