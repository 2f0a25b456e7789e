// Checkpoints and resume (docs/CHECKPOINT.md): a run resumed from any of its checkpoints
// gives bitwise the results of the uninterrupted run (frames, monitors, links), for any
// thread count; damaged, foreign and missing checkpoints; a changed scene; the stop request
// of SIGINT/SIGTERM. Stability guards: each one provoked. The SIGKILL and signal tests of
// the command line are in cli_test.sh.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "engine/io/checkpoint_file.hpp"
#include "engine/io/result_file.hpp"
#include "engine/sim/checkpointing.hpp"
#include "engine/sim/run_error.hpp"
#include "sim_test_support.hpp"

namespace htmsph {
namespace {
namespace fs = std::filesystem;
/// Removes the test directories when the tests are done (checkpoints are large).
class RemoveDirs : public ::testing::Environment {
 public:
  static std::vector<fs::path>& dirs() {
    static std::vector<fs::path> d;
    return d;
  }
  void TearDown() override {
    std::error_code ec;
    for (const fs::path& d : dirs()) fs::remove_all(d, ec);
  }
};
[[maybe_unused]] const auto* const kRemoveDirs =
    ::testing::AddGlobalTestEnvironment(new RemoveDirs);  // gtest owns it

/// A fresh directory unique to the running test and this process (test::fresh_dir), removed
/// after the tests.
fs::path fresh_dir(const std::string& name) {
  fs::path d = test::fresh_dir(name);
  RemoveDirs::dirs().push_back(d);
  return d;
}

// ---------------------------------------------------------------- comparing result files

/// Every dataset and attribute under `root` of an HDF5 file, as raw bytes by path.
std::map<std::string, std::vector<unsigned char>> objects(const fs::path& file,
                                                          const std::string& root) {
  std::map<std::string, std::vector<unsigned char>> out;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_file_locking(fapl, 0, 1);
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  if (f < 0) {
    ADD_FAILURE() << "cannot open " << file;
    return out;
  }
  if (H5Lexists(f, root.c_str(), H5P_DEFAULT) <= 0) {
    H5Fclose(f);
    return out;
  }
  struct Ctx {
    std::map<std::string, std::vector<unsigned char>>* out;
    std::string root;
  } ctx{&out, root};
  auto attrs = [](hid_t obj, const std::string& path, Ctx& c) {
    H5O_info_t info{};
    H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS);
    for (hsize_t a = 0; a < info.num_attrs; ++a) {
      const hid_t at = H5Aopen_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, a, H5P_DEFAULT,
                                      H5P_DEFAULT);
      char name[256] = {};
      H5Aget_name(at, sizeof name, name);
      const hid_t t = H5Aget_type(at);
      const hid_t sp = H5Aget_space(at);
      std::vector<unsigned char> bytes(H5Tget_size(t) *
                                       static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
      H5Aread(at, t, bytes.data());
      (*c.out)[path + "@" + name] = bytes;
      H5Sclose(sp);
      H5Tclose(t);
      H5Aclose(at);
    }
  };
  const hid_t g = H5Oopen(f, root.c_str(), H5P_DEFAULT);
  attrs(g, root, ctx);
  auto visit = [](hid_t group, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    auto& c = *static_cast<Ctx*>(data);
    const std::string path = c.root + "/" + name;
    const hid_t obj = H5Oopen(group, name, H5P_DEFAULT);
    if (info->type == H5O_TYPE_DATASET) {
      const hid_t t = H5Dget_type(obj);
      const hid_t sp = H5Dget_space(obj);
      std::vector<unsigned char> bytes(H5Tget_size(t) *
                                       static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
      if (!bytes.empty()) H5Dread(obj, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
      (*c.out)[path] = bytes;
      H5Sclose(sp);
      H5Tclose(t);
    }
    H5O_info_t ai{};
    H5Oget_info2(obj, &ai, H5O_INFO_NUM_ATTRS);
    for (hsize_t a = 0; a < ai.num_attrs; ++a) {
      const hid_t at = H5Aopen_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, a, H5P_DEFAULT,
                                      H5P_DEFAULT);
      char an[256] = {};
      H5Aget_name(at, sizeof an, an);
      const hid_t t = H5Aget_type(at);
      const hid_t sp = H5Aget_space(at);
      std::vector<unsigned char> bytes(H5Tget_size(t) *
                                       static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
      H5Aread(at, t, bytes.data());
      (*c.out)[path + "@" + an] = bytes;
      H5Sclose(sp);
      H5Tclose(t);
      H5Aclose(at);
    }
    H5Oclose(obj);
    return 0;
  };
  H5Ovisit2(g, H5_INDEX_NAME, H5_ITER_INC, visit, &ctx, H5O_INFO_BASIC);
  H5Oclose(g);
  H5Fclose(f);
  return out;
}

/// The frames, monitors, links and particles of two runs agree bit for bit (and the CSVs).
void expect_same_results(const fs::path& a, const fs::path& b) {
  for (const char* root : {"/frames", "/monitors", "/links", "/particles"}) {
    const auto x = objects(a / "run.h5", root);
    const auto y = objects(b / "run.h5", root);
    EXPECT_EQ(x.size(), y.size()) << root << " of " << a << " and " << b;
    for (const auto& [path, bytes] : x) {
      const auto it = y.find(path);
      if (it == y.end()) {
        ADD_FAILURE() << path << " missing in " << b;
        continue;
      }
      EXPECT_TRUE(it->second == bytes) << path << " differs between " << a << " and " << b;
    }
  }
  for (const auto& e : fs::directory_iterator(a / "monitors")) {
    std::ifstream fa(e.path()), fb(b / "monitors" / e.path().filename());
    const std::string ta((std::istreambuf_iterator<char>(fa)), {});
    const std::string tb((std::istreambuf_iterator<char>(fb)), {});
    EXPECT_EQ(ta, tb) << e.path().filename();
  }
  std::ifstream xa(a / "run.xdmf"), xb(b / "run.xdmf");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(xa)), {}),
            std::string((std::istreambuf_iterator<char>(xb)), {}));
}

