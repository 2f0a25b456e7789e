// Seepage (engine/sim/seepage.cpp on kernels/diffusion.hpp) end to end: validation against
// analytic solutions and the discrete properties. Each test names its reference and
// tolerance. Units: kappa = 1 m/s and S = n alpha_w rho_w g = 1 1/m, so D_h = 1 m^2/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scene/load.hpp"
#include "tests/sim_test_support.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/simulation.hpp"
#include "kernels/simd.hpp"

using namespace htmsph;
using namespace htmsph::test;

namespace {

constexpr double g0 = 9.80665;
constexpr double rho_g = 1000.0 * g0;  // Pa per m of head

std::string material(double kappa = 1.0) {
  // n alpha_w rho_w g = 1 (1/m): n = 0.5, alpha_w = 2 / (rho_w g).
  return "[materials.rock]\nporosity = 0.5\nhydraulic_conductivity = " + fmt(kappa) +
         "\nwater_density = 1000.0\nwater_compressibility = " + fmt(2.0 / rho_g) + "\n";
}

// The 1D strip of test_heat (L = 1 m, H = 0.5 m), left column at p1, else no flow.
std::string strip(double dx, const std::string& method, double duration, double stage_dt) {
  std::string s = R"(
title = "1D pressure diffusion"
[domain]
origin = [0.0, 0.0]
width = 1.0
height = 0.5
[discretisation]
spacing = )" + fmt(dx) + R"(
support_factor = 3.015
)" + material() + R"(
[physics]
seepage = true
[seepage]
method = ")" + method + R"("
[initial]
pore_pressure = 0.0
[[boundary]]
region = "left"
field = "pore_pressure"
value = 1.0
[[stage]]
name = "flow"
kind = "transient"
duration = )" + fmt(duration) + "\n";
  if (stage_dt > 0) s += "dt = " + fmt(stage_dt) + "\n";
  s += "[output]\nfields = [\"p\"]\nevery = 1000000\n";
  return s;
}

double erfc_error(const Simulation& sim, double t) {
  const Particles& P = sim.state().particles;
  return erfc_strip_error(P, P.p, sim.seepage()->fixed(), sim.scene().discretisation.spacing, t);
}

}  // namespace

// Terzaghi-like 1D pressure diffusion, D_h = 1: p / p1 = erfc(x / 2 sqrt(D t)) with the far
// face's images, at dx = L/100, t = 0.09 s (diffusion length 0.3 L). Tolerance 1% relative L2 (explicit at half
// the stable step; implicit backward Euler with dt = 1e-4 s).
TEST(Seepage, OneDimensionalTransientExplicitAndImplicit) {
  const double t = 0.09;
  for (const std::string method : {"explicit", "implicit"}) {
    auto sim = make(strip(0.01, method, t, method == "implicit" ? 1e-4 : 0.0));
    run(*sim, method);
    const double e = erfc_error(*sim, t);
    std::cout << "[seepage 1D] " << method << " L2 error " << e << "\n";
    EXPECT_LT(e, 0.01) << method;
  }
}

// The explicit strip under each run-time SIMD path (kernels/simd.hpp): its SIMD kernels are
// the explicit Laplacian and the Darcy velocity's gradient; after about 200 steps p and the
// Darcy velocity are bitwise the same on every path the build and CPU have.
TEST(Seepage, EveryRunTimeSimdPathGivesTheSameBits) {
  std::vector<double> first;
  for (const SimdPath path : simd_paths_available()) {
    const SimdPathScope scope(path);
    auto sim = make(strip(0.02, "explicit", 0.02, 0.0));
    run(*sim, std::string("paths_") + std::string(simd_path_name(path)));
    const Particles& P = sim->state().particles;
    std::vector<double> state(P.p);
    state.insert(state.end(), P.vwx.begin(), P.vwx.end());
    state.insert(state.end(), P.vwy.begin(), P.vwy.end());
    if (first.empty()) {
      first = state;
      EXPECT_GT(*std::max_element(P.vwx.begin(), P.vwx.end()), 0.0);
      continue;
    }
    ASSERT_EQ(state.size(), first.size());
    EXPECT_EQ(0, std::memcmp(state.data(), first.data(), state.size() * sizeof(double)))
        << simd_path_name(path) << " differs from scalar";
  }
}

