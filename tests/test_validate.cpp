// `htmsph validate` (engine/validate): the shared analytic references at known values, the
// error rows' pass / fail rule, the embedded scenes against their files, an unknown case
// name, one quick heat case end to end and each mechanics / coupling / fracture case at its
// quick size, the convergence order fit on synthetic data, and the stability map's default
// method. The whole quick table runs as the CTest test validate.quick.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scene/load.hpp"
#include "engine/validate/references.hpp"
#include "engine/validate/validate.hpp"

using namespace htmsph;
namespace ref = htmsph::reference;

namespace {

std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

// Kirsch (1898) at the wall: sigma_tt = 3 Sy - Sx on the x axis and 3 Sx - Sy on the y axis;
// far away the mean of the far field minus d cos 2theta. The induced wall displacement at
// theta = 0 is a [(Sx + Sy) + kappa (Sx - Sy)] / (4 G). Round-off tolerance.
TEST(ValidateReferences, KirschAtTheWallAndFarAway) {
  ref::KirschHole K{1.0, -12e6, -10e6, 4e9, 2.0};
  EXPECT_NEAR(K.hoop(1.0, 0.0), 3 * K.Sy - K.Sx, 1e-6);
  EXPECT_NEAR(K.hoop(1.0, 0.5 * std::numbers::pi), 3 * K.Sx - K.Sy, 1e-6);
  EXPECT_NEAR(K.hoop(1e4, 0.0), K.Sy, 1.0);  // a^2/r^2 = 1e-8 of the mean: 0.11 Pa
  EXPECT_NEAR(K.induced_ur(1.0, 0.0), ((K.Sx + K.Sy) + K.kappa * (K.Sx - K.Sy)) / (4 * K.G), 1e-15);
}

// erfc_strip: 1 at the fixed end (less the image from the far end), the half-space erfc
// while the far end is far (t small), and insulated at the far end (zero slope).
TEST(ValidateReferences, ErfcStripAndOgataBanksLimits) {
  EXPECT_NEAR(ref::erfc_strip(0.0, 1.0, 1e-3), 1.0, 1e-12);
  EXPECT_NEAR(ref::erfc_strip(0.1, 1.0, 1e-3), std::erfc(0.1 / (2 * std::sqrt(1e-3))), 1e-12);
  const double h = 1e-6;
  EXPECT_NEAR((ref::erfc_strip(1.0 + h, 1.0, 0.2) - ref::erfc_strip(1.0 - h, 1.0, 0.2)) / (2 * h), 0.0, 1e-6);
  // No velocity: Ogata-Banks is the half-space erfc.
  EXPECT_NEAR(ref::ogata_banks(0.2, 30.0, 0.0, 1e-3), std::erfc(0.2 / (2 * std::sqrt(0.03))), 1e-12);
  // Nearly no diffusion: a sharp front at x = v t = 0.3 m.
  EXPECT_NEAR(ref::ogata_banks(0.25, 30.0, 0.01, 1e-7), 1.0, 1e-12);
  EXPECT_NEAR(ref::ogata_banks(0.35, 30.0, 0.01, 1e-7), 0.0, 1e-12);
  // At the front, 1/2 plus the upstream image: 1/2 + 1/2 e^3 erfc(sqrt 3) = 0.643671 (hand value).
  EXPECT_NEAR(ref::ogata_banks(0.3, 30.0, 0.01, 1e-3), 0.643671, 1e-6);
}

// The borehole reference by Stehfest against the value tools/plot_profiles.py computes with an
// independent K0 (quadrature): 0.4878275 at r = 2 rb, a = 1 m^2/s, t = 0.025 s (2e-6); and the
// log fit recovers a line in ln r exactly.
TEST(ValidateReferences, BoreholeStepAndLogFit) {
  EXPECT_NEAR(ref::borehole_wall_step(0.2, 0.1, 1.0, 0.025), 0.4878275, 2e-6);
  std::vector<double> r{0.3, 0.5, 0.7, 0.9}, f;
  for (const double x : r) f.push_back(3.0 - 2.0 * std::log(x));
  const ref::LogLine line = ref::log_fit(r, f);
  EXPECT_NEAR(line.A, 3.0, 1e-12);
  EXPECT_NEAR(line.B, -2.0, 1e-12);
  EXPECT_NEAR(line.radius_at(3.0), 1.0, 1e-12);
}

// A row passes when its checked norm is within the tolerance, and only then; L2 is relative
// to the reference's norm, max to the case's scale.
TEST(ValidateRows, PassFailByTheCheckedNorm) {
  validate::ErrorSum e;
  e.add(1.1, 1.0);   // e = 0.1
  e.add(1.8, 2.0);   // e = -0.2
  const double l2 = std::sqrt((0.01 + 0.04) / 5.0);  // 0.1
  const auto a = validate::make_row("T", "dx", e, 4.0, validate::Norm::l2, 0.101, validate::Bound::target);
  EXPECT_NEAR(a.l2, l2, 1e-12);
  EXPECT_NEAR(a.max, 0.05, 1e-12);
  EXPECT_TRUE(a.pass);
  EXPECT_FALSE(validate::make_row("T", "dx", e, 4.0, validate::Norm::l2, 0.099, validate::Bound::target).pass);
  // max_scale 0: relative to each point's own value (0.1 / 1 and 0.2 / 2).
  EXPECT_NEAR(validate::make_row("T", "dx", e, 0.0, validate::Norm::max, 1.0, validate::Bound::target).max, 0.1, 1e-12);
  EXPECT_TRUE(validate::make_row("T", "dx", e, 4.0, validate::Norm::max, 0.05 + 1e-12, validate::Bound::target).pass);
  EXPECT_FALSE(validate::make_row("T", "dx", e, 4.0, validate::Norm::max, 0.049, validate::Bound::target).pass);
  // Nothing compared: not a pass.
  EXPECT_FALSE(validate::make_row("T", "dx", validate::ErrorSum{}, 1.0, validate::Norm::l2, 1.0, validate::Bound::target).pass);

  validate::Report rep;
  rep.rows.push_back(a);
  rep.rows.push_back(validate::make_row("p", "dx", e, 4.0, validate::Norm::max, 0.01, validate::Bound::regression));
  rep.rows[0].case_name = rep.rows[1].case_name = "demo";
  EXPECT_FALSE(rep.passed());
  const std::string table = validate::format_table(rep);
  EXPECT_NE(table.find("pass"), std::string::npos);
  EXPECT_NE(table.find("FAIL"), std::string::npos);
  EXPECT_NE(table.find("2 rows, 1 failed"), std::string::npos);
  EXPECT_NE(table.find("target"), std::string::npos);  // what each tolerance is
  EXPECT_NE(table.find("regression"), std::string::npos);
  const std::string csv = validate::format_csv(rep);
  EXPECT_EQ(csv.rfind("case,field,size,l2_rel,max_rel,norm,tolerance,bound,pass,wall_s,particles\n", 0), 0u);
  EXPECT_NE(csv.find("demo,\"p\",\"dx\","), std::string::npos);
  EXPECT_NE(csv.find(",L2,0.101,target,1,"), std::string::npos);
  EXPECT_NE(csv.find(",max,0.01,regression,0,"), std::string::npos);
}

// Each embedded scene is its file in the source tree as it is now, and parses.
TEST(ValidateScenes, EmbeddedScenesAreTheFilesAndParse) {
  const std::filesystem::path src = HTMSPH_SOURCE_DIR;
  const std::vector<std::pair<std::string, std::string>> scenes{
      {"conduction_erfc", "scenarios/validation/conduction_erfc.toml"},
      {"seepage_radial", "scenarios/validation/seepage_radial.toml"},
      {"borehole_cooling", "scenarios/validation/borehole_cooling.toml"},
      {"ogata_banks", "scenarios/validation/ogata_banks.toml"},
      {"patch_test", "scenarios/validation/patch_test.toml"},
      {"pwave", "scenarios/validation/pwave.toml"},
      {"plate_period", "scenarios/validation/plate_period.toml"},
      {"column_gravity", "scenarios/validation/column_gravity.toml"},
      {"terzaghi", "scenarios/validation/terzaghi.toml"},
      {"tension_bar", "scenarios/validation/tension_bar.toml"},
      {"borehole_thermoelastic", "scenarios/validation/borehole_thermoelastic.toml"},
      {"stability_block", "scenarios/validation/stability_block.toml"},
      {"stability_heat", "scenarios/validation/stability_heat.toml"},
      {"stability_seepage", "scenarios/validation/stability_seepage.toml"},
      {"kirsch_hole", "scenarios/kirsch_hole.toml"}};
  for (const auto& [name, file] : scenes) {
    SCOPED_TRACE(name);
    const std::string_view text = validate::embedded_scene(name);
    ASSERT_FALSE(text.empty());
    EXPECT_EQ(std::string(text), read_file(src / file));
    EXPECT_NO_THROW(parse_scene(text, file));
  }
  EXPECT_TRUE(validate::embedded_scene("no_such_scene").empty());
}

// An unknown case name is refused before anything runs, naming it and listing the known ones.
TEST(ValidateOptions, UnknownCaseListsTheKnownOnes) {
  validate::Options o;
  o.only = {"conduction_erfc", "kirsh"};
  try {
    (void)validate::run_validation(o);
    FAIL() << "no error";
  } catch (const validate::ValidateError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'kirsh'"), std::string::npos) << m;
    for (const auto& c : validate::cases()) EXPECT_NE(m.find(c.name), std::string::npos) << m;
  }
  EXPECT_GE(validate::cases().size(), 12u);
}

// One quick case end to end: the erfc strip at dx = L/25 (25 x 13 particles), within its
// quick tolerance of 5% L2 and above 2% (measured 3.7%: first order, docs/VALIDATION.md),
// with the particle count and a wall time recorded.
TEST(ValidateRun, QuickConductionCase) {
  validate::Options o;
  o.quick = true;
  o.threads = 2;
  o.only = {"conduction_erfc"};
  const validate::Report rep = validate::run_validation(o);
  ASSERT_EQ(rep.rows.size(), 2u);
  const auto& r = rep.rows[0];
  EXPECT_EQ(r.case_name, "conduction_erfc");
  EXPECT_TRUE(r.pass);
  EXPECT_GT(r.l2, 0.02);
  EXPECT_LT(r.l2, 0.05);
  EXPECT_EQ(r.particles, 25u * 13u);
  EXPECT_GT(r.wall_seconds, 0.0);
  // held and insulated at the walls, normalised: a tenth of the row's error or less
  EXPECT_EQ(rep.rows[1].field, "T, held and insulated at the walls, normalised");
  EXPECT_LT(rep.rows[1].l2, 0.1 * r.l2);
  EXPECT_TRUE(rep.passed());
}

namespace {

/// Run one case at its quick size on 2 threads; its rows, with the table printed on failure.
validate::Report quick_case(const std::string& name) {
  validate::Options o;
  o.quick = true;
  o.threads = 2;
  o.only = {name};
  return validate::run_validation(o);
}

}  // namespace

// Each mechanics, coupling and fracture case at its quick size within its tolerances
// (engine/validate/cases.cpp names each reference and tolerance), with its rows named.
class ValidateQuickCase : public ::testing::TestWithParam<std::string> {};

TEST_P(ValidateQuickCase, PassesAtItsQuickSize) {
  const validate::Report rep = quick_case(GetParam());
  ASSERT_FALSE(rep.rows.empty());
  for (const auto& r : rep.rows) {
    EXPECT_EQ(r.case_name, GetParam());
    EXPECT_TRUE(r.pass) << validate::format_table(rep);
    EXPECT_GT(r.particles, 0u);
    EXPECT_GT(r.dx, 0.0);
  }
  std::cout << validate::format_table(rep);
}

INSTANTIATE_TEST_SUITE_P(NewCases, ValidateQuickCase,
                         ::testing::Values("patch_test", "pwave", "plate_period", "column_gravity", "terzaghi",
                                           "tension_bar", "borehole_thermoelastic"));

// The order fit: the slope of the least-squares line in log-log. Exact for e = C dx^p;
// points without a finite, positive error are left out; fewer than two distinct dx give NAN.
TEST(ValidateConvergence, OrderFitOnSyntheticData) {
  const std::vector<double> dx{0.1, 0.05, 0.025, 0.0125};
  std::vector<double> e1, e2;
  for (const double h : dx) e1.push_back(3.0 * h), e2.push_back(0.7 * h * h);
  int used = 0;
  EXPECT_NEAR(validate::fit_order(dx, e1, &used), 1.0, 1e-12);
  EXPECT_EQ(used, 4);
  EXPECT_NEAR(validate::fit_order(dx, e2), 2.0, 1e-12);
  // A level that failed (inf, NAN) or hit round-off zero is left out; the rest fit exactly.
  std::vector<double> e3 = e2;
  e3[1] = INFINITY;
  e3[3] = 0.0;
  EXPECT_NEAR(validate::fit_order(dx, e3, &used), 2.0, 1e-12);
  EXPECT_EQ(used, 2);
  // Known least-squares slope of noisy points: log e = {0, -1.1, -1.9} at log dx = {0, -1, -2}:
  // slope = sum (x - xm)(y - ym) / sum (x - xm)^2 = (1 * 1 + 1 * 0.9) / 2 = 0.95 (hand value).
  const std::vector<double> dxn{1.0, std::exp(-1.0), std::exp(-2.0)};
  const std::vector<double> en{1.0, std::exp(-1.1), std::exp(-1.9)};
  EXPECT_NEAR(validate::fit_order(dxn, en), 0.95, 1e-12);
  EXPECT_TRUE(std::isnan(validate::fit_order({0.1}, {0.2})));
  EXPECT_TRUE(std::isnan(validate::fit_order({0.1, 0.1}, {0.2, 0.3})));
  EXPECT_TRUE(std::isnan(validate::fit_order({0.1, 0.05}, {NAN, 0.3})));
}

// An unknown case is refused by the study too, before anything runs.
TEST(ValidateConvergence, UnknownCaseIsRefused) {
  validate::ConvergenceOptions o;
  o.only = {"pwave", "p_wave"};
  EXPECT_THROW((void)validate::run_convergence(o), validate::ValidateError);
}

// Every case declares at least three convergence levels, coarse to fine, and its quick and
// full sizes; method names are unique within a case and "default" is not reused.
TEST(ValidateConvergence, CasesDeclareLevelsAndMethods) {
  for (const auto& c : validate::cases()) {
    SCOPED_TRACE(c.name);
    EXPECT_GE(c.levels.size(), 3u);
    for (std::size_t k = 1; k < c.levels.size(); ++k) EXPECT_GT(c.levels[k], c.levels[k - 1]);
    EXPECT_GT(c.quick_n, 0);
    EXPECT_GE(c.full_n, c.quick_n);
    EXPECT_GT(c.length, 0.0);
    for (std::size_t i = 0; i < c.methods.size(); ++i) {
      EXPECT_NE(c.methods[i].name, "default");
      for (std::size_t j = 0; j < i; ++j) EXPECT_NE(c.methods[i].name, c.methods[j].name);
    }
  }
}

// The stability map at its default method: the explicit step's predicted limit dx / c_p is
// conservative, so the largest stable factor found by bisection lies above 1 (measured 1.68,
// docs/VALIDATION.md "Stability map") and below 2.5 (an unstable run above it, stopped by the
// inverted-particle guard or by growth). An unknown method is refused.
TEST(ValidateStability, DefaultMethodIsStableToItsPredictedLimit) {
  validate::StabilityOptions o;
  o.threads = 2;
  const validate::StabilityReport rep = validate::run_stability(o, {"default"});
  ASSERT_EQ(rep.rows.size(), 1u);
  const auto& r = rep.rows[0];
  EXPECT_GT(r.ratio, 1.0) << r.fails_by;
  EXPECT_LT(r.ratio, 2.5) << r.fails_by;
  EXPECT_GT(r.predicted_dt, 0.0);
  EXPECT_NEAR(r.largest_stable_dt, r.ratio * r.predicted_dt, 1e-15);
  EXPECT_FALSE(r.fails_by.empty());
  const std::string csv = validate::format_stability_csv(rep);
  EXPECT_EQ(csv.rfind("case,method,predicted_dt,largest_stable_dt,ratio,fails_by,wall_s\n", 0), 0u);
  EXPECT_THROW((void)validate::run_stability(o, {"nu_0.6"}), validate::ValidateError);
}

// The diffusion cases of the map: the explicit heat limit dx^2 / (4 a) is conservative for the
// default kernel (measured 3.15, docs/VALIDATION.md), and across a capacity contrast (a
// porous, permeable band in tight rock of the same diffusivity: the links carry the mean of
// both conductivities into the tight rock's small capacity) the engine's limit counts the
// link mean, so it stays safe (measured 10.5; 0.21 before the limit counted it).
TEST(ValidateStability, DiffusionLimitsAreSafeAcrossCapacityContrasts) {
  validate::StabilityOptions o;
  o.threads = 2;
  o.iterations = 5;
  const validate::StabilityReport rep =
      validate::run_stability(o, {"heat_default", "storage_contrast_100"});
  ASSERT_EQ(rep.rows.size(), 2u);
  for (const auto& r : rep.rows) {
    SCOPED_TRACE(r.method);
    EXPECT_GT(r.ratio, 1.0) << r.fails_by;
    EXPECT_LT(r.ratio, 16.0) << r.fails_by;
    EXPECT_GT(r.predicted_dt, 0.0);
  }
  EXPECT_EQ(rep.rows[0].case_name, "heat_explicit");
  EXPECT_EQ(rep.rows[1].case_name, "seepage_explicit");
  EXPECT_LT(rep.rows[0].ratio, 6.0);
  // the contrast's step is the pair-aware limit, 50.5x below the uniform block's
  EXPECT_NEAR(rep.rows[1].predicted_dt, 0.05 * 0.05 / (4 * 50.5), 1e-9);
  std::size_t heat_methods = 0;
  for (const auto& m : validate::stability_methods()) heat_methods += m.case_name == "heat_explicit";
  EXPECT_GE(heat_methods, 6u);
}
