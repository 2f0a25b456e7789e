// The validation cases of `htmsph validate`: each runs its scene (scenarios/validation/*.toml,
// scenarios/kirsch_hole.toml) at the quick or the full size (--set overrides) and compares
// the result with its analytic reference (engine/validate/references.hpp). The tolerances of
// the full sizes are those of the test suites (tests/test_heat.cpp, test_seepage.cpp,
// test_kirsch.cpp, test_coupling.cpp, test_mechanics.cpp, test_fracture.cpp); the quick
// sizes' come from the measured convergence of each case (docs/VALIDATION.md). Each case's
// spacing is its length L over n (CaseContext::spacing): the quick, the full and the
// convergence levels of `htmsph validate --convergence`, with the method choices of each.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <numbers>
#include <string>
#include <vector>

#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"
#include "engine/state/nearest.hpp"
#include "engine/validate/references.hpp"
#include "engine/validate/validate.hpp"

namespace htmsph::validate {

namespace {

namespace ref = htmsph::reference;

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string spacing_set(double dx) { return "discretisation.spacing=" + num(dx); }
std::string over(const char* what, int n) { return std::string("dx = ") + what + "/" + std::to_string(n); }

/// A row of one scalar measurement against its reference value (L2 and max: |e| / |ref|).
Row scalar_row(const std::string& field, const std::string& size, double measured, double ref,
               double tolerance, Bound bound) {
  ErrorSum e;
  e.add(std::isfinite(measured) ? measured : INFINITY, ref);
  return make_row(field, size, e, 0.0, Norm::max, tolerance, bound);
}
constexpr Bound target = Bound::target, regression = Bound::regression;

// ---------------------------------------------------------------- conduction_erfc
// T against erfc_strip at the end of the stage, every particle, x from the fixed column.
// L2 relative to the exact profile's norm; max relative to T1 = 1. Measured (test_heat):
// 3.73% at L/25, 0.84% at L/100; tolerance 5% quick, 1% full (regression bounds). Second
// row: the left side's value and the other sides' zero flux held at the wall itself (at =
// "wall": odd and even mirrors, docs/HEAT.md) with [heat] normalise, x from the side x = 0:
// tolerance 1% quick and full (a target; measured in the table, docs/VALIDATION.md).
std::vector<Row> conduction_erfc(CaseContext& c) {
  const double dx = c.spacing();
  RunSummary w;
  auto held = c.run("conduction_erfc",
                    {spacing_set(dx), "boundary[0].at=\"wall\"", "boundary[1].at=\"wall\"",
                     "boundary[2].at=\"wall\"", "boundary[3].at=\"wall\"", "heat.normalise=true"},
                    &w);
  ErrorSum at_wall;
  {
    const Particles& P = held->state().particles;
    const double a = *held->scene().materials[0][Prop::thermal_conductivity] /
                     (*held->scene().materials[0][Prop::density] *
                      *held->scene().materials[0][Prop::specific_heat]);
    const double L = held->scene().domain.width;
    for (std::size_t i = 0; i < P.n; ++i) at_wall.add(P.T[i], ref::erfc_strip(P.X[i], L, a * w.time));
  }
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
  return {make_row("T", over("L", c.n()), e, 1.0, Norm::l2, c.quick() ? 0.05 : 0.01, regression),
          make_row("T, held and insulated at the walls, normalised", over("L", c.n()), at_wall, 1.0,
                   Norm::l2, 0.01, target)};
}

// ---------------------------------------------------------------- seepage_radial
// p against p0 ln(r/a) / ln(b/a), a and b the equivalent radii of the least-squares line
// through the solution, for a + 2 dx <= r <= b - 2 dx; max relative to p0. Tolerance
// (max): 1% full (test_seepage, measured 0.73%), 2% quick (regression bounds); the
// equivalent hole radius within a spacing of the hole's (a target).
std::vector<Row> seepage_radial(CaseContext& c) {
  const double dx = c.spacing(), a0 = 0.2, b0 = 1.0, p0 = 1.0e6;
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
  std::vector<Row> rows{make_row("p", over("b", c.n()), e, p0, Norm::max,
                                 c.quick() ? 0.02 : 0.01, regression)};
  // The equivalent radii must lie within dx of the nominal ones for the comparison to hold.
  ErrorSum ea;
  ea.add(a, a0);
  rows.push_back(make_row("equivalent hole radius", rows[0].size, ea, a0, Norm::max, dx / a0, target));
  return rows;
}

// ---------------------------------------------------------------- borehole_cooling
// T / dT against the Stehfest inverse at every free particle with r <= 4 rb, the wall at the
// geometric radius rb (the scene's fitted walls hold the first layer, at rb + dx/2, for the
// band from the wall to a spacing in). Max relative to |dT|. Tolerance (max): 2% full (the
// target of 2% of the step; measured 1.90%), 4% quick (dx = rb/5, measured 3.30%: a
// regression bound). Second row: the same scene with the wall held at rb itself (at =
// "wall", no particle held), every particle within 4 rb: 2%, the target, full and quick
// (measured 0.27% and 0.57%). Third: that run with [heat] normalise (the link factors over
// the rows' second moments, the wall's ghosts counted): 2%, the target (measured 0.18% and
// 0.66%; its order 2.19 in L2 over rb/4 to rb/10 against 1.35, docs/VALIDATION.md).
std::vector<Row> borehole_cooling(CaseContext& c) {
  const double rb = 0.1, dT = -100.0;
  const double dx = c.spacing();
  // The error of one run over its free particles within 4 rb.
  const auto error_of = [&](std::vector<std::string> overrides) {
    overrides.insert(overrides.begin(), spacing_set(dx));
    RunSummary s;
    auto sim = c.run("borehole_cooling", overrides, &s);
    const Particles& P = sim->state().particles;
    const auto& fixed = sim->thermal()->fixed();
    ErrorSum e;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double ri = std::hypot(P.X[i], P.Y[i]);
      if (fixed[i] || ri > 4 * rb) continue;
      e.add(P.T[i], dT * ref::borehole_wall_step(std::max(ri, rb), rb, 1.0, s.time));
    }
    return e;
  };
  // The second run holds the wall at rb itself ([[boundary]] at = "wall": the field's
  // mirror across r = rb): no particle is held, so every particle within 4 rb counts.
  return {make_row("T", over("rb", c.n()), error_of({}), std::abs(dT), Norm::max,
                   c.quick() ? 0.04 : 0.02, c.quick() ? regression : target),
          make_row("T, held at the wall, every particle", over("rb", c.n()),
                   error_of({"boundary[0].at=\"wall\""}), std::abs(dT), Norm::max, 0.02, target),
          make_row("T, held at the wall, normalised, every particle", over("rb", c.n()),
                   error_of({"boundary[0].at=\"wall\"", "heat.normalise=true"}), std::abs(dT),
                   Norm::max, 0.02, target)};
}

// ---------------------------------------------------------------- kirsch
// The settled plate against Kirsch at each particle's (r, theta): the hoop stress of the
// rows nearest the axes (|offset| <= dx/2) from the second row out to r = 4a (max relative
// to the local value), the wall row's hoop stress there, the same plate on fitted walls (its
// first layer's hoop stress at every angle, below), and the excavation-induced radial
// displacement of the wall particles within 10 deg of the axes (L2 relative; their max
// errors relative to each particle's own value too: the hoop stress on the axes is never
// small, at least |Sy| = 10 MPa). Tolerances
// (test_kirsch, a/dx = 10): 3% (axes), 3.5% (wall row), 3% (wall u_r). Quick (a/dx = 5,
// docs/VALIDATION.md "Convergence of the wall row": +5.1% / +3.1% wall row, +0.9% / +2.6%
// wall u_r): 7%, 4%. The axes' 3% is a target; the wall row's and u_r's are regression bounds
// (the wall row's target, 3% at every angle, is not met: docs/VALIDATION.md).
std::vector<Row> kirsch(CaseContext& c) {
  const double dx = c.spacing();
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
        const double stt = ref::polar_stress(P.sxx[i], P.syy[i], P.sxy[i], th).tt;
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
  const std::string size = over("a", c.n());
  Row a = make_row("hoop stress, axes 2nd row-4a", size, axes, 0.0, Norm::max, 0.03, target);
  Row w = make_row("hoop stress, wall row", size, wall_row, 0.0, Norm::l2, c.quick() ? 0.07 : 0.035,
                   regression);
  Row u = make_row("u_r, wall within 10 deg", size, wall_ur, 0.0, Norm::l2, c.quick() ? 0.04 : 0.03,
                   regression);
  // The same plate on fitted walls with surface = "quadratic" (the consistency force of the
  // scene's "consistent" holds the first layer at its neighbourhood's averaged radial stress:
  // 4.45% at a/dx = 10): the first layer (the circle r = a + dx/2) at every angle, max
  // relative to each particle's own value. Measured max 1.66% (L2 1.30%) at a/dx = 10, the
  // issue's target of 3% (met); 4.29% (3.49%) at a/dx = 5, a regression bound of 5%.
  auto fitted = c.run("kirsch_hole", {spacing_set(dx), "discretisation.walls=\"fitted\"",
                                      "mechanics.surface=\"quadratic\""});
  const Particles& Q = fitted->state().particles;
  ErrorSum ring;
  for (std::size_t i = 0; i < Q.n; ++i) {
    const double x = Q.X[i] - hole.centre[0], y = Q.Y[i] - hole.centre[1];
    const double r = std::hypot(x, y), th = std::atan2(y, x);
    if (!Q.active[i] || std::abs(r - (K.a + 0.5 * dx)) > 1e-6 * dx) continue;
    ring.add(ref::polar_stress(Q.sxx[i], Q.syy[i], Q.sxy[i], th).tt, K.hoop(r, th));
  }
  Row f = make_row("hoop stress, wall row, every angle (fitted walls)", size, ring, 0.0, Norm::max,
                   c.quick() ? 0.05 : 0.03, c.quick() ? regression : target);
  return {a, w, u, f};
}

// ---------------------------------------------------------------- ogata_banks
// T against Ogata-Banks over the free particles, x from the fixed column, v from the head
// drop over the distance between the fixed columns. L2 relative. Tolerance 4% (test_coupling,
// measured 0.73% at dx = 0.01 m), quick the same: a target (an accuracy a transport study
// needs), well above the error.
std::vector<Row> ogata_banks(CaseContext& c) {
  const double dx = c.spacing();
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
  return {make_row("T", over("L", c.n()), e, 1.0, Norm::l2, 0.04, target)};
}

// ---------------------------------------------------------------- patch_test
// u = A X + b on every particle of a free block, one step of 1 ps: F against I + A (max
// |F - I - A| over |A|_max, every particle) and the stress against the law at I + A (L2
// relative; max relative to the largest reference component). Exact up to round-off with the
// corrected gradient: tolerance 1e-8 (double precision), a target.
std::vector<Row> patch_test(CaseContext& c) {
  const double A[2][2] = {{1.5e-3, -0.7e-3}, {2.1e-3, -0.4e-3}};
  auto sim = c.load("patch_test", {spacing_set(c.spacing())});
  Particles& P = sim->mutable_state().particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    P.ux[i] = A[0][0] * P.X[i] + A[0][1] * P.Y[i] + 3e-4;
    P.uy[i] = A[1][0] * P.X[i] + A[1][1] * P.Y[i] - 2e-4;
  }
  c.run(*sim);
  const double E = *sim->scene().materials[0][Prop::youngs_modulus];
  const double nu = *sim->scene().materials[0][Prop::poisson_ratio];
  const auto ref_s = ref::euler_almansi_stress(1 + A[0][0], A[0][1], A[1][0], 1 + A[1][1], E, nu);
  const double smax = std::max({std::abs(ref_s[0]), std::abs(ref_s[1]), std::abs(ref_s[2])});
  ErrorSum eF, eS;
  for (std::size_t i = 0; i < P.n; ++i) {
    eF.add(P.Fxx[i], 1 + A[0][0]), eF.add(P.Fxy[i], A[0][1]), eF.add(P.Fyx[i], A[1][0]),
        eF.add(P.Fyy[i], 1 + A[1][1]);
    eS.add(P.sxx[i], ref_s[0]), eS.add(P.syy[i], ref_s[1]), eS.add(P.sxy[i], ref_s[2]);
  }
  const std::string size = over("L", c.n());
  return {make_row("F, every particle", size, eF, 2.1e-3, Norm::max, 1e-8, target),
          make_row("stress, every particle", size, eS, smax, Norm::max, 1e-8, target)};
}

