// TLF-SPH mechanics end to end (engine/sim/mechanics/): validation against analytic
// solutions, stages, boundary conditions and stability guards. Each validation names its
// reference and tolerance.
#include <gtest/gtest.h>

#include <iostream>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scene/load.hpp"
#include "tests/sim_test_support.hpp"
#include "engine/sim/mechanics/mechanics_model.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/simulation.hpp"

using namespace htmsph;
using namespace htmsph::test;

namespace {

/// The first time at which `v` crosses `level` upwards, linearly interpolated.
double first_crossing(const std::vector<double>& t, const std::vector<double>& v, double level) {
  for (std::size_t k = 1; k < v.size(); ++k) {
    if (v[k - 1] < level && v[k] >= level) {
      return t[k - 1] + (level - v[k - 1]) / (v[k] - v[k - 1]) * (t[k] - t[k - 1]);
    }
  }
  return NAN;
}

const char* kBar = R"(
title = "P-wave bar"
[domain]
origin = [0.0, 0.0]
width = "2 m"
height = "0.1 m"
[discretisation]
spacing = "0.005 m"
support_factor = 3.015
[materials.rock]
density = "2500 kg/m^3"
youngs_modulus = "10 GPa"
poisson_ratio = 0.25
[physics]
mechanics = true
[[boundary]]
region = "left"
field = "velocity_x"
value = 0.01
[[boundary]]
region = "top"
field = "normal_displacement"
value = 0
[[boundary]]
region = "bottom"
field = "normal_displacement"
value = 0
[[stage]]
name = "wave"
kind = "transient"
duration = "0.7 ms"
cfl = 0.5
[[monitor]]
name = "a"
point = [0.5, 0.05]
quantities = ["vx"]
[[monitor]]
name = "b"
point = [1.0, 0.05]
quantities = ["vx"]
[output]
fields = ["u", "v"]
every = 100000
)";

}  // namespace

// P-wave speed in a long bar held by rollers on its long sides (uniaxial strain): a step in
// velocity at the left end travels at c_p = sqrt((lambda + 2G) / rho) (plane strain).
// Measured between two stations 0.5 m apart from the half-amplitude arrival. Tolerance 2%.
TEST(MechanicsValidation, PWaveSpeedInABar) {
  auto sim = make(kBar);
  const RunSummary s = run(*sim, "pwave");
  const auto dir = s.result.parent_path();
  const Csv a = read_csv(dir / "monitors/a.csv"), b = read_csv(dir / "monitors/b.csv");
  const double ta = first_crossing(a.column("time"), a.column("vx"), 0.005);
  const double tb = first_crossing(b.column("time"), b.column("vx"), 0.005);
  ASSERT_TRUE(std::isfinite(ta) && std::isfinite(tb));
  const double E = 10e9, nu = 0.25, rho = 2500;
  const double c = std::sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / rho);
  const double measured = 0.5 / (tb - ta);
  EXPECT_NEAR(measured / c, 1.0, 0.02) << "measured " << measured << " m/s, c_p " << c;
  // Behind the front the particles move with the prescribed end velocity (momentum flux).
  EXPECT_NEAR(b.column("vx").back(), 0.01, 0.001);
}

namespace {

// Gray, Monaghan & Swift (2001), Sect. 6.1: a plate L = 0.2 m, H = 0.02 m clamped over a
// 0.06 m root, rho = 1000 kg/m^3, E = 2 MPa, nu = 0.3975, set moving in its first bending
// mode. Plane strain.
const char* kCantilever = R"(
title = "oscillating plate"
[domain]
origin = [-0.06, -0.01]
width = "0.26 m"
height = "0.02 m"
[discretisation]
spacing = "0.002 m"
support_factor = 3.015
[materials.plate]
density = "1000 kg/m^3"
youngs_modulus = "2 MPa"
poisson_ratio = 0.3975
[physics]
mechanics = true
[mechanics]
strain = "green_lagrange"
viscosity_alpha = 0.0
hourglass = 0.0
[[region]]
name = "clamp"
shape = "box"
min = [-0.07, -0.02]
max = [0.0, 0.02]
[[boundary]]
region = "clamp"
field = "displacement_x"
value = 0
[[boundary]]
region = "clamp"
field = "displacement_y"
value = 0
[[stage]]
name = "swing"
kind = "transient"
duration = "1.3 s"
cfl = 0.5
[[monitor]]
name = "tip"
point = [0.199, 0.001]
quantities = ["uy", "vy"]
every = 5
[output]
fields = ["u", "v"]
every = 1000000
)";

struct PlateMode {
  double k = 1.875104068711961 / 0.2;  // first root of cos(kL) cosh(kL) = -1
  double L = 0.2;
  [[nodiscard]] double f(double x) const {
    const double kL = k * L;
    return (std::cos(kL) + std::cosh(kL)) * (std::cosh(k * x) - std::cos(k * x)) +
           (std::sin(kL) - std::sinh(kL)) * (std::sinh(k * x) - std::sin(k * x));
  }
};

