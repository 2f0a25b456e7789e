// The paper's deep roadway (Sect. 3.2) and Daqiang roadway (Sect. 3.3) cases, reduced.
//
// Deep roadway: scenarios/roadway_htm.toml at 0.8 m spacing (2,500 particles), HTM, the
// excavation and 4,000 loading steps: the qualitative claims of Sect. 3.2 that hold for
// every strength field (docs/CASES.md): the rock fails around the roadway and mainly in
// shear, the crown settles, the floor heaves and the walls converge, the cooled and drained
// wall has T and p rising into the rock; and the energy balance stays within 1% of the
// energies' scale (docs/CHECKPOINT.md), which a particle left with only its outer-ring links
// broke on the full case before the release (docs/FRACTURE.md). The same scene held elastic
// under the four coupling conditions: the coupling's load on the rock (crown settlement, the
// largest tension and shear excess the criteria read) in the paper's order HTM > HM > TM >
// none, the part of the paper's ordering that does not depend on the strength field.
//
// Daqiang: the scene
// scenarios/daqiang_hydro_thermal.toml at 0.4 m spacing (2,292 particles), its stages to
// 50,000 h as they are. Qualitative claims of the paper on the temperature along the 6 m
// monitoring line: symmetric about the roadway's centre line (x = 12 m) without coupling;
// with the advection of heat by the water from the left boundary, warmer on the left and
// increasingly so with the boundary pressure, the trough moving right; the coupled pore
// pressure at 10 h above the uncoupled (Fig. 30; docs/CASES.md); and what the advection and
// the thermal permeability each move when switched off.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <span>
#include <utility>
#include <vector>

#include "engine/io/result_file.hpp"
#include "engine/scene/domain_shape.hpp"
#include "engine/sim/fracture.hpp"
#include "kernels/link_failure.hpp"
#include "kernels/principal.hpp"
#include "sim_test_support.hpp"

namespace htmsph {
namespace {

namespace fs = std::filesystem;
using test::fresh_dir;
using test::read_csv;

struct Line {
  std::vector<double> x, T;  // T at 50,000 h
  std::vector<double> p;     // p at 10 h
};

/// The temperature at 50,000 h and the pore pressure at 10 h (the monitor's row at the end
/// of the stage "to_10h") along the 300-point line 6 m below the top.
Line daqiang_line(const std::string& coupling, const std::string& pressure,
                  const std::vector<std::string>& extra = {}, const std::string& tag = "") {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "daqiang_hydro_thermal.toml";
  std::vector<std::string> over{"discretisation.spacing=0.4 m", "physics.coupling=" + coupling,
                                "boundary[0].value=" + pressure};
  over.insert(over.end(), extra.begin(), extra.end());
  Simulation sim(load_scene(scene, over));
  RunOptions o;
  o.out_dir = fresh_dir(coupling + "_" + pressure.substr(0, pressure.find(' ')) + tag);
  o.threads = 1;
  sim.run(o);
  const auto csv = read_csv(o.out_dir / "monitors" / "line_6m.csv");
  const auto time = csv.column("time");
  const auto at_10h = std::find_if(time.begin(), time.end(),
                                   [](double t) { return std::abs(t - 36000.0) < 1.0; });
  EXPECT_NE(at_10h, time.end()) << "no monitor row at 10 h";
  const auto row = static_cast<std::size_t>(at_10h - time.begin());
  Line l;
  for (int i = 0; i < 300; ++i) {
    const auto col = csv.column("T[" + std::to_string(i) + "]");
    const auto pc = csv.column("p[" + std::to_string(i) + "]");
    EXPECT_FALSE(col.empty()) << i;
    l.x.push_back(0.04 + 0.08 * i);  // the line's points: from 0.04 to 23.96 m
    l.T.push_back(col.empty() ? 0.0 : col.back());
    l.p.push_back(row < pc.size() ? pc[row] : 0.0);
  }
  return l;
}

double trough_x(const Line& l) {
  const auto k = std::min_element(l.T.begin(), l.T.end()) - l.T.begin();
  return l.x[static_cast<std::size_t>(k)];
}

/// T_i - T_{299-i}: the line's points i and 299 - i mirror each other about x = 12 m.
double asymmetry(const Line& l, int i) { return l.T[static_cast<std::size_t>(i)] - l.T[static_cast<std::size_t>(299 - i)]; }

// Reference: the paper's Sect. 3.2 (Figs. 12-16: shear failure around the roadway, top-arch
// settlement, floor damage and heave, wall convergence; Figs. 14-15: drainage and cooling
// towards the roadway) and the energy balance. Measured (1 thread, 7 s; the contact's
// tangential springs, docs/FRACTURE.md; the transient seepage of the paper's times): 366
// broken pairs (68 released) within 6 m of the roadway's centre, shear 257 / tension 109,
// largest balance excess 7.5e-3.
TEST(RoadwayCase, ReducedHtmFailsAroundTheRoadwayInShearAndConverges) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "roadway_htm.toml";
  Simulation sim(load_scene(scene, {"discretisation.spacing=0.8 m", "stage[5].steps=3000",
                                    "stage[6].steps=500", "stage[7].steps=500"}));
  RunOptions o;
  o.out_dir = fresh_dir("roadway_htm");
  o.threads = 1;
  const RunSummary sum = sim.run(o);
  // At most 2% of the energies' scale: the staggered coupling's time error (docs/CHECKPOINT.md)
  // over a failure sequence that is chaotic: measured 7.5e-3 for the scene's strength field,
  // 4e-4 to 2.7e-3 for Weibull seeds 1-6, 1.1e-2 with the link sums in another order (a
  // regression bound above that spread; the full case's stop before the release was +0.64).
  EXPECT_LT(sum.energy_excess_max, 0.02) << "the balance made energy";