// ---------------------------------------------------------------- pwave
// The front speed from the half-amplitude arrivals at x = 0.5 and 1.0 m against c_p (max
// relative), and the velocity behind the front at the second station against the end's
// 0.01 m/s. Regression bounds of about three times the measured errors: front speed 0.169%
// quick (H/10), 0.121% full (H/20) -> 0.5%, 0.4%; velocity 0.120%, 0.042% -> 0.4%, 0.15%.
std::vector<Row> pwave(CaseContext& c) {
  auto sim = c.load("pwave", {spacing_set(c.spacing())});
  const Particles& P = sim->state().particles;
  const std::size_t ia = nearest_particle(P, 0.5, 0.05), ib = nearest_particle(P, 1.0, 0.05);
  std::vector<double> t, va, vb;
  const Simulation* s = sim.get();
  c.run(*sim, [&] {
    t.push_back(s->state().time);
    va.push_back(s->state().particles.vx[ia]);
    vb.push_back(s->state().particles.vx[ib]);
  });
  auto crossing = [&](const std::vector<double>& v, double level) -> double {
    for (std::size_t k = 1; k < v.size(); ++k) {
      if (v[k - 1] < level && v[k] >= level) return t[k - 1] + (level - v[k - 1]) / (v[k] - v[k - 1]) * (t[k] - t[k - 1]);
    }
    return NAN;
  };
  const double dist = P.X[ib] - P.X[ia];
  const double measured = dist / (crossing(vb, 0.005) - crossing(va, 0.005));
  const Scene& sc = sim->scene();
  const double cp = ref::p_wave_speed(*sc.materials[0][Prop::youngs_modulus], *sc.materials[0][Prop::poisson_ratio],
                                      *sc.materials[0][Prop::density]);
  const std::string size = over("H", c.n());
  return {scalar_row("front speed", size, measured, cp, c.quick() ? 0.005 : 0.004, regression),
          scalar_row("vx behind the front", size, vb.empty() ? NAN : vb.back(), 0.01,
                     c.quick() ? 0.004 : 0.0015, regression)};
}

