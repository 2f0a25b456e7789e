#include "kernels/integrate.hpp"

#include <cmath>

namespace htmsph {

void kick(const KickInput& in, double dt, std::span<double> vx, std::span<double> vy,
          std::size_t begin, std::size_t end) {
  const bool all = in.active.empty();
  for (std::size_t i = begin; i < end; ++i) {
    if (!all && in.active[i] == 0) continue;
    const double s = dt / in.mass[i];
    vx[i] += s * in.fx[i];
    vy[i] += s * in.fy[i];
  }
}

void drift(std::span<const double> vx, std::span<const double> vy, double dt,
           std::span<const std::uint8_t> active, std::span<double> ux, std::span<double> uy,
           std::size_t begin, std::size_t end) {
  const bool all = active.empty();
  for (std::size_t i = begin; i < end; ++i) {
    if (!all && active[i] == 0) continue;
    ux[i] += dt * vx[i];
    uy[i] += dt * vy[i];
  }
}

void damp(const DampingOptions& o, std::span<const double> mass, std::span<const double> vx,
          std::span<const double> vy, std::span<double> fx, std::span<double> fy,
          std::size_t begin, std::size_t end) {
  auto sign = [](double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); };
  for (std::size_t i = begin; i < end; ++i) {
    double f_x = fx[i], f_y = fy[i];
    if (o.local > 0) {
      f_x -= o.local * std::abs(f_x) * sign(vx[i]);
      f_y -= o.local * std::abs(f_y) * sign(vy[i]);
    }
    if (o.viscous > 0) {
      f_x -= o.viscous * mass[i] * vx[i];
      f_y -= o.viscous * mass[i] * vy[i];
    }
    fx[i] = f_x;
    fy[i] = f_y;
  }
}

double kinetic_energy(std::span<const double> mass, std::span<const double> vx,
                      std::span<const double> vy, std::span<const std::uint8_t> active,
                      std::size_t begin, std::size_t end) {
  const bool all = active.empty();
  double e = 0;
  for (std::size_t i = begin; i < end; ++i) {
    if (!all && active[i] == 0) continue;
    e += 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i]);
  }
  return e;
}

ResidualSums residual_sums(std::span<const double> fx, std::span<const double> fy,
                           std::span<const double> sxx, std::span<const double> syy,
                           std::span<const double> sxy, std::span<const double> volume,
                           double dx, std::span<const std::uint8_t> free,
                           std::size_t begin, std::size_t end) {
  ResidualSums s;
  const bool all = free.empty();
  for (std::size_t i = begin; i < end; ++i) {
    if (!all && free[i] == 0) continue;
    s.unbalanced += fx[i] * fx[i] + fy[i] * fy[i];
    const double sig2 = sxx[i] * sxx[i] + syy[i] * syy[i] + 2 * sxy[i] * sxy[i];
    const double f = volume[i] / dx;
    s.scale += sig2 * f * f;
  }
  return s;
}

}  // namespace htmsph
