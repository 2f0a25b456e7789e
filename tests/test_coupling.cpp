// The HTM coupling terms (kernels/coupling_sources.hpp, kernels/advection.hpp,
// engine/sim/active_coupling.hpp, the seepage and heat models) end to end: Terzaghi's
// consolidation (HM), Ogata-Banks advection-diffusion (heat carried by a uniform Darcy
// velocity), the balances of a closed domain with the coupling
// off and on, the switches and the upwind kernel. Each test names its reference and
// tolerance; docs/VALIDATION.md ("Coupling") holds the measured numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/load.hpp"
#include "engine/sim/active_coupling.hpp"
#include "engine/sim/mechanics/mechanics_model.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/sim/thermal.hpp"
#include "engine/validate/references.hpp"
#include "kernels/advection.hpp"
#include "kernels/simd.hpp"
#include "kernels/coupling_sources.hpp"
#include "kernels/diffusion.hpp"
#include "tests/sim_test_support.hpp"

using namespace htmsph;
using namespace htmsph::test;

namespace {

constexpr double g0 = 9.80665;

// ---------------------------------------------------------------- Terzaghi
// A layer of thickness 2H drained at both faces (p = 0 on the top and bottom rows) and loaded
// suddenly by q on both faces, on rollers at the sides, no flow there: by symmetry the
// mid-plane y = H is fixed and impermeable, so each half is Terzaghi's column of height H on
// a rigid, impermeable base (Verruijt, Ch. 2). The symmetric layer keeps the roller rows of
// the mechanics out of the comparison (docs/SEEPAGE.md, "Validation: Terzaghi").
// E = 1 GPa, nu = 0.25: the constrained modulus M_c = lambda + 2G = 1.2 GPa; alpha = 1;
// n alpha_w = 1/M_B with M_B = 1.2 GPa.
struct Terzaghi {
  double dx = 0.025, H = 1.0, width = 0.3;
  double q = 1.0e6;                 // Pa
  double Mc = 1.2e9, MB = 1.2e9;    // Pa
  double alpha = 1.0;
  double cv = 1.0;                  // m^2/s, consolidation coefficient
  double rho = 2000;                // kg/m^3
  [[nodiscard]] double height() const { return 2 * H; }
  [[nodiscard]] int rows() const { return static_cast<int>(std::lround(height() / dx)); }
  // Drainage length: from a fixed (drained) row to the impermeable mid-plane.
  [[nodiscard]] double Lp() const { return H - 0.5 * dx; }
  // The half column as reference::Terzaghi (engine/validate/references.hpp): p0, the series
  // p(z, t) with z from the drained row, the settlement between heights a < b above the
  // mid-plane.
  [[nodiscard]] htmsph::reference::Terzaghi solution() const { return {Lp(), q, Mc, MB, alpha, cv}; }
  [[nodiscard]] double p0() const { return solution().p0(); }
  // c_v = k' / (1/M_B + alpha^2 / M_c), k' = kappa / (rho_w g)
  [[nodiscard]] double kappa() const { return cv * (1 / MB + alpha * alpha / Mc) * 1000.0 * g0; }
  [[nodiscard]] double p(double z, double t) const { return solution().p(z, t); }
  [[nodiscard]] double settlement(double t, double a, double b) const {
    return solution().settlement(t, a, b);
  }
};

std::string terzaghi_scene(const Terzaghi& c, const std::string& method, double seep_dt,
                           std::int64_t steps, std::int64_t every) {
  const double E = 1.0e9, nu = 0.25;
  const double n = 0.5, alpha_w = 1 / (n * c.MB);
  // Viscous damping 2 zeta omega_1, zeta = 1/4 of the first undrained mode of a half column
  // (omega_1 = pi c_u / (2 H)): a damping that carries less of the load while the layer
  // settles (it drags with the settlement rate) than the critical one, and still settles the
  // sudden load's waves well before T_v = 0.05.
  const double cu = std::sqrt((c.Mc + c.alpha * c.alpha * c.MB) / c.rho);
  const double damping = 0.5 * std::numbers::pi * cu / (2 * c.H);
  std::string s = R"(
title = "Terzaghi consolidation"
[domain]
origin = [0.0, 0.0]
width = )" + fmt(c.width) + R"(
height = )" + fmt(c.height()) + R"(
[discretisation]
spacing = )" + fmt(c.dx) + R"(
support_factor = 3.015
[materials.rock]
density = )" + fmt(c.rho) + R"(
youngs_modulus = )" + fmt(E) + R"(
poisson_ratio = )" + fmt(nu) + R"(
porosity = )" + fmt(n) + R"(
biot_coefficient = )" + fmt(c.alpha) + R"(
hydraulic_conductivity = )" + fmt(c.kappa()) + R"(
water_density = 1000.0
water_compressibility = )" + fmt(alpha_w) + R"(
[mechanics]
hourglass = 1.0
[physics]
mechanics = true
seepage = true
coupling = "HM"
[seepage]
method = ")" + method + R"("
dt = )" + fmt(seep_dt) + R"(
[initial]
pore_pressure = 0.0
)";
  for (const char* side : {"left", "right"}) {
    s += std::string("[[boundary]]\nregion = \"") + side +
         "\"\nfield = \"normal_displacement\"\nvalue = 0.0\n";
  }
  for (const char* side : {"top", "bottom"}) {
    s += std::string("[[boundary]]\nregion = \"") + side +
         "\"\nfield = \"normal_pressure\"\nvalue = " + fmt(c.q) + "\n[[boundary]]\nregion = \"" +
         side + "\"\nfield = \"pore_pressure\"\nvalue = 0.0\n";
  }
  s += "[[stage]]\nname = \"load\"\nkind = \"loading\"\nsteps = " + std::to_string(steps) +
       "\ncfl = 0.5\nviscous_damping = " + fmt(damping) + "\n";
  // Line monitor along the middle column, one point per row.
  const double xc = 0.5 * c.width + 0.5 * c.dx;
  s += "[[monitor]]\nname = \"column\"\nline = { start = [" + fmt(xc) + ", " +
       fmt(0.5 * c.dx) + "], end = [" + fmt(xc) + ", " + fmt(c.height() - 0.5 * c.dx) +
       "], points = " + std::to_string(c.rows()) + " }\nquantities = [\"p\", \"uy\"]\nevery = " +
       std::to_string(every) + "\n";
  s += "[output]\nfields = [\"p\", \"u\"]\nevery = 100000000\n";
  return s;
}

}  // namespace