  const Particles& P = sim.state().particles;
  auto mean = [&](std::span<const double> a, double x0, double x1, double y0, double y1) {
    double s = 0;
    int n = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.active[i] == 0 || P.X[i] <= x0 || P.X[i] >= x1 || P.Y[i] <= y0 || P.Y[i] >= y1) continue;
      s += a[i];
      ++n;
    }
    EXPECT_GT(n, 0);
    return n > 0 ? s / n : 0.0;
  };
  // The roadway: floor at y = -2.5, walls at x = -3 and 3, crown at y = 2.5.
  EXPECT_LT(mean(P.uy, -0.5, 0.5, 2.4, 3.4), -0.01) << "crown";
  EXPECT_GT(mean(P.uy, -1.0, 1.0, -3.4, -2.4), 0.01) << "floor";
  EXPECT_GT(mean(P.ux, -4.0, -3.0, -2.0, 0.0), 0.002) << "left wall";
  EXPECT_LT(mean(P.ux, 3.0, 4.0, -2.0, 0.0), -0.002) << "right wall";

  const FractureStats& f = sim.fracture()->stats();
  std::cout << "[roadway reduced] largest balance excess " << sum.energy_excess_max
            << ", shear " << f.shear << " / tension " << f.tension << " broken pairs\n";
  EXPECT_GT(f.shear, f.tension);
  const Links& L = sim.state().links;
  std::int64_t broken = 0, near = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      const std::uint32_t j = L.neighbour[k];
      const std::uint8_t m = L.mode[k];
      if (j < i || (m != 1 && m != 2 && m != 5)) continue;
      ++broken;
      const double mx = 0.5 * (P.X[i] + P.X[j]), my = 0.5 * (P.Y[i] + P.Y[j]);
      near += std::hypot(mx, my + 0.5) < 6.0 ? 1 : 0;
    }
  }
  EXPECT_GT(broken, 100);
  EXPECT_GE(static_cast<double>(near), 0.95 * static_cast<double>(broken));

  // Above the crown T rises from the cooled wall into the rock. The wall row is drained
  // (p = 0); a row further in the rock is nearly undrained over the paper's 385 s of
  // seepage, and where the unloaded rock above the crown expands the strain storage term
  // drops p far below the pre-excavation 2.1-2.2 MPa (measured -9.1 MPa 1.6 m above the
  // crown; asserted: below 1 MPa within 1 to 2.5 m of it).
  double T_prev = -INFINITY;
  for (const double y : {5.0, 8.0, 12.0, 16.0}) {
    const std::size_t i = test::nearest(P, 0.0, y);
    EXPECT_GT(P.T[i], T_prev) << y;
    EXPECT_LE(P.T[i], 50.0 + 1e-9) << y;
    T_prev = P.T[i];
  }
  EXPECT_NEAR(P.p[test::nearest(P, 0.0, 2.8)], 0.0, 1e-6) << "the drained wall row";
  double suction = INFINITY;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.active[i] != 0 && std::abs(P.X[i]) < 1.0 && P.Y[i] > 3.5 && P.Y[i] < 5.0) {
      suction = std::min(suction, P.p[i]);
    }
  }
  EXPECT_LT(suction, 1.0e6) << "the undrained suction above the crown";
}

/// What the coupling does to the rock before it fails: scenarios/roadway_htm.toml at 0.8 m
/// with the reduced test's steps under one coupling condition, its strengths raised out of
/// reach so that no link breaks (the response is then one smooth elastic field, not one of
/// the failed zone's chaotic trajectories).
struct ElasticLoad {
  double crown = 0;    // settlement of the crown, -u_y (m)
  double tension = 0;  // largest principal stress the failure reads within 8 m (Pa)
  double shear = 0;    // largest Mohr-Coulomb excess within 8 m (Pa)
  std::int64_t broken = 0;
};

ElasticLoad elastic_load(const std::string& coupling) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "roadway_htm.toml";
  // The criteria's strengths: the scene's own (the Weibull field's mean).
  const Material rock = load_scene(scene).materials.at(0);
  const double c = rock[Prop::cohesion].value();
  const double phi = rock[Prop::friction_angle].value();
  Simulation sim(load_scene(
      scene, {"discretisation.spacing=0.8 m", "stage[5].steps=3000", "stage[6].steps=500",
              "stage[7].steps=500", "materials.rock.tensile_strength=1000 MPa",
              "materials.rock.cohesion=1000 MPa", "physics.coupling=" + coupling}));
  RunOptions o;
  o.out_dir = fresh_dir("roadway_elastic_" + coupling);
  o.threads = 1;
  sim.run(o);
  const Particles& P = sim.state().particles;
  // The stress the link failure reads (docs/FRACTURE.md, "Which stress"): Terzaghi's
  // effective stress sigma + alpha p where the Biot stress acts (HM, HTM), else sigma.
  const bool biot = coupling == "HM" || coupling == "HTM";
  const double alpha = rock[Prop::biot_coefficient].value_or(1.0);
  ElasticLoad e;
  e.tension = e.shear = -INFINITY;
  double crown = 0;
  int n = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.active[i] == 0) continue;
    if (std::abs(P.X[i]) < 0.5 && P.Y[i] > 2.4 && P.Y[i] < 3.4) crown -= P.uy[i], ++n;
    if (std::hypot(P.X[i], P.Y[i] + 0.5) >= 8.0) continue;
    const double a = biot ? alpha * P.p[i] : 0.0;
    const Principal s = principal_stresses(P.sxx[i] + a, P.syy[i] + a, P.sxy[i]);
    // Plane strain: sigma_zz among the principal stresses, as the criteria read it
    // ([fracture] out_of_plane_stress = "included", docs/FRACTURE.md).
    const double hi = std::max(s.s1, P.szz[i] + a), lo = std::min(s.s2, P.szz[i] + a);
    const double centre = 0.5 * (hi + lo);
    e.tension = std::max(e.tension, hi);
    // The principal-plane criterion: shear when tau_max + sin(phi) sigma_m >= c cos(phi).
    e.shear = std::max(e.shear, 0.5 * (hi - lo) + std::sin(phi) * centre - c * std::cos(phi));
  }
  EXPECT_GT(n, 0);
  e.crown = n > 0 ? crown / n : 0.0;
  const FractureStats& f = sim.fracture()->stats();
  e.broken = f.broken + f.released;
  return e;
}

