// The engine end to end at the foundation stage: a scene becomes particles, links and a
// step graph; stages are planned from the stable limits; runs write frames and monitors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/sim_test_support.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/active_coupling.hpp"
#include "engine/sim/assemble.hpp"
#include "engine/sim/output.hpp"
#include "engine/sim/progress.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/sim/time_step.hpp"

using namespace htmsph;

namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

Scene small_block(const std::vector<std::string>& overrides = {}) {
  return load_scene(std::filesystem::path(HTMSPH_SOURCE_DIR) / "tests/data/small_block.toml",
                    overrides);
}

std::filesystem::path fresh_dir(const std::string& name) { return test::fresh_dir(name); }

}  // namespace

TEST(Simulation, BuildsParticlesLinksAndGraph) {
  Simulation sim(small_block());
  const auto& s = sim.state();
  EXPECT_EQ(s.particles.n, 200u);  // 20 x 10 at 0.05 m
  EXPECT_EQ(s.links.particles(), 200u);
  EXPECT_GT(s.links.size(), 200u * 10);
  // Mechanics: velocity Verlet with the force passes of the scene (no contact, surface
  // correction or damping here), then heat after the mechanics, then the clock.
  std::vector<std::string> names;
  for (const auto& n : sim.graph().nodes()) names.push_back(n.name);
  EXPECT_EQ(names, (std::vector<std::string>{"kick_drift", "deformation_gradient", "stress",
                                             "momentum", "external_forces", "residual", "kick",
                                             "heat", "advance_clock"}));
}

TEST(Simulation, AllocatesOnlyTheFieldsThePhysicsNeeds) {
  Physics heat_only;
  heat_only.heat = true;
  const FieldSet f = fields_needed(heat_only);
  EXPECT_TRUE(has(f, Field::temperature));
  EXPECT_FALSE(has(f, Field::stress));
  EXPECT_FALSE(has(f, Field::displacement));
  EXPECT_FALSE(has(f, Field::pore_pressure));

  // The small block has mechanics and heat, no seepage or fracture.
  Simulation sim(small_block());
  const Particles& p = sim.state().particles;
  EXPECT_EQ(p.sxx.size(), p.n);
  EXPECT_EQ(p.T.size(), p.n);
  EXPECT_TRUE(p.p.empty());
  EXPECT_TRUE(p.D.empty());
  for (double T : p.T) EXPECT_EQ(T, 200.0);  // [initial] temperature
  for (double Fxx : p.Fxx) EXPECT_EQ(Fxx, 1.0);
}

TEST(Simulation, TellsWhichPhysicsHasNoKernelYet) {
  // Mechanics, seepage and heat have their kernels: no physics is left unscheduled.
  EXPECT_TRUE(Simulation(small_block()).notes().empty());
  Simulation sim(small_block({"physics.seepage=true", "materials.rock.porosity=0.1",
                              "materials.rock.hydraulic_conductivity=1e-9"}));
  EXPECT_TRUE(sim.notes().empty());
}