/// Kinetic plus St Venant-Kirchhoff strain energy (J) of the particles.
double total_energy(const Particles& p, double E, double nu) {
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), G = E / (2 * (1 + nu));
  double e = 0;
  for (std::size_t i = 0; i < p.n; ++i) {
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
    const double Exx = 0.5 * (p.Fxx[i] * p.Fxx[i] + p.Fyx[i] * p.Fyx[i] - 1);
    const double Eyy = 0.5 * (p.Fxy[i] * p.Fxy[i] + p.Fyy[i] * p.Fyy[i] - 1);
    const double Exy = 0.5 * (p.Fxx[i] * p.Fxy[i] + p.Fyx[i] * p.Fyy[i]);
    const double tr = Exx + Eyy;
    e += p.volume[i] * (0.5 * lam * tr * tr + G * (Exx * Exx + Eyy * Eyy + 2 * Exy * Exy));
  }
  return e;
}


/// Run the plate with the first mode's velocity field; returns the measured period (from
/// the zero crossings of the tip deflection, both ways) and the energies before and after.
struct PlateRun {
  double period = NAN, analytic = NAN, e0 = 0, e1 = 0;
  std::int64_t steps = 0;
};

PlateRun run_plate(const std::vector<std::string>& overrides, const std::string& name) {
  auto sim = make(kCantilever, overrides);
  const double E = 2e6, nu = 0.3975, rho = 1000, H = 0.02;
  const PlateMode mode;
  PlateRun r;
  const double omega = std::sqrt(E * H * H * std::pow(mode.k, 4) / (12 * rho * (1 - nu * nu)));
  r.analytic = 2 * std::numbers::pi / omega;
  const double v_tip = 0.05;  // m/s: tip amplitude v/omega ~ 2 mm = 1% of L, linear regime
  Particles& p = sim->mutable_state().particles;
  for (std::size_t i = 0; i < p.n; ++i) {
    p.vy[i] = p.X[i] > 0 ? v_tip * mode.f(p.X[i]) / mode.f(mode.L) : 0.0;
  }
  r.e0 = total_energy(p, E, nu);
  const RunSummary s = run(*sim, name);
  r.steps = s.steps;
  r.e1 = total_energy(sim->state().particles, E, nu);
  const Csv tip = read_csv(s.result.parent_path() / "monitors/tip.csv");
  const auto t = tip.column("time"), uy = tip.column("uy");
  // Zero crossings either way after the start (itself a crossing): T/2, T, 3T/2, ..., half a
  // period apart, as htmsph validate's plate_period reads them.
  std::vector<double> zero;
  for (std::size_t k = 1; k < uy.size(); ++k) {
    if ((uy[k - 1] > 0 && uy[k] <= 0) || (uy[k - 1] < 0 && uy[k] >= 0)) {
      zero.push_back(t[k - 1] + uy[k - 1] / (uy[k - 1] - uy[k]) * (t[k] - t[k - 1]));
    }
  }
  if (zero.size() >= 2) {
    r.period = 2 * (zero.back() - zero.front()) / static_cast<double>(zero.size() - 1);
  }
  return r;
}

}  // namespace

// The oscillating plate: first-mode period against Euler-Bernoulli for a plane-strain plate,
// omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)), k L = 1.8751 (Gray et al. 2001, Eq. 6.2; a 2D
// plane-strain elastic solution of the same clamped plate is +0.46% longer: shear, rotary
// inertia, the clamped face), H/dx = 10. The issue's target is 3%: met with the quadratic
// surface and the clamp held at the wall (measured +1.39%, docs/VALIDATION.md). Each part is
// needed: the clamp on the row (u = 0 over its particles' rows, the plate about 1.7 spacings
// longer) +3.82%, and without the quadratic surface as well +8.67%, the one-sided rows of the
// free faces softening bending at O(dx/H). Asserted: the target with both, each switched off
// outside it, and the quadratic surface at most half the first-order error.
TEST(MechanicsValidation, OscillatingPlatePeriod) {
  const std::vector<std::string> wall{"boundary[0].at = \"wall\"", "boundary[1].at = \"wall\""};
  const std::string quad = "mechanics.surface = \"quadratic\"", t = "stage[0].duration = 0.3";
  const PlateRun both = run_plate({t, quad, wall[0], wall[1]}, "plate_wall_quadratic");
  const PlateRun row = run_plate({t, quad}, "plate_quadratic");
  const PlateRun none = run_plate({t}, "plate_first_order");
  ASSERT_TRUE(std::isfinite(both.period) && std::isfinite(row.period) && std::isfinite(none.period));
  const double e_both = both.period / both.analytic - 1, e_row = row.period / row.analytic - 1,
               e_none = none.period / none.analytic - 1;
  std::cout << "[plate period, H/dx = 10] clamp at the wall, quadratic " << 100 * e_both
            << "%; on the row, quadratic " << 100 * e_row << "%, none " << 100 * e_none << "%\n";
  EXPECT_LT(std::abs(e_both), 0.03);
  EXPECT_GT(std::abs(e_row), 0.03);
  EXPECT_LT(std::abs(e_row), 0.5 * std::abs(e_none));
}