/// Copy run directory `from` to `to`, keeping only the checkpoints up to `step`.
void copy_up_to(const fs::path& from, const fs::path& to, std::int64_t step) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
  for (const fs::path& c : list_checkpoints(to)) {
    if (c.filename().string() > checkpoint_path(to, step).filename().string()) fs::remove(c);
  }
}

// ---------------------------------------------------------------- scenes

/// The roadway scene, coarse and short: geostatic stage ended by its stop rule, a steady
/// flow, excavation with stress relief, Weibull strengths, cracks, heat and seepage.
std::vector<std::string> roadway_overrides(std::vector<std::string> more = {}) {
  std::vector<std::string> o{"stage[0].steps=20",       "stage[2].steps=40",
                             "stage[2].relief_steps=20", "output.every=7",
                             "discretisation.spacing=\"0.8 m\"", "monitor[0].every=1"};
  o.insert(o.end(), more.begin(), more.end());
  return o;
}

Scene roadway(const std::vector<std::string>& more = {}) {
  return load_scene(fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "roadway_excavation.toml",
                    roadway_overrides(more));
}

RunSummary run_into(Scene scene, const fs::path& dir, int threads,
                    const CheckpointData* resume = nullptr,
                    const std::atomic<int>* stop = nullptr) {
  Simulation sim(std::move(scene));
  RunOptions o;
  o.out_dir = dir;
  o.threads = threads;
  o.resume = resume;
  o.stop = stop;
  return sim.run(o);
}

RunSummary resume_into(const fs::path& dir, int threads, FoundCheckpoint* found_out = nullptr) {
  FoundCheckpoint found = find_checkpoint(dir);
  Scene scene = checkpoint_scene(found.data);
  const RunSummary s = run_into(std::move(scene), dir, threads, &found.data);
  if (found_out != nullptr) *found_out = std::move(found);
  return s;
}

// ---------------------------------------------------------------- resume

/// Resume from each of `steps` (the checkpoints of `ckpt`, copied into `resumed`) on one
/// thread: the run ends at the uninterrupted run's step count with its results bitwise.
void resume_each(const fs::path& ckpt, const fs::path& resumed, const fs::path& plain,
                 const std::vector<std::int64_t>& steps, std::int64_t total) {
  for (const std::int64_t step : steps) {
    SCOPED_TRACE("resumed from step " + std::to_string(step));
    copy_up_to(ckpt, resumed, step);
    const RunSummary r = resume_into(resumed, 1);
    EXPECT_EQ(r.steps, total);
    expect_same_results(plain, resumed);
  }
}

TEST(Checkpoint, ResumeFromAnyCheckpointGivesTheUninterruptedResultsBitwise) {
  const fs::path plain = fresh_dir("plain"), ckpt = fresh_dir("ckpt"), resumed = fresh_dir("resumed");
  const RunSummary a = run_into(roadway(), plain, 2);
  const RunSummary b =
      run_into(roadway({"checkpoint.every_steps=1", "checkpoint.keep=1000"}), ckpt, 1);
  ASSERT_EQ(a.steps, b.steps);
  ASSERT_GT(a.steps, 30);
  // Checkpoints after a stop rule (stage boundary), a one-step stage, the excavation's
  // first step, the relief, and late in the last stage.
  for (const std::int64_t step : std::vector<std::int64_t>{1, 2, 3, 4, 12, 27, a.steps - 2}) {
    SCOPED_TRACE("resumed from step " + std::to_string(step));
    ASSERT_TRUE(fs::exists(checkpoint_path(ckpt, step)));
    copy_up_to(ckpt, resumed, step);
    FoundCheckpoint found;
    const RunSummary r = resume_into(resumed, step % 2 == 0 ? 2 : 1, &found);
    EXPECT_EQ(found.file.filename(), checkpoint_path(ckpt, step).filename());
    EXPECT_TRUE(found.warnings.empty());
    EXPECT_EQ(r.steps, a.steps);
    EXPECT_EQ(r.frames, a.frames);
    EXPECT_EQ(r.stage_steps, a.stage_steps);
    expect_same_results(plain, resumed);
  }
}