// ---------------------------------------------------------------- plate_period
// The period of the tip's oscillation from its zero crossings (twice their mean spacing) against the
// Euler-Bernoulli first mode (max relative), with the scene's surface = "quadratic" and clamp
// held at the wall. Tolerance 3% at both sizes, the physics target (measured +0.82% at
// H/dx = 20, +1.39% at H/dx = 10; at H/dx = 10 the clamp on the row +3.82%, with surface =
// "none" as well +8.67%). Of the error, +0.46% is the plane-strain plate's own (a 2D elastic solution's period
// over Euler-Bernoulli's: shear, rotary inertia, the clamped face; docs/VALIDATION.md).
std::vector<Row> plate_period(CaseContext& c) {
  const double L = 0.2, H = 0.02, v_tip = 0.05;
  auto sim = c.load("plate_period", {spacing_set(c.spacing())});
  Particles& P = sim->mutable_state().particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    P.vy[i] = P.X[i] > 0 ? v_tip * ref::plate_mode_shape(P.X[i], L) / ref::plate_mode_shape(L, L) : 0.0;
  }
  const std::size_t tip = nearest_particle(P, 0.199, 0.001);
  std::vector<double> t, uy;
  const Simulation* s = sim.get();
  c.run(*sim, [&] {
    t.push_back(s->state().time);
    uy.push_back(s->state().particles.uy[tip]);
  });
  // Zero crossings either way, after the first half period (the start is a crossing too):
  // T/2, T, 3T/2, ... apart by half periods.
  std::vector<double> zero;
  for (std::size_t k = 1; k < uy.size(); ++k) {
    if ((uy[k - 1] > 0 && uy[k] <= 0) || (uy[k - 1] < 0 && uy[k] >= 0)) {
      zero.push_back(t[k - 1] + uy[k - 1] / (uy[k - 1] - uy[k]) * (t[k] - t[k - 1]));
    }
  }
  const double period =
      zero.size() >= 2 ? 2 * (zero.back() - zero.front()) / static_cast<double>(zero.size() - 1) : NAN;
  const Scene& sc = sim->scene();
  const double ana = ref::plate_first_period(L, H, *sc.materials[0][Prop::youngs_modulus],
                                             *sc.materials[0][Prop::poisson_ratio], *sc.materials[0][Prop::density]);
  return {scalar_row("first-mode period", over("H", c.n()), period, ana, 0.03, target)};
}

