// The validation cases of `htmsph validate`: each runs its scene (scenarios/validation/*.toml,
// scenarios/kirsch_hole.toml) at the quick or the full size (--set overrides) and compares
// the result with its analytic reference (engine/validate/references.hpp). The tolerances of
// the full sizes are those of the test suites (tests/test_heat.cpp, test_seepage.cpp,
// test_kirsch.cpp, test_coupling.cpp); the quick sizes' come from the first-order
// convergence of each case, with the figures measured in docs/VALIDATION.md.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"
#include "engine/validate/references.hpp"
#include "engine/validate/validate.hpp"

namespace htmsph::validate {

namespace {

namespace ref = htmsph::reference;

std::string spacing_set(double dx) { return "discretisation.spacing=" + std::to_string(dx); }

// ---------------------------------------------------------------- conduction_erfc
// T against erfc_strip at the end of the stage, every particle, x from the fixed column.
// L2 relative to the exact profile's norm; max relative to T1 = 1. Measured (test_heat):
// 3.73% at L/25, 0.84% at L/100; tolerance 5% quick, 1% full.
std::vector<Row> conduction_erfc(CaseContext& c) {
  const double dx = c.quick() ? 0.04 : 0.01;
  RunSummary s;
  auto sim = c.run("conduction_erfc", {spacing_set(dx)}, &s);
  const Particles& P = sim->state().particles;
  const auto& fixed = sim->thermal()->fixed();
  const double a = *sim->scene().materials[0][Prop::thermal_conductivity] /
                   (*sim->scene().materials[0][Prop::density] * *sim->scene().materials[0][Prop::specific_heat]);
  double x0 = -INFINITY, xmax = -INFINITY;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed[i]) x0 = std::max(x0, P.X[i]);
    xmax = std::max(xmax, P.X[i]);
  }
  const double Lp = xmax + 0.5 * dx - x0;
  ErrorSum e;
  for (std::size_t i = 0; i < P.n; ++i) e.add(P.T[i], ref::erfc_strip(P.X[i] - x0, Lp, a * s.time));
  const std::string size = "dx = L/" + std::to_string(static_cast<int>(std::lround(1.0 / dx)));
  return {make_row("T", size, e, 1.0, Norm::l2, c.quick() ? 0.05 : 0.01)};
}

// ---------------------------------------------------------------- seepage_radial
// p against p0 ln(r/a) / ln(b/a), a and b the equivalent radii of the least-squares line
// through the solution, for a + 2 dx <= r <= b - 2 dx; max relative to p0. Tolerance
// (max): 1% full (test_seepage, measured 0.73%), 2% quick.
std::vector<Row> seepage_radial(CaseContext& c) {
  const double dx = c.quick() ? 0.04 : 0.02, a0 = 0.2, b0 = 1.0, p0 = 1.0e6;
  auto sim = c.run("seepage_radial", {spacing_set(dx)});
  const Particles& P = sim->state().particles;
  std::vector<double> r, p;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double ri = std::hypot(P.X[i], P.Y[i]);
    if (ri < a0 + 2 * dx || ri > b0 - 2 * dx) continue;
    r.push_back(ri), p.push_back(P.p[i]);
  }
  const ref::LogLine line = ref::log_fit(r, p);
  const double a = line.radius_at(0.0), b = line.radius_at(p0);
  ErrorSum e;
  for (std::size_t k = 0; k < r.size(); ++k) e.add(p[k], p0 * std::log(r[k] / a) / std::log(b / a));
  std::vector<Row> rows{make_row("p", "dx = " + std::to_string(dx).substr(0, 4) + " m", e, p0, Norm::max,
                                 c.quick() ? 0.02 : 0.01)};
  // The equivalent radii must lie within dx of the nominal ones for the comparison to hold.
  ErrorSum ea;
  ea.add(a, a0);
  rows.push_back(make_row("equivalent hole radius", rows[0].size, ea, a0, Norm::max, dx / a0));
  return rows;
}

