#include "kernels/deformation_gradient.hpp"

#include <algorithm>
#include <cstdint>

#include "kernels/avx2_lanes.hpp"
#include "kernels/simd.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph {

namespace {

/// One row with the quadratic correction (see the header).
void quadratic_row(const VectorGradientInput& in, std::size_t i, double g[4]) {
  const LinkView& L = in.links;
  const QuadraticView& q = in.quad;
  const double bdet = in.Bxx[i] * in.Byy[i] - in.Bxy[i] * in.Byx[i];
  const double mxx = in.Byy[i] / bdet, mxy = -in.Bxy[i] / bdet;
  const double myx = -in.Byx[i] / bdet, myy = in.Bxx[i] / bdet;
  const double axi = in.ax[i], ayi = in.ay[i];
  double gxx = 0, gxy = 0, gyx = 0, gyy = 0;
  for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
    if (!L.intact[k]) continue;
    const std::uint32_t j = L.neighbour[k];
    const double dX = q.X[j] - q.X[i], dY = q.Y[j] - q.Y[i];
    const RawLink r = raw_link(mxx, mxy, myx, myy, L.dWx[k], L.dWy[k], dX, dY, q.inv_length);
    const double gx = q.Axx[i] * r.rx + q.Axy[i] * r.ry +
                      r.w * (q.Cx0[i] * r.q0 + q.Cx1[i] * r.q1 + q.Cx2[i] * r.q2);
    const double gy = q.Ayx[i] * r.rx + q.Ayy[i] * r.ry +
                      r.w * (q.Cy0[i] * r.q0 + q.Cy1[i] * r.q1 + q.Cy2[i] * r.q2);
    const double dax = in.area[j] * (in.ax[j] - axi), day = in.area[j] * (in.ay[j] - ayi);
    gxx += dax * gx;
    gxy += dax * gy;
    gyx += day * gx;
    gyy += day * gy;
  }
  g[0] = gxx;
  g[1] = gxy;
  g[2] = gyx;
  g[3] = gyy;
}

/// Row i when it has the quadratic correction (written, true); false otherwise.
inline bool quadratic_row_done(const VectorGradientInput& in, const TensorOutput& out, double id,
                               std::size_t i) {
  if (in.quad.on.empty() || !in.quad.on[i]) return false;
  double g[4];
  quadratic_row(in, i, g);
  out.xx[i] = id + g[0];
  out.xy[i] = g[1];
  out.yx[i] = g[2];
  out.yy[i] = id + g[3];
  return true;
}

/// The rows [begin, end) without the quadratic correction, over gradients gx, gy of type G
/// (the double masters or their float copies).
template <typename G>
void linear_rows(const VectorGradientInput& in, const TensorOutput& out, double id, const G* gx,
                 const G* gy, std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  for (std::size_t i = begin; i < end; ++i) {
    if (quadratic_row_done(in, out, id, i)) continue;
    const double axi = in.ax[i], ayi = in.ay[i];
    // two partial sums (even and odd links): one running sum made every link wait for the
    // previous link's add (four cycles a link)
    double g[2][4] = {};
    const auto add = [&](std::uint32_t k, double* s) {
      const std::uint32_t j = L.neighbour[k];
      const double w = L.intact[k] ? in.area[j] : 0.0;
      const double dax = w * (in.ax[j] - axi), day = w * (in.ay[j] - ayi);
      const double wx = gx[k], wy = gy[k];
      s[0] += dax * wx;
      s[1] += dax * wy;
      s[2] += day * wx;
      s[3] += day * wy;
    };
    const std::uint32_t k0 = L.offsets[i], k1 = L.offsets[i + 1];
    std::uint32_t k = k0;
    for (; k + 1 < k1; k += 2) {
      add(k, g[0]);
      add(k + 1, g[1]);
    }
    if (k < k1) add(k, g[0]);
    out.xx[i] = id + (g[0][0] + g[1][0]);
    out.xy[i] = g[0][1] + g[1][1];
    out.yx[i] = g[0][2] + g[1][2];
    out.yy[i] = id + (g[0][3] + g[1][3]);
  }
}