// Explicit above its limit is refused, naming the limit dx^2 / (4 D_h).
TEST(Seepage, ExplicitAboveItsLimitIsRefused) {
  try {
    auto sim = make(strip(0.01, "explicit", 0.01, 0.0), {"seepage.dt=1e-3"});
    run(*sim, "refused");
    FAIL() << "explicit seepage above its limit ran";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("dx^2/(4 D_h) = 2.5e-05 s"), std::string::npos)
        << e.what();
  }
}

// Steady radial seepage to a hole held at p = 0 in a disc held at p0 on its outer ring:
// p(r) = p0 ln(r/a) / ln(b/a), with a and b equivalent radii (the least-squares fit of
// p against ln r; required within dx of the nominal radii). Tolerance 1% of p0 for
// a + 2 dx <= r <= b - 2 dx. One steady solve at the stage's first step.
TEST(Seepage, SteadyRadialFlowToAHole) {
  const double dx = 0.02, b0 = 1.0, a0 = 0.2, p0 = 1.0e6;
  std::string s = R"(
title = "radial seepage"
[domain]
origin = [-1.0, -1.0]
width = 2.0
height = 2.0
shape = "disc"
[[domain.hole]]
name = "well"
shape = "circle"
centre = [0.0, 0.0]
radius = )" + fmt(a0) + R"(
[discretisation]
spacing = )" + fmt(dx) + R"(
lattice = "hexagonal"
support_factor = 3.015
)" + material() + R"(
[physics]
seepage = true
[seepage]
method = "steady"
[initial]
pore_pressure = 0.0
)";
  for (const char* side : {"left", "right", "bottom", "top"}) {
    s += std::string("[[boundary]]\nregion = \"") + side +
         "\"\nfield = \"pore_pressure\"\nvalue = " + fmt(p0) + "\n";
  }
  s += R"([[boundary]]
region = "wall:well"
field = "pore_pressure"
value = 0.0
[[stage]]
name = "flow"
kind = "steady_flow"
steps = 3
dt = 1.0
[output]
fields = ["p"]
every = 1000000
)";
  auto sim = make(s);
  run(*sim, "radial");
  const Particles& P = sim->state().particles;
  const auto& fixed = sim->seepage()->fixed();
  EXPECT_EQ(sim->seepage()->stats().updates, 1);  // one solve, later steps do nothing
  double ra = 0, rb = 0;
  int na = 0, nb = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!fixed[i]) continue;
    const double r = std::hypot(P.X[i], P.Y[i]);
    if (P.p[i] == 0) ra += r, ++na;
    else rb += r, ++nb;
  }
  ASSERT_GT(na, 0);
  ASSERT_GT(nb, 0);
  const double am = ra / na, bm = rb / nb;  // mean radii of the fixed particles
  // The equivalent radii a, b: the least-squares line p = A + B ln r through the solution
  // over the compared range (p = 0 at r = a, p0 at r = b).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double r = std::hypot(P.X[i], P.Y[i]);
    if (r < a0 + 2 * dx || r > b0 - 2 * dx) continue;
    const double x = std::log(r);
    sx += x, sy += P.p[i], sxx += x * x, sxy += x * P.p[i], ++m;
  }
  const double B = (m * sxy - sx * sy) / (m * sxx - sx * sx), A = (sy - B * sx) / m;
  const double a = std::exp(-A / B), b = std::exp((p0 - A) / B);
  double worst = 0, worst_mean = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double r = std::hypot(P.X[i], P.Y[i]);
    if (r < a0 + 2 * dx || r > b0 - 2 * dx) continue;
    const double exact = p0 * std::log(r / a) / std::log(b / a);
    worst = std::max(worst, std::abs(P.p[i] - exact) / p0);
    const double exact_m = p0 * std::log(r / am) / std::log(bm / am);
    worst_mean = std::max(worst_mean, std::abs(P.p[i] - exact_m) / p0);
  }
  std::cout << "[seepage radial] equivalent a = " << a << " b = " << b << " (nominal " << a0
            << ", " << b0 << "): max error " << worst << " of p0; with the fixed particles' "
            << "mean radii a = " << am << " b = " << bm << ": " << worst_mean << "\n";
  EXPECT_NEAR(a, a0, dx);
  EXPECT_NEAR(b, b0, dx);
  EXPECT_LT(worst, 0.01);
}

