// The coupling sources of the staggered scheme (see coupling_sources.hpp for the equations).
#include "kernels/coupling_sources.hpp"

namespace htmsph {

void volumetric_strain(std::span<const double> Fxx, std::span<const double> Fxy,
                       std::span<const double> Fyx, std::span<const double> Fyy,
                       std::span<double> e, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    e[i] = Fxx[i] * Fyy[i] - Fxy[i] * Fyx[i] - 1.0;
  }
}

void increment_source(const IncrementSource& in, double dt, std::span<double> out,
                      std::size_t begin, std::size_t end) {
  const bool with_x = !in.a.empty() && !in.x.empty() && !in.x_previous.empty();
  const bool with_y = !in.b.empty() && !in.y.empty() && !in.y_previous.empty();
  for (std::size_t i = begin; i < end; ++i) {
    double s = 0;
    if (with_x) s += in.a[i] * (in.x[i] - in.x_previous[i]);
    if (with_y) s += in.b[i] * (in.y[i] - in.y_previous[i]);
    out[i] = s / dt;
  }
}

}  // namespace htmsph