// ---------------------------------------------------------------- column_gravity
// The settled column against uniaxial strain: u_y of every particle above the fixed row (L2
// relative), sigma_yy and sigma_xx of the particles 1 m or more from both ends within the
// middle fifth of the width (the side rows' one-sided neighbourhoods left out; max relative
// to the local sigma_yy, as the test does for both). Tolerances 2% / 2% / 3%
// (tests/test_mechanics.cpp ColumnSettlesUnderGravity), quick the same plus 1%: targets at
// the full size (measured 0.44%, 0.66%, 1.36%), regression bounds at the quick one (0.81%,
// 2.67%, 3.36%).
std::vector<Row> column_gravity(CaseContext& c) {
  const double dx = c.spacing();
  auto sim = c.run("column_gravity", {spacing_set(dx)});
  const Scene& sc = sim->scene();
  ref::Column K;
  K.rho = *sc.materials[0][Prop::density];
  K.g = 10.0;
  K.E = *sc.materials[0][Prop::youngs_modulus];
  K.nu = *sc.materials[0][Prop::poisson_ratio];
  K.y0 = 0.5 * dx;
  K.y_top = sc.domain.height;
  const double W = sc.domain.width;
  const Particles& P = sim->state().particles;
  ErrorSum eu, es, ex;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.Y[i] > K.y0 + 1e-9) eu.add(P.uy[i], K.uy(P.Y[i]));
    if (P.Y[i] >= 1.0 && P.Y[i] <= K.y_top - 1.0 && std::abs(P.X[i] - 0.5 * W) <= 0.1 * W + 1e-9) {
      es.add(P.syy[i], K.syy(P.Y[i]));
      ex.add(P.sxx[i] - K.sxx(P.Y[i]) + K.syy(P.Y[i]), K.syy(P.Y[i]));  // error over |sigma_yy|
    }
  }
  const std::string size = over("W", c.n());
  const double extra = c.quick() ? 0.01 : 0.0;
  const Bound b = c.quick() ? regression : target;
  return {make_row("u_y", size, eu, 0.0, Norm::l2, 0.02 + extra, b),
          make_row("sigma_yy, centre, 1 m from ends", size, es, 0.0, Norm::max, 0.02 + extra, b),
          make_row("sigma_xx (/ |s_yy|), centre", size, ex, 0.0, Norm::max, 0.03 + extra, b)};
}