// A closed domain (no fixed pressure, no flux) keeps its water: sum S V H is conserved to
// 1e-10 relative, explicit and implicit, from a non-uniform start.
TEST(Seepage, ClosedDomainConservesWater) {
  for (const std::string method : {"explicit", "implicit"}) {
    std::string s = strip(0.02, method, 0.01, method == "implicit" ? 1e-3 : 0.0);
    s.replace(s.find("[[boundary]]"), s.find("[[stage]]") - s.find("[[boundary]]"), "");
    auto sim = make(s, {"seepage.tolerance=1e-15"});
    Particles& P = sim->mutable_state().particles;
    for (std::size_t i = 0; i < P.n; ++i) P.p[i] = rho_g * (1 + std::sin(7 * P.X[i]) * P.Y[i]);
    SeepageModel model(sim->scene(), sim->mutable_state());
    model.begin_stage(0);
    const double w0 = model.water_content();
    for (int k = 0; k < 20; ++k) model.advance(method == "implicit" ? 1e-3 : 5e-5);
    const double w1 = model.water_content();
    std::cout << "[seepage closed] " << method << " relative change " << (w1 - w0) / w0 << "\n";
    EXPECT_NEAR(w1, w0, 1e-10 * std::abs(w0)) << method;
  }
}

// Eq. 1: kappa = (1 - chi) kappa_s + chi kappa_d, chi the ramp of D between c1 and c2
// (a step when c1 = c2); kappa_d defaults to kappa_s.
TEST(Seepage, DamageInterpolation) {
  Material m;
  m[Prop::porosity] = 0.1;
  m[Prop::hydraulic_conductivity] = 1e-9;
  m[Prop::damaged_hydraulic_conductivity] = 1e-5;
  m[Prop::damage_lower] = 0.2;
  m[Prop::damage_upper] = 0.6;
  const SeepageMaterial s = seepage_material(m, Physics{});
  EXPECT_DOUBLE_EQ(s.conductivity(0.0), 1e-9);
  EXPECT_DOUBLE_EQ(s.conductivity(0.1), 1e-9);
  EXPECT_DOUBLE_EQ(s.conductivity(0.7), 1e-5);
  EXPECT_DOUBLE_EQ(s.conductivity(1.0), 1e-5);
  EXPECT_NEAR(s.conductivity(0.4), 0.5 * (1e-9 + 1e-5), 1e-20);
  EXPECT_NEAR(s.conductivity(0.3), 0.75 * 1e-9 + 0.25 * 1e-5, 1e-20);
  EXPECT_DOUBLE_EQ(damage_fraction(0.49, 0.5, 0.5), 0.0);  // the step
  EXPECT_DOUBLE_EQ(damage_fraction(0.5, 0.5, 0.5), 1.0);
  m[Prop::damaged_hydraulic_conductivity].reset();
  EXPECT_DOUBLE_EQ(seepage_material(m, Physics{}).conductivity(1.0), 1e-9);
  // From a permeability: kappa = k rho_w g / mu.
  Material k;
  k[Prop::porosity] = 0.1;
  k[Prop::permeability] = 1e-15;
  EXPECT_NEAR(seepage_material(k, Physics{}).kappa_s, 1e-15 * 1000 * g0 / 1e-3, 1e-20);
  // Storage S = n alpha_w rho_w g with the defaults.
  EXPECT_NEAR(seepage_material(k, Physics{}).storage, 0.1 * 4.4e-10 * 1000 * g0, 1e-18);
}