// What runs under each coupling condition (engine/sim/active_coupling.hpp, running_physics;
// docs/SCENE_FORMAT.md, [coupling] "What runs"): the roadway scene (mechanics, fracture,
// seepage and heat) at 0.8 m. With mechanics a diffusion field runs only where something that
// runs reads it: none and HT are mechanics (and fracture) alone, TM has no seepage, HM no
// heat, HTM everything; the step graph's nodes, the models and the allocated fields agree
// (fields_needed of the running physics), and a note names each field left out with the
// scene's outputs of it. run_uncoupled = true keeps every field turned on.
TEST(Simulation, CouplingConditionBuildsOnlyTheFieldsSomethingReads) {
  const std::filesystem::path file =
      std::filesystem::path(HTMSPH_SOURCE_DIR) / "scenarios/roadway_htm.toml";
  struct Want {
    std::string coupling;
    bool seepage, heat;
  };
  for (const Want& w : {Want{"none", false, false}, Want{"TM", false, true},
                        Want{"HM", true, false}, Want{"HT", false, false},
                        Want{"HTM", true, true}}) {
    for (const bool keep : {false, true}) {
      const std::string what = w.coupling + (keep ? " run_uncoupled" : "");
      std::vector<std::string> o{"discretisation.spacing=0.8 m", "physics.coupling=" + w.coupling};
      if (keep) o.push_back("physics.run_uncoupled=true");
      const Simulation sim(load_scene(file, o));
      const bool seepage = keep || w.seepage, heat = keep || w.heat;
      std::vector<std::string> names;
      for (const auto& n : sim.graph().nodes()) names.push_back(n.name);
      auto node = [&](const std::string& n) {
        return std::find(names.begin(), names.end(), n) != names.end();
      };
      EXPECT_TRUE(node("stress") && node("link_failure") && node("kick")) << what;
      EXPECT_EQ(node("seepage"), seepage) << what;
      EXPECT_EQ(node("heat"), heat) << what;
      EXPECT_EQ(sim.seepage() != nullptr, seepage) << what;
      EXPECT_EQ(sim.thermal() != nullptr, heat) << what;
      const Physics run = running_physics(sim.scene());
      EXPECT_EQ(run.seepage, seepage) << what;
      EXPECT_EQ(run.heat, heat) << what;
      EXPECT_TRUE(sim.scene().physics.seepage && sim.scene().physics.heat) << what;
      const Particles& P = sim.state().particles;
      EXPECT_EQ(P.p.size() == P.n, seepage) << what;
      EXPECT_EQ(P.vwx.size() == P.n, seepage) << what;
      EXPECT_EQ(P.kappa.size() == P.n, seepage) << what;
      EXPECT_EQ(P.T.size() == P.n, heat) << what;
      EXPECT_EQ(P.sxx.size(), P.n) << what;
      EXPECT_EQ(P.D.size(), P.n) << what;
      // The allocated fields are those the graph's nodes read and write, and the set
      // fields_needed gives.
      const FieldSet need = fields_needed(run);
      for (const Field f : {Field::pore_pressure, Field::water_velocity, Field::conductivity,
                            Field::seepage_history}) {
        EXPECT_EQ(has(need, f), seepage) << what << " field " << static_cast<int>(f);
      }
      EXPECT_EQ(has(need, Field::temperature), heat) << what;
      EXPECT_EQ(has(need, Field::heat_history), heat) << what;
      EXPECT_EQ(has(sim.graph().written(), Field::pore_pressure), seepage) << what;
      EXPECT_EQ(has(sim.graph().written(), Field::temperature), heat) << what;
      // One note per field left out, naming what of the output it leaves unwritten.
      const std::vector<std::string>& notes = sim.notes();
      std::string all;
      for (const std::string& n : notes) all += n + "\n";
      EXPECT_EQ(all.find("physics.seepage is on") != std::string::npos, !seepage) << all;
      EXPECT_EQ(all.find("physics.heat is on") != std::string::npos, !heat) << all;
      EXPECT_EQ(all.find("[output] fields p, vw are not written") != std::string::npos, !seepage)
          << all;
      EXPECT_EQ(all.find("monitors m1, m2, m3 read NaN for T") != std::string::npos, !heat) << all;
      EXPECT_EQ(all.find("run_uncoupled = true") != std::string::npos, !seepage || !heat) << all;
    }
  }
  // The fixed point: a term that reads a field which runs only because of another term.
  // TM plus advection: the heat runs for the thermal stress, the seepage for the heat's
  // advection. HM plus thermal_pressure: the seepage runs for the Biot stress, the heat
  // for the seepage's thermal pressure. Advection alone reads nothing that runs.
  const Scene base = load_scene(file, {"discretisation.spacing=0.8 m"});
  auto runs = [&](const std::string& coupling, bool advection, bool thermal_pressure) {
    Scene s = base;
    s.coupling = Coupling{};
    s.coupling.biot_stress = s.coupling.strain_storage = coupling == "HM";
    s.coupling.thermal_stress = s.coupling.thermoelastic = coupling == "TM";
    s.coupling.thermal_pressure = thermal_pressure;
    s.coupling.advection = advection;
    s.coupling.thermal_permeability = false;
    const Physics p = running_physics(s);
    return std::string(p.seepage ? "H" : "") + (p.heat ? "T" : "");
  };
  EXPECT_EQ(runs("TM", true, false), "HT");
  EXPECT_EQ(runs("HM", false, true), "HT");
  EXPECT_EQ(runs("none", true, false), "");
  EXPECT_EQ(runs("none", true, true), "");
  EXPECT_EQ(runs("TM", false, true), "T");
  // thermal_permeability reads T only with the stress_temperature law; thermo-osmosis
  // (soret_coefficient) always.
  Scene hm = base;
  hm.coupling.thermal_stress = hm.coupling.thermoelastic = hm.coupling.advection = false;
  hm.coupling.thermal_pressure = false;
  hm.seepage.permeability_law = PermeabilityLawKind::constant;
  EXPECT_FALSE(running_physics(hm).heat);
  hm.seepage.permeability_law = PermeabilityLawKind::stress_temperature;
  EXPECT_TRUE(running_physics(hm).heat);
  hm.coupling.thermal_permeability = false;
  EXPECT_FALSE(running_physics(hm).heat);
  hm.materials[0][Prop::soret_coefficient] = 1e-12;
  EXPECT_TRUE(running_physics(hm).heat);
  // Without mechanics every field [physics] turns on runs: they are the outputs.
  Scene flow = base;
  flow.physics.mechanics = flow.physics.fracture = false;
  flow.coupling.biot_stress = flow.coupling.thermal_stress = flow.coupling.advection = false;
  flow.coupling.thermal_pressure = flow.coupling.thermal_permeability = false;
  EXPECT_TRUE(running_physics(flow).seepage && running_physics(flow).heat);
}