#if defined(__AVX2__)
/// One first-order row, four links a batch (AVX2): each neighbour's area and field from its
/// record (pack_vector_gradient: 32 bytes, one load a lane and a transpose), the gradients
/// loaded as they lie (double, or float widened), broken links and the lanes past the row's
/// end masked to 0. Each lane's terms are the reference's; the four sums of a row run per
/// lane and are added in lane order at the end.
template <typename G>
void simd_row(const VectorGradientInput& in, const TensorOutput& out, double id,
              std::span<const G> gx, std::span<const G> gy, std::size_t i) {
  const LinkView& L = in.links;
  const double* base = in.packed.data();
  const __m256d axi = _mm256_set1_pd(in.ax[i]), ayi = _mm256_set1_pd(in.ay[i]);
  __m256d sxx = _mm256_setzero_pd(), sxy = sxx, syx = sxx, syy = sxx;
  const std::uint32_t k0 = L.offsets[i], k1 = L.offsets[i + 1];
  const auto batch = [&](const double* const rec[4], __m256d live, __m256d wx, __m256d wy) {
    __m256d r[4];  // area, a_x, a_y of j
    avx2::load_transposed(rec, 0, r);
    const __m256d A = _mm256_and_pd(r[0], live), aj = r[1], bj = r[2];
    const __m256d dax = _mm256_mul_pd(A, _mm256_sub_pd(aj, axi));
    const __m256d day = _mm256_mul_pd(A, _mm256_sub_pd(bj, ayi));
    sxx = _mm256_fmadd_pd(dax, wx, sxx);
    sxy = _mm256_fmadd_pd(dax, wy, sxy);
    syx = _mm256_fmadd_pd(day, wx, syx);
    syy = _mm256_fmadd_pd(day, wy, syy);
  };
  // whole batches (count 4: lane_records' tail branch folds away), then the row's tail
  std::uint32_t k = k0;
  for (; k + 4 <= k1; k += 4) {
    const avx2::LaneRecords lr = avx2::lane_records(base, 4, L.neighbour, L.intact, i, k, 4);
    batch(lr.rec, lr.intact, avx2::load4(&gx[k]), avx2::load4(&gy[k]));
  }
  if (k < k1) {
    const std::uint32_t count = k1 - k;
    const avx2::LaneRecords lr = avx2::lane_records(base, 4, L.neighbour, L.intact, i, k, count);
    batch(lr.rec, lr.intact, avx2::masked_load(gx, k, count), avx2::masked_load(gy, k, count));
  }
  out.xx[i] = id + avx2::lane_sum(sxx);
  out.xy[i] = avx2::lane_sum(sxy);
  out.yx[i] = avx2::lane_sum(syx);
  out.yy[i] = id + avx2::lane_sum(syy);
}

template <typename G>
void simd_rows(const VectorGradientInput& in, const TensorOutput& out, double id,
               std::span<const G> gx, std::span<const G> gy, std::size_t begin,
               std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    if (quadratic_row_done(in, out, id, i)) continue;
    simd_row(in, out, id, gx, gy, i);
  }
}
#endif

}  // namespace

void vector_gradient_reference(const VectorGradientInput& in, const TensorOutput& out,
                               bool add_identity, std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  const double id = add_identity ? 1.0 : 0.0;
  if (L.float_gradients()) {
    linear_rows(in, out, id, L.dWxf.data(), L.dWyf.data(), begin, end);
  } else {
    linear_rows(in, out, id, L.dWx.data(), L.dWy.data(), begin, end);
  }
}

void pack_vector_gradient(const VectorGradientInput& in, std::span<double> packed,
                          std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    double* r = packed.data() + 4 * i;
    r[0] = in.area[i];
    r[1] = in.ax[i];
    r[2] = in.ay[i];
    r[3] = 0.0;
  }
}

