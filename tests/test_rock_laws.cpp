// The material laws of kernels/rock_laws.hpp (the paper's Eqs. 1-10) against hand values,
// and their hooks: the seepage conductivity (engine/sim/seepage.cpp, permeability_law =
// "stress_temperature"), the damage-dependent thermal conductivity (engine/sim/thermal.cpp)
// and the scene keys' checks. Hand values are worked out in the comments; tolerances are
// relative 1e-12 unless said otherwise (the laws are closed formulas).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/scene/load.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"
#include "kernels/rock_laws.hpp"
#include "tests/sim_test_support.hpp"

using namespace htmsph;
using namespace htmsph::test;

namespace {

constexpr double g0 = 9.80665;  // m/s^2
constexpr double rel = 1e-12;

void expect_rel(double got, double want, double tol = rel) {
  EXPECT_NEAR(got, want, tol * std::abs(want)) << "got " << got << " want " << want;
}

}  // namespace

// Eq. 5 at 0, 20, 25 and 100 degC: u = 1.775e-6 / (1 + 0.033 T + 0.000221 T^2).
//   T = 20: 1 + 0.66 + 0.0884 = 1.7484;   T = 25: 1 + 0.825 + 0.138125 = 1.963125;
//   T = 100: 1 + 3.3 + 2.21 = 6.51.
// The PAPER-NOTES constants: 24 u(0) = 4.26e-5, 12 u(0) = 2.13e-5 (Eq. 7); the tables'
// "0.9e-6 at 20 degC" is u(25).
TEST(RockLaws, WaterViscosityHelmholtz) {
  expect_rel(rock::water_kinematic_viscosity(0), 1.775e-6);
  expect_rel(rock::water_kinematic_viscosity(20), 1.775e-6 / 1.7484);
  expect_rel(rock::water_kinematic_viscosity(25), 1.775e-6 / 1.963125);
  expect_rel(rock::water_kinematic_viscosity(100), 1.775e-6 / 6.51);
  expect_rel(24 * rock::water_kinematic_viscosity(0), 4.26e-5);
  expect_rel(12 * rock::water_kinematic_viscosity(0), 2.13e-5);
  EXPECT_NEAR(rock::water_kinematic_viscosity(25), 0.9e-6, 0.005e-6);
  EXPECT_NEAR(rock::water_kinematic_viscosity(20), 1.015e-6, 0.001e-6);
  // Eq. 6: the ratio u(T0) / u(T), 25 -> 100 degC: 6.51 / 1.963125.
  expect_rel(rock::viscosity_ratio(100, 25), 6.51 / 1.963125);
  expect_rel(rock::viscosity_ratio(25, 25), 1.0);
  EXPECT_LT(rock::water_kinematic_viscosity(60), rock::water_kinematic_viscosity(40));
}

// Eq. 4's pieces: H' = E / (3 (1 - 2 nu)) = 37.5 GPa / 1.5 = 25 GPa; the compressive mean
// effective stress of sigma = (-10, -20, -6) MPa, p = 2 MPa, alpha = 1:
// 36/3 - 2 = 10 MPa; the factor exp(-a sigma'_m / H') with a = 2: exp(-8e-4). Tension
// and pore pressure raise it, compression lowers it.
TEST(RockLaws, StressFactor) {
  expect_rel(rock::bulk_modulus(37.5e9, 0.25), 25e9);
  expect_rel(rock::compressive_mean_effective_stress(-10e6, -20e6, -6e6, 2e6, 1.0), 10e6);
  expect_rel(rock::stress_factor(2.0, 10e6, 25e9), std::exp(-8e-4));
  EXPECT_EQ(rock::stress_factor(0.0, 10e6, 0.0), 1.0);  // a = 0: no H' needed
  EXPECT_LT(rock::stress_factor(2.0, 10e6, 25e9), 1.0);   // compression closes
  EXPECT_GT(rock::stress_factor(2.0, -5e6, 25e9), 1.0);   // tension opens
  const double sm = rock::compressive_mean_effective_stress(-10e6, -10e6, -10e6, 4e6, 1.0);
  EXPECT_GT(rock::stress_factor(2.0, sm, 25e9), rock::stress_factor(2.0, 10e6, 25e9));
}

