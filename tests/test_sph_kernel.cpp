// SphKernel: normalisation, derivative, compact support; correct_gradients on its own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "kernels/gradient_correction.hpp"
#include "kernels/sph_kernel.hpp"

namespace htmsph {
namespace {

constexpr KernelShape kShapes[] = {KernelShape::cubic_spline, KernelShape::wendland_c2};

// Composite Simpson rule for f on [a, b] with `intervals` (even) sub-intervals.
template <class F>
double simpson(F f, double a, double b, int intervals) {
  const double step = (b - a) / intervals;
  double sum = f(a) + f(b);
  for (int k = 1; k < intervals; ++k) sum += (k % 2 == 1 ? 4.0 : 2.0) * f(a + k * step);
  return sum * step / 3.0;
}

TEST(SphKernel, IntegralOverThePlaneIsOne) {
  for (const KernelShape shape : kShapes) {
    for (const double delta : {0.03015, 1.0, 7.5}) {
      const SphKernel kernel{shape, delta};
      // 2 pi int_0^delta W(r) r dr, split at q = 1 where the cubic spline changes piece
      auto ring = [&](double r) { return 2.0 * std::numbers::pi * r * kernel.value(r); };
      const double integral =
          simpson(ring, 0, delta / 2, 2000) + simpson(ring, delta / 2, delta, 2000);
      EXPECT_NEAR(integral, 1.0, 1e-6) << "shape " << static_cast<int>(shape) << " delta " << delta;
    }
  }
}

TEST(SphKernel, IntegralOverACartesianGridIsOne) {
  // The same normalisation as a plain sum over a fine grid of the plane.
  for (const KernelShape shape : kShapes) {
    const double delta = 2.0;
    const SphKernel kernel{shape, delta};
    const int m = 400;
    const double step = delta / m;
    double sum = 0;
    for (int a = -m; a <= m; ++a)
      for (int b = -m; b <= m; ++b) sum += kernel.value(std::hypot(a * step, b * step));
    EXPECT_NEAR(sum * step * step, 1.0, 1e-6);
  }
}

TEST(SphKernel, DerivativeMatchesFiniteDifference) {
  for (const KernelShape shape : kShapes) {
    const double delta = 1.3;
    const SphKernel kernel{shape, delta};
    const double scale = std::abs(kernel.derivative(0.3 * delta));  // a typical |W'|
    const double e = 1e-6 * delta;
    for (int k = 1; k < 200; ++k) {
      const double r = delta * k / 200.0;
      const double fd = (kernel.value(r + e) - kernel.value(r - e)) / (2 * e);
      EXPECT_NEAR(kernel.derivative(r), fd, 1e-7 * scale) << "r/delta = " << r / delta;
      EXPECT_LE(kernel.derivative(r), 0.0);
    }
    EXPECT_EQ(kernel.derivative(0.0), 0.0);
  }
}

TEST(SphKernel, ValueAtTheOrigin) {
  const double h = 0.5;
  EXPECT_DOUBLE_EQ((SphKernel{KernelShape::cubic_spline, 2 * h}.value(0)),
                   10.0 / (7.0 * std::numbers::pi * h * h));
  EXPECT_DOUBLE_EQ((SphKernel{KernelShape::wendland_c2, 2 * h}.value(0)),
                   7.0 / (4.0 * std::numbers::pi * h * h));
}

TEST(SphKernel, CompactSupport) {
  for (const KernelShape shape : kShapes) {
    const double delta = 0.75;
    const SphKernel kernel{shape, delta};
    const double beyond[] = {delta, std::nextafter(delta, 2 * delta), 1.0001 * delta, 2 * delta, 1e3};
    for (const double r : beyond) {
      EXPECT_EQ(kernel.value(r), 0.0) << r;
      EXPECT_EQ(kernel.derivative(r), 0.0) << r;
    }
    for (int k = 0; k < 100; ++k) {
      const double r = delta * k / 100.0;
      EXPECT_GT(kernel.value(r), 0.0) << r;
      EXPECT_GE(kernel.value(r), kernel.value(r + delta / 100.0));  // non-increasing
    }
    EXPECT_GT(kernel.value(delta * (1 - 1e-4)), 0.0);
  }
}

TEST(GradientCorrection, IsolatedAndCollinearParticlesAreSingular) {
  // Particle 0 alone; particles 1..3 on a line, linked to each other.
  const std::vector<double> X{10, 0, 1, 2}, Y{10, 0, 0, 0}, area{1, 1, 1, 1};
  const std::vector<std::uint32_t> offsets{0, 0, 2, 4, 6};
  const std::vector<std::uint32_t> neighbour{2, 3, 1, 3, 1, 2};
  std::vector<double> gx, gy;
  for (std::size_t i = 1; i <= 3; ++i)
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      gx.push_back(-(X[neighbour[k]] - X[i]));  // radial, any magnitude
      gy.push_back(0.0);
    }
  std::vector<double> cx(gx.size()), cy(gy.size()), B(4 * 4, -7.0);
  const GradientCorrectionInput in{offsets, neighbour, X, Y, area, gx, gy, {}, kSingularRelDet};
  const GradientCorrectionOutput out{cx, cy, std::span(B).subspan(0, 4), std::span(B).subspan(4, 4),
                                     std::span(B).subspan(8, 4), std::span(B).subspan(12, 4)};
  EXPECT_EQ(correct_gradients(in, out, 0, 4), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(B[i], 1.0);
    EXPECT_EQ(B[4 + i], 0.0);
    EXPECT_EQ(B[8 + i], 0.0);
    EXPECT_EQ(B[12 + i], 1.0);
  }
  EXPECT_EQ(cx, gx);  // raw gradients kept
  EXPECT_EQ(cy, gy);
}

TEST(GradientCorrection, RangeAndMaskAndInPlace) {
  // A particle with four neighbours in a skewed star; raw gradients deliberately not
  // radial. Correction in place; a broken link is left out of M.
  const std::vector<double> X{0, 1, -0.5, 0.2, 0.3}, Y{0, 0.1, 0.8, -1.1, 0.4};
  const std::vector<double> area{0.5, 1.0, 2.0, 0.7, 0.9};
  const std::vector<std::uint32_t> offsets{0, 4, 4, 4, 4, 4};
  const std::vector<std::uint32_t> neighbour{1, 2, 3, 4};
  std::vector<double> gx{-0.9, 0.6, -0.1, -0.2}, gy{-0.2, -0.7, 1.2, -0.5};
  const std::vector<std::uint8_t> intact{1, 1, 1, 0};
  std::vector<double> b(4 * 5, 0.0);
  auto run = [&](std::span<const std::uint8_t> mask) {
    std::vector<double> cx = gx, cy = gy;
    const GradientCorrectionInput in{offsets, neighbour, X, Y, area, cx, cy, mask, kSingularRelDet};
    const std::span<double> bs(b);
    const GradientCorrectionOutput out{cx, cy, bs.subspan(0, 5), bs.subspan(5, 5), bs.subspan(10, 5),
                                       bs.subspan(15, 5)};
    EXPECT_EQ(correct_gradients(in, out, 0, 1), 0u);
    // sum over the counted links of V_j (phi_j - phi_i) gradtilde = grad phi
    for (const auto& [px, py] : {std::pair{1.0, 0.0}, std::pair{0.0, 1.0}, std::pair{2.5, -1.5}}) {
      double sx = 0, sy = 0;
      for (std::size_t k = 0; k < 4; ++k) {
        if (!mask.empty() && mask[k] == 0) continue;
        const std::uint32_t j = neighbour[k];
        const double dphi = px * (X[j] - X[0]) + py * (Y[j] - Y[0]);
        sx += area[j] * dphi * cx[k];
        sy += area[j] * dphi * cy[k];
      }
      EXPECT_NEAR(sx, px, 1e-13);
      EXPECT_NEAR(sy, py, 1e-13);
    }
  };
  run({});
  run(intact);
}

}  // namespace
}  // namespace htmsph