// Float link data (discretisation.link_precision = "float"): the float copies are derived,
// not saved, and a resume rounds them again from the checkpoint's doubles, which the
// excavation and the cracks have recorrected. Resumed on 1 thread before and after the
// excavation and late in the run: bitwise the uninterrupted run on 2 threads, whose results
// differ from the double run's (the copies were read).
TEST(Checkpoint, FloatLinkDataResumesBitwise) {
  const fs::path plain = fresh_dir("float_plain"), ckpt = fresh_dir("float_ckpt"),
                 resumed = fresh_dir("float_resumed"), dbl = fresh_dir("float_double");
  const std::string single = "discretisation.link_precision=\"float\"";
  const RunSummary a = run_into(roadway({single}), plain, 2);
  const RunSummary b = run_into(
      roadway({single, "checkpoint.every_steps=1", "checkpoint.keep=1000"}), ckpt, 1);
  ASSERT_EQ(a.steps, b.steps);
  ASSERT_GT(a.steps, 30);
  resume_each(ckpt, resumed, plain, {2, 27, a.steps - 2}, a.steps);
  run_into(roadway(), dbl, 2);
  EXPECT_NE(objects(plain / "run.h5", "/frames"), objects(dbl / "run.h5", "/frames"));
}

// Implicit heat and seepage at every step (the Daqiang scene at 0.8 m, 580 particles, 140
// steps): each transient CG solve starts from the latest solve's change scaled to its step
// (engine/sim/diffusion_solve.hpp), so a resumed run must carry that change; resumed
// within a stage, at a stage's first step and after one, bitwise the uninterrupted results.
TEST(Checkpoint, ResumedImplicitSolvesStartWhereTheOriginalDid) {
  auto daqiang = [](std::vector<std::string> o) {
    // At 0.8 m the roadway leaves no room for fitted layers (3.8 m of rock below its floor).
    o.emplace_back("discretisation.spacing=\"0.8 m\"");
    o.emplace_back("discretisation.walls=\"lattice\"");
    return load_scene(fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "daqiang_hydro_thermal.toml", o);
  };
  const fs::path plain = fresh_dir("dq_plain"), ckpt = fresh_dir("dq_ckpt"),
                 resumed = fresh_dir("dq_resumed");
  const RunSummary a = run_into(daqiang({}), plain, 2);
  const RunSummary b =
      run_into(daqiang({"checkpoint.every_steps=1", "checkpoint.keep=1000"}), ckpt, 1);
  ASSERT_EQ(a.steps, 140);
  ASSERT_EQ(b.steps, 140);
  resume_each(ckpt, resumed, plain, {5, 10, 11, 75}, a.steps);
}

// The borehole scene reduced for resumes: 0.08 m with one fitted layer (the bore, 0.1 m,
// leaves room for no more; the resume then covers the fitted particles too), cooling stages
// cut to 10 steps, equilibrium stages to 20, plus `extra`. A plain run on 2 threads and one
// that checkpoints every step on 1, then resumed from the checkpoints after the steps
// `at`: bitwise the plain run.
static void resume_borehole(const std::vector<std::string>& extra, const std::string& name,
                            const std::vector<std::int64_t>& at) {
  auto borehole = [&](std::vector<std::string> o) {
    for (const char* k : {"discretisation.spacing=\"0.08 m\"", "discretisation.fitted_layers=1",
                          "stage[0].steps=10", "stage[1].steps=20", "stage[2].steps=10",
                          "stage[3].steps=20", "stage[4].steps=10", "stage[5].steps=20",
                          "stage[6].steps=10", "stage[7].steps=20"}) {
      o.emplace_back(k);
    }
    o.insert(o.end(), extra.begin(), extra.end());
    return load_scene(fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "borehole_cold_shock.toml", o);
  };
  const fs::path plain = fresh_dir(name + "_plain"), ckpt = fresh_dir(name + "_ckpt"),
                 resumed = fresh_dir(name + "_resumed");
  const RunSummary a = run_into(borehole({}), plain, 2);
  const RunSummary b =
      run_into(borehole({"checkpoint.every_steps=1", "checkpoint.keep=1000"}), ckpt, 1);
  ASSERT_EQ(a.steps, 120);
  ASSERT_EQ(b.steps, 120);
  resume_each(ckpt, resumed, plain, at, a.steps);
}

// The fixed-stress split (the reduced borehole, the equilibria's coupling ramps cut to 10
// steps): the strain predicted while the mechanics waits, the mark that it moved in a
// geostatic stage and the fields the ramp starts from must survive a resume; resumed within
// a cooling stage, at the end of one, within an equilibrium's ramp, after it and at the
// boundary after the stage, bitwise the same.
TEST(Checkpoint, ResumedFixedStressSplitKeepsItsPrediction) {
  resume_borehole({"stage[1].coupling_ramp_steps=10", "stage[3].coupling_ramp_steps=10",
                   "stage[5].coupling_ramp_steps=10", "stage[7].coupling_ramp_steps=10"},
                  "bh", {5, 10, 15, 20, 30, 41});
}

