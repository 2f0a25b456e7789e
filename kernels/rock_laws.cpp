#include "kernels/rock_laws.hpp"

#include <algorithm>
#include <cmath>

namespace htmsph::rock {

namespace {

// 1 + 0.033 Theta + 0.000221 Theta^2 (Eq. 5's denominator, -).
double helmholtz(double theta) { return 1.0 + theta * (0.033 + 0.000221 * theta); }

}  // namespace

double water_kinematic_viscosity(double theta) { return 1.775e-6 / helmholtz(theta); }

double viscosity_ratio(double theta, double theta0) {
  return helmholtz(theta) / helmholtz(theta0);
}

double damage_weight(double D, double c1, double c2) {
  if (D < c1) return 0.0;
  if (D >= c2 || c2 <= c1) return 1.0;
  return (D - c1) / (c2 - c1);
}

double compressive_mean_effective_stress(double sxx, double syy, double szz, double p,
                                         double alpha) {
  return -(sxx + syy + szz) / 3.0 - alpha * p;
}

double bulk_modulus(double youngs_modulus, double poisson_ratio) {
  return youngs_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio));
}

double stress_factor(double a, double sigma_m, double H_prime) {
  if (a == 0) return 1.0;
  return std::exp(-a * sigma_m / H_prime);
}

double storage_conductivity(double g, double fracture_density, double aperture, double u) {
  return g * fracture_density * aperture * aperture * aperture / (24.0 * u);
}

double damage_conductivity(double g, double aperture, double u) {
  return g * aperture * aperture / (12.0 * u);
}

double PermeabilityLaw::factor(double sxx, double syy, double szz, double p,
                               double theta) const {
  const double t = std::clamp(theta, theta_min, theta_max);
  const double s = compressive_mean_effective_stress(sxx, syy, szz, p, alpha);
  return viscosity_ratio(t, theta0) * stress_factor(a, s, H_prime);
}

double PermeabilityLaw::conductivity(double D, double sxx, double syy, double szz, double p,
                                     double theta) const {
  const double chi = damage_weight(D, c1, c2);
  return ((1.0 - chi) * kappa_s0 + chi * kappa_d0) * factor(sxx, syy, szz, p, theta);
}

double PermeabilityLaw::damage_domain(double sxx, double syy, double szz, double p,
                                      double theta) const {
  return kappa_d0 * factor(sxx, syy, szz, p, theta);
}

double damaged_thermal_conductivity(double lambda_s, double lambda_d, double D, double c1,
                                    double c2) {
  const double chi = damage_weight(D, c1, c2);
  return (1.0 - chi) * lambda_s + chi * lambda_d;
}

}  // namespace htmsph::rock