// The surface-consistent boundary treatment is refused with the two-way Biot coupling: in
// the single-drained Terzaghi column (hourglass 0, 1 or 10) it diverged within 200 to 1300
// steps at cfl 0.5, while the same column without seepage is stable (docs/MECHANICS.md,
// "Free surfaces"). In the symmetric layer of terzaghi_scene it is a stable-step limit
// that the staggered coupling lowers: at 5e-5 s per seepage step it runs at cfl 0.35 and
// diverges at 0.42 and 0.5 (of the undrained step), at 2e-4 s it runs at 0.5, at 1.25e-5 s
// it diverges at 0.35; with coupling = "none" it runs at 0.7 and diverges at 0.9
// (docs/SEEPAGE.md, "Validation: Terzaghi").
TEST(Coupling, SurfaceConsistentIsRefusedWithTwoWayBiotCoupling) {
  Terzaghi c;
  std::string text = terzaghi_scene(c, "implicit", 1e-3, 10, 1);
  const std::string key = "hourglass = 1.0\n";
  text.replace(text.find(key), key.size(), key + "surface = \"consistent\"\n");
  try {
    auto sim = make(text);
    FAIL() << "accepted surface = consistent with HM coupling";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "mechanics.surface") << e.what();
    EXPECT_NE(std::string(e.what()).find("Biot"), std::string::npos) << e.what();
  }
  // With the strain-rate term off the coupling is one-way, and the option is accepted.
  auto one_way = make(text, {"coupling.strain_storage=false"});
  EXPECT_NE(one_way, nullptr);
}

