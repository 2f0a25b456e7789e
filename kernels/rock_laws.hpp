#pragma once
// Material laws of fractured rock (the paper's Sect. 2.1, Eqs. 1-10; PAPER-NOTES, "Seepage
// and permeability"): water viscosity with temperature, hydraulic conductivity of the
// storage and damage domains with stress, pore pressure and temperature, the damage
// interpolation, and the damage-dependent thermal conductivity. Pure functions of scalars;
// no engine header. Conventions: stress tension positive (Pa), pore pressure p positive in
// compression of the fluid (Pa), temperature Theta in degC, kinematic viscosity u (m^2/s),
// hydraulic conductivity kappa (m/s). docs/SEEPAGE.md and docs/HEAT.md hold the choices.
#include <cstdint>

namespace htmsph::rock {

/// Eq. 5 (the Helmholtz formula for pure water, 0-100 degC):
///   u(Theta) = 1.775e-6 / (1 + 0.033 Theta + 0.000221 Theta^2)   (m^2/s, Theta in degC).
/// u(0) = 1.775e-6, u(20) = 1.015e-6, u(25) = 0.904e-6, u(100) = 0.273e-6 m^2/s.
[[nodiscard]] double water_kinematic_viscosity(double theta);

/// Eq. 6: kappa(Theta) / kappa(Theta0) = u(Theta0) / u(Theta)
///   = (1 + 0.033 Theta + 0.000221 Theta^2) / (1 + 0.033 Theta0 + 0.000221 Theta0^2).
[[nodiscard]] double viscosity_ratio(double theta, double theta0);

/// The damage-domain weight chi_d of Eq. 1: 0 for D < c1, (D - c1) / (c2 - c1) for
/// c1 <= D < c2, 1 for D >= c2 (a step at c1 when c1 = c2); chi_s = 1 - chi_d.
[[nodiscard]] double damage_weight(double D, double c1, double c2);

/// The compressive mean effective stress of Eq. 4 (PAPER-NOTES: the factor must lower the
/// conductivity under compression): sigma'_m = -(sxx + syy + szz) / 3 - alpha p   (Pa),
/// stress tension positive, so sigma'_m > 0 in compression.
[[nodiscard]] double compressive_mean_effective_stress(double sxx, double syy, double szz,
                                                       double p, double alpha);

/// H' of Eq. 4: H' = E / (3 (1 - 2 nu)), the drained bulk modulus (Pa). With it the
/// exponent's alpha = E / (3 (1 - 2 nu) H') is exactly 1.
[[nodiscard]] double bulk_modulus(double youngs_modulus, double poisson_ratio);

/// The stress factor of Eqs. 4 and 7: exp(-a sigma'_m / H') with the coupling parameter a
/// (-), sigma'_m from compressive_mean_effective_stress (Pa) and H' (Pa).
[[nodiscard]] double stress_factor(double a, double sigma_m, double H_prime);

/// Eq. 4, storage domain, without the stress factor (the cubic law for a fracture set of
/// density lambda and aperture b0): kappa_s = g lambda b0^3 / (24 u)   (m/s);
/// g (m/s^2), lambda (1/m), b0 (m), u (m^2/s). With u = u(0) this is Eq. 7's
/// g lambda b0^3 / 4.26e-5 (4.26e-5 = 24 x 1.775e-6).
[[nodiscard]] double storage_conductivity(double g, double fracture_density, double aperture,
                                          double u);

/// Eq. 4, damage domain, without the stress factor (the cubic law of one fracture of
/// aperture b0): kappa_d = g b0^2 / (12 u)   (m/s); Eq. 7's g b0^2 / 2.13e-5 at u = u(0).
[[nodiscard]] double damage_conductivity(double g, double aperture, double u);

/// The stress-temperature permeability law of one material (Eqs. 2, 4, 6, 7): the two
/// domains' conductivities at the reference temperature theta0 and zero effective stress,
/// scaled per particle by the same factor
///   kappa_x(sigma, p, Theta) = kappa_x(Theta0) u(Theta0) / u(Theta) exp(-a sigma'_m / H'),
/// x = s, d; then Eq. 2: kappa = chi_s kappa_s + chi_d kappa_d. Theta is taken within
/// [theta_min, theta_max] = [0, 100] degC, the range of Eq. 5 (outside it the formula's
/// denominator falls to zero at -42 degC).
struct PermeabilityLaw {
  double kappa_s0 = 0;        // storage domain at theta0, zero stress (m/s)
  double kappa_d0 = 0;        // damage domain at theta0, zero stress (m/s)
  double theta0 = 0;          // reference temperature (degC)
  double a = 0;               // stress coupling parameter (-); 0: no stress dependence
  double H_prime = 0;         // E / (3 (1 - 2 nu)) (Pa); needed when a != 0
  double alpha = 1;           // the exponent's effective stress coefficient (exactly 1, Eq. 4)
  double c1 = 0.5, c2 = 0.5;  // Eq. 1 damage limits
  static constexpr double theta_min = 0, theta_max = 100;  // degC, Eq. 5's range

  /// u(theta0) / u(Theta) exp(-a sigma'_m / H') for the stress (Pa), p (Pa), Theta (degC).
  [[nodiscard]] double factor(double sxx, double syy, double szz, double p,
                              double theta) const;
  /// Eq. 2 with Eq. 7: the conductivity of a particle with damage D (m/s).
  [[nodiscard]] double conductivity(double D, double sxx, double syy, double szz, double p,
                                    double theta) const;
  /// The damage-domain value alone (m/s): what a broken link carries (docs/SEEPAGE.md).
  [[nodiscard]] double damage_domain(double sxx, double syy, double szz, double p,
                                     double theta) const;
};

/// Eqs. 8-9: the thermal conductivity of a particle with damage D,
///   lambda^t = chi_s lambda_s + chi_d lambda_d   (W/(m K)),
/// lambda_s the storage (intact, mixture) value, lambda_d the damage domain's (the paper: 0,
/// a failed particle insulates; Eq. 9). The link value (Eq. 10) is the link mean of the
/// two ends' lambda^t (kernels/diffusion.hpp, link_conductivity).
[[nodiscard]] double damaged_thermal_conductivity(double lambda_s, double lambda_d, double D,
                                                  double c1, double c2);

}  // namespace htmsph::rock
