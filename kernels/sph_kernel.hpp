#pragma once
// SPH smoothing kernels in 2D, normalised so that the integral over the plane is 1.
// Support radius delta (m); smoothing length h = delta / 2; q = r / h in [0, 2).
//   cubic B-spline:  W = s (1 - 1.5 q^2 + 0.75 q^3)      0 <= q < 1
//                    W = s 0.25 (2 - q)^3                1 <= q < 2,   s = 10 / (7 pi h^2)
//   Wendland C2:     W = s (1 - q/2)^4 (2 q + 1)         0 <= q < 2,   s = 7 / (4 pi h^2)
// Pure functions; no engine header.

namespace htmsph {

enum class KernelShape { cubic_spline, wendland_c2 };

struct SphKernel {
  KernelShape shape = KernelShape::cubic_spline;
  double support = 0;        // delta (m)

  /// W(r) (1/m^2).
  [[nodiscard]] double value(double r) const;
  /// dW/dr (1/m^3), <= 0.
  [[nodiscard]] double derivative(double r) const;
};

}  // namespace htmsph