// Terzaghi 1D consolidation (Terzaghi 1925; Verruijt, "Theory and problems of poroelasticity",
// Ch. 2), in the symmetric layer of terzaghi_scene: after the sudden load the pore pressure
// jumps to the undrained p0 = alpha M_B q / (M_c + alpha^2 M_B) (0.5 MPa here) and
// dissipates as p = p0 sum_m 2/m sin(m z/L) exp(-m^2 c_v t / L^2), m = pi (2k+1)/2, z from
// the nearer drained row, L = H - dx/2 the drainage length (drained row to mid-plane),
// c_v = k' / (1/M_B + alpha^2/M_c). Compared at T_v = c_v t / L^2 = 0.05, 0.2, 0.4 over the
// rows of the middle column (the two fixed rows left out), and the settlement
// int (q - alpha p)/M_c dy between the particles' heights: the whole layer (bottom row to
// top row, 2 x the half column from the mid-plane to the drained row's centre) and an
// interior gauge 4 rows in from each face. Tolerances: pressure 2.5% of p0 at T_v = 0.05 and
// 0.2, 3% at 0.4; settlement 3%; gauge 2%. Measured (dx = H/40, 12 columns): max |p - p_ref|
// 2.0 / 1.7 / 2.6% of p0; settlement -2.4 / -2.5 / -2.5%; gauge -0.8 / -1.3 / -1.4%
// (docs/SEEPAGE.md, "Validation: Terzaghi": what each error comes from, and why the layer is
// symmetric: on rollers at the base the early pressure reads 4% low). The mechanics runs
// quasi-statically (the damping of terzaghi_scene, hourglass control against the odd-even
// mode) while the seepage advances 5e-5 s per step: 7800 steps to T_v = 0.4.
TEST(Coupling, TerzaghiConsolidation) {
  const Terzaghi c;
  const double L = c.Lp();
  const std::vector<double> Tv = {0.05, 0.2, 0.4};
  const double t_end = Tv.back() * L * L / c.cv;
  const std::int64_t every = 25;
  const double seep_dt = 5e-5;
  const auto steps = static_cast<std::int64_t>(std::ceil(t_end / seep_dt / every)) * every;
  const int rows = c.rows();
  for (const std::string method : {"implicit"}) {
    auto sim = make(terzaghi_scene(c, method, seep_dt, steps, every));
    RunOptions o;
    o.out_dir = fresh_dir("terzaghi_" + method);
    const RunSummary sum = sim->run(o);
    ASSERT_EQ(sum.steps, steps);
    const Csv csv = read_csv(o.out_dir / "monitors" / "column.csv");
    ASSERT_EQ(csv.names.size(), 2u + 2u * static_cast<std::size_t>(rows));
    ASSERT_EQ(csv.names[2], "p[0]");
    const auto step_col = csv.column("step");
    ASSERT_FALSE(step_col.empty());
    for (const double tv : Tv) {
      const double t = tv * L * L / c.cv;
      // The sample at the seepage time t (step = t / seep_dt, a multiple of `every`).
      const auto want = static_cast<double>(std::llround(t / seep_dt / every) * every);
      std::size_t r = 0;
      while (r < step_col.size() && step_col[r] != want) ++r;
      ASSERT_LT(r, step_col.size()) << "no sample at step " << want;
      const double ts = want * seep_dt;
      double worst = 0;
      for (int k = 1; k + 1 < rows; ++k) {  // the top and bottom rows are fixed
        const double z = L - std::abs((k + 0.5) * c.dx - c.H);  // from the nearer drained row
        const double p = csv.rows[r][2 + 2 * k];
        worst = std::max(worst, std::abs(p - c.p(z, ts)) / c.p0());
      }
      auto uy = [&](int k) { return csv.rows[r][2 + 2 * k + 1]; };
      const double s_num = uy(0) - uy(rows - 1);
      const double s_ref = 2 * c.settlement(ts, 0.0, L);
      const double s_err = (s_num - s_ref) / s_ref;
      const int k0 = 4, k1 = rows - 5;
      const double g_num = uy(k0) - uy(k1);
      const double g_ref = 2 * c.settlement(ts, 0.0, L - 4 * c.dx);
      const double g_err = (g_num - g_ref) / g_ref;
      const double p_mid =
          0.5 * (csv.rows[r][2 + 2 * (rows / 2 - 1)] + csv.rows[r][2 + 2 * (rows / 2)]);
      std::cout << "[coupling terzaghi] " << method << " T_v = " << tv << ": max |p - p_ref| / p0 "
                << worst << ", p_mid / p0 = " << p_mid / c.p0() << " (ref "
                << c.p(L - 0.5 * c.dx, ts) / c.p0() << "); settlement " << s_num << " m vs "
                << s_ref << " m (" << 100 * s_err << "%), interior gauge " << 100 * g_err
                << "%\n";
      EXPECT_LT(worst, tv < 0.3 ? 0.025 : 0.03) << method << " T_v " << tv;
      EXPECT_LT(std::abs(s_err), 0.03) << method << " T_v " << tv;
      EXPECT_LT(std::abs(g_err), 0.02) << method << " T_v " << tv;
    }
  }
}

// ---------------------------------------------------------------- Ogata-Banks

namespace {

// C / C0 at x >= 0 of the half-line held at C0 at x = 0 from t = 0, uniform velocity u and
// diffusivity D (Ogata & Banks 1961):
//   1/2 [erfc((x - u t) / (2 sqrt(D t))) + exp(u x / D) erfc((x + u t) / (2 sqrt(D t)))]
using htmsph::reference::ogata_banks;  // shared with `htmsph validate`

// A strip L x Hs, head H1 on the left column and 0 on the right (steady seepage: a uniform
// Darcy velocity v = kappa H1 / (L - dx)), temperature 1 on the left column, 0 initially.
// rho c = 1 J/(m^3 K) (thermal_diffusivity alone) and rho_w c_w = 1: the heat moves at v.
std::string ogata_scene(double dx, double L, double Hs, double D, double v, double t,
                        const std::string& heat_method, const std::string& coupling) {
  const double kappa = 1.0, H1 = v * (L - dx) / kappa;
  return R"(
title = "Ogata-Banks"
[domain]
origin = [0.0, 0.0]
width = )" + fmt(L) + R"(
height = )" + fmt(Hs) + R"(
[discretisation]
spacing = )" + fmt(dx) + R"(
support_factor = 3.015
[materials.rock]
porosity = 0.5
hydraulic_conductivity = )" + fmt(kappa) + R"(
water_density = 1.0
water_specific_heat = 1.0
thermal_diffusivity = )" + fmt(D) + R"(
[physics]
seepage = true
heat = true
coupling = ")" + coupling + R"("
[seepage]
method = "steady"
[heat]
method = ")" + heat_method + R"("
[initial]
pore_pressure = 0.0
temperature = 0.0
[[boundary]]
region = "left"
field = "head"
value = )" + fmt(H1) + R"(
[[boundary]]
region = "right"
field = "head"
value = 0.0
[[boundary]]
region = "left"
field = "temperature"
value = 1.0
[[stage]]
name = "flow"
kind = "transient"
duration = )" + fmt(t) + R"(
[output]
fields = ["T"]
every = 100000000
)";
}

// Relative L2 error of T against `exact(x)` over the free particles, x from the fixed column.
template <class Exact>
double profile_error(const Simulation& sim, Exact exact) {
  const Particles& P = sim.state().particles;
  const auto& fixed = sim.thermal()->fixed();
  double x0 = -INFINITY;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed[i]) x0 = std::max(x0, P.X[i]);
  }
  double e2 = 0, n2 = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed[i]) continue;
    const double ref = exact(P.X[i] - x0);
    e2 += (P.T[i] - ref) * (P.T[i] - ref);
    n2 += ref * ref;
  }
  return std::sqrt(e2 / n2);
}

}  // namespace

