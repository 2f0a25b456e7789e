// The paper's borehole cold shock (Sect. 3.1, Fig. 7b), reduced: the scene
// scenarios/borehole_cold_shock.toml at 0.02 m spacing (twice the case's), its four cooling
// decades and equilibria as they are. The pore-pressure change along the +x axis at 1000 s
// against the thermoporoelastic solution of a cooled, drained borehole in an infinite medium
// (engine/validate/references.hpp, BoreholeThermoporoelastic), built from the scene's own
// parameters; docs/CASES.md has the full-size numbers. And at 0.025 m, what each coupling
// term that acts there moves when it is switched off.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "engine/sim/fracture.hpp"
#include "engine/sweep/sweep_file.hpp"
#include "kernels/link_failure.hpp"
#include "engine/validate/references.hpp"
#include "sim_test_support.hpp"

namespace htmsph {
namespace {

namespace fs = std::filesystem;
using test::fresh_dir;

// Tolerances (measured at this spacing, see the test's output): the largest drop within 10%
// of the analytic one and at a radius within 2 spacings of it; every particle of the axis row
// with rb + dx <= r <= 4 rb within 12% of the analytic largest drop (the held wall row sits
// half a spacing outside the wall, as for the temperature, docs/CASES.md).
TEST(BoreholeCase, PorePressureFollowsTheThermoporoelasticSolution) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "borehole_cold_shock.toml";
  const double dx = 0.02;
  // On the lattice: the profile is its row along +x (the scene's fitted rings: the test below).
  Simulation sim(load_scene(scene, {"discretisation.spacing=0.02 m", "discretisation.walls=\"lattice\""}));
  RunOptions o;
  o.out_dir = fresh_dir("borehole_case");
  o.threads = 2;
  const RunSummary r = sim.run(o);
  ASSERT_NEAR(r.time, 1000.0, 1.0);

  // The scene's parameters (Table 1 and the benchmark set written in the scene).
  const double E = 37.5e9, nu = 0.25, beta = 7.6e-6, alpha = 0.44, n = 0.01;
  const double K = E / (3 * (1 - 2 * nu)), G = E / (2 * (1 + nu)), constrained = K + 4 * G / 3;
  const double inv_m = n * 4.4e-10 + (alpha - n) / 44.64e9;
  reference::BoreholeThermoporoelastic ref;
  ref.rb = 0.1;
  ref.a = 5.1e-6;
  ref.dT = 80.0 - 200.0;
  ref.storage = inv_m + alpha * alpha / constrained;
  ref.source = n * 3.0e-4 + (alpha - n) * 3 * beta - alpha * 3 * K * beta / constrained;
  ref.mobility = 4.0e-19 / 3.0e-4;

  const Particles& P = sim.state().particles;
  double row_y = 1e9;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.X[i] > 0 && P.Y[i] >= 0) row_y = std::min(row_y, P.Y[i]);
  }
  double drop = 0, drop_r = 0, exact_drop = 0, exact_r = 0, worst = 0, worst_r = 0;
  int compared = 0;
  for (double rr = ref.rb; rr <= 4 * ref.rb; rr += 0.0025) {
    const double p = ref.pore_pressure(rr, r.time);
    if (-p > exact_drop) exact_drop = -p, exact_r = rr;
  }
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.X[i] <= 0 || std::abs(P.Y[i] - row_y) > 1e-9) continue;
    const double rr = std::hypot(P.X[i], P.Y[i]);
    if (rr > 4 * ref.rb) continue;
    if (-P.p[i] > drop) drop = -P.p[i], drop_r = rr;
    if (rr < ref.rb + dx) continue;
    const double e = std::abs(P.p[i] - ref.pore_pressure(rr, r.time));
    if (e > worst) worst = e, worst_r = rr;
    ++compared;
  }
  std::cout << "[borehole] at t = " << r.time << " s: largest drop " << drop / 1e6 << " MPa at r = "
            << drop_r << " m (analytic " << exact_drop / 1e6 << " MPa at " << exact_r
            << " m); largest error " << worst / exact_drop << " of it at r = " << worst_r
            << " m over " << compared << " particles\n";
  EXPECT_GT(compared, 10);
  EXPECT_NEAR(drop, exact_drop, 0.10 * exact_drop);
  EXPECT_NEAR(drop_r, exact_r, 2 * dx);
  EXPECT_LT(worst, 0.12 * exact_drop);
}