// Values held at the wall itself ([[boundary]] at = "wall", the mirror of
// engine/sim/wall_mirror.hpp) for the temperature and the pore pressure, the reduced
// borehole: the walls' values and which holes hold them are part of the models' sections,
// so a run resumed within a cooling stage, at its end and in an equilibrium is bitwise the
// same. Both fields normalised ([heat] / [seepage] normalise), whose moments count the walls'
// ghosts (the load recomputes them; here every stage holds the same walls, so the test
// would not see a load that kept the constructor's).
TEST(Checkpoint, ResumedWallConditionsHoldAtTheWall) {
  resume_borehole({"boundary[0].at=\"wall\"", "boundary[1].at=\"wall\"", "heat.normalise=true",
                   "seepage.normalise=true"},
                  "bhw", {5, 10, 30, 41});
}

// Sides held and insulated at the wall (the odd and even mirrors of the rectangle's sides
// and their corners' double images) with [heat] normalise: a strip whose left side is held
// at the wall in the first stage and insulated at the wall in the second, the other sides
// insulated at the wall throughout. Which walls are insulated and the held values are part
// of the heat section: resumed within each stage and at the change, bitwise the same.
TEST(Checkpoint, ResumedSidesHeldAndInsulatedAtTheWall) {
  const std::string text = R"toml(title = "sides at the wall"
[domain]
width = 0.5
height = 0.25
[discretisation]
spacing = 0.025
[materials.rock]
density = 1.0
specific_heat = 1.0
thermal_conductivity = 1.0
[physics]
heat = true
[heat]
method = "explicit"
normalise = true
[initial]
temperature = 0.0
[[boundary]]
region = "left"
field = "temperature"
value = 1.0
at = "wall"
stages = ["hold"]
[[boundary]]
region = "left"
field = "heat_flux"
value = 0.0
at = "wall"
stages = ["rest"]
[[boundary]]
region = "bottom"
field = "heat_flux"
value = 0.0
at = "wall"
[[boundary]]
region = "top"
field = "heat_flux"
value = 0.0
at = "wall"
[[boundary]]
region = "right"
field = "heat_flux"
value = 0.0
at = "wall"
[[stage]]
name = "hold"
kind = "transient"
dt = 1e-4
steps = 20
[[stage]]
name = "rest"
kind = "transient"
dt = 1e-4
steps = 20
)toml";
  const auto scene = [&](const std::vector<std::string>& o) { return parse_scene(text, "sides.toml", o); };
  const fs::path plain = fresh_dir("sides_plain"), ckpt = fresh_dir("sides_ckpt"),
                 resumed = fresh_dir("sides_resumed");
  const RunSummary a = run_into(scene({}), plain, 2);
  const RunSummary b = run_into(scene({"checkpoint.every_steps=1", "checkpoint.keep=1000"}), ckpt, 1);
  ASSERT_EQ(a.steps, 40);
  ASSERT_EQ(b.steps, 40);
  resume_each(ckpt, resumed, plain, {5, 20, 21, 33}, a.steps);
}

// A clamp held at the wall in the first stage and on the row in the second (the ghosts of
// engine/sim/mechanics/wall_ghosts.hpp are rebuilt from the scene at each stage and after a
// load): a plate sagging under gravity, resumed within each stage and at the change,
// bitwise the same as the uninterrupted run.
TEST(Checkpoint, ResumedClampHeldAtTheWall) {
  const std::string text = R"toml(title = "clamp at the wall"
[domain]
origin = [-0.012, -0.01]
width = 0.112
height = 0.02
[discretisation]
spacing = 0.004
[materials.plate]
density = 1000.0
youngs_modulus = 2e6
poisson_ratio = 0.3975
[physics]
mechanics = true
gravity = [0.0, -9.81]
[mechanics]
strain = "green_lagrange"
surface = "quadratic"
viscosity_alpha = 0.0
[[region]]
name = "clamp"
shape = "box"
min = [-0.02, -0.02]
max = [0.0, 0.02]
[[boundary]]
region = "clamp"
field = "displacement_x"
value = 0.0
at = "wall"
stages = ["wall"]
[[boundary]]
region = "clamp"
field = "displacement_y"
value = 0.0
at = "wall"
stages = ["wall"]
[[boundary]]
region = "clamp"
field = "displacement_x"
value = 0.0
stages = ["row"]
[[boundary]]
region = "clamp"
field = "displacement_y"
value = 0.0
stages = ["row"]
[[stage]]
name = "wall"
kind = "transient"
steps = 20
cfl = 0.5
[[stage]]
name = "row"
kind = "transient"
steps = 20
cfl = 0.5
)toml";
  const auto scene = [&](const std::vector<std::string>& o) { return parse_scene(text, "clamp.toml", o); };
  const fs::path plain = fresh_dir("clamp_plain"), ckpt = fresh_dir("clamp_ckpt"),
                 resumed = fresh_dir("clamp_resumed");
  const RunSummary a = run_into(scene({}), plain, 2);
  const RunSummary b = run_into(scene({"checkpoint.every_steps=1", "checkpoint.keep=1000"}), ckpt, 1);
  ASSERT_EQ(a.steps, 40);
  ASSERT_EQ(b.steps, 40);
  resume_each(ckpt, resumed, plain, {5, 20, 21, 33}, a.steps);
}