// ---------------------------------------------------------------- borehole_cooling
// T / dT against the Stehfest inverse at every free particle with r <= 4 rb; r_w from the
// steady log fit of borehole_steady. Max relative to |dT|. Tolerance (max): 2% full
// (test_heat, measured 1.85%), 4% quick (dx = rb/5).
std::vector<Row> borehole_cooling(CaseContext& c) {
  const double rb = 0.1, half = 0.8, dT = -100.0;
  const double dx = c.quick() ? 0.02 : 0.01;
  double rw = 0;
  {
    auto steady = c.run("borehole_steady", {spacing_set(dx)});
    const Particles& P = steady->state().particles;
    std::vector<double> r, T;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double ri = std::hypot(P.X[i], P.Y[i]);
      if (ri < rb + 2 * dx || ri > half - 2 * dx) continue;
      r.push_back(ri), T.push_back(P.T[i]);
    }
    rw = ref::log_fit(r, T).radius_at(100.0);
  }
  RunSummary s;
  auto sim = c.run("borehole_cooling", {spacing_set(dx)}, &s);
  const Particles& P = sim->state().particles;
  const auto& fixed = sim->thermal()->fixed();
  ErrorSum e;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double ri = std::hypot(P.X[i], P.Y[i]);
    if (fixed[i] || ri > 4 * rb) continue;
    e.add(P.T[i], dT * ref::borehole_wall_step(std::max(ri, rw), rw, 1.0, s.time));
  }
  const std::string size = "dx = rb/" + std::to_string(static_cast<int>(std::lround(rb / dx)));
  return {make_row("T", size, e, std::abs(dT), Norm::max, c.quick() ? 0.04 : 0.02)};
}

// ---------------------------------------------------------------- kirsch
// The settled plate against Kirsch at each particle's (r, theta): the hoop stress of the
// rows nearest the axes (|offset| <= dx/2) from the second row out to r = 4a (max relative
// to the local value), the wall row's hoop stress, and the excavation-induced radial
// displacement of the wall particles within 10 deg of the axes (L2 relative; their max
// errors relative to each particle's own value too: the hoop stress on the axes is never
// small, at least |Sy| = 10 MPa). Tolerances
// (test_kirsch, a/dx = 10): 3% (axes), 3.5% (wall row), 3% (wall u_r). Quick (a/dx = 5,
// docs/VALIDATION.md "Convergence of the wall row": +5.1% / +3.1% wall row, +0.9% / +2.6%
// wall u_r): 7%, 4%.
std::vector<Row> kirsch(CaseContext& c) {
  const double dx = c.quick() ? 0.2 : 0.1;
  auto sim = c.run("kirsch_hole", {spacing_set(dx)});
  const Scene& scene = sim->scene();
  const Hole& hole = scene.domain.holes.at(0);
  const double E = *scene.materials[0][Prop::youngs_modulus];
  const double nu = *scene.materials[0][Prop::poisson_ratio];
  ref::KirschHole K;
  K.a = hole.radius;
  K.Sy = -scene.initial.vertical_stress.value_or(0.0);
  K.Sx = scene.initial.lateral_coefficient * K.Sy;
  K.G = E / (2 * (1 + nu));
  K.kappa = 3 - 4 * nu;
  const Particles& P = sim->state().particles;
  const int wall_bit = sim->state().groups.bit("wall:" + hole.name);
  double wall_along[2] = {INFINITY, INFINITY};
  ErrorSum axes, wall_row, wall_ur;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < P.n; ++i) {
      if (!P.active[i]) continue;
      const double x = P.X[i] - hole.centre[0], y = P.Y[i] - hole.centre[1];
      const double r = std::hypot(x, y), th = std::atan2(y, x);
      for (int ax = 0; ax < 2; ++ax) {
        const double off = ax == 0 ? std::abs(y) : std::abs(x);
        const double along = ax == 0 ? std::abs(x) : std::abs(y);
        if (off > 0.5 * dx * (1 + 1e-6) || r > 4 * K.a + 1e-9) continue;
        if (pass == 0) {
          wall_along[ax] = std::min(wall_along[ax], along);
          continue;
        }
        const double cs = std::cos(th), sn = std::sin(th);
        const double stt = P.sxx[i] * sn * sn + P.syy[i] * cs * cs - 2 * P.sxy[i] * sn * cs;
        const double ana = K.hoop(r, th);
        if ((along - wall_along[ax]) / dx < 0.5) {
          wall_row.add(stt, ana);
        } else {
          axes.add(stt, ana);
        }
      }
    }
  }
  const double pi = std::numbers::pi;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.active[i] || wall_bit < 0 || !P.in_group(i, wall_bit)) continue;
    const double x = P.X[i] - hole.centre[0], y = P.Y[i] - hole.centre[1];
    const double r = std::hypot(x, y), th = std::atan2(y, x);
    const double dth0 = std::abs(std::remainder(th, pi));
    const double dth90 = std::abs(std::remainder(th - 0.5 * pi, pi));
    if (std::min(dth0, dth90) > 10 * pi / 180) continue;
    wall_ur.add(P.ux[i] * std::cos(th) + P.uy[i] * std::sin(th), K.induced_ur(r, th));
  }
  const std::string size = "a/dx = " + std::to_string(static_cast<int>(std::lround(K.a / dx)));
  Row a = make_row("hoop stress, axes 2nd row-4a", size, axes, 0.0, Norm::max, 0.03);
  Row w = make_row("hoop stress, wall row", size, wall_row, 0.0, Norm::l2, c.quick() ? 0.07 : 0.035);
  Row u = make_row("u_r, wall within 10 deg", size, wall_ur, 0.0, Norm::l2, c.quick() ? 0.04 : 0.03);
  return {a, w, u};
}