// Darcy velocity of a linear head H = 0.3 x - 0.7 y + 2: vw = -kappa grad H at every
// particle, interior and boundary (corrected gradient), to 1e-10; gravity on: the head
// includes the elevation.
TEST(Seepage, DarcyVelocityOfALinearHeadIsExact) {
  for (const bool gravity : {false, true}) {
    std::string s = strip(0.05, "implicit", 0.01, 1e-3);
    s.replace(s.find("[[boundary]]"), s.find("[[stage]]") - s.find("[[boundary]]"), "");
    if (gravity) s.replace(s.find("seepage = true"), 14, "seepage = true\ngravity = [0.0, -9.80665]");
    s = s.replace(s.find("hydraulic_conductivity = 1"), 26, "hydraulic_conductivity = 2.5");
    auto sim = make(s);
    Particles& P = sim->mutable_state().particles;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double H = 0.3 * P.X[i] - 0.7 * P.Y[i] + 2;
      P.p[i] = rho_g * (H - (gravity ? P.Y[i] : 0.0));
    }
    SeepageModel model(sim->scene(), sim->mutable_state());
    double worst = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      worst = std::max(worst, std::abs(P.vwx[i] + 2.5 * 0.3));
      worst = std::max(worst, std::abs(P.vwy[i] - 2.5 * 0.7));
      EXPECT_DOUBLE_EQ(P.kappa[i], 2.5);
    }
    std::cout << "[seepage darcy] gravity " << gravity << ": max |vw + kappa grad H| " << worst
              << " m/s\n";
    EXPECT_LT(worst, 1e-10);
  }
}

// A maximum principle with a conductivity contrast of 1e6 (the heat suite's
// MaximumPrincipleWithContrast for water): p fixed at 0 and 1 MPa on the left and right,
// kappa = 1e-6 m/s on the left half and 1 m/s on the right (harmonic link mean), start at
// 0.5 MPa; every p stays in [0, 1 MPa] within 1e-6 Pa (1e-12 relative: the p -> H -> p
// round trip), explicit, implicit and steady.
TEST(Seepage, MaximumPrincipleWithContrast) {
  const double p1 = 1.0e6;
  std::string base = R"(
[domain]
origin = [0.0, 0.0]
width = 0.4
height = 0.1
[discretisation]
spacing = 0.01
support_factor = 3.015
[[region]]
name = "open"
shape = "box"
min = [0.2, -1.0]
max = [1.0, 1.0]
)" + material(1e-6) + R"(
[materials.fast]
region = "open"
hydraulic_conductivity = 1.0
[physics]
seepage = true
[initial]
pore_pressure = 5.0e5
[[boundary]]
region = "left"
field = "pore_pressure"
value = 0.0
[[boundary]]
region = "right"
field = "pore_pressure"
value = )" + fmt(p1) + R"(
[[stage]]
name = "run"
kind = "transient"
steps = 300
[output]
fields = ["p"]
every = 1000000
)";
  for (const std::string method : {"explicit", "implicit", "steady"}) {
    std::string seep = "[seepage]\nmethod = \"" + method + "\"\nlink_mean = \"harmonic\"\n";
    if (method != "explicit") seep += "dt = 0.01\n";
    auto sim = make(base + seep);
    run(*sim, "maxp_" + method);
    const Particles& P = sim->state().particles;
    const auto& fixed = sim->seepage()->fixed();
    double lo = INFINITY, hi = -INFINITY, moved = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      lo = std::min(lo, P.p[i]), hi = std::max(hi, P.p[i]);
      if (!fixed[i]) moved = std::max(moved, std::abs(P.p[i] - 5.0e5));
    }
    std::cout << "[seepage] contrast 1e6 " << method << ": p in [" << lo << ", " << hi
              << "] Pa; free particles moved up to " << moved << " Pa\n";
    EXPECT_GE(lo, -1e-6) << method;
    EXPECT_LE(hi, p1 + 1e-6) << method;
    EXPECT_GT(moved, 1e4) << method;  // it did flow
  }
}