// Ogata-Banks 1D advection-diffusion (Ogata & Banks 1961, USGS Prof. Paper 411-A): heat
// carried by a uniform Darcy velocity v = 0.01 m/s (from a steady seepage between fixed
// heads) with a = 1e-3 m^2/s, the left column at T = 1 from t = 0, strip 1 m x 0.3 m at
// dx = 0.01 m, t = 30 s (v t = 0.3 m, sqrt(a t) = 0.17 m; grid Peclet v dx / a = 0.1).
// Tolerance: 4% relative L2 (explicit and implicit heat), where the pure diffusion
// (coupling = "none") is more than 10 x as far from the reference. The Darcy velocity is
// uniform to 1% of v more than 0.1 m from the fixed columns.
TEST(Coupling, OgataBanksAdvectionDiffusion) {
  const double dx = 0.01, L = 1.0, Hs = 0.3, D = 1e-3, v = 0.01, t = 30.0;
  auto ref = [&](double x) { return ogata_banks(x, t, v, D); };
  double off_error = 0;
  {
    auto sim = make(ogata_scene(dx, L, Hs, D, v, t, "explicit", "none"));
    run(*sim, "diffusion_only");
    off_error = profile_error(*sim, ref);
    std::cout << "[coupling ogata-banks] advection off: L2 error " << off_error << "\n";
  }
  for (const std::string method : {"explicit", "implicit"}) {
    std::vector<std::string> set;
    if (method == "implicit") set.push_back("heat.dt=0.05");  // 4 x the explicit limit
    std::string scene = ogata_scene(dx, L, Hs, D, v, t, method, "HT");
    if (method == "implicit") scene.replace(scene.find("duration"), 8, "dt = 0.05\nduration");
    auto sim = make(scene, set);
    const RunSummary sum = run(*sim, "ogata_" + method);
    const Particles& P = sim->state().particles;
    // Uniform away from the fixed columns; within the support of them the truncated rows
    // make the steady head slightly non-linear (docs/SEEPAGE.md), reported as dv_end.
    double dv = 0, dv_end = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double d = std::max(std::abs(P.vwx[i] - v), std::abs(P.vwy[i]));
      (P.X[i] > 0.1 && P.X[i] < L - 0.1 ? dv : dv_end) = std::max(
          P.X[i] > 0.1 && P.X[i] < L - 0.1 ? dv : dv_end, d);
    }
    const double e = profile_error(*sim, ref);
    const HeatStats& hs = sim->thermal()->stats();
    std::cout << "[coupling ogata-banks] " << method << ": L2 error " << e << " (" << sum.steps
              << " steps), max |v_w - v| " << dv << " m/s, advection Courant "
              << hs.advection_courant << " in " << hs.advection_substeps << " substep(s); "
              << "within 0.1 m of the fixed columns max |v_w - v| " << dv_end << " m/s\n";
    EXPECT_LT(dv, 0.01 * v) << method;
    EXPECT_LT(e, 0.04) << method;
    EXPECT_GT(off_error, 10 * e) << method;
  }
}

// ---------------------------------------------------------------- balances

namespace {

// A free box (no condition) with all three physics, a non-uniform p and T and an initial
// velocity field that strains the rock: seepage explicit at the mechanical step, heat
// implicit with [heat] dt = 1 s (CG to 1e-14).
std::string box_scene(const std::string& coupling) {
  return R"(
title = "closed HTM box"
[domain]
origin = [0.0, 0.0]
width = 0.4
height = 0.3
[discretisation]
spacing = 0.02
support_factor = 3.015
[materials.rock]
density = 2600.0
youngs_modulus = 1.0e10
poisson_ratio = 0.25
porosity = 0.2
biot_coefficient = 0.8
thermal_expansion = 1.0e-5
hydraulic_conductivity = 1.0e-7
water_thermal_expansion = 2.0e-4
thermal_conductivity = 3.0
specific_heat = 900.0
[physics]
mechanics = true
seepage = true
heat = true
coupling = ")" + coupling + R"("
[seepage]
method = "explicit"
[heat]
method = "implicit"
dt = 1.0
tolerance = 1.0e-14
[initial]
pore_pressure = 1.0e6
temperature = 20.0
[[stage]]
name = "move"
kind = "transient"
steps = 200
[output]
fields = ["p", "T"]
every = 100000000
)";
}

void perturb(Particles& P) {
  for (std::size_t i = 0; i < P.n; ++i) {
    P.p[i] = 1.0e6 * (1 + 0.5 * std::sin(7 * P.X[i]) * P.Y[i] / 0.3);
    P.T[i] = 20 + 30 * std::sin(5 * P.X[i] + 3 * P.Y[i]);
    P.vx[i] = 0.1 * std::sin(std::numbers::pi * P.X[i] / 0.4) * std::cos(4 * P.Y[i]);
    P.vy[i] = -0.05 * std::cos(3 * P.X[i]) * std::sin(std::numbers::pi * P.Y[i] / 0.3);
  }
}

}  // namespace