// ---------------------------------------------------------------- ogata_banks
// T against Ogata-Banks over the free particles, x from the fixed column, v from the head
// drop over the distance between the fixed columns. L2 relative. Tolerance 4% (test_coupling,
// measured 0.73% at dx = 0.01 m), quick the same.
std::vector<Row> ogata_banks(CaseContext& c) {
  const double dx = c.quick() ? 0.02 : 0.01;
  RunSummary s;
  auto sim = c.run("ogata_banks", {spacing_set(dx)}, &s);
  const Scene& scene = sim->scene();
  double H1 = 0;
  for (const auto& b : scene.boundaries) {
    if (b.field == BcField::head && b.region == "left") H1 = b.value;
  }
  const double kappa = *scene.materials[0][Prop::hydraulic_conductivity];
  const double D = *scene.materials[0][Prop::thermal_diffusivity];
  const double v = kappa * H1 / (scene.domain.width - dx);
  const Particles& P = sim->state().particles;
  const auto& fixed = sim->thermal()->fixed();
  double x0 = -INFINITY;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed[i]) x0 = std::max(x0, P.X[i]);
  }
  ErrorSum e;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!fixed[i]) e.add(P.T[i], ref::ogata_banks(P.X[i] - x0, s.time, v, D));
  }
  return {make_row("T", "dx = " + std::to_string(dx).substr(0, 4) + " m", e, 1.0, Norm::l2, 0.04)};
}

}  // namespace

const std::vector<std::pair<CaseInfo, CaseFunction>>& case_table() {
  static const std::vector<std::pair<CaseInfo, CaseFunction>> table{
      {{"conduction_erfc", "1D conduction into a strip against erfc with images (Carslaw & Jaeger)",
        "dx = L/25", "dx = L/100"},
       conduction_erfc},
      {{"seepage_radial", "steady radial seepage to a hole against p0 ln(r/a)/ln(b/a) (Thiem)",
        "dx = 0.04 m", "dx = 0.02 m"},
       seepage_radial},
      {{"borehole_cooling", "borehole wall cooling against the Stehfest inverse of the K0 solution",
        "dx = rb/5", "dx = rb/10"},
       borehole_cooling},
      {{"ogata_banks", "advection-diffusion of heat by steady seepage against Ogata-Banks",
        "dx = 0.02 m", "dx = 0.01 m"},
       ogata_banks},
      {{"kirsch", "circular hole under biaxial far-field stress against Kirsch (1898)", "a/dx = 5",
        "a/dx = 10"},
       kirsch},
  };
  return table;
}

}  // namespace htmsph::validate