/// What the coupling terms move in the borehole cold shock (reduced: 0.025 m, the four
/// cooling decades and equilibria as they are): at t = 1000 s on the particle row along +x,
/// the hoop stress sigma_yy of the wall row (tension positive), the largest pore-pressure
/// drop and the largest rise within 4 r_b, and T at the row particle nearest r = 0.14 m.
struct BoreTerms {
  double hoop = 0;  // sigma_tt of the wall row (Pa)
  double drop = 0;  // largest -p on the row, r <= 4 r_b (Pa)
  double rise = 0;  // largest p on the row, r <= 4 r_b (Pa)
  double T = 0;     // T near r = 0.14 m (degC)
};

BoreTerms bore_terms(const std::string& name, const std::vector<std::string>& extra) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "borehole_cold_shock.toml";
  // On the lattice, whose row along +x the outputs are read on (what a term moves does not
  // depend on how the wall is discretised).
  std::vector<std::string> o{"discretisation.spacing=0.025 m", "discretisation.walls=\"lattice\""};
  o.insert(o.end(), extra.begin(), extra.end());
  Simulation sim(load_scene(scene, o));
  RunOptions r;
  r.out_dir = fresh_dir("borehole_term_" + name);
  r.threads = 1;
  EXPECT_NEAR(sim.run(r).time, 1000.0, 1.0) << name;
  const Particles& P = sim.state().particles;
  double row_y = 1e9;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.X[i] > 0 && P.Y[i] >= 0) row_y = std::min(row_y, P.Y[i]);
  }
  BoreTerms t;
  double first = 1e9, near = 1e9;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.X[i] <= 0 || std::abs(P.Y[i] - row_y) > 1e-9) continue;
    const double rr = std::hypot(P.X[i], P.Y[i]);
    if (rr < first) first = rr, t.hoop = P.syy[i];
    if (std::abs(rr - 0.14) < std::abs(near - 0.14)) near = rr, t.T = P.T[i];
    if (rr > 0.4) continue;
    t.drop = std::max(t.drop, -P.p[i]);
    t.rise = std::max(t.rise, P.p[i]);
  }
  std::cout << "[borehole term] " << name << ": wall-row hoop " << t.hoop / 1e6
            << " MPa (r = " << first << " m), largest drop " << t.drop / 1e6
            << " MPa, largest rise " << t.rise / 1e6 << " MPa, T(" << near << " m) " << t.T
            << " degC\n";
  return t;
}

// Every coupling term of the borehole cold shock that acts there (a term switched off
// changes a named output, in the physically expected direction, by more than a stated
// margin). Reference values measured at 0.025 m, t = 1000 s: wall-row hoop stress
// 33.99 MPa, largest pore-pressure drop 1.328 MPa, no rise, T(0.138 m) 117.69 degC. Off:
// - thermal stress: hoop -0.21 MPa (the cooled skin no longer contracts, so nothing pulls
//   the wall in tension; what is left is the poroelastic part); asserted |hoop| < 0.05 x.
//   Drop 2.506 MPa: the skeleton's thermal contraction, which squeezes the pores and so
//   takes back part of the water's thermal drop through the strain term, is gone (the
//   source loses alpha 3 K beta / (K + 4G/3)); asserted > 1.5 x.
// - thermal pressure: no drop at all (the drop of the paper's Fig. 7b is the cooled water and
//   grains contracting, (n beta_w + (alpha - n) 3 beta_s) dT); the thermal contraction of
//   the skeleton alone raises p instead, by 1.18 MPa at most; asserted drop < 0.1 x and a rise
//   above 0.5 MPa.
// - strain storage: drop 2.651 MPa (neither the skeleton's thermal contraction nor its
//   response to the suction gives pressure back: the rigid-skeleton drop at the storage
//   n c_w + (alpha - n) / K_s); asserted > 1.5 x.
// - Biot stress: drop 1.388 MPa (the suction no longer contracts the skeleton, so the strain
//   term no longer gives part of the drop back); asserted > 1.02 x. The wall-row hoop stress
//   moves by 0.08 MPa (0.2%: p is held at 0 on the wall row), not asserted.
// None of these moves T(0.138 m) by more than 0.02 K. Not run: the thermoelastic source
// (at 0.02 m: 0.003 K, the drop by 1e-4 of itself), advection (permeability 4e-19 m^2: 0.013 K,
// the drop by 2e-4) and the thermal permeability (the scene's permeability law is not
// "stress_temperature": bitwise the same run). About 14 s on 1 thread.
TEST(BoreholeCase, EachCouplingTermActs) {
  const BoreTerms base = bore_terms("base", {});
  EXPECT_GT(base.hoop, 25e6) << "cooling pulls the wall in tension";
  EXPECT_GT(base.drop, 1.0e6) << "cooling lowers the pore pressure";
  const BoreTerms thermal = bore_terms("thermal", {"coupling.thermal_stress=false"});
  EXPECT_LT(std::abs(thermal.hoop), 0.05 * base.hoop) << "thermal stress: hoop";
  EXPECT_GT(thermal.drop, 1.5 * base.drop) << "thermal stress: drop";
  const BoreTerms tp = bore_terms("pressure", {"coupling.thermal_pressure=false"});
  EXPECT_LT(tp.drop, 0.1 * base.drop) << "thermal pressure: drop";
  EXPECT_GT(tp.rise, 0.5e6) << "thermal pressure: the contraction alone raises p";
  const BoreTerms storage = bore_terms("storage", {"coupling.strain_storage=false"});
  EXPECT_GT(storage.drop, 1.5 * base.drop) << "strain storage";
  const BoreTerms biot = bore_terms("biot", {"coupling.biot_stress=false"});
  EXPECT_GT(biot.drop, 1.02 * base.drop) << "Biot stress";
}