// A stage whose fields all do not run (the roadway's steady_flow stage under none, its dt
// taken away) passes its duration in one step of the clock; with the fields running the
// heat's step plans it; a stage that nothing turned on would run is refused as before.
TEST(TimeStep, StageWithNothingToRunPassesItsDuration) {
  const std::filesystem::path file =
      std::filesystem::path(HTMSPH_SOURCE_DIR) / "scenarios/roadway_htm.toml";
  Scene none = load_scene(file, {"discretisation.spacing=0.8 m", "physics.coupling=none"});
  ASSERT_EQ(none.stages[1].kind, StageKind::steady_flow);
  none.stages[1].dt.reset();
  const StagePlan idle = plan_stage(none, 1);
  EXPECT_EQ(idle.governed_by, "nothing of the stage runs");
  EXPECT_EQ(idle.steps, 1);
  EXPECT_EQ(idle.dt, *none.stages[1].duration);
  Scene kept = none;
  kept.physics.run_uncoupled = true;
  EXPECT_EQ(plan_stage(kept, 1).governed_by, "heat");  // implicit heat picks the step
  Scene dry = none;
  dry.physics.seepage = dry.physics.heat = false;
  EXPECT_THROW((void)plan_stage(dry, 1), SceneError);
}

TEST(TimeStep, MechanicsLimitIsSpacingOverPWaveSpeed) {
  const Scene scene = small_block();
  const TimeStepLimits lim = stable_limits(scene);
  // P-wave modulus M = E (1 - nu) / ((1 + nu)(1 - 2 nu)), c = sqrt(M / rho).
  const double E = 3.6e9, nu = 0.3, rho = 2600;
  const double c = std::sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / rho);
  ASSERT_TRUE(lim.mechanics.has_value());
  EXPECT_NEAR(lim.wave_speed, c, 1e-9 * c);
  EXPECT_NEAR(*lim.mechanics, 0.05 / c, 1e-15);
  // Heat: dx^2 / (4 a), a = lambda / (rho c_s).
  ASSERT_TRUE(lim.heat.has_value());
  EXPECT_NEAR(*lim.heat, 0.05 * 0.05 / (4 * 2.78 / (2600 * 840.0)), 1e-6);
  const StagePlan plan = plan_stage(scene, 0);
  EXPECT_EQ(plan.governed_by, "mechanics");
  EXPECT_NEAR(plan.dt, 0.5 * 0.05 / c, 1e-15);  // default cfl 0.5
  EXPECT_EQ(plan.steps, 120);
}