// Energy (kinetic + strain) drifts under 1% over five periods without artificial viscosity
// (St Venant-Kirchhoff, so the discrete energy is exact; reference: conservation of energy
// by velocity Verlet for a conservative force). H/dx = 10, the clamp held at the wall: the
// pair force with the clamp's mirror images is the derivative of the plate's energy alone
// (engine/sim/mechanics/wall_ghosts.hpp), so the energy keeps.
TEST(MechanicsValidation, OscillatingPlateConservesEnergy) {
  const PlateRun r = run_plate({"boundary[0].at = \"wall\"", "boundary[1].at = \"wall\""}, "plate_energy");
  ASSERT_GT(r.e0, 0);
  std::cout << "[plate energy, clamp at the wall] " << r.e0 << " -> " << r.e1 << " J\n";
  EXPECT_NEAR(r.e1 / r.e0, 1.0, 0.01) << "energy " << r.e0 << " -> " << r.e1 << " J";
  EXPECT_GT(static_cast<double>(r.steps), 5 * r.analytic / 1.6e-5);  // five periods were run
}

// A clamp held at the wall (at = "wall"): the clamp's particles within reach of the plate
// carry the odd image of its displacement across the side x = 0, so a linear field that
// vanishes there, u = (e x, e x / 2), continues through them as itself, and every plate
// particle's F is exact (reference: the first-order corrected gradient is exact for linear
// fields; tolerance 1e-9 e); the clamp's particles keep F = I. On the row the clamp holds
// u = 0 over its rows: the plate's first column reads F_xx - 1 off by more than 10% of e.
TEST(Mechanics, ClampHeldAtTheWallIsExactForALinearField) {
  const double e = 1e-3;
  auto first_column_error = [&](const std::vector<std::string>& o, bool check_all) {
    auto sim = make(kCantilever, o);
    SimState& st = sim->mutable_state();
    Particles& P = st.particles;
    MechanicsModel m(sim->scene(), st);
    m.begin_stage(0);
    for (std::size_t i = 0; i < P.n; ++i) {
      P.ux[i] = P.X[i] > 0 ? e * P.X[i] : 0.0;
      P.uy[i] = P.X[i] > 0 ? 0.5 * e * P.X[i] : 0.0;
    }
    m.deformation();
    double worst = 0, first = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.X[i] < 0) {
        if (check_all) {
          EXPECT_EQ(P.Fxx[i], 1.0);
          EXPECT_EQ(P.Fyx[i], 0.0);
        }
        continue;
      }
      const double err = std::max({std::abs(P.Fxx[i] - 1 - e), std::abs(P.Fyx[i] - 0.5 * e),
                                   std::abs(P.Fxy[i]), std::abs(P.Fyy[i] - 1)});
      worst = std::max(worst, err);
      if (P.X[i] < 0.002) first = std::max(first, std::abs(P.Fxx[i] - 1 - e));
    }
    if (check_all) {
      EXPECT_LT(worst, 1e-9 * e);
    }
    return first;
  };
  const double wall = first_column_error({"boundary[0].at = \"wall\"", "boundary[1].at = \"wall\""}, true);
  const double row = first_column_error({}, false);
  std::cout << "[clamp, linear field] first column's F_xx error / e: at the wall " << wall / e
            << ", on the row " << row / e << "\n";
  EXPECT_GT(row, 0.1 * e);
}

// What a clamp at the wall cannot carry is refused when the rock is built, naming the
// boundary's line and key: one component only, the consistent surface (its force balances
// tractions the mirror does not carry), and a box side that is not midway between particle
// rows (a held particle linked to the plate then has no plate particle at its image).
TEST(Mechanics, ClampHeldAtTheWallRefusesWhatItCannotCarry) {
  const std::string wall_x = "boundary[0].at = \"wall\"", wall_y = "boundary[1].at = \"wall\"";
  auto refused = [&](const std::vector<std::string>& o, std::initializer_list<std::string> parts) {
    try {
      auto sim = make(kCantilever, o);
      ADD_FAILURE() << "no error";
    } catch (const SceneError& err) {
      const std::string what = err.what();
      EXPECT_EQ(err.key(), "boundary.at") << what;
      EXPECT_GT(err.line(), 0) << what;
      for (const std::string& p : parts) EXPECT_NE(what.find(p), std::string::npos) << p << " not in: " << what;
    }
  };
  refused({wall_x}, {"\"wall\" for displacement_x of region 'clamp'", "not for displacement_y",
                     "both displacement_x and displacement_y"});
  refused({wall_x, wall_y, "mechanics.surface = \"consistent\""}, {"surface = \"consistent\""});
  refused({wall_x, wall_y, "region[0].max = [0.0005, 0.02]"},
          {"has no rock particle at its image", "midway between particle rows"});
}