// Reference: the paper's Sect. 3.2 orders damage and top-arch settlement HTM > HM > TM >
// none. With failure that order is a trend over strength fields, not a property of each
// (docs/CASES.md). What every field shares is the load the coupling puts on the rock before
// it fails, here with the transient seepage of the paper's seepage times (10 to 385 s,
// nearly undrained: Skempton's B = 0.88): the cooled wall's thermal contraction (TM) pulls
// the rock into the opening and lowers the confinement; the pore pressure (HM) drains at
// the wall but, undrained a row further in, falls where the unloading rock expands (the
// suction above the crown) and so raises the effective confinement the criteria read.
// Measured (0.8 m): crown settlement none / TM / HM / HTM 30.50 / 30.96 / 30.50 / 31.04 mm;
// largest principal stress read 5.98 / 6.48 / 3.55 / 3.52 MPa; largest Mohr-Coulomb excess
// tau_max + sin(phi) sigma_m - c cos(phi) 5.92 / 6.09 / 5.67 / 5.94 MPa. Asserted, each
// with its margin: the thermal load raises all three (TM > none, HTM > HM in the
// settlement and the shear excess, by 0.5%; the smallest measured step is 1.5%); the
// undrained suction lowers the tension read by more than 20% (HM < none, HTM < TM) and the
// shear excess by more than 2% (HM < none; measured 4.1%). Plane strain's sigma_zz, read
// among the principal stresses as the criteria do, is the intermediate stress at these
// maxima. The field is deterministic, so no seed enters. 11 s on 1 thread.
// The largest tension read is a flaw tip's; the suction's fall of it is a result of this
// spacing on the lattice (at 0.4 m HM raises it 13%; docs/CASES.md, known gap 6).
TEST(RoadwayCase, CouplingLoadsTheElasticRock) {
  const std::vector<std::string> order = {"none", "TM", "HM", "HTM"};
  std::vector<ElasticLoad> e;
  for (const std::string& c : order) {
    e.push_back(elastic_load(c));
    std::cout << "[roadway elastic] " << c << ": crown " << e.back().crown * 1e3
              << " mm, tension " << e.back().tension / 1e6 << " MPa, shear excess "
              << e.back().shear / 1e6 << " MPa\n";
  }
  for (std::size_t k = 0; k < order.size(); ++k) {
    EXPECT_EQ(e[k].broken, 0) << order[k] << ": the rock is to stay elastic";
    EXPECT_GT(e[k].crown, 0.02) << order[k];
  }
  const ElasticLoad &none = e[0], &tm = e[1], &hm = e[2], &htm = e[3];
  EXPECT_GT(tm.crown, 1.005 * none.crown) << "thermal contraction settles the crown";
  EXPECT_GT(tm.tension, 1.005 * none.tension) << "thermal contraction: tension";
  EXPECT_GT(tm.shear, 1.005 * none.shear) << "thermal contraction: shear";
  EXPECT_GT(htm.crown, 1.005 * hm.crown) << "thermal contraction under HM";
  EXPECT_GT(htm.shear, 1.005 * hm.shear) << "thermal contraction under HM: shear";
  EXPECT_LT(hm.tension, 0.8 * none.tension) << "undrained suction confines";
  EXPECT_LT(htm.tension, 0.8 * tm.tension) << "undrained suction confines (with heat)";
  EXPECT_LT(hm.shear, 0.98 * none.shear) << "undrained suction confines: shear";
}

/// What the coupling terms move in the elastic roadway (strengths out of reach, 0.8 m, the
/// excavation and 1,400 loading steps): the crown's settlement, the pore pressure 5.5 m
/// above the crown and its least value 1 to 2.5 m above it, and the largest water velocity
/// at a flaw's particles at 42 h (the end of the pre-excavation flow, frame 4).
struct TermOutputs {
  double crown = 0;       // -u_y at the crown (m)
  double p8 = 0;          // p at (0, 8) (Pa)
  double p_above = 0;     // least p with |x| < 1, 3.5 < y < 5 (Pa)
  double v_flaw = 0;      // largest |v_w| at flaw particles at 42 h (m/s)
};