// The cubic laws of Eq. 4 and their Eq. 7 forms at 0 degC: lambda = 10 1/m, b0 = 0.1 mm:
//   kappa_s = g lambda b0^3 / (24 u(0)) = 9.80665 x 10 x 1e-12 / 4.26e-5 = 2.30203e-6 m/s,
//   kappa_d = g b0^2 / (12 u(0)) = 9.80665e-8 / 2.13e-5 = 4.60406e-3 m/s;
// at 25 degC both times 1.963125 (Eq. 7's numerator polynomial).
TEST(RockLaws, CubicLawsMatchEquation7) {
  const double u0 = rock::water_kinematic_viscosity(0);
  expect_rel(rock::storage_conductivity(g0, 10, 1e-4, u0), g0 * 10 * 1e-12 / 4.26e-5);
  expect_rel(rock::damage_conductivity(g0, 1e-4, u0), g0 * 1e-8 / 2.13e-5);
  EXPECT_NEAR(rock::storage_conductivity(g0, 10, 1e-4, u0), 2.30203e-6, 1e-11);
  EXPECT_NEAR(rock::damage_conductivity(g0, 1e-4, u0), 4.60406e-3, 1e-8);
  const double u25 = rock::water_kinematic_viscosity(25);
  expect_rel(rock::damage_conductivity(g0, 1e-4, u25), 1.963125 * g0 * 1e-8 / 2.13e-5);
}

// The law of Eqs. 2, 6, 7 from reference values (the tables' form): kappa_s(25 degC) =
// 3.0e-9 m/s, kappa_d = 3.0e-6 m/s; at 50 degC times (1 + 1.65 + 0.5525) / 1.963125; with
// D >= c2 the damage value; the ramp between; a = 2, H' = 25 GPa, sigma'_m = 10 MPa:
// times exp(-8e-4). Temperatures outside [0, 100] degC are taken at the ends.
TEST(RockLaws, PermeabilityLawReferenceForm) {
  rock::PermeabilityLaw law;
  law.kappa_s0 = 3.0e-9;
  law.kappa_d0 = 3.0e-6;
  law.theta0 = 25;
  law.c1 = 0.2;
  law.c2 = 0.6;
  expect_rel(law.conductivity(0, 0, 0, 0, 0, 25), 3.0e-9);
  const double r50 = 3.2025 / 1.963125;
  expect_rel(law.conductivity(0, 0, 0, 0, 0, 50), 3.0e-9 * r50);
  expect_rel(law.conductivity(0.7, 0, 0, 0, 0, 50), 3.0e-6 * r50);
  expect_rel(law.conductivity(0.4, 0, 0, 0, 0, 25), 0.5 * (3.0e-9 + 3.0e-6));
  expect_rel(law.damage_domain(0, 0, 0, 0, 50), 3.0e-6 * r50);
  expect_rel(law.conductivity(0, 0, 0, 0, 0, 150), law.conductivity(0, 0, 0, 0, 0, 100));
  expect_rel(law.conductivity(0, 0, 0, 0, 0, -60), law.conductivity(0, 0, 0, 0, 0, 0));
  law.a = 2;
  law.H_prime = 25e9;
  expect_rel(law.conductivity(0, -10e6, -20e6, -6e6, 2e6, 25), 3.0e-9 * std::exp(-8e-4));
  // Eq. 1's step at c1 = c2 = 0.5 (the paper).
  law.c1 = law.c2 = 0.5;
  expect_rel(law.conductivity(0.49, 0, 0, 0, 0, 25), 3.0e-9);
  expect_rel(law.conductivity(0.5, 0, 0, 0, 0, 25), 3.0e-6);
}