namespace {

// A strip with mechanics and fracture (so that D and the link state exist), steady seepage
// between p = 1 MPa on the left and 0 on the right; kappa_d = 100 kappa_s.
std::string damage_strip(const std::string& resolve) {
  return R"x(
[domain]
origin = [0.0, 0.0]
width = 0.4
height = 0.1
[discretisation]
spacing = 0.01
support_factor = 3.015
)x" + material(1.0) + R"x(damaged_hydraulic_conductivity = 100.0
density = "2600 kg/m^3"
youngs_modulus = "37.5 GPa"
poisson_ratio = 0.25
tensile_strength = "5 MPa"
cohesion = "10 MPa"
friction_angle = "30 deg"
[physics]
mechanics = true
fracture = true
seepage = true
[seepage]
method = "steady"
resolve = ")x" + resolve + R"x("
[initial]
pore_pressure = 0.0
[[boundary]]
region = "left"
field = "pore_pressure"
value = 1.0e6
[[boundary]]
region = "right"
field = "pore_pressure"
value = 0.0
[[stage]]
name = "flow"
kind = "steady_flow"
steps = 1
dt = 1.0
[output]
fields = ["p"]
every = 1000000
)x";
}

}  // namespace

// [seepage] resolve = "on_damage": a steady stage solves again when the conductivity field
// has changed since its latest solve, here damage D = 1 given to the particles with
// 0.1 < x < 0.2 m (kappa 1 -> 100 m/s), then one link broken by hand; updates without a
// change do not solve. The re-solved p equals a fresh steady solve of the damaged state to
// 1e-6 of p1 (the CG tolerance, 1e-10, on each), and differs from the undamaged solution
// by more than 10% of p1 somewhere. With resolve = "once" the field stays as first solved.
TEST(Seepage, SteadyResolvesOnDamage) {
  for (const std::string resolve : {"on_damage", "once"}) {
    auto sim = make(damage_strip(resolve));
    SimState& st = sim->mutable_state();
    Particles& P = st.particles;
    SeepageModel model(sim->scene(), st);
    model.begin_stage(0);
    model.update(1.0);
    model.update(1.0);  // nothing changed: no solve
    EXPECT_EQ(model.stats().updates, 1) << resolve;
    const std::vector<double> intact_p = P.p;
    for (std::size_t i = 0; i < P.n; ++i) P.D[i] = P.X[i] > 0.1 && P.X[i] < 0.2 ? 1.0 : 0.0;
    model.update(1.0);
    const bool again = resolve == "on_damage";
    EXPECT_EQ(model.stats().updates, again ? 2 : 1) << resolve;
    double moved = 0;
    for (std::size_t i = 0; i < P.n; ++i) moved = std::max(moved, std::abs(P.p[i] - intact_p[i]));
    // A fresh model solving the damaged state from scratch.
    const std::vector<double> resolved = P.p;
    P.p.assign(P.n, 0.0);
    SeepageModel fresh(sim->scene(), st);
    fresh.begin_stage(0);
    fresh.update(1.0);
    double diff = 0;
    for (std::size_t i = 0; i < P.n; ++i) diff = std::max(diff, std::abs(resolved[i] - P.p[i]));
    std::cout << "[seepage] resolve " << resolve << ": after damage max |p - p_intact| = "
              << moved << " Pa, max |p - p_fresh| = " << diff << " Pa\n";
    if (again) {
      EXPECT_GT(moved, 1e5);
      EXPECT_LT(diff, 1.0);
      // A broken link alone changes the field too (it carries kappa_d); then nothing.
      st.links.intact[st.links.offsets[P.n / 2]] = 0;
      model.update(1.0);
      EXPECT_EQ(model.stats().updates, 3);
      model.update(1.0);
      EXPECT_EQ(model.stats().updates, 3);
    } else {
      EXPECT_EQ(moved, 0.0);
      EXPECT_GT(diff, 1e5);
    }
  }
}

