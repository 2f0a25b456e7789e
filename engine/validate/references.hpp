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
//   euler_almansi_stress plane-strain stress of the constitutive law at a given F (patch test)
//   p_wave_speed        c_p = sqrt((lambda + 2G) / rho) (uniaxial strain)
//   plate_first_period  first bending period of a clamped-free plane-strain plate
//   Column              a column on rollers under its own weight (uniaxial strain)
//   Terzaghi            1D consolidation: pore pressure series and settlement
//   BoreholeThermoelastic  plane-strain thermal stresses in an annulus cooled from its bore
//   BoreholeThermoporoelastic  pore pressure around a cooled, drained borehole (infinite medium)
// tools/plot_profiles.py and tools/kirsch.py evaluate the same formulas in Python.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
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

/// A Cartesian stress rotated to the polar components at the angle theta (rad) about the
/// origin: sigma_rr and sigma_tt (Pa).
struct PolarStress {
  double rr = 0, tt = 0;
};
inline PolarStress polar_stress(double sxx, double syy, double sxy, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {sxx * c * c + syy * s * s + 2 * sxy * s * c, sxx * s * s + syy * c * c - 2 * sxy * s * c};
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
  /// Excavation-induced tangential displacement (m), likewise:
  /// du_t = -2 d ((kappa - 1) a^2 + a^4/r^2) sin 2theta / (4 G r).
  [[nodiscard]] double induced_ut(double r, double theta) const {
    const double d = 0.5 * (Sx - Sy);
    return -2 * d * ((kappa - 1) * a * a + a * a * a * a / (r * r)) * std::sin(2 * theta) / (4 * G * r);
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

/// Plane-strain Cauchy stress {sxx, syy, sxy} (Pa) of the Euler-Almansi law at F = [[Fxx, Fxy],
/// [Fyx, Fyy]]: e = (I - F^-T F^-1) / 2, sigma = lambda tr(e) I + 2 G e (docs/MECHANICS.md).
inline std::array<double, 3> euler_almansi_stress(double Fxx, double Fxy, double Fyx, double Fyy, double E,
                                                  double nu) {
  const double det = Fxx * Fyy - Fxy * Fyx;
  // F^-1 = [[Fyy, -Fxy], [-Fyx, Fxx]] / det; b^-1 = F^-T F^-1.
  const double ixx = Fyy / det, ixy = -Fxy / det, iyx = -Fyx / det, iyy = Fxx / det;
  const double bxx = ixx * ixx + iyx * iyx, byy = ixy * ixy + iyy * iyy, bxy = ixx * ixy + iyx * iyy;
  const double exx = 0.5 * (1 - bxx), eyy = 0.5 * (1 - byy), exy = -0.5 * bxy;
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), G = E / (2 * (1 + nu));
  const double tr = exx + eyy;
  return {lam * tr + 2 * G * exx, lam * tr + 2 * G * eyy, 2 * G * exy};
}

/// P-wave speed of uniaxial strain, sqrt((lambda + 2G) / rho) (m/s).
inline double p_wave_speed(double E, double nu, double rho) {
  return std::sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / rho);
}

/// First-mode period (s) of a clamped-free plate of length L and thickness H in plane strain,
/// Euler-Bernoulli: omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)), k L = 1.875104068711961 (the
/// first root of cos kL cosh kL = -1; Gray, Monaghan & Swift 2001, Eq. 6.2).
inline double plate_first_period(double L, double H, double E, double nu, double rho) {
  const double k = 1.875104068711961 / L;
  return 2 * std::numbers::pi / std::sqrt(E * H * H * std::pow(k, 4) / (12 * rho * (1 - nu * nu)));
}

/// The first bending mode shape of the clamped-free plate, f(0) = 0 at the clamp.
inline double plate_mode_shape(double x, double L) {
  const double k = 1.875104068711961 / L, kL = k * L;
  return (std::cos(kL) + std::cosh(kL)) * (std::cosh(k * x) - std::cos(k * x)) +
         (std::sin(kL) - std::sinh(kL)) * (std::sinh(k * x) - std::sin(k * x));
}