// Eqs. 8-9: lambda^t = chi_s lambda_s + chi_d lambda_d; the paper's lambda_d = 0 with
// c1 = c2 = 0.5: 2.78 W/(m K) below D = 0.5, 0 from it; a ramp c1 = 0.2, c2 = 0.6 with
// lambda_d = 1: at D = 0.3, 0.75 x 2.78 + 0.25 x 1.
TEST(RockLaws, DamagedThermalConductivity) {
  expect_rel(rock::damaged_thermal_conductivity(2.78, 0.0, 0.4, 0.5, 0.5), 2.78);
  EXPECT_EQ(rock::damaged_thermal_conductivity(2.78, 0.0, 0.5, 0.5, 0.5), 0.0);
  EXPECT_EQ(rock::damaged_thermal_conductivity(2.78, 0.0, 1.0, 0.5, 0.5), 0.0);
  expect_rel(rock::damaged_thermal_conductivity(2.78, 1.0, 0.3, 0.2, 0.6), 0.75 * 2.78 + 0.25);
  EXPECT_EQ(rock::damage_weight(0.1, 0.2, 0.6), 0.0);
  expect_rel(rock::damage_weight(0.5, 0.2, 0.6), 0.75);
  EXPECT_EQ(rock::damage_weight(0.6, 0.2, 0.6), 1.0);
}

namespace {

// A small seepage + heat + mechanics + fracture block (every hook present), 0.2 m x 0.1 m.
std::string hook_scene(const std::string& material_extra, const std::string& seepage_extra,
                       bool mechanics = true) {
  std::string s = R"x(
[domain]
origin = [0.0, 0.0]
width = 0.2
height = 0.1
[discretisation]
spacing = 0.01
support_factor = 3.015
[materials.rock]
density = "2600 kg/m^3"
specific_heat = "790 J/(kg K)"
thermal_conductivity = "2.78 W/(m K)"
porosity = 0.01
hydraulic_conductivity = "3.0e-9 m/s"
)x";
  if (mechanics) {
    s += R"x(youngs_modulus = "37.5 GPa"
poisson_ratio = 0.25
tensile_strength = "5 MPa"
cohesion = "10 MPa"
friction_angle = "30 deg"
)x";
  }
  s += material_extra + "[physics]\nheat = true\nseepage = true\n";
  if (mechanics) s += "mechanics = true\nfracture = true\n";
  s += "[heat]\nmethod = \"implicit\"\n[seepage]\nmethod = \"implicit\"\n" + seepage_extra + R"x(
[initial]
temperature = 50.0
[[stage]]
name = "flow"
kind = "steady_flow"
steps = 1
dt = 1.0
[output]
fields = ["p"]
every = 1000000
)x";
  return s;
}

// Remove the first occurrence of `what` from `s` (it must be there).
void drop(std::string& s, const std::string& what) {
  const std::size_t at = s.find(what);
  ASSERT_NE(at, std::string::npos) << what;
  s.erase(at, what.size());
}

}  // namespace

// The seepage hook: per particle kappa = 3e-9 u(25)/u(T) exp(-a sigma'_m / H') (Eqs. 6, 7)
// from each particle's T, stress and p; a damaged particle (D = 1) the damage-domain value
// kappa_d = g b0^2 / (12 u(T)) exp(...) from fracture_aperture = 0.1 mm. Tolerance 1e-12
// relative against the laws evaluated by hand formulas.
TEST(RockLawHooks, SeepageConductivityFromStressPressureTemperature) {
  auto sim = make(hook_scene("reference_temperature = 25.0\nfracture_aperture = \"0.1 mm\"\n"
                             "permeability_stress_coupling = 2.0\n",
                             "permeability_law = \"stress_temperature\"\n"));
  Particles& P = sim->mutable_state().particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    P.T[i] = 20 + 400 * P.X[i];  // 20 .. 100 degC
    P.sxx[i] = -10e6 * (1 + P.Y[i]);
    P.syy[i] = -20e6;
    P.szz[i] = -6e6;
    P.p[i] = 2e6 * P.X[i];
    P.D[i] = P.X[i] > 0.15 ? 1.0 : 0.0;
  }
  SeepageModel model(sim->scene(), sim->mutable_state());
  const double H = 37.5e9 / 1.5;
  double worst = 0;
  int damaged = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double sm = (10e6 * (1 + P.Y[i]) + 20e6 + 6e6) / 3 - P.p[i];
    const double T = P.T[i];
    const double poly = 1 + 0.033 * T + 0.000221 * T * T;
    const double f = poly / 1.963125 * std::exp(-2.0 * sm / H);
    const double want = P.D[i] >= 0.5 ? g0 * 1e-8 * poly / 2.13e-5 * std::exp(-2.0 * sm / H)
                                      : 3.0e-9 * f;
    damaged += P.D[i] >= 0.5;
    worst = std::max(worst, std::abs(P.kappa[i] - want) / want);
  }
  std::cout << "[rock laws] seepage hook: max relative error " << worst << " over " << P.n
            << " particles (" << damaged << " damaged)\n";
  EXPECT_GT(damaged, 0);
  EXPECT_LT(worst, 1e-12);
}