// ---------------------------------------------------------------- terzaghi
// Pore pressure of every free particle (the drained top row left out) at T_v = 0.2 against
// the series (max relative to p0; tolerance 3%, tests/test_coupling.cpp TerzaghiConsolidation,
// quick 5%), and the settlement of the top row over the bottom row (relative; 4%, quick 6%).
// The full size's p is a target (measured 0.90%); the rest are regression bounds (settlement
// 3.08% full, 5.66% quick; p 1.88% quick).
std::vector<Row> terzaghi(CaseContext& c) {
  const double dx = c.spacing(), Hc = 1.0, Tv = 0.2;
  ref::Terzaghi K;
  K.Lp = Hc - 0.5 * dx;
  K.q = 1.0e6, K.Mc = 1.2e9, K.MB = 1.2e9, K.alpha = 1.0, K.cv = 1.0;
  const double t_end = Tv * K.Lp * K.Lp / K.cv;
  // The seepage step of the scene (and of the method): steps to reach t_end.
  double seep_dt = 0;
  {
    auto probe = c.load("terzaghi", {spacing_set(dx), "stage[0].steps=1"});
    seep_dt = probe->scene().seepage.dt.value_or(0.0);
  }
  if (!(seep_dt > 0)) throw std::logic_error("terzaghi: the scene needs [seepage] dt");
  const auto steps = static_cast<std::int64_t>(std::llround(t_end / seep_dt));
  auto sim = c.load("terzaghi", {spacing_set(dx), "stage[0].steps=" + std::to_string(steps)});
  c.run(*sim);
  const double t = static_cast<double>(steps) * seep_dt;
  const Particles& P = sim->state().particles;
  const auto& fixed = sim->seepage()->fixed();
  ErrorSum ep;
  double top = 0, bottom = 0;
  int ntop = 0, nbottom = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!fixed[i]) ep.add(P.p[i], K.p(K.Lp - P.Y[i], t));
    if (P.Y[i] > Hc - dx) top += P.uy[i], ++ntop;
    if (P.Y[i] < dx) bottom += P.uy[i], ++nbottom;
  }
  const double settle = top / std::max(ntop, 1) - bottom / std::max(nbottom, 1);
  const double ref_settle = -K.settlement(t, 0.5 * dx, Hc - 0.5 * dx);
  const std::string size = over("Hc", c.n());
  return {make_row("p at T_v = 0.2", size, ep, K.p0(), Norm::max, c.quick() ? 0.05 : 0.03,
                   c.quick() ? regression : target),
          scalar_row("settlement at T_v = 0.2", size, settle, ref_settle, c.quick() ? 0.06 : 0.04,
                     regression)};
}