TEST(Checkpoint, KeepsTheNewestK) {
  const fs::path dir = fresh_dir("keep");
  const RunSummary s = run_into(roadway({"checkpoint.every_steps=5", "checkpoint.keep=3"}), dir, 2);
  const auto files = list_checkpoints(dir);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0], s.checkpoint);
  std::int64_t newest = s.steps - s.steps % 5;
  if (newest == s.steps) newest -= 5;  // the last step writes no checkpoint
  EXPECT_EQ(files[0].filename(), checkpoint_path(dir, newest).filename());
  for (const auto& e : fs::directory_iterator(dir / "checkpoints")) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
}

TEST(Checkpoint, FileHoldsEveryAllocatedArray) {
  const fs::path dir = fresh_dir("arrays");
  run_into(roadway({"checkpoint.every_steps=10"}), dir, 2);
  const CheckpointData d = read_checkpoint(list_checkpoints(dir).front());
  Simulation sim(roadway());
  for (const ParticleArray& a : particle_arrays(sim.mutable_state().particles)) {
    bool allocated = false;
    std::visit([&](auto* v) { allocated = !v->empty(); }, a.array);
    EXPECT_EQ(d.section("particles").has(a.name), allocated) << a.name;
  }
  for (const char* s : {"scene", "run", "links", "mechanics", "fracture", "seepage", "heat"}) {
    EXPECT_TRUE(d.has(s)) << s;
  }
  EXPECT_TRUE(d.section("links").has("broken_step"));
  EXPECT_TRUE(d.section("fracture").has("cohesion"));
}

// ---------------------------------------------------------------- bad checkpoints

/// Overwrite `count` bytes in the middle of `file`.
void damage(const fs::path& file, std::size_t count = 4096) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(fs::file_size(file) / 2));
  const std::string junk(count, '\x5a');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

class BadCheckpoints : public ::testing::Test {
 protected:
  void SetUp() override {
    plain_ = fresh_dir("plain");
    dir_ = fresh_dir("ckpt");
    run_into(roadway(), plain_, 2);
    run_into(roadway({"checkpoint.every_steps=10", "checkpoint.keep=3"}), dir_, 2);
    files_ = list_checkpoints(dir_);
    ASSERT_EQ(files_.size(), 3u);
  }
  fs::path plain_, dir_;
  std::vector<fs::path> files_;
};

TEST_F(BadCheckpoints, DamagedNewestFallsBackToTheOneBefore) {
  damage(files_[0]);
  EXPECT_THROW(read_checkpoint(files_[0]), CheckpointError);
  FoundCheckpoint found;
  resume_into(dir_, 2, &found);
  EXPECT_EQ(found.file, files_[1]);
  ASSERT_EQ(found.warnings.size(), 1u);
  EXPECT_NE(found.warnings[0].find(files_[0].string()), std::string::npos) << found.warnings[0];
  EXPECT_NE(found.warnings[0].find("damaged checkpoint"), std::string::npos) << found.warnings[0];
  expect_same_results(plain_, dir_);
}

TEST_F(BadCheckpoints, TruncatedNewestFallsBack) {
  fs::resize_file(files_[0], fs::file_size(files_[0]) / 3);
  FoundCheckpoint found;
  resume_into(dir_, 1, &found);
  EXPECT_EQ(found.file, files_[1]);
  EXPECT_EQ(found.warnings.size(), 1u);
  expect_same_results(plain_, dir_);
}

TEST_F(BadCheckpoints, ForeignHdf5FileIsSkipped) {
  fs::copy_file(plain_ / "run.h5", checkpoint_path(dir_, 999999), fs::copy_options::overwrite_existing);
  FoundCheckpoint found;
  resume_into(dir_, 2, &found);
  EXPECT_EQ(found.file, files_[0]);
  ASSERT_EQ(found.warnings.size(), 1u);
  EXPECT_NE(found.warnings[0].find("not an htmsph checkpoint"), std::string::npos);
  expect_same_results(plain_, dir_);
}

TEST_F(BadCheckpoints, AllDamagedIsAnErrorNamingEachFile) {
  for (const fs::path& f : files_) damage(f, 100000);
  try {
    find_checkpoint(dir_);
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    EXPECT_FALSE(e.damaged());
    const std::string m = e.what();
    EXPECT_NE(m.find("no checkpoint reads back whole"), std::string::npos) << m;
    for (const fs::path& f : files_) EXPECT_NE(m.find(f.string()), std::string::npos) << m;
  }
}

TEST_F(BadCheckpoints, ChangedSceneIsRefusedAndCheckpointTableMayChange) {
  const FoundCheckpoint found = find_checkpoint(dir_);
  try {
    require_same_scene(roadway({"checkpoint.every_steps=10", "checkpoint.keep=3",
                                "stage[2].steps=41"}),
                       found.data, found.file);
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    const std::string m = e.what();
    EXPECT_FALSE(e.damaged());
    EXPECT_NE(m.find("the scene differs"), std::string::npos) << m;
    EXPECT_NE(m.find("steps = 41"), std::string::npos) << m;
    EXPECT_NE(m.find(found.file.string()), std::string::npos) << m;
  }
  EXPECT_NO_THROW(require_same_scene(roadway({"checkpoint.every_steps=7"}), found.data, found.file));
  // run() itself refuses it too, and writes nothing.
  const auto before = fs::last_write_time(dir_ / "run.h5");
  EXPECT_THROW(run_into(roadway({"stage[2].steps=41"}), dir_, 1, &found.data), CheckpointError);
  EXPECT_EQ(fs::last_write_time(dir_ / "run.h5"), before);
}

