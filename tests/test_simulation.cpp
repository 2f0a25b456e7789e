// The engine end to end at the foundation stage: a scene becomes particles, links and a
// step graph; stages are planned from the stable limits; runs write frames and monitors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/sim_test_support.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/assemble.hpp"
#include "engine/sim/output.hpp"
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
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "time,step,T[0],T[1],T[2],T[3],T[4]");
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