// The quadratic surface keeps the swinging plate's energy (kinetic + strain) within 1% over
// five periods (velocity Verlet with a conservative force), H/dx = 5, where most rows carry
// the correction. "consistent" adds the surface-consistency force, which is not the
// derivative of an energy: the same plate gains energy until the energy guard stops it.
TEST(MechanicsValidation, QuadraticSurfaceConservesThePlatesEnergy) {
  const PlateRun r = run_plate({"discretisation.spacing = 0.004", "mechanics.surface = \"quadratic\""},
                               "plate_quadratic_energy");
  ASSERT_GT(r.e0, 0);
  EXPECT_NEAR(r.e1 / r.e0, 1.0, 0.01) << "energy " << r.e0 << " -> " << r.e1 << " J";
  try {
    run_plate({"discretisation.spacing = 0.004", "mechanics.surface = \"consistent\""},
              "plate_consistent_energy");
    FAIL() << "the consistent surface kept the plate's energy";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("energy balance"), std::string::npos) << e.what();
  }
}

namespace {

const char* kColumn = R"(
title = "column under its own weight"
[domain]
origin = [0.0, 0.0]
width = "1 m"
height = "10 m"
[discretisation]
spacing = "0.1 m"
support_factor = 3.015
[materials.rock]
density = "2500 kg/m^3"
youngs_modulus = "10 GPa"
poisson_ratio = 0.25
[physics]
mechanics = true
gravity = [0.0, -10.0]
[[boundary]]
region = "left"
field = "normal_displacement"
value = 0
[[boundary]]
region = "right"
field = "normal_displacement"
value = 0
[[boundary]]
region = "bottom"
field = "normal_displacement"
value = 0
[[stage]]
name = "settle"
kind = "loading"
steps = 40000
kinetic_damping = true
stop = { residual = 1e-5 }
[output]
fields = ["u", "sigma"]
every = 100000
)";

}  // namespace

// A column on rollers settling under gravity, quasi-static by kinetic damping (dynamic
// relaxation). Reference: uniaxial strain, sigma_yy = -rho g (y_top - y) and
// u_y = -(rho g / M) (H y' - y'^2 / 2), y' the height above the fixed bottom layer,
// M = lambda + 2G. Tolerance 2% of the analytic value away from the ends.
TEST(MechanicsValidation, ColumnSettlesUnderGravity) {
  auto sim = make(kColumn);
  const RunSummary s = run(*sim, "column");
  ASSERT_EQ(s.stage_steps.size(), 1u);
  EXPECT_LT(s.stage_steps[0], 40000) << "the stop rule ends the stage";
  EXPECT_LT(sim->mechanics()->stats().residual, 1e-5);
  const Particles& p = sim->state().particles;
  const double rho = 2500, g = 10, E = 10e9, nu = 0.25;
  const double M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
  const double y0 = 0.05, H = 10.0 - y0;
  for (const double y : {2.05, 5.05, 8.05, 9.95}) {
    const std::size_t i = nearest(p, 0.55, y);
    const double yp = p.Y[i] - y0;
    const double u = -(rho * g / M) * (H * yp - 0.5 * yp * yp);
    EXPECT_NEAR(p.uy[i], u, 0.02 * std::abs(u)) << "y = " << p.Y[i];
    if (y < 9) {
      const double sig = -rho * g * (10.0 - p.Y[i]);
      EXPECT_NEAR(p.syy[i], sig, 0.02 * std::abs(sig)) << "y = " << p.Y[i];
      // Lateral stress of uniaxial strain: sigma_xx = nu / (1 - nu) sigma_yy.
      EXPECT_NEAR(p.sxx[i], nu / (1 - nu) * sig, 0.03 * std::abs(sig)) << "y = " << p.Y[i];
    }
    EXPECT_NEAR(p.ux[i], 0.0, 0.03 * std::abs(u));  // roller sides: 2% seen near the base
  }
}

namespace {

const char* kGeostatic = R"(
title = "geostatic and excavation"
[domain]
origin = [-4.0, -4.0]
width = "8 m"
height = "8 m"
[[domain.hole]]
name = "tunnel"
shape = "circle"
centre = [0.0, 0.0]
radius = "1 m"
[discretisation]
spacing = "0.2 m"
support_factor = 3.015
[materials.rock]
density = "2600 kg/m^3"
youngs_modulus = "3.6 GPa"
poisson_ratio = 0.3
[physics]
mechanics = true
[initial]
vertical_stress = "21 MPa"
lateral_coefficient = 1.2
[[boundary]]
region = "left"
field = "normal_displacement"
value = 0
[[boundary]]
region = "right"
field = "normal_displacement"
value = 0
[[boundary]]
region = "bottom"
field = "normal_displacement"
value = 0
[[boundary]]
region = "top"
field = "normal_pressure"
value = "21 MPa"
[[stage]]
name = "geostatic"
kind = "geostatic"
steps = 3000
kinetic_damping = true
stop = { residual = 1e-4 }
zero_displacement = true
[[stage]]
name = "excavation"
kind = "excavation"
excavate = ["tunnel"]
steps = 200
[output]
fields = ["u", "sigma"]
every = 100000
)";

}  // namespace