// A closed domain conserves water (sum S V H) and heat (sum rho c V T) with the coupling
// off, to 1e-10 relative, while the rock moves; with the coupling on, the changes equal the
// coupling sources the models report (the strain-storage and thermal-pressure water, the
// thermoelastic and advected heat), to 1e-10 relative, and those sources are at least 1e3
// times that tolerance.
TEST(Coupling, ClosedDomainBalances) {
  for (const std::string coupling : {"none", "HTM"}) {
    // Uncoupled, nothing that runs reads p or T: run_uncoupled keeps the two fields running,
    // whose balances are the point here.
    std::string text = box_scene(coupling);
    if (coupling == "none") text.insert(text.find("coupling = "), "run_uncoupled = true\n");
    auto sim = make(text);
    perturb(sim->mutable_state().particles);
    // The models took their coupling history at construction, so the perturbation enters
    // the first updates as a coupling increment (balanced like any other).
    const double w0 = sim->seepage()->water_content();
    const double h0 = sim->thermal()->heat_content();
    run(*sim, "box_" + coupling);
    const double w1 = sim->seepage()->water_content();
    const double h1 = sim->thermal()->heat_content();
    const SeepageStats& ss = sim->seepage()->stats();
    const HeatStats& hs = sim->thermal()->stats();
    const double heat_sources = hs.thermoelastic_heat + hs.advected_heat;
    const double dw = (w1 - w0 - ss.coupling_volume) / std::abs(w0);
    const double dh = (h1 - h0 - heat_sources) / std::abs(h0);
    std::cout << "[coupling balance] " << coupling << ": water change " << (w1 - w0) / w0
              << " of which coupling " << ss.coupling_volume / w0 << ", residual " << dw
              << "; heat change " << (h1 - h0) / h0 << " of which thermoelastic "
              << hs.thermoelastic_heat / h0 << ", advected " << hs.advected_heat / h0
              << ", residual " << dh << "\n";
    EXPECT_LT(std::abs(dw), 1e-10) << coupling;
    EXPECT_LT(std::abs(dh), 1e-10) << coupling;
    if (coupling == "none") {
      EXPECT_EQ(ss.coupling_volume, 0.0);
      EXPECT_EQ(heat_sources, 0.0);
    } else {
      EXPECT_GT(std::abs(ss.coupling_volume), 1e-7 * std::abs(w0));
      EXPECT_GT(std::abs(hs.thermoelastic_heat), 1e-7 * std::abs(h0));
      EXPECT_GT(std::abs(hs.advected_heat), 1e-7 * std::abs(h0));
    }
  }
}

// ---------------------------------------------------------------- switches

// [physics] coupling and the [coupling] table: the shorthand sets the pairs, the table single
// terms; the mechanics sees biot_coefficient / thermal_expansion = 0 for the stress terms
// switched off. Bad values name the file, line, key and the allowed values.
TEST(Coupling, SwitchesAndTheirErrors) {
  const std::string base = box_scene("HTM");
  auto with = [&](const std::string& physics_value, const std::string& table) {
    std::string s = base;
    s.replace(s.find("coupling = \"HTM\""), 16, physics_value);
    return s + table;
  };
  {
    const Scene hm = parse_scene(with("coupling = \"HM\"", ""), "test.toml");
    EXPECT_TRUE(hm.coupling.biot_stress && hm.coupling.strain_storage);
    EXPECT_FALSE(hm.coupling.thermal_stress || hm.coupling.thermoelastic ||
                 hm.coupling.thermal_pressure || hm.coupling.advection ||
                 hm.coupling.thermal_permeability);
    const Scene tm = parse_scene(
        with("coupling = \"TM\"", "[coupling]\nadvection = true\nthermal_permeability = true\n"),
        "test.toml");
    EXPECT_TRUE(tm.coupling.thermal_stress && tm.coupling.thermoelastic && tm.coupling.advection &&
                tm.coupling.thermal_permeability);
    EXPECT_FALSE(tm.coupling.biot_stress || tm.coupling.strain_storage ||
                 tm.coupling.thermal_pressure);
    const Scene all = parse_scene(with("", ""), "test.toml");  // default: every term
    const ActiveCoupling a = active_coupling(all);
    EXPECT_TRUE(a.biot_stress && a.thermal_stress && a.strain_storage && a.thermal_pressure &&
                a.advection && a.thermoelastic && a.thermal_permeability);
    Scene no_heat = all;
    no_heat.physics.heat = false;
    const ActiveCoupling b = active_coupling(no_heat);
    EXPECT_TRUE(b.biot_stress && b.strain_storage);
    EXPECT_FALSE(b.thermal_stress || b.thermal_pressure || b.advection || b.thermoelastic ||
                 b.thermal_permeability);
    const Scene ht = parse_scene(with("coupling = \"HT\"", ""), "test.toml");
    EXPECT_TRUE(ht.coupling.thermal_pressure && ht.coupling.advection &&
                ht.coupling.thermal_permeability);
  }
  {
    auto sim = make(with("coupling = \"TM\"", ""));
    ASSERT_NE(sim->mechanics(), nullptr);
    EXPECT_EQ(sim->mechanics()->constants()[0].biot, 0.0);
    EXPECT_GT(sim->mechanics()->constants()[0].thermal, 0.0);
    auto hm = make(with("coupling = \"HM\"", ""));
    EXPECT_DOUBLE_EQ(hm->mechanics()->constants()[0].biot, 0.8);
    EXPECT_EQ(hm->mechanics()->constants()[0].thermal, 0.0);
    EXPECT_DOUBLE_EQ(hm->scene().materials[0][Prop::thermal_expansion].value_or(0), 1e-5);
  }
  auto error_of = [&](const std::string& text) -> std::string {
    try {
      (void)parse_scene(text, "test.toml");
    } catch (const SceneError& e) {
      return e.what();
    }
    return "";
  };
  const std::string bad = error_of(with("coupling = \"HMT\"", ""));
  std::cout << "[coupling switches] " << bad << "\n";
  EXPECT_NE(bad.find("test.toml:"), std::string::npos) << bad;
  EXPECT_NE(bad.find("physics.coupling"), std::string::npos) << bad;
  EXPECT_NE(bad.find("\"none\", \"HM\", \"TM\", \"HT\", \"HTM\""), std::string::npos) << bad;
  const std::string not_bool = error_of(with("", "[coupling]\nadvection = \"yes\"\n"));
  EXPECT_NE(not_bool.find("coupling.advection"), std::string::npos) << not_bool;
  const std::string unknown = error_of(with("", "[coupling]\nbiot = false\n"));
  EXPECT_NE(unknown.find("biot_stress"), std::string::npos) << unknown;
}

