#pragma once
// Analytic references of the radial validations that exist only in the Laplace domain:
// the Gaver-Stehfest inversion and the radial cooling (or heating) of a borehole wall in an
// infinite medium (Carslaw & Jaeger 13.5), T(r, s) = dT K0(r q) / (s K0(r_b q)),
// q = sqrt(s / a), with K0 the modified Bessel function of the second kind (libstdc++'s
// std::cyl_bessel_k). tools/plot_profiles.py evaluates the same formulas in Python.
#include <cmath>
#include <cstddef>
#include <vector>

namespace htmsph::test {

/// The Stehfest weights V_k, k = 1..N (N even):
///   V_k = (-1)^(k + N/2) sum_{j = floor((k+1)/2)}^{min(k, N/2)}
///         j^(N/2) (2j)! / [(N/2 - j)! j! (j - 1)! (k - j)! (2j - k)!].
inline std::vector<double> stehfest_weights(int N) {
  const auto fact = [](int n) {
    double f = 1;
    for (int i = 2; i <= n; ++i) f *= i;
    return f;
  };
  const int h = N / 2;
  std::vector<double> V(static_cast<std::size_t>(N) + 1, 0.0);
  for (int k = 1; k <= N; ++k) {
    double s = 0;
    for (int j = (k + 1) / 2; j <= std::min(k, h); ++j) {
      s += std::pow(j, h) * fact(2 * j) /
           (fact(h - j) * fact(j) * fact(j - 1) * fact(k - j) * fact(2 * j - k));
    }
    V[static_cast<std::size_t>(k)] = ((k + h) % 2 == 0 ? 1.0 : -1.0) * s;
  }
  return V;
}

/// f(t) from its Laplace transform F(s): (ln 2 / t) sum_k V_k F(k ln 2 / t). N = 14 keeps
/// about 6 significant digits in double precision for smooth, non-oscillating f.
template <class F>
double stehfest_invert(const F& transform, double t, int N = 14) {
  static const std::vector<double> V = stehfest_weights(14);
  const std::vector<double> W = N == 14 ? V : stehfest_weights(N);
  const double ln2t = std::log(2.0) / t;
  double f = 0;
  for (int k = 1; k <= N; ++k) f += W[static_cast<std::size_t>(k)] * transform(k * ln2t);
  return ln2t * f;
}

/// (T(r, t) - T_far) / (T_wall - T_far) around a borehole of radius rb (m) whose wall is
/// held at T_wall from t = 0 in an infinite medium at T_far, diffusivity a (m^2/s):
/// the inverse of K0(r sqrt(s/a)) / (s K0(rb sqrt(s/a))).
inline double borehole_wall_step(double r, double rb, double a, double t) {
  return stehfest_invert(
      [&](double s) {
        const double q = std::sqrt(s / a);
        return std::cyl_bessel_k(0.0, r * q) / (s * std::cyl_bessel_k(0.0, rb * q));
      },
      t);
}

}  // namespace htmsph::test