TEST_F(BadCheckpoints, ResultFileOlderThanTheCheckpointIsRefused) {
  // The run.h5 of a run stopped at its first step holds 2 frames; the checkpoint counts more.
  const fs::path stopped = fresh_dir("stopped");
  const std::atomic<int> stop{2};
  run_into(roadway(), stopped, 1, nullptr, &stop);
  fs::copy_file(stopped / "run.h5", dir_ / "run.h5", fs::copy_options::overwrite_existing);
  const auto size = fs::file_size(dir_ / "run.h5");
  const FoundCheckpoint found = find_checkpoint(dir_);
  try {
    run_into(checkpoint_scene(found.data), dir_, 1, &found.data);
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find((dir_ / "run.h5").string() + ": holds 2 frames"), std::string::npos) << m;
  }
  EXPECT_EQ(fs::file_size(dir_ / "run.h5"), size);  // left as it was
  EXPECT_FALSE(fs::exists(dir_ / "run.h5.resume"));
}

TEST(Checkpoint, NewRunRemovesThePreviousRunsCheckpoints) {
  const fs::path dir = fresh_dir("again");
  run_into(roadway({"checkpoint.every_steps=10"}), dir, 2);
  ASSERT_FALSE(list_checkpoints(dir).empty());
  run_into(roadway(), dir, 2);
  EXPECT_TRUE(list_checkpoints(dir).empty());
}

TEST(CheckpointErrors, DirectoryWithoutCheckpoints) {
  const fs::path dir = fresh_dir("none");
  run_into(roadway(), dir, 2);
  try {
    find_checkpoint(dir);
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint to resume from"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(find_checkpoint(dir / "missing"), CheckpointError);
}

TEST(CheckpointErrors, ChecksumCatchesAFlippedByte) {
  const fs::path dir = fresh_dir("flip");
  fs::create_directories(dir);
  CheckpointData d;
  d.add("s").put("x", std::vector<double>(1000, 1.5));
  write_checkpoint(dir / "c.h5", d);
  EXPECT_EQ(read_checkpoint(dir / "c.h5").section("s").get<double>("x").size(), 1000u);
  // Flip one byte of the data (the doubles 1.5 are 00 00 00 00 00 00 F8 3F).
  std::string bytes;
  {
    std::ifstream f(dir / "c.h5", std::ios::binary);
    bytes.assign((std::istreambuf_iterator<char>(f)), {});
  }
  const std::string pattern("\x00\x00\x00\x00\x00\x00\xf8\x3f", 8);
  const auto at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 6] = '\xf0';
  {
    std::ofstream f(dir / "c.h5", std::ios::binary | std::ios::trunc);
    f << bytes;
  }
  try {
    (void)read_checkpoint(dir / "c.h5");
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    EXPECT_TRUE(e.damaged());
    EXPECT_NE(std::string(e.what()).find("checksum of /s/x does not match"), std::string::npos)
        << e.what();
  }
}

// ---------------------------------------------------------------- stop request

TEST(Checkpoint, StopRequestWritesCheckpointAndFrameThenResumesBitwise) {
  const fs::path plain = fresh_dir("plain"), dir = fresh_dir("stopped");
  const RunSummary a = run_into(roadway(), plain, 2);
  const std::atomic<int> stop{15};  // as if SIGTERM arrived before the first step
  const RunSummary s = run_into(roadway(), dir, 2, nullptr, &stop);
  EXPECT_TRUE(s.stopped);
  EXPECT_EQ(s.steps, 1);
  EXPECT_EQ(s.checkpoints, 1);
  EXPECT_TRUE(fs::exists(checkpoint_path(dir, 1)));
  // frame 0 and the state where it stopped
  EXPECT_EQ(s.frames, 2);
  const std::string info = describe_result(dir / "run.h5");
  EXPECT_NE(info.find("000001  step 1 "), std::string::npos) << info;
  const RunSummary r = resume_into(dir, 1);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.steps, a.steps);
  expect_same_results(plain, dir);
}

// ---------------------------------------------------------------- stability guards

RunSummary run_into_dir(Simulation& sim, const std::string& name) {
  RunOptions o;
  o.out_dir = fresh_dir(name);
  return sim.run(o);
}

const char* kBlock = R"toml(
title = "guard block"
[domain]
origin = [0.0, 0.0]
width = "1 m"
height = "0.5 m"
[discretisation]
spacing = "0.05 m"
support_factor = 3.015
[materials.rock]
density = "2600 kg/m^3"
youngs_modulus = "3.6 GPa"
poisson_ratio = 0.3
thermal_conductivity = "2.78 W/(m K)"
specific_heat = "840 J/(kg K)"
[physics]
mechanics = true
heat = true
[[boundary]]
region = "bottom"
field = "normal_displacement"
value = 0
[[boundary]]
region = "top"
field = "normal_pressure"
value = "1 MPa"
[[boundary]]
region = "left"
field = "temperature"
value = "80 degC"
[initial]
temperature = "20 degC"
[[stage]]
name = "load"
kind = "loading"
steps = 200
[output]
fields = ["u", "v", "T"]
every = 50
)toml";