// ---------------------------------------------------------------- thermo-osmosis (Soret)
namespace {

// A strip 1 m x 0.3 m, T held at 0 (left) and 100 degC (right), the head held at 0 on both
// ends; D_Theta = d_left on the left half and d_right on the right. Stage 1 solves the
// steady temperature, stage 2 the steady head with that temperature.
std::string soret_strip(const std::string& d_left, const std::string& d_right) {
  return R"(
title = "thermo-osmosis in a strip"
[domain]
origin = [0.0, 0.0]
width = 1.0
height = 0.3
[discretisation]
spacing = 0.02
[[region]]
name = "left_half"
shape = "box"
min = [0.0, 0.0]
max = [0.5, 0.3]
[materials.rock]
density = 1000.0
specific_heat = 1.0
thermal_conductivity = 1.0
porosity = 0.1
hydraulic_conductivity = 1e-6
soret_coefficient = )" + d_right + R"(
[materials.osmotic]
region = "left_half"
soret_coefficient = )" + d_left + R"(
[physics]
seepage = true
heat = true
[heat]
method = "steady"
correction = true
[seepage]
method = "steady"
correction = true
[[boundary]]
region = "left"
field = "temperature"
value = 0.0
[[boundary]]
region = "right"
field = "temperature"
value = 100.0
[[boundary]]
region = "left"
field = "head"
value = 0.0
[[boundary]]
region = "right"
field = "head"
value = 0.0
[[stage]]
name = "temperature"
kind = "steady_flow"
dt = 1.0
steps = 1
[[stage]]
name = "flow"
kind = "steady_flow"
dt = 1.0
steps = 1
)";
}

}  // namespace

// Reference: with a uniform D_Theta and a linear temperature the thermo-osmotic flux is
// divergence-free, so the head stays 0 and the Darcy velocity is v = -D_Theta dT/dx
// (Eq. 11 in head form). Tolerance: 1e-6 m on the head (against the 0.5 m of the two-
// material case below) and 0.5% on the velocity away from the held columns.
TEST(Seepage, ThermoOsmosisOfALinearTemperatureIsUniform) {
  auto sim = make(soret_strip("\"2e-8 m^2/(s K)\"", "\"2e-8 m^2/(s K)\""));
  run(*sim, "soret_uniform", 2);
  const Particles& P = sim->state().particles;
  double worst_h = 0, worst_v = 0;
  int checked = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    worst_h = std::max(worst_h, std::abs(P.p[i]) / (1000.0 * 9.80665));
    if (P.X[i] < 0.2 || P.X[i] > 0.8) continue;
    // The velocity against -D_Theta times the central difference of the computed T along
    // the row (the discrete steady T is linear only to about 1%, near the held columns).
    const std::size_t a = nearest(P, P.X[i] - 0.02, P.Y[i]);
    const std::size_t b = nearest(P, P.X[i] + 0.02, P.Y[i]);
    const double v_ref = -2e-8 * (P.T[b] - P.T[a]) / (P.X[b] - P.X[a]);
    worst_v = std::max(worst_v, std::abs(P.vwx[i] / v_ref - 1.0));
    ++checked;
  }
  EXPECT_GT(checked, 200);
  EXPECT_LT(worst_h, 1e-6);
  EXPECT_LT(worst_v, 5e-3);
}