TermOutputs term_outputs(const std::string& name, const std::vector<std::string>& extra) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "roadway_htm.toml";
  std::vector<std::string> o{"discretisation.spacing=0.8 m", "stage[5].steps=1000",
                             "stage[6].steps=200", "stage[7].steps=200",
                             "materials.rock.tensile_strength=1000 MPa",
                             "materials.rock.cohesion=1000 MPa"};
  o.insert(o.end(), extra.begin(), extra.end());
  Simulation sim(load_scene(scene, o));
  RunOptions r;
  r.out_dir = fresh_dir("roadway_term_" + name);
  r.threads = 1;
  sim.run(r);
  const Particles& P = sim.state().particles;
  const Links& L = sim.state().links;
  TermOutputs t;
  double crown = 0;
  int n = 0;
  t.p_above = INFINITY;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.active[i] == 0) continue;
    if (std::abs(P.X[i]) < 0.5 && P.Y[i] > 2.4 && P.Y[i] < 3.4) crown -= P.uy[i], ++n;
    if (std::abs(P.X[i]) < 1.0 && P.Y[i] > 3.5 && P.Y[i] < 5.0) t.p_above = std::min(t.p_above, P.p[i]);
  }
  t.crown = n > 0 ? crown / n : 0.0;
  t.p8 = P.p[test::nearest(P, 0.0, 8.0)];
  const std::vector<double> vw = read_dataset(r.out_dir / "run.h5", "/frames/000004/vw");
  for (std::size_t i = 0; i < P.n; ++i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (L.mode[k] != static_cast<std::uint8_t>(LinkFailureMode::flaw)) continue;
      t.v_flaw = std::max(t.v_flaw, std::hypot(vw[2 * i], vw[2 * i + 1]));
    }
  }
  std::cout << "[roadway term] " << name << ": crown " << t.crown * 1e3 << " mm, p(0,8) "
            << t.p8 / 1e6 << " MPa, least p above the crown " << t.p_above / 1e6
            << " MPa, flaw velocity at 42 h " << t.v_flaw << " m/s\n";
  return t;
}

// Every coupling term of the roadway acts (issue: a term switched off changes a named
// output, in the physically expected direction, by more than a stated margin). Reference
// values measured at 0.8 m: crown 30.89 mm, p(0,8) 2.98 MPa, least p above the crown
// 2.18 MPa, flaw velocity at 42 h 6.4e-8 m/s. Off:
// - Biot stress: p(0,8) 5.85 MPa (the skeleton no longer carries the water's pressure back,
//   so the undrained compression is larger); asserted > 1.5 x.
// - thermal stress: crown 30.80 mm (no thermal contraction); asserted < 0.999 x.
// - strain storage: p(0,8) 1.45 MPa (no undrained pressure), crown 32.31 mm (no undrained
//   stiffening); asserted < 0.7 x and > 1.02 x.
// - thermal pressure: least p above the crown 2.64 MPa (the cooled water no longer
//   contracts); asserted > +0.2 MPa.
// - thermal permeability: flaw velocity 3.4e-8 m/s (kappa at 25 degC, not 50); < 0.7 x.
// - flaw channels (b0 = 1 nm: kappa_d ~ 0): flaw velocity 4.5e-9 m/s; < 0.2 x.
// Advection and the thermoelastic source change none of these at 4 digits: over the
// paper's seepage times (385 s in all) the water moves millimetres, and the thermoelastic
// source is (1 - n) Theta0 3 K beta / (rho c) = 6 mK per 1e-3 of volumetric strain here
// (docs/CASES.md). About 20 s on 1 thread.
TEST(RoadwayCase, EachCouplingTermActsInTheElasticRoadway) {
  const TermOutputs base = term_outputs("base", {});
  const TermOutputs biot = term_outputs("biot", {"coupling.biot_stress=false"});
  EXPECT_GT(biot.p8, 1.5 * base.p8) << "Biot stress";
  const TermOutputs thermal = term_outputs("thermal", {"coupling.thermal_stress=false"});
  EXPECT_LT(thermal.crown, 0.999 * base.crown) << "thermal stress";
  const TermOutputs storage = term_outputs("storage", {"coupling.strain_storage=false"});
  EXPECT_LT(storage.p8, 0.7 * base.p8) << "strain storage: pressure";
  EXPECT_GT(storage.crown, 1.02 * base.crown) << "strain storage: settlement";
  const TermOutputs tp = term_outputs("pressure", {"coupling.thermal_pressure=false"});
  EXPECT_GT(tp.p_above, base.p_above + 0.2e6) << "thermal pressure";
  const TermOutputs perm = term_outputs("permeability", {"coupling.thermal_permeability=false"});
  EXPECT_LT(perm.v_flaw, 0.7 * base.v_flaw) << "thermal permeability";
  const TermOutputs sealed = term_outputs("sealed", {"materials.rock.fracture_aperture=1e-9 m"});
  EXPECT_LT(sealed.v_flaw, 0.2 * base.v_flaw) << "flaw channels";
}

