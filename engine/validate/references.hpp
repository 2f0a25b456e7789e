#pragma once
// Analytic references of the validation cases (header only, pure functions), shared by `htmsph validate`
// (engine/validate/validate.cpp) and the test suites (tests/): one implementation of each.
//
//   erfc_strip          1D conduction / pressure diffusion into a strip, with images
//   stehfest_invert     Gaver-Stehfest inversion of a Laplace transform
//   borehole_wall_step  radial cooling of a borehole wall (Carslaw & Jaeger 13.5)
//   KirschHole          hoop stress and excavation-induced radial displacement (Kirsch 1898)
//   ogata_banks         1D advection-diffusion (Ogata & Banks 1961)
//   log_fit             least-squares line f = A + B ln r (equivalent radii of radial cases)
// tools/plot_profiles.py and tools/kirsch.py evaluate the same formulas in Python.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace htmsph::reference {

/// phi / phi1 at x from the fixed end of a strip of length Lp insulated at its far end, for
/// a unit diffusivity: the half-space erfc(x / (2 sqrt(t))) with its images (Carslaw &
/// Jaeger 3.3), sum_n (-1)^n [erfc((2n Lp + x) / 2 sqrt t) + erfc((2(n+1) Lp - x) / 2 sqrt t)].
/// For a diffusivity a, pass a t as t.
inline double erfc_strip(double x, double Lp, double t) {
  const double s = 2 * std::sqrt(t);
  double T = 0;
  for (int n = 0; n < 4; ++n) {
    const double sign = n % 2 == 0 ? 1.0 : -1.0;
    T += sign * (std::erfc((2 * n * Lp + x) / s) + std::erfc((2 * (n + 1) * Lp - x) / s));
  }
  return T;
}

/// The Stehfest weights V_k, k = 1..N (N even; V[0] unused):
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
  static const std::vector<double> V14 = stehfest_weights(14);
  const std::vector<double> other = N == 14 ? std::vector<double>{} : stehfest_weights(N);
  const std::vector<double>& W = N == 14 ? V14 : other;
  const double ln2t = std::log(2.0) / t;
  double f = 0;
  for (int k = 1; k <= N; ++k) f += W[static_cast<std::size_t>(k)] * transform(k * ln2t);
  return ln2t * f;
}

/// (T(r, t) - T_far) / (T_wall - T_far) around a borehole of radius rb (m) whose wall is
/// held at T_wall from t = 0 in an infinite medium at T_far, diffusivity a (m^2/s): the
/// Stehfest inverse of K0(r sqrt(s/a)) / (s K0(rb sqrt(s/a))), K0 the modified Bessel
/// function of the second kind (std::cyl_bessel_k).
inline double borehole_wall_step(double r, double rb, double a, double t) {
  return stehfest_invert(
      [&](double s) {
        const double q = std::sqrt(s / a);
        return std::cyl_bessel_k(0.0, r * q) / (s * std::cyl_bessel_k(0.0, rb * q));
      },
      t);
}

/// Kirsch (1898): a hole of radius a in an infinite, linear elastic plate, plane strain,
/// under the far field Sx, Sy (Pa, tension positive); theta from +x, G the shear modulus,
/// kappa = 3 - 4 nu. m = (Sx + Sy) / 2, d = (Sx - Sy) / 2.
struct KirschHole {
  double a = 0, Sx = 0, Sy = 0, G = 0, kappa = 0;

  /// sigma_tt = m (1 + a^2/r^2) - d (1 + 3 a^4/r^4) cos 2theta (Pa).
  [[nodiscard]] double hoop(double r, double theta) const {
    const double m = 0.5 * (Sx + Sy), d = 0.5 * (Sx - Sy);
    const double q2 = a * a / (r * r);
    return m * (1 + q2) - d * (1 + 3 * q2 * q2) * std::cos(2 * theta);
  }
  /// Excavation-induced radial displacement (m; negative: into the hole), the Kirsch
  /// displacement minus that of the uniform far field:
  /// du_r = [2 m a^2 + 2 d ((kappa + 1) a^2 - a^4/r^2) cos 2theta] / (4 G r).
  [[nodiscard]] double induced_ur(double r, double theta) const {
    const double m = 0.5 * (Sx + Sy), d = 0.5 * (Sx - Sy);
    return (2 * m * a * a + 2 * d * ((kappa + 1) * a * a - a * a * a * a / (r * r)) * std::cos(2 * theta)) /
           (4 * G * r);
  }
};

/// C / C0 at x >= 0 of the half-line held at C0 at x = 0 from t = 0, uniform velocity u (m/s)
/// and diffusivity D (m^2/s) (Ogata & Banks 1961):
///   1/2 [erfc((x - u t) / (2 sqrt(D t))) + exp(u x / D) erfc((x + u t) / (2 sqrt(D t)))].
inline double ogata_banks(double x, double t, double u, double D) {
  const double s = 2 * std::sqrt(D * t);
  const double second = u * x / D < 700 ? std::exp(u * x / D) * std::erfc((x + u * t) / s) : 0.0;
  return 0.5 * (std::erfc((x - u * t) / s) + second);
}

/// The least-squares line f = A + B ln r through the points (r_k, f_k).
struct LogLine {
  double A = 0, B = 0;
  /// The radius where the line reaches f.
  [[nodiscard]] double radius_at(double f) const { return std::exp((f - A) / B); }
};
inline LogLine log_fit(std::span<const double> r, std::span<const double> f) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const auto m = static_cast<double>(r.size());
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double x = std::log(r[k]);
    sx += x, sy += f[k], sxx += x * x, sxy += x * f[k];
  }
  LogLine line;
  line.B = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  line.A = (sy - line.B * sx) / m;
  return line;
}

}  // namespace htmsph::reference