// Fitted walls (docs/SCENE_FORMAT.md, "Fitted walls"), the scene as shipped, at the case's
// own spacing (a / dx = 10): the wall's held temperature and pressure on the first layer, all of
// it at r = a + dx / 2, and the rings beyond it. Reference: the problem is axisymmetric, so
// every particle of a ring is to read the same. Asserted at 1000 s: the first layer's hoop
// stress within 3% of its mean at every angle (measured +-1.5%; the lattice's wall row, its
// particles from r = 1.012 a to 1.098 a: 27.0 to 52.5 MPa about a mean of 37.3 MPa, -28% to
// +41%) and the temperature of the second layer the same all round within 0.1 K (measured
// a standard deviation of 0.01-0.05 K over the four decades; the lattice's row at 1.1-1.2 a:
// 0.6-4.7 K). About 30 s on 1 thread.
TEST(BoreholeCase, FittedWallsKeepTheColdShockAxisymmetric) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "borehole_cold_shock.toml";
  Simulation sim(load_scene(scene));
  ASSERT_EQ(sim.scene().discretisation.walls, WallFit::fitted) << "the scene as shipped";
  const double a = sim.scene().domain.holes.at(0).radius, dx = sim.scene().discretisation.spacing;
  RunOptions o;
  o.out_dir = fresh_dir("borehole_fitted");
  o.threads = 2;
  const RunSummary r = sim.run(o);
  ASSERT_NEAR(r.time, 1000.0, 1.0);
  const Particles& P = sim.state().particles;
  std::vector<double> hoop, T2;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double rr = std::hypot(P.X[i], P.Y[i]), th = std::atan2(P.Y[i], P.X[i]);
    const double c = std::cos(th), s = std::sin(th);
    if (std::abs(rr - (a + 0.5 * dx)) < 1e-9) {
      hoop.push_back(P.sxx[i] * s * s + P.syy[i] * c * c - 2 * P.sxy[i] * s * c);
    } else if (std::abs(rr - (a + 1.5 * dx)) < 1e-9) {
      T2.push_back(P.T[i]);
    }
  }
  ASSERT_GE(hoop.size(), 60U);
  ASSERT_GE(T2.size(), 60U);
  double mean = 0, Tmean = 0, Tvar = 0;
  for (const double h : hoop) mean += h / static_cast<double>(hoop.size());
  for (const double t : T2) Tmean += t / static_cast<double>(T2.size());
  for (const double t : T2) Tvar += (t - Tmean) * (t - Tmean) / static_cast<double>(T2.size());
  const auto [lo, hi] = std::minmax_element(hoop.begin(), hoop.end());
  std::cout << "[borehole fitted] first layer hoop stress " << *lo / 1e6 << " to " << *hi / 1e6
            << " MPa about " << mean / 1e6 << " MPa; second layer T sd " << std::sqrt(Tvar) << " K\n";
  EXPECT_GT(mean, 0.0) << "the cooled wall is in hoop tension";
  EXPECT_LT(*hi, 1.03 * mean);
  EXPECT_GT(*lo, 0.97 * mean);
  EXPECT_LT(std::sqrt(Tvar), 0.1);
}