TEST(Guards, StableRunPassesAndTheirCostIsSmall) {
  auto sim = test::make(kBlock, {"guards.every=1"});
  RunOptions o;
  o.out_dir = fresh_dir("stable");
  const RunSummary s = sim->run(o);
  EXPECT_EQ(s.steps, 200);
  EXPECT_GE(s.guard_seconds, 0.0);
  EXPECT_LT(s.guard_seconds, 0.5 * s.wall_seconds);
  std::cout << "[guards] every step: " << s.guard_seconds * 1e3 << " ms of " << s.wall_seconds * 1e3
            << " ms over " << s.steps << " steps, " << sim->state().particles.n << " particles\n";
}

TEST(Guards, EnergyGrowthOfAnUnstableStepStopsTheRun) {
  // A hundredth of the mass: the stage's step is ten times the stable limit. The balance
  // (which trips first, the test below) is out of the way.
  auto sim = test::make(kBlock, {"guards.every=1", "guards.energy_balance=1e300"});
  for (double& m : sim->mutable_state().particles.mass) m *= 0.01;
  try {
    run_into_dir(*sim, "energy");
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    std::cout << "[guard message] " << m << "\n";
    EXPECT_NE(m.find("mechanical energy"), std::string::npos) << m;
    EXPECT_NE(m.find("time step above the stable limit"), std::string::npos) << m;
    EXPECT_NE(m.find("particle "), std::string::npos) << m;
    EXPECT_EQ(m.rfind("step ", 0), 0u) << m;
  }
}

// The step of a guard's message ("step N: ...").
std::int64_t message_step(const std::string& m) { return std::stoll(m.substr(5)); }