// Geostatic stage (the paper's Sect. 3.2.1) with the balance (the default, docs/
// SCENE_FORMAT.md [initial]): the prestress sigma_v = 21 MPa, K0 = 1.2 with the pressure load
// on the top and rollers elsewhere is a discrete equilibrium from the first step, so the
// stop rule ends the stage at once and the prestress is kept to round-off (1e-9).
TEST(Mechanics, BalancedGeostaticStateIsAnEquilibrium) {
  auto sim = make(kGeostatic, {"stage[1].steps = 1"});
  const RunSummary s = run(*sim, "geostatic_balanced");
  ASSERT_EQ(s.stage_steps.size(), 2u);
  EXPECT_LE(s.stage_steps[0], 3);
  const Particles& p = sim->state().particles;
  for (const double x : {-3.9, -2.1, 0.1, 3.9}) {
    const std::size_t i = nearest(p, x, 2.1);
    EXPECT_NEAR(p.s0yy[i], -21e6, 1e-9 * 21e6);
    EXPECT_NEAR(p.s0xx[i], -25.2e6, 1e-9 * 25.2e6);
    EXPECT_NEAR(p.s0zz[i], -25.2e6, 1e-9 * 25.2e6);
  }
}

// The balance force of a particle that loses links goes (docs/MECHANICS.md, "Balance of the
// initial state"): it balanced the residual of the particle's neighbourhood at the time, and
// kept as a constant load on a particle broken loose it drives the fragment off (the
// roadway case's runaway fragments, docs/CASES.md). Here a particle two rows below the
// loaded top loses every link: while its damage is what it was at the balance the force on
// it is its balance force alone (the check of the set-up: nonzero); once its damage has
// changed the force is exactly 0 (no links, no load on it), and stays 0.
TEST(Mechanics, BalanceForceGoesWhenAParticleLosesLinks) {
  auto sim = make(kGeostatic, {"physics.fracture = true", "materials.rock.tensile_strength = \"5 MPa\"",
                               "materials.rock.cohesion = \"10 MPa\"",
                               "materials.rock.friction_angle = \"30 deg\""});
  SimState& st = sim->mutable_state();
  Particles& P = st.particles;
  Links& L = st.links;
  ASSERT_EQ(P.D.size(), P.n);
  MechanicsModel m(sim->scene(), st);
  m.begin_stage(0);
  double top = -1e300;
  for (std::size_t i = 0; i < P.n; ++i) top = std::max(top, P.Y[i]);
  const std::size_t i = nearest(P, 0.1, top - 2 * sim->scene().discretisation.spacing);
  for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
    L.intact[k] = 0;
    L.intact[L.twin[k]] = 0;
  }
  auto force = [&] {
    m.deformation();
    m.stress(0);
    m.forces(0.0);
    return std::hypot(P.fx[i], P.fy[i]);
  };
  const double held = force();
  std::cout << "[mechanics balance] the loose particle's balance force " << held << " N\n";
  EXPECT_GT(held, 1e3);
  P.D[i] = 1.0;
  EXPECT_EQ(force(), 0.0);
  P.D[i] = 0.0;  // the release is for good
  EXPECT_EQ(force(), 0.0);
}

// Without the balance, the paper's procedure: damping finds the discrete equilibrium, the
// displacements are zeroed and the stress kept as the prestress. The SPH free surfaces
// shift the interior stress by a few per cent (measured: +2% sigma_yy, +3% sigma_xx at 40
// particles across); tolerance 5% of the far field, and u = 0 after the stage.
TEST(Mechanics, GeostaticStageZeroesDisplacementAndKeepsStress) {
  auto sim = make(kGeostatic, {"initial.balance = false", "stage[1].steps = 1"});
  const RunSummary s = run(*sim, "geostatic");
  ASSERT_EQ(s.stage_steps.size(), 2u);
  EXPECT_LT(s.stage_steps[0], 3000) << "the stop rule ends the stage";
  const Particles& p = sim->state().particles;
  const std::size_t mid = nearest(p, 2.1, 2.1);
  EXPECT_NEAR(p.s0yy[mid], -21e6, 0.05 * 21e6);
  EXPECT_NEAR(p.s0xx[mid], -25.2e6, 0.05 * 25.2e6);
  EXPECT_NE(p.s0yy[mid], -21e6);  // the damping did move it
}