// The temperature held at the wall itself ([[boundary]] at = "wall", engine/sim/wall_mirror.hpp;
// the pore pressure too) against the wall row ("row", the default), the scene at 0.02 m (its
// fitted rings), t = 1000 s, against radial conduction from a wall held at r = r_b
// (engine/validate/references.hpp, BoreholeThermoelastic::temperature_change), relative to
// the step |T_w - T_0| = 120 K, over the particles within 4 r_b: all of them, and those a
// spacing or more from the wall (the row's first ring is held at T_w, half a spacing out).
// Measured: the row 11.7% (all; its held ring) and 4.8% (beyond the first ring); at the wall
// 1.7% and 1.7% (implicit, the scene's steps), 1.3% (explicit: the last decade's 20 steps of
// 45 s as 60 of 15 s, the stable limit being 19.6 s). Tolerances: 3% for the wall over all
// particles (the physics target is 2% at the case's 0.01 m, where it reads 0.9%), and half
// the row's error beyond the first ring.
TEST(BoreholeCase, TemperatureHeldAtTheWallFollowsTheGeometricRadius) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "borehole_cold_shock.toml";
  struct Worst {
    double all = 0, beyond = 0;  // largest error / 120 K: every particle, r >= r_b + dx
  };
  const auto worst = [&](std::vector<std::string> o, const std::string& dir) {
    o.emplace_back("discretisation.spacing=\"0.02 m\"");
    Simulation sim(load_scene(scene, o));
    RunOptions opt;
    opt.out_dir = fresh_dir(dir);
    opt.threads = 2;
    const RunSummary r = sim.run(opt);
    EXPECT_NEAR(r.time, 1000.0, 1.0);
    reference::BoreholeThermoelastic ref;
    ref.rb = sim.scene().domain.holes.at(0).radius;
    ref.a = 5.1e-6;
    ref.dT = 80.0 - 200.0;
    const double dx = sim.scene().discretisation.spacing;
    const Particles& P = sim.state().particles;
    Worst w;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double rr = std::hypot(P.X[i], P.Y[i]);
      if (rr > 4 * ref.rb) continue;
      const double e = std::abs((P.T[i] - 200.0) - ref.temperature_change(rr, r.time)) / 120.0;
      w.all = std::max(w.all, e);
      if (rr >= ref.rb + dx) w.beyond = std::max(w.beyond, e);
    }
    return w;
  };
  const Worst row = worst({}, "bh_held_row");
  const Worst wall = worst({"boundary[0].at=\"wall\"", "boundary[1].at=\"wall\""}, "bh_held_wall");
  const Worst expl = worst({"boundary[0].at=\"wall\"", "boundary[1].at=\"wall\"",
                            "heat.method=\"explicit\"", "stage[6].dt=\"15 s\"", "stage[6].steps=60"},
                           "bh_held_wall_explicit");
  std::cout << "[borehole held] largest T error within 4 r_b at 1000 s (all / beyond the first "
               "ring): row " << 100 * row.all << "% / " << 100 * row.beyond << "%, wall "
            << 100 * wall.all << "% / " << 100 * wall.beyond << "%, explicit " << 100 * expl.all
            << "% / " << 100 * expl.beyond << "%\n";
  EXPECT_LT(wall.all, 0.03);
  EXPECT_LT(expl.all, 0.03);
  EXPECT_LT(wall.beyond, 0.5 * row.beyond);
}