// ---------------------------------------------------------------- the upwind kernel

// kernels/advection.hpp: the upwind operator's entries (advection_entries; each rate is
// csr_apply of them). For T linear along the flow the rate is exactly -C_w v . grad T at
// every particle with an upstream link, boundaries included (1e-12 relative; the inflow
// corner has none and gets 0); for any T it is a combination of upstream differences with
// non-negative weights: offdiag_k >= 0, diag_i = -sum_k offdiag_k (1e-14 relative), so
// -diag_i (min_j T_j - T_i) <= rate_i <= -diag_i (max_j T_j - T_i) over the row's
// neighbours (the maximum principle).
TEST(Coupling, UpwindAdvectionIsExactForLinearFieldsAndMonotone) {
  auto sim = make(ogata_scene(0.05, 1.0, 0.6, 1e-3, 0.01, 1.0, "explicit", "HT"));
  const Particles& P = sim->state().particles;
  const Links& L = sim->state().links;
  std::vector<double> radial(L.size()), area(P.n), cw(P.n, 1.0), vx(P.n, 0.3), vy(P.n, -0.2);
  for (std::size_t i = 0; i < P.n; ++i) area[i] = P.volume[i] / sim->scene().discretisation.thickness;
  radial_factors(L.offsets, L.neighbour, P.X, P.Y, sph_kernel_of(sim->scene().discretisation),
                 radial, 0, P.n);
  const AdvectionOperator op{L.offsets, L.neighbour, L.intact, radial, area, P.X, P.Y,
                             vx, vy, cw, {}};
  const double speed = std::hypot(0.3, -0.2), ex = 0.3 / speed, ey = -0.2 / speed;
  std::vector<double> T(P.n), rate(P.n), diag(P.n), off(L.size());
  advection_entries(op, diag, off, 0, P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    double sum = 0;
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      EXPECT_GE(off[k], 0.0);
      sum += off[k];
    }
    EXPECT_NEAR(diag[i], -sum, 1e-14 * sum) << i;
  }
  for (std::size_t i = 0; i < P.n; ++i) T[i] = 2 + 0.5 * (ex * P.X[i] + ey * P.Y[i]);
  (void)csr_apply(L.offsets, L.neighbour, diag, off, T, rate, 0, P.n);
  double worst = 0;
  std::size_t no_upstream = 0;  // inflow corners: no upstream link, the rate is 0
  for (std::size_t i = 0; i < P.n; ++i) {
    if (diag[i] == 0) {
      ++no_upstream;
      EXPECT_EQ(rate[i], 0.0);
      continue;
    }
    worst = std::max(worst, std::abs(rate[i] + speed * 0.5) / (speed * 0.5));
  }
  std::cout << "[coupling upwind] linear field: max relative error " << worst << " over "
            << P.n - no_upstream << " particles (" << no_upstream << " without an upstream link)\n";
  EXPECT_LT(worst, 1e-12);
  EXPECT_LE(no_upstream, 2u);
  for (std::size_t i = 0; i < P.n; ++i) T[i] = std::sin(37.0 * static_cast<double>(i)) * std::cos(11.0 * P.X[i]);
  (void)csr_apply(L.offsets, L.neighbour, diag, off, T, rate, 0, P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    double lo = T[i], hi = T[i];
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      lo = std::min(lo, T[L.neighbour[k]]);
      hi = std::max(hi, T[L.neighbour[k]]);
    }
    EXPECT_LE(diag[i], 0.0);
    EXPECT_LE(rate[i], -diag[i] * (hi - T[i]) + 1e-12) << i;
    EXPECT_GE(rate[i], -diag[i] * (lo - T[i]) - 1e-12) << i;
  }
  // A velocity along a lattice line up to rounding (vy = 1e-18 vx): the inflow column's
  // links along the column are across the flow, with -e . d ~ 1e-18 dx of either sign; they
  // are not upstream, so that column gets 0 and no row's sum_up b_ij exceeds
  // |v| / (0.2 r_min) (the lattice's nearest neighbours at dx).
  std::vector<double> along(P.n, 0.3), tiny(P.n, 0.3e-18);
  const AdvectionOperator lattice{L.offsets, L.neighbour, L.intact, radial, area, P.X, P.Y,
                                  along, tiny, cw, {}};
  advection_entries(lattice, diag, off, 0, P.n);
  const double dx = 0.05, x_min = *std::min_element(P.X.begin(), P.X.end());
  for (std::size_t i = 0; i < P.n; ++i) {
    EXPECT_LE(-diag[i], 0.3 * cw[i] / (kUpwindCosine * dx) * (1 + 1e-12)) << i;
    if (P.X[i] < x_min + 0.5 * dx) {
      EXPECT_EQ(diag[i], 0.0) << i;
    }
  }
}