void vector_gradient(const VectorGradientInput& in, const TensorOutput& out, bool add_identity,
                     std::size_t begin, std::size_t end) {
#if defined(__AVX2__)
  const LinkView& L = in.links;
  const double id = add_identity ? 1.0 : 0.0;
  const std::size_t n = L.offsets.size() - 1;
  const bool aligned = reinterpret_cast<std::uintptr_t>(in.packed.data()) % 32 == 0;
  if (in.packed.size() < 4 * n || !aligned || !simd_allows(SimdPath::avx2)) {
    vector_gradient_reference(in, out, add_identity, begin, end);  // no records, or forced
  } else if (L.float_gradients()) {
    simd_rows(in, out, id, L.dWxf, L.dWyf, begin, end);
  } else {
    simd_rows(in, out, id, L.dWx, L.dWy, begin, end);
  }
#else
  vector_gradient_reference(in, out, add_identity, begin, end);
#endif
}

bool vector_gradient_has_simd_path() {
#if defined(__AVX2__)
  return simd_allows(SimdPath::avx2);
#else
  return false;
#endif
}

// ---------------------------------------------------------------- scalar gradients

void scalar_gradient_reference(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                               std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  const bool two = !in.b.empty();
  const bool all_active = in.active.empty();
  for (std::size_t i = begin; i < end; ++i) {
    // In quads (kernels/simd/lanes.hpp), each term as the SIMD paths form it:
    // A_j (a_j - a_i) g_k with A_j 0 for a broken link or an inactive j.
    double gx[4] = {0, 0, 0, 0}, gy[4] = {0, 0, 0, 0}, tx[4] = {0, 0, 0, 0}, ty[4] = {0, 0, 0, 0};
    if (all_active || in.active[i] != 0) {
      const double ai = in.a[i], bi = two ? in.b[i] : 0.0;
      const std::uint32_t k0 = L.offsets[i], k1 = L.offsets[i + 1];
      for (std::uint32_t k = k0; k < k1; ++k) {
        const std::uint32_t j = L.neighbour[k];
        const std::uint32_t l = (k - k0) % 4;
        const bool part = L.intact[k] != 0 && (all_active || in.active[j] != 0);
        const double Aj = part ? in.area[j] : 0.0;
        const double w = Aj * (in.a[j] - ai);
        gx[l] += w * L.dWx[k];
        gy[l] += w * L.dWy[k];
        if (two) {
          const double wt = Aj * (in.b[j] - bi);
          tx[l] += wt * L.dWx[k];
          ty[l] += wt * L.dWy[k];
        }
      }
      for (std::uint32_t l = (k1 - k0) % 4; l != 0 && l < 4; ++l) {
        gx[l] += 0.0;
        gy[l] += 0.0;
        tx[l] += 0.0;
        ty[l] += 0.0;
      }
    }
    const auto sum = [](const double (&s)[4]) { return ((s[0] + s[1]) + s[2]) + s[3]; };
    out.ax[i] = sum(gx);
    out.ay[i] = sum(gy);
    if (two) {
      out.bx[i] = sum(tx);
      out.by[i] = sum(ty);
    }
  }
}

void pack_scalar_gradient(const ScalarGradientInput& in, std::span<double> packed,
                          std::size_t begin, std::size_t end) {
  const bool two = !in.b.empty();
  for (std::size_t i = begin; i < end; ++i) {
    double* r = packed.data() + 4 * i;
    r[0] = in.a[i];
    r[1] = in.active.empty() || in.active[i] != 0 ? in.area[i] : 0.0;
    r[2] = two ? in.b[i] : 0.0;
    r[3] = 0.0;
  }
}

void scalar_gradient(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                     std::size_t begin, std::size_t end) {
  const std::size_t n = in.links.offsets.size() - 1;
  if (in.packed.size() >= 4 * n) {
#if HTMSPH_SIMD_AVX2
    if (simd_allows(SimdPath::avx2)) return simd::scalar_gradient_avx2(in, out, begin, end);
#endif
#if HTMSPH_SIMD_SSE2
    if (simd_allows(SimdPath::sse2)) return simd::scalar_gradient_sse2(in, out, begin, end);
#endif
#if HTMSPH_SIMD_NEON
    if (simd_allows(SimdPath::neon)) return simd::scalar_gradient_neon(in, out, begin, end);
#endif
  }
  scalar_gradient_reference(in, out, begin, end);
}

}  // namespace htmsph
