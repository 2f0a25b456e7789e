// SPH smoothing kernels in 2D (see sph_kernel.hpp for the formulas).
//   cubic B-spline:  dW/dr = (s / h) (-3 q + 2.25 q^2)      0 <= q < 1
//                    dW/dr = (s / h) (-0.75 (2 - q)^2)      1 <= q < 2
//   Wendland C2:     dW/dr = (s / h) (-5 q (1 - q/2)^3)     0 <= q < 2
// r >= 0 is a distance; both functions are 0 for r >= delta (compact support).
#include "kernels/sph_kernel.hpp"

#include <numbers>

namespace htmsph {
namespace {

// Normalisation s (1/m^2) for the smoothing length h = delta / 2.
double normalisation(KernelShape shape, double h) {
  const double c = shape == KernelShape::cubic_spline ? 10.0 / 7.0 : 7.0 / 4.0;
  return c / (std::numbers::pi * h * h);
}

}  // namespace

double SphKernel::value(double r) const {
  const double h = 0.5 * support;
  const double q = r / h;
  if (!(q < 2.0)) return 0.0;  // also NaN
  const double s = normalisation(shape, h);
  if (shape == KernelShape::cubic_spline) {
    if (q < 1.0) return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    const double t = 2.0 - q;
    return s * 0.25 * t * t * t;
  }
  const double t = 1.0 - 0.5 * q;
  const double t2 = t * t;
  return s * t2 * t2 * (2.0 * q + 1.0);
}

double SphKernel::derivative(double r) const {
  const double h = 0.5 * support;
  const double q = r / h;
  if (!(q < 2.0)) return 0.0;
  const double s_h = normalisation(shape, h) / h;
  if (shape == KernelShape::cubic_spline) {
    if (q < 1.0) return s_h * (-3.0 * q + 2.25 * q * q);
    const double t = 2.0 - q;
    return -0.75 * s_h * t * t;
  }
  const double t = 1.0 - 0.5 * q;
  return -5.0 * s_h * q * t * t * t;
}

}  // namespace htmsph