// The energy balance (docs/CHECKPOINT.md): with the step ten times the stable limit the
// energy exceeds the work of the load at once; the balance stops the run at an earlier
// step than the growth bound does (the same run with the balance out of the way).
TEST(Guards, EnergyBalanceOfAnUnstableStepStopsTheRunFirst) {
  auto unstable = [](const std::vector<std::string>& sets) {
    auto sim = test::make(kBlock, sets);
    for (double& m : sim->mutable_state().particles.mass) m *= 0.01;
    try {
      run_into_dir(*sim, "balance");
    } catch (const RunError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string balance = unstable({"guards.every=1", "guards.energy_factor=1e300"});
  const std::string growth = unstable({"guards.every=1", "guards.energy_balance=1e300"});
  std::cout << "[balance] " << balance << "\n[growth] " << growth << "\n";
  ASSERT_EQ(balance.rfind("step ", 0), 0u) << balance;
  ASSERT_EQ(growth.rfind("step ", 0), 0u) << growth;
  EXPECT_NE(balance.find("energy balance fails"), std::string::npos) << balance;
  EXPECT_NE(balance.find("work done on the rock"), std::string::npos) << balance;
  EXPECT_NE(balance.find("time step above the stable limit"), std::string::npos) << balance;
  EXPECT_LT(message_step(balance), message_step(growth));
}

// A stable run obeys the balance closely in both directions. The block under a suddenly
// applied top pressure, or under gravity, without artificial viscosity: the energy equals
// the work of the load and of gravity (measured -0.19% and -0.002% of the energies'
// scale; held to 2%). With a thermal expansion, the left side held at 80 degC and heat
// updates of 10 s a step, the temperature changes work on the strain (-3.3 J of ~50 J):
// the balance closes within the staggered coupling's time error (measured 3.3% at cfl 0.1,
// 10% at cfl 0.5; held to 6% at cfl 0.1). Local damping only takes energy out (the excess
// goes negative: -0.50).
TEST(Guards, EnergyBalanceClosesForLoadsGravityAndTemperature) {
  struct Variant {
    const char* name;
    std::vector<std::string> sets;
    double lo, hi;  // the latest excess lies in [lo, hi]
  };
  const std::vector<Variant> variants{
      {"load", {"mechanics.viscosity_alpha=0", "mechanics.viscosity_beta=0"}, -0.02, 0.02},
      {"gravity",
       {"mechanics.viscosity_alpha=0", "mechanics.viscosity_beta=0", "physics.gravity=[0.0, -9.81]",
        "boundary[1].value=0.0"},
       -0.02, 0.02},
      {"thermal",
       {"mechanics.viscosity_alpha=0", "mechanics.viscosity_beta=0",
        "materials.rock.thermal_expansion=\"1e-5 1/K\"", "physics.coupling=\"TM\"",
        "heat.method=\"implicit\"", "heat.dt=\"10 s\"", "boundary[1].value=0.0", "stage[0].cfl=0.1"},
       -0.06, 0.06},
      {"damped", {"stage[0].local_damping=0.5"}, -1.0, 0.0},
  };
  for (const Variant& v : variants) {
    std::vector<std::string> sets = v.sets;
    sets.push_back("guards.every=10");
    sets.push_back("guards.energy_balance=0.05");
    sets.push_back("stage[0].steps=400");
    auto sim = test::make(kBlock, sets);
    RunSummary s;
    try {
      s = run_into_dir(*sim, std::string("balance_") + v.name);
    } catch (const RunError& e) {
      ADD_FAILURE() << v.name << ": " << e.what();
      continue;
    }
    std::cout << "[balance] " << v.name << ": latest excess " << s.energy_excess_last
              << ", largest " << s.energy_excess_max << "\n";
    EXPECT_EQ(s.steps, 400) << v.name;
    EXPECT_GE(s.energy_excess_last, v.lo) << v.name;
    EXPECT_LE(s.energy_excess_last, v.hi) << v.name;
    EXPECT_LE(s.energy_excess_max, 0.05) << v.name;
  }
}

TEST(Guards, NonFiniteTemperatureNamesParticleFieldAndStep) {
  // Heat only (with mechanics the stress node meets the NaN first and names it).
  const std::string heat_only = R"toml(
[domain]
origin = [0.0, 0.0]
width = "1 m"
height = "0.5 m"
[discretisation]
spacing = "0.05 m"
support_factor = 3.015
[materials.rock]
density = "2600 kg/m^3"
thermal_conductivity = "2.78 W/(m K)"
specific_heat = "840 J/(kg K)"
[physics]
heat = true
[[boundary]]
region = "left"
field = "temperature"
value = "80 degC"
[[stage]]
name = "heat"
kind = "transient"
steps = 20
[output]
fields = ["T"]
)toml";
  auto sim = test::make(heat_only);
  Particles& P = sim->mutable_state().particles;
  const std::size_t i = test::nearest(P, 0.5, 0.25);
  P.T[i] = NAN;
  try {
    run_into_dir(*sim, "nan");
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    std::cout << "[guard message] " << m << "\n";
    EXPECT_EQ(m.rfind("step 1: particle ", 0), 0u) << m;
    EXPECT_NE(m.find("T = nan"), std::string::npos) << m;
    EXPECT_NE(m.find("diffusion diverged"), std::string::npos) << m;
  }
}

TEST(Guards, TemperatureBoundsWriteTheLastGoodFrame) {
  // The left side is held at 80 degC: T rises past the bound near it within steps.
  auto sim = test::make(kBlock, {"guards.every=1", "guards.temperature=[\"0 degC\", \"20.5 degC\"]",
                                 "heat.every=1"});
  const fs::path dir = fresh_dir("bounds");
  RunOptions o;
  o.out_dir = dir;
  std::string message;
  try {
    sim->run(o);
  } catch (const RunError& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty()) << "no error";
  EXPECT_NE(message.find("[guards] temperature"), std::string::npos) << message;
  const std::int64_t failed = std::stoll(message.substr(5));
  // The last frame is the state of the step before, which passed.
  const std::string info = describe_result(dir / "run.h5");
  EXPECT_NE(info.find("step " + std::to_string(failed - 1) + " "), std::string::npos) << info;
}

TEST(Guards, PorePressureBounds) {
  // 10 MPa held on the left side, 5 MPa allowed: the first interval check stops the run.
  const std::string scene = R"toml(
title = "guard seepage"
[domain]
origin = [0.0, 0.0]
width = 1.0
height = 0.5
[discretisation]
spacing = 0.05
support_factor = 3.015
[materials.rock]
porosity = 0.5
hydraulic_conductivity = 1e-6
[physics]
seepage = true
[[boundary]]
region = "left"
field = "pore_pressure"
value = "10 MPa"
[[stage]]
name = "flow"
kind = "transient"
steps = 20
[guards]
every = 5
pore_pressure = ["0 MPa", "5 MPa"]
[output]
fields = ["p"]
)toml";
  auto sim = test::make(scene);
  try {
    run_into_dir(*sim, "pressure");
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    std::cout << "[guard message] " << m << "\n";
    EXPECT_EQ(m.rfind("step 5: particle ", 0), 0u) << m;
    EXPECT_NE(m.find("p = 1e+07"), std::string::npos) << m;
    EXPECT_NE(m.find("[guards] pore_pressure"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace htmsph

// A record of fixed length (a model's counters) read with get_sized: the right length is
// returned as stored; another length is a damaged checkpoint (so the resume falls back to
// the one before), the message naming the section, the array and both lengths.
TEST(Checkpoint, FixedLengthRecordOfAnotherLengthIsDamaged) {
  htmsph::StateRecord r;
  r.name = "heat";
  r.put("stats_counts", std::vector<std::int64_t>{4, 5, 6});
  EXPECT_EQ(r.get_sized<std::int64_t>("stats_counts", 3), (std::vector<std::int64_t>{4, 5, 6}));
  try {
    (void)r.get_sized<std::int64_t>("stats_counts", 2);
    FAIL() << "no error";
  } catch (const htmsph::CheckpointError& e) {
    EXPECT_TRUE(e.damaged());
    EXPECT_NE(std::string(e.what()).find("heat/stats_counts holds 3 values, this engine writes 2"),
              std::string::npos)
        << e.what();
  }
}