// The aperture-and-density form of the storage domain: kappa_s = g lambda b0^3 / (24 u(T))
// at zero stress (a = 0; no reference_temperature needed), heat and mechanics absent: T is
// the initial 50 degC. 1 + 1.65 + 0.5525 = 3.2025.
TEST(RockLawHooks, ApertureFormWithoutHeat) {
  std::string s = hook_scene("fracture_aperture = \"0.1 mm\"\nfracture_density = \"10 1/m\"\n",
                             "permeability_law = \"stress_temperature\"\n", false);
  drop(s, "hydraulic_conductivity = \"3.0e-9 m/s\"\n");
  drop(s, "heat = true\n");
  drop(s, "[heat]\nmethod = \"implicit\"\n");
  auto sim = make(s);
  const Particles& P = sim->state().particles;
  const double want = g0 * 10 * 1e-12 * 3.2025 / 4.26e-5;
  for (std::size_t i = 0; i < P.n; ++i) expect_rel(P.kappa[i], want);
}

// The thermal_permeability coupling term off (coupling "none", "HM", "TM"), heat running:
// the seepage does not see the temperature, kappa is the value at the reference
// temperature (Table 3's "kappa at 25 degC" for the paper's uncoupled runs, Fig. 30);
// on, the particle's T as above. Exact to 1e-12 relative.
TEST(RockLawHooks, TemperatureFactorOnlyWithThermalPermeability) {
  for (const bool on : {false, true}) {
    auto sim = make(hook_scene("reference_temperature = 25.0\n",
                               "permeability_law = \"stress_temperature\"\n" +
                                   std::string(on ? "" : "[coupling]\nthermal_permeability = false\n")));
    Particles& P = sim->mutable_state().particles;
    for (std::size_t i = 0; i < P.n; ++i) P.T[i] = 90;
    SeepageModel model(sim->scene(), sim->mutable_state());
    const double poly90 = 1 + 0.033 * 90 + 0.000221 * 90 * 90;
    for (std::size_t i = 0; i < P.n; ++i) {
      expect_rel(P.kappa[i], on ? 3.0e-9 * poly90 / 1.963125 : 3.0e-9);
    }
  }
}

// The cubic law of Eq. 4 under the constant law: with hydraulic_conductivity (kappa_s) and
// fracture_aperture b0, the damage domain is g b0^2 / (12 u(Theta0)) at reference_temperature
// (u(25 degC) = 1.775e-6 / 1.963125 m^2/s, Eq. 5) whatever T is; D >= 0.5 is the damage domain
// (c1 = c2 = 0.5). Exact to 1e-12 relative.
TEST(RockLawHooks, CubicLawDamageDomainUnderTheConstantLaw) {
  auto sim = make(hook_scene("reference_temperature = 25.0\nfracture_aperture = \"1e-6 m\"\n", ""));
  Particles& P = sim->mutable_state().particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    P.T[i] = 90;
    P.D[i] = P.X[i] > 0.15 ? 1.0 : 0.0;
  }
  SeepageModel model(sim->scene(), sim->mutable_state());
  const double kd = g0 * 1e-12 / (12 * 1.775e-6 / 1.963125);
  int damaged = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    damaged += P.D[i] >= 0.5;
    expect_rel(P.kappa[i], P.D[i] >= 0.5 ? kd : 3.0e-9);
  }
  EXPECT_GT(damaged, 0);
  EXPECT_GT(kd / 3.0e-9, 100.0);  // a crack is a fast path (Sect. 3.2.1)
}