// ---------------------------------------------------------------- tension_bar
// sigma_xx in the gauge section at the step of the first broken link against the tensile
// strength (relative; tolerance 5%, tests/test_fracture.cpp TensionBarFailsAtTheTensileStrength,
// quick 8%), and the largest stress before it (no early break: at most 5% above). Targets
// (a link breaks at its strength), except the quick size's 8% (measured 3.7%).
std::vector<Row> tension_bar(CaseContext& c) {
  auto sim = c.load("tension_bar", {spacing_set(c.spacing())});
  const std::size_t mid = nearest_particle(sim->state().particles, 0.505, 0.055);
  std::vector<std::int64_t> step;
  std::vector<double> sxx;
  const Simulation* s = sim.get();
  c.run(*sim, [&] {
    step.push_back(s->state().step);
    sxx.push_back(s->state().particles.sxx[mid]);
  });
  const Links& L = sim->state().links;
  std::int64_t first = -1;
  for (std::size_t k = 0; k < L.size(); ++k) {
    if (L.mode[k] == 1 && (first < 0 || L.broken_step[k] < first)) first = L.broken_step[k];
  }
  double at = NAN, before = -INFINITY;
  for (std::size_t k = 0; k < step.size(); ++k) {
    if (step[k] < first) before = std::max(before, sxx[k]);
    if (step[k] == first) at = sxx[k];
  }
  const double st = *sim->scene().materials[0][Prop::tensile_strength];
  const std::string size = over("H", c.n());
  Row no_early = scalar_row("peak stress before the first break", size, before, st, 0.05, target);
  no_early.pass = std::isfinite(before) && before <= 1.05 * st;
  return {scalar_row("stress at the first break", size, at, st, c.quick() ? 0.08 : 0.05,
                     c.quick() ? regression : target),
          no_early};
}