/// A column on rollers under its own weight, uniaxial strain: the top face at y_top, the
/// fixed bottom row's centres at y0, M = lambda + 2G.
struct Column {
  double rho = 0, g = 0, E = 0, nu = 0, y0 = 0, y_top = 0;
  [[nodiscard]] double M() const { return E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)); }
  /// sigma_yy = -rho g (y_top - y).
  [[nodiscard]] double syy(double y) const { return -rho * g * (y_top - y); }
  /// sigma_xx = nu / (1 - nu) sigma_yy.
  [[nodiscard]] double sxx(double y) const { return nu / (1 - nu) * syy(y); }
  /// u_y = -(rho g / M) (H y' - y'^2 / 2), y' = y - y0, H = y_top - y0.
  [[nodiscard]] double uy(double y) const {
    const double yp = y - y0, H = y_top - y0;
    return -(rho * g / M()) * (H * yp - 0.5 * yp * yp);
  }
};

/// Terzaghi's consolidation of a column drained at the top (Terzaghi 1925; Verruijt,
/// "Theory and problems of poroelasticity", Ch. 2): drainage length Lp, load q, constrained
/// modulus Mc, Biot modulus MB, Biot coefficient alpha, consolidation coefficient cv.
struct Terzaghi {
  double Lp = 1, q = 0, Mc = 0, MB = 0, alpha = 1, cv = 1;
  /// Undrained response: p0 = alpha M_B q / (M_c + alpha^2 M_B).
  [[nodiscard]] double p0() const { return alpha * MB * q / (Mc + alpha * alpha * MB); }
  /// p = p0 sum_m 2/m sin(m z/Lp) exp(-m^2 cv t / Lp^2), m = pi (2k+1)/2, z from the drained row.
  [[nodiscard]] double p(double z, double t) const {
    const double Tv = cv * t / (Lp * Lp);
    double s = 0;
    for (int k = 0; k < 400; ++k) {
      const double m = std::numbers::pi * (2 * k + 1) / 2;
      s += 2 / m * std::sin(m * z / Lp) * std::exp(-m * m * Tv);
    }
    return p0() * s;
  }
  /// Compression between heights a < b above the impermeable base (the drained row at Lp):
  /// int_a^b (q - alpha p) / Mc dy (Simpson, 2000 panels).
  [[nodiscard]] double settlement(double t, double a, double b) const {
    const int n = 2000;
    const double h = (b - a) / n;
    double s = 0;
    for (int k = 0; k <= n; ++k) {
      const double y = a + k * h;
      s += (q - alpha * p(Lp - y, t)) / Mc * (k == 0 || k == n ? 1 : (k % 2 == 1 ? 4 : 2));
    }
    return s * h / 3;
  }
};