// The coupling ramp ([[stage]] coupling_ramp_steps, docs/MECHANICS.md): the first cooling
// decade on a 0.6 m block at 0.02 m, then its equilibrium stage, with a uniform tensile
// strength of 60 MPa, between the relaxed hoop stress at the wall (E beta |dT| / (1 - nu) =
// 45.6 MPa) and the constrained stress 3 K beta |dT| = 68.4 MPa that the first step of the
// equilibrium reads when the whole cooling enters at once. Ramped over the scene's 300 steps
// no pair breaks; without the ramp (0 steps) pairs break (105), all in that first step.
TEST(CouplingRamp, CoolingRampedIntoTheEquilibriumBreaksNoLinkBelowItsStrength) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "borehole_cold_shock.toml";
  auto broken = [&](int ramp) {
    Scene sc = load_scene(
        scene, {"domain.origin=[-0.3, -0.3]", "domain.width=\"0.6 m\"", "domain.height=\"0.6 m\"",
                "discretisation.spacing=\"0.02 m\"", "discretisation.fitted_layers=2",
                "physics.fracture=true",
                "materials.granite.tensile_strength=\"60 MPa\"",
                "materials.granite.cohesion=\"200 MPa\"", "materials.granite.friction_angle=\"40 deg\"",
                "mechanics.hourglass=10", "stage[1].coupling_ramp_steps=" + std::to_string(ramp)});
    sc.stages.resize(2);  // cool_1s, equilibrium_1s
    Simulation sim(std::move(sc));
    RunOptions o;
    o.out_dir = fresh_dir("borehole_ramp" + std::to_string(ramp));
    o.threads = 2;
    const RunSummary r = sim.run(o);
    std::int64_t first = -1;
    for (const std::int32_t b : sim.state().links.broken_step) {
      if (b >= 0) first = first < 0 ? b : std::min<std::int64_t>(first, b);
    }
    std::cout << "[borehole ramp] " << ramp << " ramp steps: " << sim.fracture()->stats().broken
              << " pairs broken (first at step " << first << "), " << r.steps << " steps\n";
    return std::pair{sim.fracture()->stats().broken, first};
  };
  const auto [ramped, ramped_first] = broken(300);
  const auto [at_once, at_once_first] = broken(0);
  EXPECT_EQ(ramped, 0);
  EXPECT_GT(at_once, 20);
  EXPECT_EQ(at_once_first, 20) << "the first step after the 20 cooling steps";
}