// The explicit diffusion limit counts the links between materials: a link carries the link
// mean of its two ends' conductivities into each end's capacity, so a permeable, porous band
// next to tight rock of the same D_h (kappa and storage both 100x lower) bounds the step by
// mean(kappa_rock, kappa_band) / S_rock = 50.5 D_h, not by either material's own D_h (measured:
// validate --stability storage_contrast_100 went unstable at 0.21 of the single-material limit).
// The harmonic mean puts at most 2 kappa_rock there. Uniform materials keep dx^2 / (4 D_h).
TEST(TimeStep, DiffusionLimitCountsTheLinksBetweenMaterials) {
  const std::filesystem::path file =
      std::filesystem::path(HTMSPH_SOURCE_DIR) / "scenarios/validation/stability_seepage.toml";
  const double dx = 0.05, D = 1.0;  // the scene's D_h of both materials
  const TimeStepLimits uniform = stable_limits(load_scene(file));
  ASSERT_TRUE(uniform.seepage.has_value());
  EXPECT_NEAR(*uniform.seepage, dx * dx / (4 * D), 1e-9 * dx * dx);
  const std::vector<std::string> contrast{"materials.rock.porosity=0.005",
                                          "materials.rock.hydraulic_conductivity=0.01"};
  const TimeStepLimits arith = stable_limits(load_scene(file, contrast));
  ASSERT_TRUE(arith.seepage.has_value());
  EXPECT_NEAR(*arith.seepage, dx * dx / (4 * 50.5 * D), 1e-9 * dx * dx);
  std::vector<std::string> harmonic = contrast;
  harmonic.push_back("seepage.link_mean=\"harmonic\"");
  const TimeStepLimits harm = stable_limits(load_scene(file, harmonic));
  ASSERT_TRUE(harm.seepage.has_value());
  EXPECT_NEAR(*harm.seepage, dx * dx / (4 * (2 * 0.01 * 1.0 / 1.01 / 0.01) * D), 1e-9 * dx * dx);
  // A contrast of kappa alone: the band's own D_h = 100 governs (the mean, 50.5, is less).
  const TimeStepLimits kappa = stable_limits(load_scene(file, {"materials.band.hydraulic_conductivity=100"}));
  ASSERT_TRUE(kappa.seepage.has_value());
  EXPECT_NEAR(*kappa.seepage, dx * dx / (4 * 100 * D), 1e-9 * dx * dx);
}

TEST(TimeStep, StepAboveTheLimitIsRefusedWithTheLimitInTheMessage) {
  const Scene scene = small_block({"stage[0].dt=1.0"});
  try {
    plan_stage(scene, 0);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("small_block.toml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("stage[0].dt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("stable mechanics limit"), std::string::npos) << msg;
    EXPECT_NE(msg.find("reduce_dt"), std::string::npos) << msg;
  }
  const Scene reduced = small_block({"stage[0].dt=1.0", "stage[0].reduce_dt=true"});
  const StagePlan plan = plan_stage(reduced, 0);
  EXPECT_LT(plan.dt, 1e-4);
  EXPECT_NE(plan.governed_by.find("reduced"), std::string::npos);
}

TEST(TimeStep, DurationEndsExactly) {
  const Scene scene = small_block({"stage[0].steps=0", "stage[0].duration=1e-3"});
  const StagePlan plan = plan_stage(scene, 0);
  const double total = static_cast<double>(plan.steps - 1) * plan.dt + plan.last_dt;
  EXPECT_NEAR(total, 1e-3, 1e-15);
  EXPECT_GT(plan.last_dt, 0.0);
  EXPECT_LE(plan.last_dt, plan.dt * (1 + 1e-12));
}