// surface = "consistent" (docs/MECHANICS.md, "Free surfaces"): the surface-consistency force
// makes the uniform prestress with its tractions (the pressure on the top, the rollers'
// reactions) an exact discrete equilibrium without the balance force, where the plain
// scheme's damping moves the interior stress by 2-3% (the test above). The geostatic stage
// meets its stop rule at once and keeps the prestress to 1e-9.
TEST(Mechanics, ConsistentSurfaceKeepsTheUniformPrestressWithoutBalance) {
  auto sim = make(kGeostatic, {"initial.balance = false", "mechanics.surface = \"consistent\"",
                               "stage[1].steps = 1"});
  const RunSummary s = run(*sim, "geostatic_consistent");
  ASSERT_EQ(s.stage_steps.size(), 2u);
  EXPECT_LE(s.stage_steps[0], 3);
  const Particles& p = sim->state().particles;
  for (const double x : {-3.9, -2.1, 0.1, 3.9}) {
    for (const double y : {-3.9, 2.1, 3.9}) {
      const std::size_t i = nearest(p, x, y);
      EXPECT_NEAR(p.s0yy[i], -21e6, 1e-9 * 21e6) << x << ", " << y;
      EXPECT_NEAR(p.s0xx[i], -25.2e6, 1e-9 * 25.2e6) << x << ", " << y;
    }
  }
}

// surface = "consistent" builds on the gradient correction and is refused without it (and
// with [physics] fracture), naming the key.
TEST(Mechanics, ConsistentSurfaceIsRefusedWithoutGradientCorrection) {
  try {
    auto sim = make(kGeostatic, {"mechanics.surface = \"consistent\"",
                                 "discretisation.gradient_correction = false"});
    FAIL() << "surface = consistent was accepted without the gradient correction";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "mechanics.surface") << e.what();
  }
}

// Excavation removes the hole's particles together with their links: they are inactive,
// carry no stress, and no intact link reaches them; the wall unloads radially (sigma_rr
// falls towards zero at the wall) and the rock moves into the opening.
TEST(Mechanics, ExcavationRemovesParticlesAndLinks) {
  auto sim = make(kGeostatic, {"stage[1].steps = 400"});
  const RunSummary s = run(*sim, "excavation");
  const SimState& st = sim->state();
  const Particles& p = st.particles;
  std::size_t removed = 0;
  for (std::size_t i = 0; i < p.n; ++i) {
    const bool inside = std::hypot(p.X[i], p.Y[i]) < 1.0;
    EXPECT_EQ(p.active[i], inside ? 0 : 1) << i;
    if (!inside) continue;
    ++removed;
    EXPECT_EQ(p.sxx[i], 0.0);
    for (std::uint32_t k = st.links.offsets[i]; k < st.links.offsets[i + 1]; ++k) {
      EXPECT_EQ(st.links.intact[k], 0);
      EXPECT_EQ(st.links.intact[st.links.twin[k]], 0);
    }
  }
  EXPECT_GT(removed, 60u);  // pi R^2 / dx^2 = 78
  // The crown moves down and the side walls move inwards.
  const std::size_t crown = nearest(p, 0.1, 1.1), side = nearest(p, 1.1, 0.1);
  EXPECT_LT(p.uy[crown], 0);
  EXPECT_LT(p.ux[side], 0);
  // The frames carry `active` for an excavating scene.
  EXPECT_EQ(s.frames, 3);
}

// A monitor inside a hole that a later stage excavates samples the rock until then and is
// NaN from the excavation on, with either sampling (docs/SCENE_FORMAT.md [[monitor]]): the
// point is in the opening. A kernel monitor just outside the wall keeps averaging the
// particles left within its support.
TEST(Mechanics, MonitorInAnExcavatedHoleTurnsNaN) {
  const std::string text = std::string(kGeostatic) + R"(
[[monitor]]
name = "centre"
point = [0.1, 0.1]
quantities = ["syy"]
[[monitor]]
name = "centre_kernel"
point = [0.1, 0.1]
quantities = ["syy"]
sampling = "kernel"
[[monitor]]
name = "wall_kernel"
point = [0.0, 1.02]
quantities = ["syy"]
sampling = "kernel"
)";
  auto sim = make(text, {"stage[1].steps = 20"});
  RunOptions o;
  o.out_dir = fresh_dir("monitor_gone");
  const RunSummary s = sim->run(o);
  ASSERT_EQ(s.stage_steps.size(), 2u);
  const std::filesystem::path mon = o.out_dir / "monitors";
  for (const char* name : {"centre", "centre_kernel", "wall_kernel"}) {
    const Csv csv = read_csv(mon / (std::string(name) + ".csv"));
    const std::vector<double> step = csv.column("step"), syy = csv.column("syy");
    ASSERT_FALSE(syy.empty()) << name;
    std::size_t before = 0, after = 0;
    for (std::size_t k = 0; k < syy.size(); ++k) {
      const bool excavated = step[k] > static_cast<double>(s.stage_steps[0]);
      if (!excavated) {
        ++before;
        EXPECT_TRUE(std::isfinite(syy[k])) << name << " step " << step[k];
        EXPECT_LT(syy[k], -1e6) << name << " carries the prestress before the excavation";
        continue;
      }
      ++after;
      if (std::string(name) == "wall_kernel") {
        EXPECT_TRUE(std::isfinite(syy[k])) << name << " step " << step[k];
      } else {
        EXPECT_TRUE(std::isnan(syy[k])) << name << " step " << step[k] << ": " << syy[k];
      }
    }
    EXPECT_GT(before, 0u) << name;
    EXPECT_GT(after, 0u) << name;
  }
}