// The constant law keeps the material's kappa whatever T and the stress are.
TEST(RockLawHooks, ConstantLawIgnoresTemperature) {
  auto sim = make(hook_scene("", ""));
  Particles& P = sim->mutable_state().particles;
  for (std::size_t i = 0; i < P.n; ++i) P.T[i] = 90, P.sxx[i] = -50e6;
  SeepageModel model(sim->scene(), sim->mutable_state());
  for (std::size_t i = 0; i < P.n; ++i) EXPECT_DOUBLE_EQ(P.kappa[i], 3.0e-9);
}

// The heat hook: with fracture on, lambda_i = chi_s lambda_mix + chi_d lambda_d per heat
// update (Eqs. 8-9): particles with D >= 0.5 conduct damaged_thermal_conductivity (0 by
// default, Eq. 9; 0.5 W/(m K) here), the others the mixture 0.01 x 0.6 + 0.99 x 2.78.
TEST(RockLawHooks, ThermalConductivityFollowsDamage) {
  for (const bool given : {false, true}) {
    auto sim = make(hook_scene(given ? "damaged_thermal_conductivity = 0.5\n" : "", ""));
    Particles& P = sim->mutable_state().particles;
    ThermalModel model(sim->scene(), sim->mutable_state());
    const double mix = 0.01 * 0.6 + 0.99 * 2.78;
    for (std::size_t i = 0; i < P.n; ++i) expect_rel(model.conductivity()[i], mix);
    for (std::size_t i = 0; i < P.n; ++i) P.D[i] = P.X[i] < 0.05 ? 0.6 : 0.2;
    model.advance(1.0);
    for (std::size_t i = 0; i < P.n; ++i) {
      const double want = P.X[i] < 0.05 ? (given ? 0.5 : 0.0) : mix;
      EXPECT_DOUBLE_EQ(model.conductivity()[i], want) << i;
    }
  }
}

// The keys' checks: each bad combination is a SceneError naming the key and what is
// allowed.
TEST(RockLawHooks, SceneChecks) {
  const auto refused = [](const std::string& text, const std::string& expect) {
    test::expect_refused(text, expect);
  };
  const std::string law = "permeability_law = \"stress_temperature\"\n";
  // A law key under the constant law.
  refused(hook_scene("permeability_stress_coupling = 1.0\n", ""),
          "permeability_stress_coupling only with");
  // The aperture form under the constant law needs the temperature of its viscosity.
  refused(hook_scene("fracture_aperture = \"0.1 mm\"\n", ""), "reference_temperature");
  // Two values of one domain.
  refused(hook_scene("reference_temperature = 25.0\nfracture_density = \"10 1/m\"\n"
                     "fracture_aperture = \"0.1 mm\"\n", ""),
          "two values of the storage domain");
  refused(hook_scene("reference_temperature = 25.0\ndamaged_hydraulic_conductivity = "
                     "\"1e-7 m/s\"\nfracture_aperture = \"0.1 mm\"\n", ""),
          "two values of the damage domain");
  // The reference form needs its temperature.
  refused(hook_scene("", law), "reference_temperature");
  // The law with the explicit method.
  {
    std::string s = hook_scene("reference_temperature = 25.0\n", law);
    drop(s, "[seepage]\nmethod = \"implicit\"\n");
    s += "[seepage]\nmethod = \"explicit\"\n" + law;
    drop(s, law);  // the first, in the table dropped above
    refused(s, "method = \"implicit\" or \"steady\"");
  }
  // A stress coupling without mechanics.
  refused(hook_scene("reference_temperature = 25.0\npermeability_stress_coupling = 1.0\n", law,
                     false),
          "physics.mechanics = true");
  // resolve = "on_damage" only with the steady method.
  refused(hook_scene("", "resolve = \"on_damage\"\n"), "only with method = \"steady\"");
  refused(hook_scene("", "permeability_law = \"cubic\"\n"), "permeability_law");
  // reference_temperature outside Eq. 5's range.
  refused(hook_scene("reference_temperature = 120.0\n", law), "reference_temperature");
  EXPECT_NO_THROW((void)parse_scene(hook_scene("reference_temperature = 25.0\n", law), "ok.toml"));
}