// ---------------------------------------------------------------- borehole_thermoelastic
// The cooled borehole's equilibrium stresses against the plane-strain thermoelastic
// solution of the traction-free annulus rb <= r <= R = 0.8 m (the scene's disc) at the heat
// stage's end time, the temperature's wall at the geometric radius rb (the scene's fitted
// walls: the held first layer at rb + dx/2 stands for the band from the wall to a spacing
// in): the particles with rb + dx <= r <= 4 rb, rotated to polar components: sigma_tt and
// sigma_rr (L2 relative; max relative to the wall hoop stress S |dT|), and T there (max
// relative to |dT|), against the annulus insulated at R as the disc is. The scene's surface =
// "quadratic" with hourglass 1, 80 heat steps. Tolerances from the measured sizes
// (docs/VALIDATION.md: L2 5.94% / 4.12% at rb/5, 2.53% / 2.11% at rb/10; T 3.23% / 1.86%
// max). Regression bounds all. The same rows with the temperature held at the wall itself
// (at = "wall") and normalised (measured 1.46% / 2.31% / 0.71% at rb/5, 0.49% / 0.94% /
// 0.23% at rb/10): regression bounds for the stresses, 2% (the target) for T.
std::vector<Row> borehole_thermoelastic(CaseContext& c) {
  const double dx = c.spacing(), rb = 0.1, dT = -100.0;
  const std::string size = over("rb", c.n());
  // The rows of one run: `suffix` names them, tol[3] their tolerances, bound[3] their kinds.
  const auto rows_of = [&](std::vector<std::string> overrides, const std::string& suffix,
                           const std::array<double, 3>& tol, const std::array<Bound, 3>& bound) {
    overrides.insert(overrides.begin(), spacing_set(dx));
    auto sim = c.run("borehole_thermoelastic", overrides);
    const Scene& sc = sim->scene();
    const double E = *sc.materials[0][Prop::youngs_modulus], nu = *sc.materials[0][Prop::poisson_ratio];
    const double beta = *sc.materials[0][Prop::thermal_expansion];
    ref::BoreholeThermoelastic K;
    K.rb = rb;
    K.R = 0.8;
    K.insulated = true;  // the disc's outer face conducts nothing (no condition on it)
    K.a = *sc.materials[0][Prop::thermal_diffusivity];
    K.dT = dT;
    K.S = E * beta / (1 - nu);
    // The heat clock: the cooling stage's steps times its dt.
    const double t = static_cast<double>(sc.stages.at(0).steps) * sc.stages.at(0).dt.value_or(0.0);
    const Particles& P = sim->state().particles;
    ErrorSum et, er, eT;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (!P.active[i]) continue;
      const double r = std::hypot(P.X[i], P.Y[i]);
      if (r < rb + dx * (1 - 1e-9) || r > 4 * rb) continue;
      const ref::PolarStress ps =
          ref::polar_stress(P.sxx[i], P.syy[i], P.sxy[i], std::atan2(P.Y[i], P.X[i]));
      et.add(ps.tt, K.stt(r, t));
      er.add(ps.rr, K.srr(r, t));
      eT.add(P.T[i], K.temperature_change(r, t));
    }
    const double scale = K.S * std::abs(dT);
    return std::vector<Row>{
        make_row("sigma_tt, rb + dx <= r <= 4 rb" + suffix, size, et, scale, Norm::l2, tol[0], bound[0]),
        make_row("sigma_rr, rb + dx <= r <= 4 rb" + suffix, size, er, scale, Norm::l2, tol[1], bound[1]),
        make_row("T, rb + dx <= r <= 4 rb" + suffix, size, eT, std::abs(dT), Norm::max, tol[2], bound[2])};
  };
  const bool q = c.quick();
  std::vector<Row> rows = rows_of({}, "", {q ? 0.08 : 0.04, q ? 0.06 : 0.03, q ? 0.04 : 0.025},
                                  {regression, regression, regression});
  // The same cooling with the temperature held at the wall itself (at = "wall") and the
  // normalised Laplacian (docs/HEAT.md: exact for quadratics once the wall's ghosts complete
  // the supports; on the held row it over-corrects, so the run above keeps it off).
  for (Row& r : rows_of({"boundary[0].at=\"wall\"", "heat.normalise=true"}, ", held at the wall",
                        {q ? 0.03 : 0.015, q ? 0.05 : 0.025, 0.02}, {regression, regression, target})) {
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace

namespace {

/// Method choices shared by several cases (overrides in --set syntax, given the spacing dx).
Method set(std::string name, std::vector<std::string> o) {
  return {std::move(name), [o = std::move(o)](double) { return o; }};
}
Method wendland() { return set("wendland_c2", {"discretisation.kernel=\"wendland_c2\""}); }
Method support(double f) {
  char n[32];
  std::snprintf(n, sizeof n, "support_%.2g", f);
  return set(n, {"discretisation.support_factor=" + num(f)});
}
/// Implicit heat with a step `factor` times the explicit limit dx^2 / (4 a), a the case's
/// diffusivity.
Method heat_implicit(double factor, double a) {
  return {"implicit_" + num(factor) + "x",
          [=](double dx) { return std::vector<std::string>{"heat.method=\"implicit\"",
                                                           "stage[0].dt=" + num(factor * dx * dx / (4 * a))}; }};
}

}  // namespace

const std::vector<std::pair<CaseInfo, CaseFunction>>& case_table() {
  static const std::vector<std::pair<CaseInfo, CaseFunction>> table{
      {{"conduction_erfc", "1D conduction into a strip against erfc with images (Carslaw & Jaeger)",
        "dx = L/25", "dx = L/100", 1.0, 25, 100, {10, 20, 40, 80},
        {wendland(), support(2.0), set("correction", {"heat.correction=true"}), heat_implicit(4, 1.0),
         {"implicit_dt_2.25ms", [](double) {
            return std::vector<std::string>{"heat.method=\"implicit\"", "stage[0].dt=0.00225"};
          }},
         set("normalise", {"heat.normalise=true"})}},
       conduction_erfc},
      {{"seepage_radial", "steady radial seepage to a hole against p0 ln(r/a)/ln(b/a) (Thiem)",
        "dx = b/25", "dx = b/50", 1.0, 25, 50, {20, 25, 40, 50},
        {wendland(), set("correction", {"seepage.correction=true"}),
         set("normalise", {"seepage.normalise=true"})}},
       seepage_radial},
      {{"borehole_cooling", "borehole wall cooling against the Stehfest inverse of the K0 solution",
        "dx = rb/5", "dx = rb/10", 0.1, 5, 10, {4, 5, 8, 10},
        {set("correction", {"heat.correction=true"}), heat_implicit(4, 1.0),
         set("normalise", {"heat.normalise=true"})}},
       borehole_cooling},
      {{"ogata_banks", "advection-diffusion of heat by steady seepage against Ogata-Banks",
        "dx = L/50", "dx = L/100", 1.0, 50, 100, {25, 50, 100},
        {wendland(), set("correction", {"heat.correction=true"}),
         set("normalise", {"heat.normalise=true"})}},
       ogata_banks},
      {{"terzaghi", "1D consolidation under a sudden load against Terzaghi's series (HM coupling)",
        "dx = Hc/20", "dx = Hc/40", 1.0, 20, 40, {10, 20, 40},
        {{"explicit_seepage", [](double dx) {
            // forward Euler at 0.8 of its limit dx^2 / (4 D_h), D_h = k' M_B = 2 m^2/s
            return std::vector<std::string>{"seepage.method=\"explicit\"",
                                            "seepage.dt=" + num(std::min(2.5e-5, 0.8 * dx * dx / 8))};
          }},
         set("implicit_dt_1e-4", {"seepage.dt=1e-4"}), set("correction", {"seepage.correction=true"})}},
       terzaghi},
      {{"tension_bar", "bar in uniaxial tension breaking at its tensile strength", "dx = H/5", "dx = H/10",
        0.1, 5, 10, {5, 10, 20}, {wendland(), set("link_plane", {"fracture.plane=\"link\""})}},
       tension_bar},
      {{"kirsch", "circular hole under biaxial far-field stress against Kirsch (1898)", "dx = a/5",
        "dx = a/10", 1.0, 5, 10, {5, 10, 15, 20},
        {wendland(), set("surface_none", {"mechanics.surface=\"none\""}),
         set("hourglass_0", {"mechanics.hourglass=0"})}},
       kirsch},
      {{"borehole_thermoelastic", "thermoelastic stresses around a cooled borehole (plane strain, Stehfest)",
        "dx = rb/5", "dx = rb/10", 0.1, 5, 10, {5, 10, 20},
        {set("surface_none", {"mechanics.surface=\"none\"", "mechanics.hourglass=0"})}},
       borehole_thermoelastic},
      {{"patch_test", "an affine displacement gives F = I + A and its uniform stress at every particle",
        "dx = L/10", "dx = L/40", 1.0, 10, 40, {10, 20, 40},
        {set("no_correction", {"discretisation.gradient_correction=false"}), wendland()}},
       patch_test},
      {{"pwave", "P-wave front speed in a bar in uniaxial strain against sqrt((lambda + 2G) / rho)",
        "dx = H/10", "dx = H/20", 0.1, 10, 20, {5, 10, 20, 30},
        {wendland(), support(2.5), set("hourglass_1", {"mechanics.hourglass=1.0"})}},
       pwave},
      {{"plate_period", "oscillating plate's first-mode period against Euler-Bernoulli (Gray et al. 2001)",
        "dx = H/10", "dx = H/20", 0.02, 10, 20, {5, 10, 15, 20},
        {wendland(), set("surface_none", {"mechanics.surface=\"none\""}),
         set("clamp_row", {"boundary[0].at=\"row\"", "boundary[1].at=\"row\""})}},
       plate_period},
      {{"column_gravity", "column on rollers settling under gravity against uniaxial strain",
        "dx = W/10", "dx = W/20", 1.0, 10, 20, {5, 10, 20, 40},
        {wendland(), set("surface_consistent", {"mechanics.surface=\"consistent\""}),
         set("hourglass_1", {"mechanics.hourglass=1.0"})}},
       column_gravity},
  };
  return table;
}

}  // namespace htmsph::validate
