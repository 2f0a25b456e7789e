#include "kernels/deformation_gradient.hpp"

#include <algorithm>
#include <cstdint>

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
    // In quads (kernels/simd/lanes.hpp), each term as the SIMD paths form it.
    double g[4][4] = {};  // [lane][xx, xy, yx, yy]
    const std::uint32_t k0 = L.offsets[i], k1 = L.offsets[i + 1];
    for (std::uint32_t k = k0; k < k1; ++k) {
      double* s = g[(k - k0) % 4];
      const std::uint32_t j = L.neighbour[k];
      const double w = L.intact[k] ? in.area[j] : 0.0;
      const double dax = w * (in.ax[j] - axi), day = w * (in.ay[j] - ayi);
      const double wx = gx[k], wy = gy[k];
      s[0] += dax * wx;
      s[1] += dax * wy;
      s[2] += day * wx;
      s[3] += day * wy;
    }
    for (std::uint32_t l = (k1 - k0) % 4; l != 0 && l < 4; ++l) {
      for (double& v : g[l]) v += 0.0;
    }
    const auto sum = [&](int c) { return ((g[0][c] + g[1][c]) + g[2][c]) + g[3][c]; };
    out.xx[i] = id + sum(0);
    out.xy[i] = sum(1);
    out.yx[i] = sum(2);
    out.yy[i] = id + sum(3);
  }
}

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
  const std::size_t n = in.links.offsets.size() - 1;
  if (in.packed.size() >= 4 * n) {
    if (const simd::Kernels* k = simd::kernels())
      return k->vector_gradient(in, out, add_identity, begin, end);
  }
  vector_gradient_reference(in, out, add_identity, begin, end);
}

bool vector_gradient_has_simd_path() { return simd_path() != SimdPath::scalar; }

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
    if (const simd::Kernels* k = simd::kernels()) return k->scalar_gradient(in, out, begin, end);
  }
  scalar_gradient_reference(in, out, begin, end);
}

}  // namespace htmsph