// Prescribed velocity: the boundary moves with it, u = v t.
TEST(Mechanics, PrescribedVelocityMovesTheBoundary) {
  auto sim = make(kBar, {"stage[0].duration = 0.1 ms"});
  const RunSummary s = run(*sim, "velocity");
  const Particles& p = sim->state().particles;
  const std::size_t i = nearest(p, 0.0, 0.05);
  EXPECT_NEAR(p.ux[i], 0.01 * s.time, 1e-12);
  EXPECT_NEAR(p.vx[i], 0.01, 1e-15);
  EXPECT_NEAR(p.uy[nearest(p, 1.0, 0.0)], 0.0, 1e-15);  // rollers
}

namespace {

const char* kFreeBlock = R"(
title = "free block"
[domain]
origin = [0.0, 0.0]
width = "2 m"
height = "2 m"
[discretisation]
spacing = "0.1 m"
support_factor = 3.015
[materials.rock]
density = "2500 kg/m^3"
youngs_modulus = "10 GPa"
poisson_ratio = 0.25
[physics]
mechanics = true
[mechanics]
viscosity_alpha = 0.0
[[stage]]
name = "free"
kind = "transient"
steps = 3000
[output]
fields = ["u"]
every = 100000
)";

/// RMS over intact links of the misfit |F_i X_ij - x_ij| / |X_ij|: the part of the motion
/// the deformation gradient does not see (zero-energy modes).
double misfit(const SimState& s) {
  const Particles& p = s.particles;
  const Links& L = s.links;
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.n; ++i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      const std::uint32_t j = L.neighbour[k];
      const double Xx = p.X[j] - p.X[i], Xy = p.Y[j] - p.Y[i];
      const double xx = Xx + p.ux[j] - p.ux[i], xy = Xy + p.uy[j] - p.uy[i];
      const double ex = p.Fxx[i] * Xx + p.Fxy[i] * Xy - xx, ey = p.Fyx[i] * Xx + p.Fyy[i] * Xy - xy;
      sum += (ex * ex + ey * ey) / (Xx * Xx + Xy * Xy);
      ++count;
    }
  }
  return std::sqrt(sum / static_cast<double>(count));
}

double free_block_misfit(double hourglass) {
  auto sim = make(kFreeBlock, {"mechanics.hourglass = " + std::to_string(hourglass)});
  Particles& p = sim->mutable_state().particles;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1, 1);
  for (std::size_t i = 0; i < p.n; ++i) {  // velocity noise: every mode, zero-energy ones too
    p.vx[i] = 1e-3 * d(rng);
    p.vy[i] = 1e-3 * d(rng);
  }
  run(*sim, "free_block");
  return misfit(sim->state());
}

}  // namespace

// Zero-energy modes: particle motions that leave F unchanged feel no restoring force, so
// under velocity noise they drift without bound; the hourglass control (Ganzenmueller 2015)
// gives them stiffness and keeps them small. Reference: the misfit |F X_ij - x_ij| of
// the free block after 3000 undamped steps; the control must cut it at least fivefold.
TEST(Mechanics, HourglassControlSuppressesZeroEnergyModes) {
  const double off = free_block_misfit(0.0), on = free_block_misfit(1.0);
  std::cout << "misfit without control " << off << ", with gamma = 1: " << on << "\n";
  EXPECT_GT(off, 5 * on);
}

// Stability: a time step 1.5x the stable limit dx / c_p is refused at load, naming the
// limit; with reduce_dt it is reduced to the limit.
TEST(MechanicsStability, StepAboveTheLimitIsRefused) {
  const double c = std::sqrt(10e9 * 0.75 / (1.25 * 0.5) / 2500);
  const double limit = 0.005 / c;
  std::ostringstream dt;
  dt.precision(17);
  dt << "stage[0].dt = " << 1.5 * limit;
  try {
    auto sim = make(kBar, {dt.str()});
    sim->run(RunOptions{fresh_dir("refused"), 1, nullptr, false});
    FAIL() << "a step of 1.5x the limit ran";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("stable mechanics limit"), std::string::npos) << e.what();
  }
  auto sim = make(kBar, {dt.str(), "stage[0].reduce_dt = true", "stage[0].duration = 0.02 ms"});
  const RunSummary s = sim->run(RunOptions{fresh_dir("reduced"), 1, nullptr, false});
  EXPECT_LE(s.time / static_cast<double>(s.steps), limit * (1 + 1e-12));
}