/// Quasi-static plane-strain thermoelastic stresses in a traction-free annulus rb <= r <= R
/// (unloaded; Timoshenko & Goodier, "Theory of elasticity", Sect. 151, the thick cylinder)
/// whose temperature change is that of its wall r = rb held at dT from t = 0, S = E beta /
/// (1 - nu), beta the linear expansion (tools/borehole.py gives the infinite plate's,
/// R -> infinity):
///   sigma_rr = S / r^2 [(r^2 - rb^2) / (R^2 - rb^2) I(R) - I(r)],
///   sigma_tt = S / r^2 [(r^2 + rb^2) / (R^2 - rb^2) I(R) + I(r) - dT(r) r^2],
/// I(r) = int_rb^r dT(r') r' dr' (Pa, tension positive), dT and I the Stehfest inverses of
/// their transforms, q = sqrt(s / a): in an infinite medium (insulated = false)
///   dT K0(q r) / (s K0(q rb)),  dT (rb K1(q rb) - r K1(q r)) / (q s K0(q rb));
/// with the outer face r = R insulated (insulated = true: the annulus conducts alone, the
/// heat that would leave it kept in it), D = K0(q rb) I1(q R) + I0(q rb) K1(q R),
///   dT [K0(q r) I1(q R) + I0(q r) K1(q R)] / (s D),
///   dT [I1(q R) (rb K1(q rb) - r K1(q r)) + K1(q R) (r I1(q r) - rb I1(q rb))] / (q s D).
struct BoreholeThermoelastic {
  double rb = 0, R = 0, a = 1, dT = 0, S = 0;
  bool insulated = false;
  [[nodiscard]] double temperature_change(double r, double t) const {
    if (r <= rb) return dT;
    if (!insulated) return dT * borehole_wall_step(r, rb, a, t);
    return dT * stehfest_invert(
                    [&](double s) {
                      const double q = std::sqrt(s / a);
                      return annulus(q, r) / (s * annulus(q, rb));
                    },
                    t);
  }
  [[nodiscard]] double integral(double r, double t) const {
    if (r <= rb) return 0.0;
    return dT * stehfest_invert(
                    [&](double s) {
                      const double q = std::sqrt(s / a);
                      const double inner = rb * std::cyl_bessel_k(1.0, q * rb) - r * std::cyl_bessel_k(1.0, q * r);
                      if (!insulated) return inner / (q * s * std::cyl_bessel_k(0.0, q * rb));
                      return (std::cyl_bessel_i(1.0, q * R) * inner +
                              std::cyl_bessel_k(1.0, q * R) *
                                  (r * std::cyl_bessel_i(1.0, q * r) - rb * std::cyl_bessel_i(1.0, q * rb))) /
                             (q * s * annulus(q, rb));
                    },
                    t);
  }
  [[nodiscard]] double srr(double r, double t) const {
    return S / (r * r) * ((r * r - rb * rb) / (R * R - rb * rb) * integral(R, t) - integral(r, t));
  }
  [[nodiscard]] double stt(double r, double t) const {
    return S / (r * r) *
           ((r * r + rb * rb) / (R * R - rb * rb) * integral(R, t) + integral(r, t) - temperature_change(r, t) * r * r);
  }

 private:
  /// K0(q x) I1(q R) + I0(q x) K1(q R): the insulated annulus's radial solution (zero slope
  /// at R); at x = rb it is D.
  [[nodiscard]] double annulus(double q, double x) const {
    return std::cyl_bessel_k(0.0, q * x) * std::cyl_bessel_i(1.0, q * R) +
           std::cyl_bessel_i(0.0, q * x) * std::cyl_bessel_k(1.0, q * R);
  }
};

/// The pore-pressure change around a borehole of radius rb whose wall is cooled (held at
/// dT from t = 0) and drained (p = p_0 there), in an infinite, saturated, plane-strain
/// thermoporoelastic medium (McTigue 1986; the structure of the wellbore solutions of Li,
/// Cui & Roegiers 1998): heat conducts on its own (diffusivity a), the displacement is
/// irrotational, so (lambda + 2G) eps = alpha p + 3 K beta dT, and the fluid balance
/// (1/M) dp/dt + alpha d eps/dt - beta_z dT/dt = (k / mu) lap p becomes
///   S' dp/dt = (k / mu) lap p + B' dT/dt,  S' = 1/M + alpha^2 / (lambda + 2G),
///   B' = beta_z - alpha 3 K beta / (lambda + 2G),
/// with the Laplace solution p = D dT [K0(q_T r) / K0(q_T rb) - K0(q_p r) / K0(q_p rb)] / s,
/// D = B' / (S' - (k / mu) / a), q_T = sqrt(s / a), q_p = sqrt(s S' mu / k).
struct BoreholeThermoporoelastic {
  double rb = 0, a = 1, dT = 0;
  double storage = 0;   // S' (1/Pa)
  double source = 0;    // B' (1/K)
  double mobility = 0;  // k / mu (m^2 / (Pa s))
  [[nodiscard]] double pore_pressure(double r, double t) const {
    const double D = source / (storage - mobility / a);
    return D * dT * stehfest_invert(
                        [&](double s) {
                          const double qt = std::sqrt(s / a), qp = std::sqrt(s * storage / mobility);
                          return (std::cyl_bessel_k(0.0, qt * r) / std::cyl_bessel_k(0.0, qt * rb) -
                                  std::cyl_bessel_k(0.0, qp * r) / std::cyl_bessel_k(0.0, qp * rb)) /
                                 s;
                        },
                        t);
  }
};

}  // namespace htmsph::reference