// Homogeneity on the roadway (docs/SWEEP.md, "Homogeneity on the roadway"), reduced as
// scenarios/sweep_homogeneity.toml reduces it: scenarios/roadway_excavation.toml at 0.8 m,
// 4,000 excavation steps with the support relaxed over the first 1,250, the Weibull modulus
// of cohesion and tensile strength m = 1.5 against m = 50 for three Weibull fields.
// Reference: the heterogeneity studies of rock failure (Tang et al. 2000, Int. J. Rock
// Mech. Min. Sci. 37, 555-569, RFPA): in a heterogeneous rock the weak elements fail early
// (acoustic emission long before the peak) and damage spreads; a homogeneous one stays
// nearly intact until it fails at once. Asserted for every seed: the heterogeneous rock's
// first broken pair comes earlier in the excavation (measured 61-222 steps earlier over
// seeds 1-6) and by 80% of the relief (step 1,000) it has broken at least three times as
// many pairs (measured 26-147 against 3-4 for seeds 1-3; the homogeneous rock then breaks 300-375 pairs
// within the next 250 steps).
// The damage ratio at the end (broken pairs / rock pairs) is a trend of the ensemble at
// this size, not of each field (seeds 1-6: 0.0097-0.0155 at m = 1.5, 0.0101-0.0116 at m =
// 50; seed 2 is the other way round): asserted for the three fields' mean, above m = 50's
// by 5% (measured 18%). 25 s on 1 thread.
TEST(RoadwayCase, ReducedRockFailsEarlierAndMoreWhenHeterogeneous) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "roadway_excavation.toml";
  struct Failure {
    double ratio = 0;                    // broken pairs / rock pairs at the end
    std::vector<std::int64_t> breaks;    // the excavation step of every broken pair, sorted
  };
  auto failure = [&](const char* m, int seed) {
    Simulation sim(load_scene(
        scene, {"discretisation.spacing=0.8 m", "stage[2].relief_steps=1250", "stage[2].steps=4000",
                "output.every=100000", std::string("heterogeneity.modulus=") + m,
                "heterogeneity.seed=" + std::to_string(seed)}));
    RunOptions o;
    o.out_dir = fresh_dir(std::string("roadway_homogeneity_") + m + "_" + std::to_string(seed));
    o.threads = 1;
    const RunSummary sum = sim.run(o);
    EXPECT_EQ(sum.stage_steps.size(), 3U);
    const std::int64_t start = sum.stage_steps.at(0) + sum.stage_steps.at(1);  // the excavation's
    const Particles& P = sim.state().particles;
    const Links& L = sim.state().links;
    Failure f;
    std::int64_t rock = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
        if (L.neighbour[k] <= i) continue;
        const auto mode = static_cast<LinkFailureMode>(L.mode[k]);
        if (mode != LinkFailureMode::excavated) ++rock;
        if (mode == LinkFailureMode::tension || mode == LinkFailureMode::shear) {
          f.breaks.push_back(L.broken_step[k] - start);
        }
      }
    }
    std::sort(f.breaks.begin(), f.breaks.end());
    const FractureStats& s = sim.fracture()->stats();
    EXPECT_EQ(static_cast<std::int64_t>(f.breaks.size()), s.tension + s.shear);
    f.ratio = static_cast<double>(s.tension + s.shear) / static_cast<double>(rock);
    return f;
  };
  double low_mean = 0, high_mean = 0;
  for (const int seed : {1, 2, 3}) {
    const Failure low = failure("1.5", seed), high = failure("50", seed);
    ASSERT_FALSE(low.breaks.empty());
    ASSERT_FALSE(high.breaks.empty()) << "seed " << seed << ": the homogeneous rock is to fail too";
    auto before = [](const Failure& f, std::int64_t step) {
      return std::lower_bound(f.breaks.begin(), f.breaks.end(), step) - f.breaks.begin();
    };
    std::cout << "seed " << seed << ": first break at excavation step " << low.breaks.front()
              << " (m = 1.5) and " << high.breaks.front() << " (m = 50); broken by step 1000 "
              << before(low, 1000) << " and " << before(high, 1000) << "; damage ratio "
              << low.ratio << " and " << high.ratio << "\n";
    EXPECT_LT(low.breaks.front(), high.breaks.front()) << "seed " << seed;
    EXPECT_GE(before(low, 1000), 3 * std::max<std::ptrdiff_t>(before(high, 1000), 1)) << "seed " << seed;
    low_mean += low.ratio / 3;
    high_mean += high.ratio / 3;
  }
  EXPECT_GT(low_mean, 1.05 * high_mean);
}

// Dropping a field nothing reads changes no mechanics (engine/sim/active_coupling.hpp,
// running_physics): the roadway at 0.8 m, a few hundred steps through every stage kind,
// under none, TM and HM, once as it runs (none: mechanics and fracture alone; TM: no
// seepage; HM: no heat) and once with [physics] run_uncoupled = true (every field runs, as
// before the rule): displacements, velocities, stresses, damage and the links' states
// bitwise equal. The result file of the run without seepage and heat opens, its frames
// hold no p or T, and the monitors' p and T columns are NaN.
TEST(RoadwayCase, FieldsNothingReadsLeaveTheMechanicsBitwise) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "roadway_htm.toml";
  const std::vector<std::string> reduced{"discretisation.spacing=0.8 m", "stage[0].steps=300",
                                         "stage[4].steps=200",  "stage[4].relief_steps=100",
                                         "stage[5].steps=100",  "stage[6].steps=50",
                                         "stage[7].steps=50"};
  for (const std::string coupling : {"none", "TM", "HM"}) {
    std::vector<std::unique_ptr<Simulation>> sims;
    std::vector<double> wall;
    std::vector<fs::path> dirs;
    for (const bool keep : {false, true}) {
      std::vector<std::string> o = reduced;
      o.push_back("physics.coupling=" + coupling);
      if (keep) o.push_back("physics.run_uncoupled=true");
      sims.push_back(std::make_unique<Simulation>(load_scene(scene, o)));
      RunOptions r;
      r.out_dir = fresh_dir("roadway_needed_" + coupling + (keep ? "_kept" : ""));
      r.threads = 1;
      dirs.push_back(r.out_dir);
      wall.push_back(sims.back()->run(r).wall_seconds);
    }
    std::cout << "[needed fields] " << coupling << ": " << wall[0] << " s as it runs, "
              << wall[1] << " s with every field\n";
    const Simulation& a = *sims[0];
    const Simulation& b = *sims[1];
    EXPECT_EQ(a.seepage() != nullptr, coupling == "HM") << coupling;
    EXPECT_EQ(a.thermal() != nullptr, coupling == "TM") << coupling;
    ASSERT_NE(b.seepage(), nullptr);
    ASSERT_NE(b.thermal(), nullptr);
    const Particles& P = a.state().particles;
    const Particles& Q = b.state().particles;
    EXPECT_EQ(a.state().step, b.state().step) << coupling;
    EXPECT_EQ(a.state().time, b.state().time) << coupling;
    EXPECT_TRUE(P.ux == Q.ux && P.uy == Q.uy) << coupling << ": displacement";
    EXPECT_TRUE(P.vx == Q.vx && P.vy == Q.vy) << coupling << ": velocity";
    EXPECT_TRUE(P.sxx == Q.sxx && P.syy == Q.syy && P.sxy == Q.sxy && P.szz == Q.szz)
        << coupling << ": stress";
    EXPECT_TRUE(P.D == Q.D) << coupling << ": damage";
    EXPECT_TRUE(a.state().links.mode == b.state().links.mode) << coupling << ": links";
    EXPECT_GT(a.fracture()->stats().broken, 0) << coupling << ": the run is to break links";
    EXPECT_EQ(a.fracture()->stats().broken, b.fracture()->stats().broken) << coupling;
    if (coupling != "none") continue;
    const fs::path file = dirs[0] / "run.h5";
    EXPECT_NO_THROW((void)describe_result(file));
    EXPECT_FALSE(read_dataset(file, "/frames/000000/u").empty());
    EXPECT_THROW((void)read_dataset(file, "/frames/000000/p"), ResultFileError);
    EXPECT_THROW((void)read_dataset(file, "/frames/000000/T"), ResultFileError);
    const auto csv = read_csv(file.parent_path() / "monitors" / "m1.csv");
    ASSERT_FALSE(csv.column("p").empty());
    for (const double v : csv.column("p")) EXPECT_TRUE(std::isnan(v));
    for (const double v : csv.column("T")) EXPECT_TRUE(std::isnan(v));
    for (const double v : csv.column("uy")) EXPECT_FALSE(std::isnan(v));
  }

}