// A long damped run stays bounded: 6000 steps of local damping around the geostatic
// state move no particle more than 1e-3 of the domain and end with little kinetic energy.
TEST(MechanicsStability, LongDampedRunStaysBounded) {
  auto sim = make(kGeostatic, {"initial.balance = false", "stage[0].steps = 6000",
                               "stage[0].kinetic_damping = false", "stage[0].local_damping = 0.8",
                               "stage[0].stop = {}", "stage[0].zero_displacement = false",
                               "stage[1].steps = 1"});
  run(*sim, "bounded");
  const Particles& p = sim->state().particles;
  double umax = 0;
  for (std::size_t i = 0; i < p.n; ++i) umax = std::max(umax, std::hypot(p.ux[i], p.uy[i]));
  EXPECT_LT(umax, 8e-3);
  EXPECT_GT(umax, 0);
  EXPECT_TRUE(std::isfinite(sim->mechanics()->stats().kinetic_energy));
}

// An inverted particle (det F <= 0) stops the run with the step, the particle and the
// field named.
TEST(MechanicsStability, InvertedParticleStopsTheRunNamingIt) {
  auto sim = make(kFreeBlock, {"stage[0].steps = 50"});
  Particles& p = sim->mutable_state().particles;
  const std::size_t i = nearest(p, 1.05, 1.05);
  p.vx[i] = 5e4;  // m/s: crosses its neighbours within a few steps
  RunOptions o;
  o.out_dir = fresh_dir("inverted");
  try {
    sim->run(o);
    FAIL() << "the run went on";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("step "), std::string::npos) << m;
    EXPECT_NE(m.find("particle "), std::string::npos) << m;
    EXPECT_NE(m.find("det F"), std::string::npos) << m;
    std::cout << m << "\n";
  }
  // The frames written before the failure are kept.
  EXPECT_TRUE(std::filesystem::exists(o.out_dir / "run.h5"));
}

// Monitors: principal stresses and the maximum shear from sxx, syy, sxy, and kernel
// sampling (Shepard) reproduces a uniform field exactly.
TEST(Mechanics, MonitorsPrincipalStressesAndKernelSampling) {
  std::string text = kGeostatic;
  text += R"(
[[monitor]]
name = "near"
point = [2.05, 2.05]
quantities = ["sxx", "syy", "s1", "s2", "tau_max"]
[[monitor]]
name = "smooth"
point = [2.05, 2.05]
quantities = ["sxx", "s1"]
sampling = "kernel"
)";
  auto sim = make(text, {"stage[0].steps = 2", "stage[1].steps = 1", "stage[1].excavate = []"});
  const RunSummary s = run(*sim, "monitors");
  const Csv near = read_csv(s.result.parent_path() / "monitors/near.csv");
  const Csv smooth = read_csv(s.result.parent_path() / "monitors/smooth.csv");
  EXPECT_NEAR(near.column("s1").front(), -21e6, 1);
  EXPECT_NEAR(near.column("s2").front(), -25.2e6, 1);
  EXPECT_NEAR(near.column("tau_max").front(), 2.1e6, 1);
  EXPECT_NEAR(smooth.column("sxx").front(), -25.2e6, 1e-6 * 25.2e6);
  EXPECT_NEAR(smooth.column("s1").front(), -21e6, 1e-6 * 21e6);
}

// A disc under a uniform normal pressure on its four quarter-arcs (radial normals, the
// load shared over pi R / 2 each): the state is hydrostatic, sigma_xx = sigma_yy = -p at
// the centre (Lame: a solid disc under external pressure). Tolerance 5%: measured +3.0% at
// R/dx = 20, the load acting on the outermost row's centres, half a spacing inside R.
TEST(Mechanics, DiscUnderExternalPressureIsHydrostatic) {
  std::string text = R"(
title = "disc under pressure"
[domain]
origin = [0.0, 0.0]
width = "1 m"
height = "1 m"
shape = "disc"
[discretisation]
spacing = "0.025 m"
support_factor = 3.015
[materials.rock]
density = "2600 kg/m^3"
youngs_modulus = "10 GPa"
poisson_ratio = 0.25
[physics]
mechanics = true
[mechanics]
hourglass = 1.0
[[stage]]
name = "press"
kind = "loading"
steps = 20000
local_damping = 0.7
stop = { residual = 1e-5 }
[output]
fields = ["u", "sigma"]
every = 100000
)";
  for (const char* side : {"left", "right", "bottom", "top"}) {
    text += std::string("[[boundary]]\nregion = \"") + side +
            "\"\nfield = \"normal_pressure\"\nvalue = \"5 MPa\"\n";
  }
  auto sim = make(text);
  const RunSummary s = run(*sim, "disc_pressure");
  EXPECT_LT(s.stage_steps[0], 20000) << "a balanced load converges; a net force would not";
  const Particles& p = sim->state().particles;
  const std::size_t c = nearest(p, 0.5, 0.5);
  EXPECT_NEAR(p.sxx[c], -5e6, 0.05 * 5e6);
  EXPECT_NEAR(p.syy[c], -5e6, 0.05 * 5e6);
  EXPECT_NEAR(p.sxx[c], p.syy[c], 0.01 * 5e6);  // hydrostatic: the normals are radial
  EXPECT_NEAR(p.sxy[c], 0.0, 0.01 * 5e6);
}
