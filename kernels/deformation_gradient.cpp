#include "kernels/deformation_gradient.hpp"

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

/// The rows [begin, end) without the quadratic correction, over gradients gx, gy of type G
/// (the double masters or their float copies).
template <typename G>
void linear_rows(const VectorGradientInput& in, const TensorOutput& out, double id, const G* gx,
                 const G* gy, std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  const bool quad = !in.quad.on.empty();
  for (std::size_t i = begin; i < end; ++i) {
    if (quad && in.quad.on[i]) {
      double g[4];
      quadratic_row(in, i, g);
      out.xx[i] = id + g[0];
      out.xy[i] = g[1];
      out.yx[i] = g[2];
      out.yy[i] = id + g[3];
      continue;
    }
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

}  // namespace

void vector_gradient(const VectorGradientInput& in, const TensorOutput& out, bool add_identity,
                     std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  const double id = add_identity ? 1.0 : 0.0;
  if (L.float_gradients()) {
    linear_rows(in, out, id, L.dWxf.data(), L.dWyf.data(), begin, end);
  } else {
    linear_rows(in, out, id, L.dWx.data(), L.dWy.data(), begin, end);
  }
}

}  // namespace htmsph