// Without coupling nothing distinguishes left from right in the heat problem (the water
// pressure on the left does not reach the temperature): the line is symmetric about the
// roadway's centre line to the CG tolerance (1e-10 relative; measured 0.00 K at 2 decimals).
TEST(DaqiangCase, TemperatureSymmetricWithoutCoupling) {
  const Line l = daqiang_line("none", "10 MPa");
  double worst = 0.0;
  for (int i = 0; i < 150; ++i) worst = std::max(worst, std::abs(asymmetry(l, i)));
  EXPECT_LT(worst, 1e-6);
  // The coldest point of the line lies beside the centre line: within two spacings, since at
  // 0.4 m the line (1.7 m above the crown) crosses the fitted layers' blend, whose particles
  // the line's nearest-particle samples follow (measured 12.76 m).
  EXPECT_NEAR(trough_x(l), 12.0, 0.8);
  EXPECT_LT(*std::min_element(l.T.begin(), l.T.end()), 40.0);  // the roadway cooled the line
}

// With HTM coupling (advection of heat by the Darcy flow from the left), at 50,000 h:
// measured at 0.4 m on the square lattice, before the scene's fitted walls, on the particle
// row above the line (tools/daqiang.py), T(8 m) - T(16 m) = 2.30, 3.61, 4.13 K and the
// trough at x = 12.6, 12.6, 13.0 m for 5, 10, 15 MPa. The
// monitor samples the row below (y = 9.8 m), where the trough sits on the particle at
// x = 12.2 m at 5 MPa. Asserted: the left side warmer by more than 1 K, the asymmetry
// growing with the pressure, the trough right of the centre line (without coupling the
// first minimum is the point on the particle left of it) and not moving left.
TEST(DaqiangCase, TroughMovesRightWithBoundaryPressure) {
  const Line p5 = daqiang_line("HTM", "5 MPa");
  const Line p15 = daqiang_line("HTM", "15 MPa");
  // Point 99 (x = 7.96 m) and its mirror 200 (x = 16.04 m).
  const double a5 = asymmetry(p5, 99);
  const double a15 = asymmetry(p15, 99);
  EXPECT_GT(a5, 1.0);
  EXPECT_GT(a15, a5 + 0.5);
  EXPECT_GT(trough_x(p5), 12.0);
  EXPECT_GE(trough_x(p15), trough_x(p5));
}

// The paper's Fig. 30: at 10 h the coupled pore pressure is above the uncoupled one along
// the line, because the rock at up to 46 degC conducts water better than Table 3's
// kappa at 25 degC (Eq. 6, the thermal_permeability term: u(25)/u(46) = 1.53); the
// difference is largest on the left, in front of the roadway, and small right of its
// centre line. Measured at 0.4 m, 10 MPa, on the square lattice: largest difference
// 0.72 MPa at x = 6.2 m; at x = 16 m 0.15 MPa. Asserted: coupled >= uncoupled at every point (to 1 Pa), the largest
// difference above 0.3 MPa and left of the roadway's left wall (x = 10.1 m), the
// difference 4 m right of the centre line below half the largest.
TEST(DaqiangCase, CoupledPorePressureAboveUncoupled) {
  const Line none = daqiang_line("none", "10 MPa");
  const Line htm = daqiang_line("HTM", "10 MPa");
  double largest = 0, at = 0;
  for (std::size_t i = 0; i < 300; ++i) {
    const double d = htm.p[i] - none.p[i];
    EXPECT_GE(d, -1.0) << "x = " << none.x[i];
    if (d > largest) largest = d, at = none.x[i];
  }
  EXPECT_GT(largest, 0.3e6);
  EXPECT_LT(at, 10.1);
  EXPECT_GT(at, 2.0);
  EXPECT_LT(htm.p[200] - none.p[200], 0.5 * largest);  // x = 16.04 m
}

