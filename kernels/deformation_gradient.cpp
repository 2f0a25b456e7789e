#include "kernels/deformation_gradient.hpp"

namespace htmsph {

void vector_gradient(const VectorGradientInput& in, const TensorOutput& out, bool add_identity,
                     std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  const double id = add_identity ? 1.0 : 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    const double axi = in.ax[i], ayi = in.ay[i];
    double gxx = 0, gxy = 0, gyx = 0, gyy = 0;
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      const std::uint32_t j = L.neighbour[k];
      const double w = L.intact[k] ? in.area[j] : 0.0;
      const double dax = w * (in.ax[j] - axi), day = w * (in.ay[j] - ayi);
      gxx += dax * L.dWx[k];
      gxy += dax * L.dWy[k];
      gyx += day * L.dWx[k];
      gyy += day * L.dWy[k];
    }
    out.xx[i] = id + gxx;
    out.xy[i] = gxy;
    out.yx[i] = gyx;
    out.yy[i] = id + gyy;
  }
}

}  // namespace htmsph