// The Ogata-Banks strip with advection (explicit heat, HT) under each run-time SIMD path
// (kernels/simd.hpp): every link loop of the scene runs on it (the explicit Laplacian, the
// Darcy velocity, the upwind operator); after 30 s of heat time T, p and the Darcy velocity
// are bitwise the same on every path the build and CPU have.
TEST(Coupling, EveryRunTimeSimdPathGivesTheSameBits) {
  std::vector<double> first;
  for (const SimdPath path : simd_paths_available()) {
    const SimdPathScope scope(path);
    auto sim = make(ogata_scene(0.02, 1.0, 0.2, 1e-3, 0.01, 30.0, "explicit", "HT"));
    run(*sim, std::string("ogata_paths_") + std::string(simd_path_name(path)));
    const Particles& P = sim->state().particles;
    std::vector<double> state(P.T);
    for (const auto* f : {&P.p, &P.kappa}) state.insert(state.end(), f->begin(), f->end());
    state.insert(state.end(), P.vwx.begin(), P.vwx.end());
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

// The upwind operator's run-time SIMD paths (kernels/simd.hpp, over pack_advection's records)
// against the scalar reference on the Ogata-Banks strip with random velocities (every 29th
// at rest), every 11th pair broken, every 13th particle inactive: every path the build and
// CPU have gives the reference's entries bitwise, for any split of the rows; the
// lattice-line velocity of the test above too.
TEST(Coupling, UpwindPathsGiveTheReferenceBitwise) {
  auto sim = make(ogata_scene(0.05, 1.0, 0.6, 1e-3, 0.01, 1.0, "explicit", "HT"));
  const Particles& P = sim->state().particles;
  Links L = sim->state().links;
  for (std::size_t k = 0; k < L.size(); k += 11) {
    if (L.twin[k] > k) L.intact[k] = L.intact[L.twin[k]] = 0;
  }
  std::vector<double> radial(L.size()), area(P.n), cw(P.n), vx(P.n), vy(P.n);
  std::vector<std::uint8_t> active(P.n, 1);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < P.n; ++i) {
    area[i] = P.volume[i] / sim->scene().discretisation.thickness;
    cw[i] = 1e3 * (1.5 + u(rng));
    vx[i] = i % 29 == 3 ? 0.0 : u(rng);
    vy[i] = i % 29 == 3 ? 0.0 : u(rng);
    if (i % 13 == 4) active[i] = 0;
  }
  radial_factors(L.offsets, L.neighbour, P.X, P.Y, sph_kernel_of(sim->scene().discretisation),
                 radial, 0, P.n);
  std::vector<double> storage(4 * P.n);
  const std::span<double> records(storage);
  int compared = 0;
  const auto compare = [&](std::span<const double> wx, std::span<const double> wy) {
    AdvectionOperator op{L.offsets, L.neighbour, L.intact, radial, area, P.X, P.Y,
                         wx, wy, cw, active};
    std::vector<double> rd(P.n), ro(L.size());
    advection_entries_reference(op, rd, ro, 0, P.n);
    EXPECT_LT(*std::min_element(rd.begin(), rd.end()), 0.0);
    pack_advection(op, records, 0, P.n);
    op.packed = records;
    for (const SimdPath path : simd_paths_available()) {
      SCOPED_TRACE(std::string(simd_path_name(path)));
      const SimdPathScope scope(path);
      std::vector<double> sd(P.n, -1), so(L.size(), -1), pd(P.n, -1), po(L.size(), -1);
      advection_entries(op, sd, so, 0, P.n);
      for (std::size_t b = 0; b < P.n; b += 7) advection_entries(op, pd, po, b, std::min(P.n, b + 7));
      EXPECT_EQ(0, std::memcmp(sd.data(), rd.data(), P.n * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(so.data(), ro.data(), L.size() * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(pd.data(), rd.data(), P.n * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(po.data(), ro.data(), L.size() * sizeof(double)));
      ++compared;
    }
  };
  compare(vx, vy);
  const std::vector<double> along(P.n, 0.3), tiny(P.n, 0.3e-18);
  compare(along, tiny);
  EXPECT_EQ(compared, 2 * static_cast<int>(simd_paths_available().size()));
}

// ---------------------------------------------------------------- fixed-stress split

namespace {

// A closed, practically impermeable block (undrained over the run), heated by 10 K at once
// (every particle held at 30 degC from the first flow stage), the mechanics paused while the
// water flows (steady_flow stages) and free to expand in a geostatic stage between them.
// E = 10 GPa, nu = 0.25: lambda + 2G = 12 GPa (the split's constrained modulus), lambda + G =
// 8 GPa (the free plane-strain block's); alpha = 0.8, n = 0.2, K_s = K / (1 - alpha).
std::string undrained_block(const std::string& split, bool expand) {
  return R"(
title = "undrained heated block"
[domain]
origin = [0.0, 0.0]
width = 0.2
height = 0.2
[discretisation]
spacing = 0.02
support_factor = 3.015
[materials.rock]
density = 2600.0
youngs_modulus = 1.0e10
poisson_ratio = 0.25
porosity = 0.2
biot_coefficient = 0.8
grain_bulk_modulus = 3.3333333333333333e10
thermal_expansion = 1.0e-5
hydraulic_conductivity = 1.0e-20
water_thermal_expansion = 2.0e-4
thermal_conductivity = 3.0
specific_heat = 900.0
[physics]
mechanics = true
seepage = true
heat = true
[coupling]
advection = false
[seepage]
method = "implicit"
split = ")" + split + R"("
[heat]
method = "implicit"
[initial]
temperature = 20.0
[[boundary]]
region = "all"
field = "temperature"
value = 30.0
[[stage]]
name = "heat_up"
kind = "steady_flow"
dt = 1.0
steps = 3
)" + std::string(expand ? R"(
[[stage]]
name = "expand"
kind = "geostatic"
steps = 20000
local_damping = 0.8
stop = { residual = 1e-7 }
[[stage]]
name = "flow"
kind = "steady_flow"
dt = 1.0
steps = 1
)" : "") + R"(
[output]
fields = ["p", "T"]
every = 100000000
)";
}

double mean_pressure(const Particles& P) {
  double s = 0;
  for (std::size_t i = 0; i < P.n; ++i) s += P.p[i];
  return s / static_cast<double>(P.n);
}

}  // namespace

// Reference: the undrained thermoporoelastic response (McTigue 1986) of the fluid balance
// (1/M) dp + alpha d eps - beta_z dT = 0, beta_z = n beta_w + (alpha - n) 3 beta. Three
// updates with the mechanics paused (the temperature jumps before the first): fixed strain
// gives dp = M beta_z dT; fixed stress
// predicts d eps = (alpha dp + 3 K beta dT) / (lambda + 2G) and gives
// dp = (beta_z - alpha 3K beta / (lambda + 2G)) / (1/M + alpha^2 / (lambda + 2G)) dT, both to
// 1e-9 relative (the later updates keep the prediction while the mechanics waits). After the
// free block expands (geostatic stage), the next update corrects the
// prediction towards the free block's undrained value (lambda + G in place of lambda + 2G):
// the error at least halves. Water is conserved to 1e-10 against the coupling volume.
TEST(Coupling, FixedStressSplitPredictsTheUndrainedResponse) {
  const double E = 1e10, nu = 0.25, alpha = 0.8, n = 0.2, beta = 1e-5, dT = 10;
  const double G = E / (2 * (1 + nu)), K = E / (3 * (1 - 2 * nu)), lambda = K - 2 * G / 3;
  const double inv_m = n * 4.4e-10 + (alpha - n) * (1 - alpha) / K;
  const double beta_z = n * 2e-4 + (alpha - n) * 3 * beta;
  const double three_k_beta = 3 * K * beta;
  auto undrained = [&](double modulus) {
    return (beta_z - alpha * three_k_beta / modulus) / (inv_m + alpha * alpha / modulus) * dT;
  };
  const double p_free = undrained(lambda + G);
  double error_before = 0;
  for (const std::string split : {"fixed_strain", "fixed_stress"}) {
    auto sim = make(undrained_block(split, false));
    run(*sim, "undrained_" + split + "_1");
    const double p1 = mean_pressure(sim->state().particles);
    const double expect = split == "fixed_stress" ? undrained(lambda + 2 * G) : beta_z / inv_m * dT;
    std::cout << "[undrained] " << split << ": first update " << p1 << " Pa (expected " << expect
              << "), free block " << p_free << "\n";
    EXPECT_NEAR(p1, expect, 1e-9 * expect) << split;
    if (split == "fixed_stress") error_before = std::abs(p1 - p_free);
  }
  auto sim = make(undrained_block("fixed_stress", true));
  const double w0 = sim->seepage()->water_content();
  run(*sim, "undrained_expand");
  const double p3 = mean_pressure(sim->state().particles);
  const double w1 = sim->seepage()->water_content();
  std::cout << "[undrained] after the expansion: " << p3 << " Pa (free block " << p_free
            << ", error " << std::abs(p3 - p_free) << " against " << error_before << ")\n";
  EXPECT_LT(std::abs(p3 - p_free), 0.5 * error_before);
  EXPECT_NEAR(w1 - w0, sim->seepage()->stats().coupling_volume, 1e-10 * std::abs(w1 - w0));
}