// Every coupling term of the Daqiang case that acts there (a term switched off changes a
// named output, in the physically expected direction, by more than a stated margin), at
// 0.4 m, 10 MPa, HTM, T and p held at the wall. Reference values: T(7.96 m) - T(16.04 m) at
// 50,000 h 4.00 K, the line's least T 36.75 degC (trough at x = 13.24 m), p at x = 6.2 m at
// 10 h 4.203 MPa. Off:
// - advection: the line symmetric (1.1e-7 K; trough at 12.76 m) and its least T 32.75 degC:
//   the water from the 46 degC left boundary no longer carries heat towards the roadway;
//   asserted |asymmetry| < 0.01 K and the least T lower by more than 2 K. p at 10 h is the
//   same to 4 digits (the rock has hardly cooled by then, so kappa(Theta) is the same).
// - thermal permeability: p(6.2 m, 10 h) 3.503 MPa (kappa at 25 degC, Table 3's value, not
//   at up to 46 degC: u(25)/u(46) = 1.53, the paper's Fig. 30); asserted lower by more than
//   0.35 MPa. The asymmetry 3.61 K and the least T 35.69 degC (less water, less heat carried);
//   asserted the asymmetry lower by more than 0.2 K.
// Not run: the thermal pressure (the scene gives no water_thermal_expansion, default 0:
// bitwise the same run); thermo-osmosis is off (no soret_coefficient) and no [coupling]
// term. About 2 s on 1 thread.
TEST(DaqiangCase, EachCouplingTermActs) {
  const auto report = [](const std::string& name, const Line& l) {
    std::cout << "[daqiang term] " << name << ": T(7.96) - T(16.04) " << asymmetry(l, 99)
              << " K, least T " << *std::min_element(l.T.begin(), l.T.end()) << " degC at x = "
              << trough_x(l) << " m, p(6.2 m, 10 h) " << l.p[77] / 1e6 << " MPa\n";
  };
  const auto least = [](const Line& l) { return *std::min_element(l.T.begin(), l.T.end()); };
  const Line base = daqiang_line("HTM", "10 MPa");
  report("base", base);
  EXPECT_GT(asymmetry(base, 99), 1.0);
  const Line adv = daqiang_line("HTM", "10 MPa", {"coupling.advection=false"}, "_advection");
  report("advection", adv);
  EXPECT_LT(std::abs(asymmetry(adv, 99)), 0.01) << "advection: symmetric";
  EXPECT_LT(least(adv), least(base) - 2.0) << "advection: the trough colder";
  const Line perm = daqiang_line("HTM", "10 MPa", {"coupling.thermal_permeability=false"},
                                 "_permeability");
  report("thermal_permeability", perm);
  EXPECT_LT(perm.p[77], base.p[77] - 0.35e6) << "thermal permeability: pressure";  // x = 6.2 m
  EXPECT_LT(asymmetry(perm, 99), asymmetry(base, 99) - 0.2) << "thermal permeability: heat";
}

/// A roadway 2 m wide with 1.6 m walls and a semicircular arch in an 8 m x 7 m block at
/// 0.05 m, 50 degC, its wall held at 20 degC for 100 explicit steps of 225 s.
std::string roadway_cooling() {
  return R"toml(title = "roadway wall"
[domain]
origin = [0.0, 0.0]
width = "8 m"
height = "7 m"
[[domain.hole]]
name = "roadway"
shape = "roadway"
centre = [4.0, 2.0]
width = "2 m"
wall_height = "1.6 m"
arch_radius = "1 m"
[discretisation]
spacing = "0.05 m"
support_factor = 3.015
[materials.rock]
density = "2500 kg/m^3"
specific_heat = "1000 J/(kg K)"
thermal_conductivity = "2.5 W/(m K)"
[physics]
heat = true
[heat]
method = "explicit"
[initial]
temperature = "50 degC"
[[boundary]]
region = "wall:roadway"
field = "temperature"
value = "20 degC"
[[stage]]
name = "cool"
kind = "transient"
dt = "225 s"
steps = 100
)toml";
}