// Cracks without lattice directions (docs/FRACTURE.md, "Cracks without lattice
// directions"): seed 1 of scenarios/study_borehole_cracks.toml on fitted walls and on the
// lattice, the cold shock on a 0.6 m block at the case's spacing with tensile failure (Weibull
// tensile strengths, m = 5, mean 40 MPa, below the relaxed wall hoop stress of 45.6 MPa) and
// the cooling ramped into each equilibrium stage. The statistic: the share s of the pairs
// broken in tension or shear whose crack face (normal to the pair) lies within 11.25 degrees
// of the lattice's axes and diagonals, 0.5 when the faces prefer no direction, 20/28 = 0.71
// for the links of the square lattice's support, which a crack on the lattice can only
// follow. Thresholds: |s - 0.5| <= 0.1 on fitted walls (the broken pairs of a crack are not
// independent; the study's three seeds measured 0.49-0.54) and s >= 0.65 on the lattice
// (0.72-0.73), so that the statistic is seen to detect the preference; the same share of all
// pairs within 2 spacings of the wall within 0.05 of 0.5 (the lattice: 0.71). Cracks all
// round: every 22.5-degree sector of the circumference holds broken pairs and each quadrant
// 15-35% of them. And fracture on fitted walls is as deterministic as on the lattice: 1 and
// 2 threads give bitwise the same fields and links.
TEST(BoreholeCase, FittedWallsCrackWithoutLatticeDirections) {
  sweep::SweepSpec study = sweep::load_sweep(fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "study_borehole_cracks.toml");
  const std::vector<sweep::Case> cases = sweep::expand_cases(study);
  auto cracked = [&](const char* walls, int threads) {
    const auto c = std::find_if(cases.begin(), cases.end(), [&](const sweep::Case& k) {
      const auto has = [&](const std::string& o) {
        return std::find(k.overrides.begin(), k.overrides.end(), o) != k.overrides.end();
      };
      return has(std::string("discretisation.walls=\"") + walls + "\"") && has("heterogeneity.seed=1");
    });
    EXPECT_NE(c, cases.end()) << walls;
    auto sim = std::make_unique<Simulation>(load_scene(study.scene, c->overrides));
    RunOptions o;
    o.out_dir = fresh_dir(std::string("borehole_cracks_") + walls + std::to_string(threads));
    o.threads = threads;
    sim->run(o);
    return sim;
  };
  // Within 11.25 degrees of a multiple of 45 degrees.
  auto lattice_direction = [](double dx, double dy) {
    const double deg = std::fmod(std::atan2(dy, dx) * 180 / std::numbers::pi + 360.0, 45.0);
    return std::min(deg, 45 - deg) < 11.25;
  };
  struct Cracks {
    std::size_t broken = 0;
    double share = 0;             // broken pairs' faces along lattice directions
    double links_near_wall = 0;   // the same of all pairs within 2 spacings of the wall
    std::array<std::size_t, 16> sectors{};
  };
  auto measure = [&](const Simulation& sim) {
    const Particles& P = sim.state().particles;
    const Links& L = sim.state().links;
    const double a = sim.scene().domain.holes.at(0).radius, dx = sim.scene().discretisation.spacing;
    Cracks c;
    std::size_t aligned = 0, near = 0, near_aligned = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
        const std::uint32_t j = L.neighbour[k];
        if (j <= i) continue;  // each pair once
        const double dX = P.X[j] - P.X[i], dY = P.Y[j] - P.Y[i];
        const double mx = 0.5 * (P.X[i] + P.X[j]), my = 0.5 * (P.Y[i] + P.Y[j]);
        const bool along = lattice_direction(-dY, dX);  // the face is normal to the pair
        if (std::hypot(mx, my) < a + 2 * dx) {
          ++near;
          near_aligned += along ? 1 : 0;
        }
        const auto mode = static_cast<LinkFailureMode>(L.mode[k]);
        if (mode != LinkFailureMode::tension && mode != LinkFailureMode::shear) continue;
        ++c.broken;
        aligned += along ? 1 : 0;
        const double th = std::fmod(std::atan2(my, mx) + 2 * std::numbers::pi, 2 * std::numbers::pi);
        ++c.sectors[std::min<std::size_t>(15, static_cast<std::size_t>(th / (std::numbers::pi / 8)))];
      }
    }
    c.share = c.broken > 0 ? static_cast<double>(aligned) / static_cast<double>(c.broken) : 0.0;
    c.links_near_wall = static_cast<double>(near_aligned) / static_cast<double>(near);
    return c;
  };
  const auto fitted1 = cracked("fitted", 1), fitted2 = cracked("fitted", 2);
  const auto lattice = cracked("lattice", 2);
  const Cracks f = measure(*fitted1), l = measure(*lattice);
  std::cout << "[borehole cracks] fitted: " << f.broken << " pairs broken, faces along lattice "
            << "directions " << f.share << " (links near the wall " << f.links_near_wall
            << "); lattice: " << l.broken << ", " << l.share << " (" << l.links_near_wall << ")\n";
  EXPECT_GT(f.broken, 200U);
  EXPECT_NEAR(f.share, 0.5, 0.1);
  EXPECT_NEAR(f.links_near_wall, 0.5, 0.05);
  EXPECT_GE(l.share, 0.65);
  EXPECT_GE(l.links_near_wall, 0.65);
  for (std::size_t q = 0; q < 4; ++q) {
    const std::size_t in_q = f.sectors[4 * q] + f.sectors[4 * q + 1] + f.sectors[4 * q + 2] +
                             f.sectors[4 * q + 3];
    const double part = static_cast<double>(in_q) / static_cast<double>(f.broken);
    EXPECT_GT(part, 0.15) << "quadrant " << q;
    EXPECT_LT(part, 0.35) << "quadrant " << q;
  }
  for (std::size_t k = 0; k < 16; ++k) EXPECT_GT(f.sectors[k], 0U) << "sector " << k;
  const Particles& a = fitted1->state().particles;
  const Particles& b = fitted2->state().particles;
  EXPECT_TRUE(std::equal(a.ux.begin(), a.ux.end(), b.ux.begin()));
  EXPECT_TRUE(std::equal(a.sxx.begin(), a.sxx.end(), b.sxx.begin()));
  EXPECT_TRUE(std::equal(a.sxy.begin(), a.sxy.end(), b.sxy.begin()));
  EXPECT_EQ(a.T, b.T);
  EXPECT_EQ(a.p, b.p);
  EXPECT_EQ(a.D, b.D);
  EXPECT_EQ(fitted1->state().links.mode, fitted2->state().links.mode);
  EXPECT_EQ(fitted1->state().links.broken_step, fitted2->state().links.broken_step);
}

}  // namespace
}  // namespace htmsph