// Reference: 1D steady flow with a step in D_Theta at x = L/2 and the head held at 0 at both
// ends: the water flux q = -kappa H' - D T' is uniform, so H is a tent with its apex at the
// step, H(L/2) = -(dT/dx)(D_left - D_right) L / (4 kappa) = -0.5 m here. Tolerance 5% (the
// kernel smooths the step over a support radius).
TEST(Seepage, ThermoOsmosisAcrossAStepInTheCoefficient) {
  auto sim = make(soret_strip("2e-8", "0.0"));
  run(*sim, "soret_step", 2);
  const Particles& P = sim->state().particles;
  const std::size_t mid = nearest(P, 0.5, 0.15);
  const double h_mid = P.p[mid] / (1000.0 * 9.80665);
  EXPECT_NEAR(h_mid, -0.5, 0.025) << "x = " << P.X[mid];
  // The osmotic flux drains the left half towards the left end, and the right half's head
  // follows: the head is below the held 0 everywhere inside.
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.X[i] > 0.05 && P.X[i] < 0.95) {
      EXPECT_LT(P.p[i], 0.0) << "x = " << P.X[i];
    }
  }
}

// ---------------------------------------------------------------- grain compressibility
// The storage 1/M = n alpha_w + (alpha - n) / K_s (docs/SEEPAGE.md). Here n alpha_w rho_w g
// = 1 1/m and K_s is chosen so that the grains' term equals the water's: the storage doubles
// and the hydraulic diffusivity halves, D_h = 0.5 m^2/s.
TEST(Seepage, GrainCompressibilityAddsToTheStorage) {
  Material m;
  m[Prop::porosity] = 0.1;
  m[Prop::water_compressibility] = 4.4e-10;
  m[Prop::biot_coefficient] = 0.8;
  EXPECT_DOUBLE_EQ(storage_coefficient(m), 0.1 * 4.4e-10);  // rigid grains
  m[Prop::grain_bulk_modulus] = 40e9;
  EXPECT_NEAR(storage_coefficient(m), 0.1 * 4.4e-10 + 0.7 / 40e9, 1e-24);

  const double n_aw = 0.5 * 2.0 / rho_g;  // 1/Pa, the strip's water term
  const std::string ks = "materials.rock.grain_bulk_modulus=" + fmt(0.5 / n_aw);
  // Reference: erfc diffusion with D_h = 0.5, i.e. the D_h = 1 profile of t / 2. Tolerance
  // 2.5% relative L2 at dx = L/50 (measured 1.85%; rigid grains' storage would put the
  // front at sqrt(2) times the distance, tens of per cent off).
  auto sim = make(strip(0.02, "explicit", 0.18, 0.0), {"materials.rock.biot_coefficient=1.0", ks});
  run(*sim, "grains");
  const double e = erfc_error(*sim, 0.09);
  std::cout << "[seepage grains] L2 error against D_h = 0.5: " << e << "\n";
  EXPECT_LT(e, 0.025);
  // The explicit limit doubles with the storage: 4e-5 s is refused with rigid grains
  // (limit 2.5e-5 s) and accepted with these (5e-5 s).
  auto rigid = make(strip(0.01, "explicit", 1e-4, 0.0), {"seepage.dt=4e-5"});
  EXPECT_THROW(run(*rigid, "rigid"), SceneError);
  auto soft = make(strip(0.01, "explicit", 1e-4, 0.0),
                   {"seepage.dt=4e-5", "materials.rock.biot_coefficient=1.0", ks});
  EXPECT_NO_THROW(run(*soft, "soft"));
}

TEST(Seepage, GrainStorageBelowPorosityIsRefused) {
  try {
    (void)make(strip(0.01, "explicit", 0.01, 0.0),
               {"materials.rock.biot_coefficient=0.3", "materials.rock.grain_bulk_modulus=40e9"});
    FAIL() << "accepted biot_coefficient below porosity with grain_bulk_modulus";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "materials.rock.grain_bulk_modulus") << e.what();
    EXPECT_NE(std::string(e.what()).find("below porosity"), std::string::npos) << e.what();
  }
}