// A roadway's wall held at T_w by mirror values across its outline ([[boundary]] at = "wall",
// engine/sim/wall_mirror.hpp) against the wall row ("row": the particles within half a
// spacing), early in the cooling, when the skin sqrt(a t) = 0.15 m (3 spacings) is far
// below the roadway's size: beside the wall's middle (1.6 m walls, 0.8 m from either end)
// and under the floor's middle (1 m from the corners) the planar solution
// T_0 + (T_w - T_0) erfc(delta / 2 sqrt(a t)) of the distance delta from the wall line
// (Carslaw & Jaeger 2.4), above the crown the cylinder's of the arch radius
// (engine/validate/references.hpp, borehole_wall_step); the corners' effect on these lines
// is below erfc(0.8 / 0.3) = 1.6e-4. Over the particles within 0.6 m (4 skins) of the wall
// on the three lines (bands of +-0.1 m), relative to the step of 30 K; explicit steps of
// 225 s (the stable limit is about 600 s). Measured, side / floor / crown: the lattice's row
// 9.4 / 9.4 / 11.6%, at the wall 0.39 / 0.39 / 2.8% (the arch on the lattice's staircase);
// the fitted layers' row 9.4 / 9.4 / 10.5%, at the wall 0.51 / 0.39 / 0.68%. Asserted: 2%
// (the borehole's physics target) on the straight walls of both and all round the fitted
// layers, and half the row's error at the lattice's crown and on the fitted layers.
TEST(RoadwayWall, TemperatureHeldAtTheWallFollowsTheOutline) {
  const std::string text = roadway_cooling();
  const double a = 1e-6, T0 = 50, Tw = 20, cx = 4, y0 = 2, y1 = 3.6, R = 1;
  struct Worst {
    double side = 0, floor = 0, crown = 0;
    [[nodiscard]] double all() const { return std::max({side, floor, crown}); }
  };
  const auto worst = [&](const std::vector<std::string>& over, const std::string& dir) {
    Simulation sim(parse_scene(text, "roadway_wall.toml", over));
    RunOptions o;
    o.out_dir = fresh_dir(dir);
    o.threads = 2;
    const RunSummary r = sim.run(o);
    EXPECT_NEAR(r.time, 22500.0, 1.0);
    const double s = 2 * std::sqrt(a * r.time);
    const Particles& P = sim.state().particles;
    Worst w;
    std::size_t n_side = 0, n_floor = 0, n_crown = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double x = P.X[i], y = P.Y[i];
      const auto err = [&](double ref) { return std::abs(P.T[i] - ref) / (T0 - Tw); };
      if (std::abs(y - 0.5 * (y0 + y1)) < 0.1 && x > cx + R && x < cx + R + 0.6) {
        w.side = std::max(w.side, err(T0 + (Tw - T0) * std::erfc((x - cx - R) / s)));
        ++n_side;
      } else if (std::abs(x - cx) < 0.1 && y < y0 && y > y0 - 0.6) {
        w.floor = std::max(w.floor, err(T0 + (Tw - T0) * std::erfc((y0 - y) / s)));
        ++n_floor;
      } else if (const double rr = std::hypot(x - cx, y - y1);
                 std::abs(x - cx) < 0.1 && y > y1 && rr < R + 0.6) {
        w.crown = std::max(w.crown, err(T0 + (Tw - T0) * reference::borehole_wall_step(rr, R, a, r.time)));
        ++n_crown;
      }
    }
    EXPECT_GE(std::min({n_side, n_floor, n_crown}), 20U) << dir;
    return w;
  };
  const auto print = [](const char* name, const Worst& w) {
    std::cout << " " << name << " side " << 100 * w.side << "% floor " << 100 * w.floor
              << "% crown " << 100 * w.crown << "%;";
  };
  const Worst row = worst({}, "row");
  const Worst wall = worst({"boundary[0].at=\"wall\""}, "wall");
  const Worst frow = worst({"discretisation.walls=\"fitted\""}, "fitted_row");
  const Worst fwall = worst({"discretisation.walls=\"fitted\"", "boundary[0].at=\"wall\""}, "fitted_wall");
  std::cout << "[roadway wall] largest T error within 0.6 m at 22500 s:";
  print("lattice row", row);
  print("wall", wall);
  print("fitted row", frow);
  print("wall", fwall);
  std::cout << "\n";
  // the target on the straight walls of either discretisation and all round the fitted
  // layers; on the lattice's staircase at the arch the mirror halves the row's error
  EXPECT_LT(std::max(wall.side, wall.floor), 0.02);
  EXPECT_LT(fwall.all(), 0.02);
  EXPECT_LT(wall.crown, 0.5 * row.crown);
  EXPECT_LT(fwall.all(), 0.5 * frow.all());
}

// A hole excavated by a stage holds its wall so from that stage on: the roadway of
// roadway_cooling() dug by the cooling stage itself (with the mechanics, which excavates;
// unloaded and uncoupled, the rock stays at rest), on the lattice, whose particles inside the
// roadway are then excavated instead of absent. The rock's temperatures equal those of the
// hole open from the start (the same particles, links and ghosts; the excavated ones take no
// part) to 1e-12 K (measured 7e-15 K: the sums' order).
TEST(RoadwayWall, HeldAtTheWallOfAHoleExcavatedLater) {
  // the mechanics excavates (unloaded, uncoupled: the rock stays at rest)
  std::string open = roadway_cooling();
  open.replace(open.find("heat = true"), 11,
               "heat = true\nmechanics = true\ncoupling = \"none\"\nrun_uncoupled = true");
  open.replace(open.find("density = "), 10, "youngs_modulus = \"10 GPa\"\npoisson_ratio = 0.25\ndensity = ");
  open.replace(open.find("dt = \"225 s\""), 12, "heat_dt = \"225 s\"");  // mechanics: its own dt
  const std::string dug = [&] {
    std::string t = open;
    t.replace(t.find("steps = 100"), 11, "steps = 100\nexcavate = [\"roadway\"]");
    t.replace(t.find("value = \"20 degC\""), 17, "value = \"20 degC\"\nstages = [\"cool\"]");
    return t;
  }();
  const auto temperatures = [](const std::string& text, const std::string& dir) {
    Simulation sim(parse_scene(text, "roadway_wall.toml", {"boundary[0].at=\"wall\""}));
    RunOptions o;
    o.out_dir = fresh_dir(dir);
    o.threads = 2;
    sim.run(o);
    const Particles& P = sim.state().particles;
    std::vector<std::pair<std::array<double, 2>, double>> out;  // (X, Y) -> T of the rock
    const Hole& h = sim.scene().domain.holes.at(0);
    for (std::size_t i = 0; i < P.n; ++i) {
      if (!inside_hole(h, {P.X[i], P.Y[i]})) out.push_back({{P.X[i], P.Y[i]}, P.T[i]});
    }
    return out;
  };
  const auto a = temperatures(open, "open");
  const auto b = temperatures(dug, "dug");
  ASSERT_EQ(a.size(), b.size());
  double worst = 0, cooled = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].first, b[i].first) << i;
    worst = std::max(worst, std::abs(a[i].second - b[i].second));
    cooled = std::max(cooled, 50.0 - a[i].second);
  }
  std::cout << "[roadway wall] excavated by the stage against open from the start: largest |dT| "
            << worst << " K (largest cooling " << cooled << " K)\n";
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(cooled, 20.0);
}

}  // namespace
}  // namespace htmsph