TEST(Simulation, RunWritesFramesMonitorsAndAdvancesTime) {
  const auto dir = fresh_dir("run");
  Simulation sim(small_block());
  const StagePlan plan = plan_stage(sim.scene(), 0);
  RunOptions opt;
  opt.out_dir = dir;
  opt.threads = 1;
  const RunSummary s = sim.run(opt);
  EXPECT_EQ(s.steps, 120);
  EXPECT_NEAR(s.time, 120 * plan.dt, 1e-12);
  EXPECT_EQ(s.frames, 4);  // steps 0, 50, 100 and the last, 120
  EXPECT_TRUE(std::filesystem::exists(dir / "run.h5"));
  EXPECT_TRUE(std::filesystem::exists(dir / "run.xdmf"));
  const std::string csv = read_text(dir / "monitors/profile.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "time [s],step,T[0] [degC],T[1] [degC],T[2] [degC],T[3] [degC],T[4] [degC]");
  const auto X = read_dataset(dir / "run.h5", "/particles/X");
  ASSERT_EQ(X.size(), 400u);
  EXPECT_DOUBLE_EQ(X[0], 0.025);
  EXPECT_DOUBLE_EQ(X[1], 0.025);
  std::filesystem::remove_all(dir);
}

TEST(Output, FrameColumnsSkipFieldsTheSceneDoesNotHold) {
  Simulation sim(small_block());
  const auto cols = frame_columns(sim.state().particles, {"u", "sigma", "T", "p", "D"});
  ASSERT_EQ(cols.size(), 3u);
  EXPECT_EQ(cols[0].name, "u");
  EXPECT_EQ(cols[0].columns.size(), 2u);
  EXPECT_EQ(cols[1].name, "sigma");
  EXPECT_EQ(cols[1].columns.size(), 4u);
  EXPECT_EQ(cols[2].name, "T");
}

TEST(Output, MonitorsTakeTheNearestParticle) {
  Simulation sim(small_block());
  const Particles& p = sim.state().particles;
  Monitor m;
  m.name = "corner";
  m.point = {0.0, 0.0};
  m.quantities = {"T", "p"};
  const MonitorProbe probe = resolve_monitor(m, p);
  ASSERT_EQ(probe.particle.size(), 1u);
  EXPECT_DOUBLE_EQ(p.X[probe.particle[0]], 0.025);
  EXPECT_DOUBLE_EQ(p.Y[probe.particle[0]], 0.025);
  const auto v = sample(probe, p);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], 200.0);
  EXPECT_TRUE(std::isnan(v[1]));  // no seepage: p is not held
}

// The progress line's ETA where a stop rule can end a stage early: the stage's steps left
// follow the stop rule's measure (exponential decay from its first value to its least), not
// the stage's maximum; the steps a stage did not take leave the run's total.
TEST(Progress, StopRuleEstimateFollowsTheMeasure) {
  // ln(1e3) per 100 steps, 1e3 more to go: 100 steps, within the 10,000 left.
  EXPECT_EQ(Progress::steps_to_target(1.0, 1e-3, 100, 1e-6, 10000), 100);
  EXPECT_EQ(Progress::steps_to_target(1.0, 1e-3, 100, 1e-6, 50), 50);       // capped
  EXPECT_EQ(Progress::steps_to_target(1.0, 1.0, 100, 1e-6, 10000), 10000);  // no decay yet
  EXPECT_EQ(Progress::steps_to_target(1.0, 1e-7, 100, 1e-6, 10000), 1);     // reached

  std::ostringstream out;
  Progress p(out, /*terminal=*/false, 1100);  // a stage of at most 1000 steps, then 100
  p.begin_stage(0, 1000, 1e-6);
  std::int64_t step = 0;
  for (; step < 140; ++step) {
    p.update("balance", step + 1, 0.0, std::pow(0.9, step + 1));
    if (std::pow(0.9, step + 1) < 1e-6) break;
  }
  p.end_stage(step + 1);
  p.begin_stage(step + 1, 100);
  for (std::int64_t k = 0; k < 100; ++k) p.update("load", step + 2 + k, 0.0);
  const std::string text = out.str();
  std::cout << text;
  // The print at step 110 (10% of the run): 0.9^n reaches 1e-6 at n = 132, 22 steps on.
  const auto at = text.find("[balance] step 110/1100");
  ASSERT_NE(at, std::string::npos) << text;
  const auto rule = text.find("(stop rule in ~", at);
  ASSERT_NE(rule, std::string::npos) << text;
  const long expect = std::stol(text.substr(rule + 15));
  EXPECT_GE(expect, 21);
  EXPECT_LE(expect, 23);
  // The stage ended at step 132 of its 1000: the total is 132 + 100.
  EXPECT_NE(text.find("[load] step 220/232"), std::string::npos) << text;
}