// The time mapping (docs/SEEPAGE.md, "Time mapping"). Reference: the water balance, exact
// to the CG tolerance: with a constant inflow q through the left side (length 0.5 m, 1 m
// thick) and no other boundary flow, sum S V H grows by q A t over the seepage time t the
// updates advance. Stage "load" (10 steps, every = 4) updates at its steps 3, 7, 9 with
// windows 4, 4, 2: 2 + 2 + 1 = 5 s of its seepage_dt = 2 s; stage "flow" (steady_flow)
// updates at each of its 3 steps with the stage's dt of 1 s: 3 s, whatever every says. The old global count (step % every) gave
// "flow" one update of 4 s.
TEST(SeepageTime, StagesCarryTheirMappedTimes) {
  const std::string s = R"(
[domain]
origin = [0.0, 0.0]
width = 0.5
height = 0.5
[discretisation]
spacing = 0.05
support_factor = 3.015
[materials.rock]
porosity = 0.5
hydraulic_conductivity = 1e-3
water_density = 1000.0
water_compressibility = )" + fmt(2.0 / rho_g) + R"(
density = 2600.0
youngs_modulus = 1e9
poisson_ratio = 0.25
biot_coefficient = 0.5
[physics]
mechanics = true
seepage = true
coupling = "HM"
[coupling]
strain_storage = false
[seepage]
method = "implicit"
every = 4
tolerance = 1e-15
[initial]
pore_pressure = 0.0
[[boundary]]
region = "left"
field = "water_flux"
value = -1e-3
[[boundary]]
region = "bottom"
field = "normal_displacement"
value = 0.0
[[stage]]
name = "load"
kind = "loading"
steps = 10
seepage_dt = 2.0
[[stage]]
name = "flow"
kind = "steady_flow"
steps = 3
dt = 1.0
[output]
fields = ["p"]
every = 1000000
)";
  auto sim = make(s);
  const double w0 = sim->seepage()->water_content();
  RunOptions o;
  o.out_dir = fresh_dir("seepage_time");
  o.threads = 1;
  const RunSummary r = sim->run(o);
  const double added = sim->seepage()->water_content() - w0;
  const double want = 1e-3 * 0.5 * 1.0 * (5.0 + 3.0);
  std::cout << "[seepage time] water added " << added << " m^3, q A t = " << want << " ("
            << sim->seepage()->stats().updates << " updates)\n";
  EXPECT_EQ(sim->seepage()->stats().updates, 3 + 3);
  EXPECT_NEAR(added, want, 1e-9 * want);
  // The field's clock (the frames' seepage_time): 2 + 2 + 1 s of loading, 3 x 1 s of flow.
  EXPECT_DOUBLE_EQ(sim->seepage()->stats().time, 5.0 + 3.0);
  EXPECT_EQ(r.steps, 13);
}

// A stage's seepage_dt / heat_dt in a steady_flow stage, or without the physics, is refused
// at load with the key and what is allowed.
TEST(SeepageTime, StageUpdateTimesRefusedWhereTheyCannotApply) {
  const auto refused = [](const std::string& text, const std::string& expect) {
    test::expect_refused(text, expect);
  };
  std::string s = strip(0.05, "implicit", 1.0, 0.1);
  std::string flow = s;
  flow.replace(flow.find("kind = \"transient\""), 18, "kind = \"steady_flow\"");
  flow.insert(flow.find("[output]"), "seepage_dt = 1.0\n");
  refused(flow, "seepage_dt only in an excavation, loading or transient stage");
  std::string heat = s;
  heat.insert(heat.find("[output]"), "heat_dt = 1.0\n");
  refused(heat, "heat_dt only with physics.heat = true");
}
