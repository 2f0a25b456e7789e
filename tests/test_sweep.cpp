// Sweeps: expansion of grid, zipped, range, log and random axes; errors naming the sweep
// file, line and key; running cases as child processes with failures, crashes and timeouts
// recorded; resuming a killed sweep; atomic case folders; the summary table.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "engine/io/result_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/time_step.hpp"
#include "engine/sweep/files.hpp"
#include "engine/sweep/link_cache.hpp"
#include "engine/sweep/summary.hpp"
#include "engine/sweep/sweep_file.hpp"
#include "engine/sweep/sweep_run.hpp"
#include "tests/sim_test_support.hpp"
#include "tests/block_scene.hpp"

namespace fs = std::filesystem;
using namespace htmsph;
using namespace htmsph::sweep;

namespace {

// The tiny block (tests/block_scene.hpp) at 60 steps.
const std::string block_scene = htmsph::test::block_scene(60, 10, 30);

fs::path fresh(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() /
                     ("htmsph_test_sweep_" + std::string(info->name()) + "_" +
                      std::to_string(::getpid()) + "_" + name);  // concurrent ctest runs
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

std::string read(const fs::path& p) {
  std::string t;
  read_text(p, t);
  return t;
}

/// A sweep file `body` beside the block scene (base.toml) in a fresh folder.
SweepSpec spec_of(const fs::path& dir, const std::string& body) {
  write(dir / "base.toml", block_scene);
  write(dir / "sweep.toml", "scene = \"base.toml\"\n" + body);
  return load_sweep(dir / "sweep.toml");
}

/// The message of the SceneError that `f` throws ("" when it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

std::vector<std::string> tomls(const Axis& a) {
  std::vector<std::string> out;
  for (const auto& v : a.values) out.push_back(v.toml);
  return out;
}

SweepOptions options_for(const fs::path& out, int jobs, int threads) {
  SweepOptions o;
  o.out_dir = out;
  o.jobs = jobs;
  o.threads = threads;
  o.cores = 2;
  o.executable = fs::path(HTMSPH_BINARY_DIR) / "htmsph";
  return o;
}

std::vector<std::string> csv_rows(const fs::path& csv) {
  std::vector<std::string> rows;
  std::istringstream in(read(csv));
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  return rows;
}

}  // namespace

// ---------------------------------------------------------------- expansion

TEST(SweepExpand, GridIsACartesianProductFirstAxisSlowest) {
  const fs::path d = fresh("grid");
  SweepSpec s = spec_of(d, R"(
[[axis]]
key = "materials.rock.poisson_ratio"
values = [0.2, 0.25, 0.3]
[[axis]]
key = "boundary[1].value"
values = ["1 MPa", "2 MPa"]
)");
  const auto cases = expand_cases(s);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_EQ(cases[0].id, "0000");
  EXPECT_EQ(cases[5].id, "0005");
  EXPECT_EQ(cases[1].overrides, (std::vector<std::string>{"materials.rock.poisson_ratio=0.2",
                                                            "boundary[1].value=\"2 MPa\""}));
  EXPECT_EQ(cases[4].overrides[0], "materials.rock.poisson_ratio=0.3");
  EXPECT_EQ(cases[4].overrides[1], "boundary[1].value=\"1 MPa\"");
  EXPECT_EQ(s.axes[1].unit, "MPa");
  EXPECT_DOUBLE_EQ(*s.axes[1].values[1].number, 2.0);
}

TEST(SweepExpand, ZippedAxesAdvanceTogetherAndCombineWithOthers) {
  const fs::path d = fresh("zip");
  SweepSpec s = spec_of(d, R"(
set = ["stage[0].steps=20"]
[[axis]]
key = "boundary[1].value"
values = ["1 MPa", "2 MPa", "3 MPa"]
group = "load"
[[axis]]
key = "materials.rock.youngs_modulus"
values = ["1 GPa", "2 GPa", "3 GPa"]
group = "load"
[[axis]]
key = "materials.rock.poisson_ratio"
values = [0.2, 0.3]
)");
  const auto cases = expand_cases(s, {"output.every=10"});
  ASSERT_EQ(cases.size(), 6u);
  for (const Case& c : cases) EXPECT_EQ(c.value[0], c.value[1]);
  EXPECT_EQ(cases[3].value, (std::vector<std::size_t>{1, 1, 1}));
  EXPECT_EQ(cases[3].overrides, (std::vector<std::string>{"stage[0].steps=20", "output.every=10",
                                                            "boundary[1].value=\"2 MPa\"",
                                                            "materials.rock.youngs_modulus=\"2 GPa\"",
                                                            "materials.rock.poisson_ratio=0.3"}));
}

TEST(SweepExpand, LinearRangesKeepEndsUnitsAndIntegers) {
  const fs::path d = fresh("range");
  SweepSpec s = spec_of(d, R"(
[[axis]]
key = "materials.rock.poisson_ratio"
range = { start = 0.1, stop = 0.3, count = 3 }
[[axis]]
key = "stage[0].steps"
range = { start = 10, stop = 40, count = 4 }
[[axis]]
key = "boundary[1].value"
range = { start = "0 MPa", stop = "15 MPa", count = 4 }
[[axis]]
key = "materials.rock.density"
range = { start = 2000, stop = 2001, count = 3 }
)");
  EXPECT_EQ(tomls(s.axes[0]), (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  EXPECT_EQ(tomls(s.axes[1]), (std::vector<std::string>{"10", "20", "30", "40"}));
  EXPECT_EQ(tomls(s.axes[2]), (std::vector<std::string>{"\"0 MPa\"", "\"5 MPa\"", "\"10 MPa\"", "\"15 MPa\""}));
  EXPECT_EQ(s.axes[2].unit, "MPa");
  EXPECT_DOUBLE_EQ(*s.axes[2].values[3].number, 15.0);
  EXPECT_EQ(tomls(s.axes[3]), (std::vector<std::string>{"2000", "2000.5", "2001"}));
  EXPECT_EQ(expand_cases(s).size(), 3u * 4u * 4u * 3u);
}

TEST(SweepExpand, LogRangeIsGeometricWithExactEnds) {
  const fs::path d = fresh("log");
  SweepSpec s = spec_of(d, R"(
[[axis]]
key = "materials.rock.youngs_modulus"
range = { start = 1e9, stop = 1e11, count = 3, spacing = "log" }
)");
  ASSERT_EQ(s.axes[0].values.size(), 3u);
  EXPECT_EQ(*s.axes[0].values[0].number, 1e9);
  EXPECT_NEAR(*s.axes[0].values[1].number, 1e10, 1e-3);
  EXPECT_EQ(*s.axes[0].values[2].number, 1e11);
  EXPECT_EQ(s.axes[0].kind, AxisKind::log);
}

TEST(SweepExpand, RandomSamplesAreSeededInRangeAndReproducible) {
  const fs::path d = fresh("random");
  const std::string body = R"(
[[axis]]
key = "materials.rock.poisson_ratio"
random = { min = 0.1, max = 0.4, count = 20, seed = SEED }
[[axis]]
key = "stage[0].steps"
random = { min = 5, max = 9, count = 50, seed = 1, integer = true }
)";
  auto with_seed = [&](const std::string& seed) {
    std::string b = body;
    b.replace(b.find("SEED"), 4, seed);
    return spec_of(d, b);
  };
  const SweepSpec a = with_seed("3"), b = with_seed("3"), c = with_seed("4");
  EXPECT_EQ(tomls(a.axes[0]), tomls(b.axes[0]));
  EXPECT_NE(tomls(a.axes[0]), tomls(c.axes[0]));
  for (const auto& v : a.axes[0].values) {
    EXPECT_GE(*v.number, 0.1);
    EXPECT_LT(*v.number, 0.4);
  }
  bool seen[10] = {};
  for (const auto& v : a.axes[1].values) {
    const double x = *v.number;
    EXPECT_EQ(x, std::floor(x));
    EXPECT_GE(x, 5);
    EXPECT_LE(x, 9);
    EXPECT_EQ(v.toml, std::to_string(static_cast<int>(x)));  // a TOML integer for integer keys
    seen[static_cast<int>(x)] = true;
  }
  for (int k = 5; k <= 9; ++k) EXPECT_TRUE(seen[k]) << k;  // both ends reachable
}

// ---------------------------------------------------------------- errors

TEST(SweepErrors, MalformedAxesNameFileLineAndKey) {
  const fs::path d = fresh("malformed");
  const std::string file = (d / "sweep.toml").string();
  EXPECT_EQ(error_of([&] { spec_of(d, "\n[[axis]]\nkey = \"seed\"\nrange = { start = 1, stop = 5, count = 0 }\n"); }),
            file + ":5: key 'axis[0].range.count': found 0; allowed an integer >= 1");
  EXPECT_NE(error_of([&] { spec_of(d, "\n[[axis]]\nkey = \"seed\"\nrang = { start = 1 }\n"); })
                .find(file + ":5: key 'axis[0].rang': found an unknown key (did you mean 'range'?)"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              spec_of(d, "[[axis]]\nkey = \"materials.rock.density\"\nrange = { start = 0, stop = 5, count = 3, spacing = \"log\" }\n");
            }).find(file + ":4: key 'axis[0].range.start': found 0; allowed start > 0 and stop > 0"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec_of(d, "[[axis]]\nkey = \"seed\"\n"); })
                .find(file + ":3: key 'axis[0].key': found no values; allowed exactly one of values"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              spec_of(d, "[[axis]]\nkey = \"boundary[1].value\"\nrange = { start = \"1 MPa\", stop = \"5 kPa\", count = 2 }\n");
            }).find("key 'axis[0].range.stop'"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              spec_of(d, "[[axis]]\nkey = \"seed\"\nvalues = [1, 2]\ngroup = \"g\"\n"
                         "[[axis]]\nkey = \"stage[0].steps\"\nvalues = [1, 2, 3]\ngroup = \"g\"\n");
            }).find(file + ":9: key 'axis[1].group': found \"g\" with 3 values; allowed the same number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec_of(d, "[[axis]]\nkey = \"seed\"\nvalues = [1]\n[[axis]]\nkey = \"seed\"\nvalues = [2]\n"); })
                .find(file + ":6: key 'axis[1].key'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec_of(d, "[[summary]]\nname = \"x\"\nmonitor = \"top\"\nstat = \"biggest\"\ncolumn = \"uy\"\n"); })
                .find("key 'summary[0].stat': found \"biggest\""),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              write(d / "sweep.toml", "scene = \"missing.toml\"\n");
              load_sweep(d / "sweep.toml");
            }).find(file + ":1: key 'scene'"),
            std::string::npos);
}

// A base scene path the system refuses (longer than a file name may be: a fuzzer's finding,
// tests/fuzz/regressions/fuzz_sweep) is an error naming the sweep file, line and key, not a
// crash.
TEST(SweepErrors, AScenePathTooLongIsAnErrorNotACrash) {
  const fs::path d = fresh("long_scene");
  const std::string file = (d / "sweep.toml").string();
  const std::string msg = error_of([&] {
    parse_sweep("scene = \"" + std::string(5000, 'a') + ".toml\"\n", d / "sweep.toml");
  });
  EXPECT_EQ(msg.rfind(file + ":1: key 'scene'", 0), 0u) << msg;
  EXPECT_NE(msg.find("allowed"), std::string::npos) << msg;
}

TEST(SweepErrors, EveryCaseSceneIsCheckedAgainstTheSweepLine) {
  const fs::path d = fresh("cases");
  const std::string file = (d / "sweep.toml").string();
  auto resolve = [&](const std::string& body) {
    return error_of([&] {
      SweepSpec s = spec_of(d, body);
      auto cases = expand_cases(s);
      resolve_cases(s, cases);
    });
  };
  // an unknown scene key: the axis's line, the scene key and the case
  const std::string unknown = resolve("\n\n[[axis]]\nkey = \"materials.rock.cohesio\"\nvalues = [\"1 MPa\"]\n");
  EXPECT_EQ(unknown.rfind(file + ":4: key 'materials.rock.cohesio': found an unknown key (did you mean 'cohesion'?)", 0), 0u)
      << unknown;
  EXPECT_NE(unknown.find("case 0000"), std::string::npos) << unknown;
  // only the third case is refused: nothing runs, the message names that case
  const std::string third = resolve("[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.2, 0.3, 0.7]\n");
  EXPECT_EQ(third.rfind(file + ":2: key 'materials.rock.poisson_ratio': found 0.7", 0), 0u) << third;
  EXPECT_NE(third.find("case 0002"), std::string::npos) << third;
  EXPECT_NE(third.find("allowed"), std::string::npos) << third;
  // a fixed override: the line of `set`
  const std::string set = resolve("\nset = [\"stage[0].steps=-3\"]\n");
  EXPECT_EQ(set.rfind(file + ":3: key 'stage[0].steps'", 0), 0u) << set;
  // a time step above the stable limit, found by planning every case's stages
  const std::string dt = resolve("[[axis]]\nkey = \"stage[0].dt\"\nvalues = [1e-7, 1.0]\n");
  EXPECT_EQ(dt.rfind(file + ":2: key 'stage[0].dt'", 0), 0u) << dt;  // the axis, not the base scene's stage
  EXPECT_NE(dt.find("stable"), std::string::npos) << dt;
  EXPECT_NE(dt.find("case 0001"), std::string::npos) << dt;
  // summaries: the monitor, its column, a field the frames hold, links without fracture
  EXPECT_EQ(resolve("\n[[summary]]\nname = \"a\"\nmonitor = \"topp\"\ncolumn = \"uy\"\n").rfind(file + ":3: key 'summary.a.monitor': found no monitor \"topp\" (did you mean \"top\"?)", 0), 0u);
  EXPECT_EQ(resolve("[[summary]]\nname = \"a\"\nmonitor = \"top\"\ncolumn = \"T\"\n").rfind(file + ":2: key 'summary.a.column'", 0), 0u);
  EXPECT_EQ(resolve("[[summary]]\nname = \"a\"\nfield = \"D\"\n").rfind(file + ":2: key 'summary.a.field'", 0), 0u);
  EXPECT_EQ(resolve("[[summary]]\nname = \"a\"\nlinks = \"damage_ratio\"\n").rfind(file + ":2: key 'summary.a.links'", 0), 0u);
  // and a good sweep resolves every case's scene
  SweepSpec s = spec_of(d, "[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.2, 0.3]\n");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  EXPECT_EQ(*parse_scene(cases[1].resolved_scene, "resolved.toml").materials[0][Prop::poisson_ratio], 0.3);
  EXPECT_EQ(*parse_scene(cases[0].resolved_scene, "resolved.toml").materials[0][Prop::poisson_ratio], 0.2);
}

// Every scene and sweep file the project ships (scenarios/, scenarios/validation/) loads,
// plans its stages, and for a sweep file resolves every case's scene and summaries: what
// `htmsph run` and `htmsph sweep` check before anything runs. A sweep file is one with a
// top-level `scene` key.
TEST(ShippedFiles, EverySceneLoadsAndEverySweepResolves) {
  int scenes = 0, sweeps = 0;
  for (const test::ShippedFile& f : test::shipped_files()) {
    SCOPED_TRACE(f.path.string());
    try {
      if (f.sweep) {
        SweepSpec spec = load_sweep(f.path);
        auto cases = expand_cases(spec);
        resolve_cases(spec, cases);
        EXPECT_FALSE(cases.empty());
        ++sweeps;
      } else {
        const Scene scene = load_scene(f.path);
        for (std::size_t k = 0; k < scene.stages.size(); ++k) EXPECT_GT(plan_stage(scene, k).steps, 0) << k;
        ++scenes;
      }
    } catch (const std::exception& x) {
      ADD_FAILURE() << x.what();
    }
  }
  EXPECT_GE(scenes, 20);
  EXPECT_GE(sweeps, 4);
}

TEST(SweepWorkers, JobsTimesThreadsStayWithinTheCores) {
  EXPECT_EQ(plan_workers(0, 0, 8, 100).jobs, 8);
  EXPECT_EQ(plan_workers(0, 0, 8, 100).threads, 1);
  EXPECT_EQ(plan_workers(0, 0, 8, 2).threads, 4);  // few cases: more threads each
  EXPECT_EQ(plan_workers(2, 0, 8, 100).threads, 4);
  EXPECT_EQ(plan_workers(0, 4, 8, 100).jobs, 2);
  EXPECT_EQ(plan_workers(3, 2, 8, 100).jobs, 3);
  try {
    plan_workers(4, 3, 8, 100);
    ADD_FAILURE() << "4 x 3 on 8 cores accepted";
  } catch (const SweepError& e) {
    EXPECT_TRUE(e.bad_input());
    EXPECT_NE(std::string(e.what()).find("allowed jobs x threads <= 8"), std::string::npos) << e.what();
  }
  EXPECT_THROW(plan_workers(9, 0, 8, 100), SweepError);
}

// ---------------------------------------------------------------- running

TEST(SweepRun, AFailingCaseIsRecordedAndTheOthersRun) {
  const fs::path d = fresh("failing");
  SweepSpec s = spec_of(d, R"(
[[axis]]
key = "boundary[1].value"
values = ["1 MPa", "1e13 Pa", "2 MPa"]
[[summary]]
name = "uy_top"
monitor = "top"
column = "uy"
[[summary]]
name = "syy_max"
field = "sigma"
component = "yy"
stat = "max"
)");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  const SweepReport r = run_sweep(s, cases, options_for(d / "out", 2, 1));
  EXPECT_EQ(r.done, 2u);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(r.records[1].status, "failed");
  EXPECT_NE(r.records[1].error.find("inverted particle"), std::string::npos) << r.records[1].error;
  EXPECT_TRUE(std::isnan(r.records[1].figures[0]));
  // the figures are the run's own: the monitor's last row, the last frame's maximum
  const auto rows = csv_rows(d / "out/cases/0002/monitors/top.csv");
  const std::string last = rows.back();
  const std::size_t c1 = last.find(','), c2 = last.find(',', c1 + 1), c3 = last.find(',', c2 + 1);
  EXPECT_EQ(r.records[2].figures[0], std::stod(last.substr(c2 + 1, c3 - c2 - 1)));
  EXPECT_GT(r.records[2].figures[1], 0.0);
  EXPECT_NEAR(r.records[2].figures[0] / r.records[0].figures[0], 2.0, 0.05);  // linear elastic
  // the table: a row per case, the failure with its error
  const auto table = csv_rows(d / "out/sweep.csv");
  ASSERT_EQ(table.size(), 4u);
  EXPECT_EQ(table[0], "case,status,boundary[1].value,wall_s,uy_top [m],syy_max [Pa],error");
  EXPECT_EQ(table[2].rfind("0001,failed,1e13 Pa,", 0), 0u) << table[2];
  EXPECT_NE(table[2].find("inverted particle"), std::string::npos);
  EXPECT_EQ(table[3].rfind("0002,done,2 MPa,", 0), 0u) << table[3];
  const std::vector<double> h5_uy = read_dataset(d / "out/sweep.h5", "/table/uy_top");
  ASSERT_EQ(h5_uy.size(), 3u);
  EXPECT_EQ(h5_uy[2], r.records[2].figures[0]);
  EXPECT_TRUE(std::isnan(h5_uy[1]));
  EXPECT_EQ(read_dataset(d / "out/sweep.h5", "/table/wall_s").size(), 3u);
  // each case keeps its resolved scene, which loads to the case's scene
  const std::string scene = read(d / "out/cases/0001/scene.toml");
  EXPECT_EQ(scene, cases[1].resolved_scene);
  EXPECT_EQ(parse_scene(scene, "scene.toml").boundaries[1].value, 1e13);
}

// "q[*]" reads a line monitor's mean over its points at each sample (the mean stress across a
// section), "q[k]" one point; a point monitor has no "[*]".
TEST(SweepRun, ALineMonitorsMeanColumnIsTheMeanOfItsPoints) {
  const fs::path d = fresh("line_mean");
  write(d / "base.toml", block_scene + R"(
[[monitor]]
name = "row"
line = { start = [0.025, 0.1], end = [0.375, 0.1], points = 3 }
quantities = ["syy"]
every = 10
)");
  write(d / "sweep.toml", R"(scene = "base.toml"
[[summary]]
name = "row_mean"
monitor = "row"
column = "syy[*]"
stat = "max"
[[summary]]
name = "row_1"
monitor = "row"
column = "sigma_yy[1]"
stat = "final"
)");
  SweepSpec s = load_sweep(d / "sweep.toml");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  const SweepReport r = run_sweep(s, cases, options_for(d / "out", 1, 1));
  ASSERT_EQ(r.done, 1u);
  const auto rows = csv_rows(d / "out/cases/0000/monitors/row.csv");
  ASSERT_GT(rows.size(), 2u);
  EXPECT_EQ(rows[0], "time [s],step,sigma_yy[0] [Pa],sigma_yy[1] [Pa],sigma_yy[2] [Pa]");
  double most = -std::numeric_limits<double>::infinity(), last_1 = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    std::vector<double> v;
    std::istringstream in(rows[k]);
    for (std::string cell; std::getline(in, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 5u);
    most = std::max(most, (v[2] + v[3] + v[4]) / 3.0);
    last_1 = v[3];
  }
  EXPECT_EQ(r.records[0].figures[0], most);
  EXPECT_EQ(r.records[0].figures[1], last_1);
  EXPECT_GT(most, 0.0);  // the top's pull (traction_y 1 MPa) reaches the row
  EXPECT_EQ(csv_rows(d / "out/sweep.csv")[0], "case,status,wall_s,row_mean [Pa],row_1 [Pa],error");

  write(d / "point.toml", "scene = \"base.toml\"\n[[summary]]\nname = \"x\"\nmonitor = \"top\"\n"
                         "column = \"uy[*]\"\n");
  SweepSpec p = load_sweep(d / "point.toml");
  auto pc = expand_cases(p);
  const std::string e = error_of([&] { resolve_cases(p, pc); });
  EXPECT_NE(e.find("key 'summary.x.column': found \"u_y[*]\""), std::string::npos) << e;
}

TEST(SweepRun, ARestartSkipsFinishedCasesAndRerunsUnfinishedOnes) {
  const fs::path d = fresh("resume");
  SweepSpec s = spec_of(d, "[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.2, 0.25, 0.3, 0.35]\n"
                           "[[summary]]\nname = \"uy\"\nmonitor = \"top\"\ncolumn = \"uy\"\n");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  const fs::path out = d / "out";
  const SweepReport first = run_sweep(s, cases, options_for(out, 2, 1));
  ASSERT_EQ(first.done, 4u);
  const std::string record0 = read(out / "cases/0000/case.toml");
  const auto time0 = fs::last_write_time(out / "cases/0000/run.h5");
  const double uy3 = first.records[3].figures[0];

  // what a sweep killed during cases 0001 and 0003 leaves: case 0001 half-written in its
  // .partial folder (a complete-looking run.h5 and case.toml do not make it finished), and
  // case 0003's folder gone
  fs::rename(out / "cases/0001", out / "cases/0001.partial");
  fs::remove_all(out / "cases/0003");
  fs::create_directories(out / "cases/0003.partial");
  write(out / "cases/0003.partial/run.h5", "half a file");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));

  const SweepReport second = run_sweep(s, cases, options_for(out, 2, 1));
  EXPECT_EQ(second.skipped, 2u);
  EXPECT_EQ(second.ran, 2u);
  EXPECT_EQ(second.done, 4u);
  EXPECT_EQ(read(out / "cases/0000/case.toml"), record0);          // untouched
  EXPECT_EQ(fs::last_write_time(out / "cases/0000/run.h5"), time0);
  EXPECT_FALSE(fs::exists(out / "cases/0001.partial"));
  EXPECT_FALSE(fs::exists(out / "cases/0003.partial"));
  EXPECT_EQ(second.records[3].figures[0], uy3);                      // the same numbers again
  EXPECT_EQ(second.records[0].figures[0], first.records[0].figures[0]);  // read back for skipped cases

  // a third run has nothing left to do
  const SweepReport third = run_sweep(s, cases, options_for(out, 1, 1));
  EXPECT_EQ(third.skipped, 4u);
  EXPECT_EQ(third.ran, 0u);
  EXPECT_EQ(csv_rows(out / "sweep.csv").size(), 5u);

  // an edited sweep does not mix its cases with these
  SweepSpec edited = spec_of(d, "[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.21, 0.25, 0.3, 0.35]\n");
  auto edited_cases = expand_cases(edited);
  resolve_cases(edited, edited_cases);
  try {
    run_sweep(edited, edited_cases, options_for(out, 1, 1));
    ADD_FAILURE() << "an edited sweep reused the folder";
  } catch (const SweepError& e) {
    EXPECT_TRUE(e.bad_input());
    EXPECT_NE(std::string(e.what()).find("holds a case of another sweep"), std::string::npos) << e.what();
  }
}

TEST(SweepRun, CaseNumbersDoNotDependOnJobsOrThreads) {
  const fs::path d = fresh("determinism");
  SweepSpec s = spec_of(d, "[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.2, 0.3]\n");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  run_sweep(s, cases, options_for(d / "a", 2, 1));
  run_sweep(s, cases, options_for(d / "b", 1, 2));
  for (const char* id : {"0000", "0001"}) {
    const std::string a = read(d / "a/cases" / id / "monitors/top.csv");
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, read(d / "b/cases" / id / "monitors/top.csv")) << id;
  }
}

TEST(SweepRun, CrashesAndTimeoutsAreRecordedWithoutStoppingTheSweep) {
  const fs::path d = fresh("crash");
  SweepSpec s = spec_of(d, "timeout = \"1 s\"\n[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.2, 0.3, 0.25]\n");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  // a stand-in for the engine: a hard crash, a hang, a clean run, by the case's value
  const fs::path fake = d / "fake_htmsph";
  write(fake, "#!/bin/sh\n"
              "case \"$*\" in\n"
              "  *poisson_ratio=0.2) echo 'about to crash'; kill -SEGV $$ ;;\n"
              "  *poisson_ratio=0.3) exec sleep 30 ;;\n"
              "  *) exit 0 ;;\n"
              "esac\n");
  fs::permissions(fake, fs::perms::owner_all);
  SweepOptions o = options_for(d / "out", 2, 1);
  o.executable = fake;
  const auto t0 = std::chrono::steady_clock::now();
  const SweepReport r = run_sweep(s, cases, o);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  EXPECT_EQ(r.records[0].status, "crashed");
  EXPECT_NE(r.records[0].error.find("signal 11"), std::string::npos) << r.records[0].error;
  EXPECT_NE(r.records[0].error.find("about to crash"), std::string::npos) << r.records[0].error;
  EXPECT_EQ(r.records[1].status, "timeout");
  EXPECT_EQ(r.records[2].status, "done");
  EXPECT_EQ(r.failed, 2u);
  // recorded failures are finished cases: skipped on a restart, rerun with retry_failed
  EXPECT_EQ(run_sweep(s, cases, o).ran, 0u);
  o.retry_failed = true;
  EXPECT_EQ(run_sweep(s, cases, o).ran, 2u);
}

TEST(SweepRun, ACaseStoppedBySignalStaysUnfinished) {
  const fs::path d = fresh("stopped");
  SweepSpec s = spec_of(d, "[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.2, 0.3]\n");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  const fs::path fake = d / "fake_htmsph";  // as htmsph run exits after SIGINT: code 3
  write(fake, "#!/bin/sh\nexit 3\n");
  fs::permissions(fake, fs::perms::owner_all);
  SweepOptions o = options_for(d / "out", 1, 1);
  o.executable = fake;
  try {
    run_sweep(s, cases, o);
    ADD_FAILURE() << "a stopped case did not stop the sweep";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("case 0000 was stopped by a signal"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "out/cases/0000"));  // not recorded: rerun next time
  EXPECT_FALSE(fs::exists(d / "out/cases/0001"));  // not started
  EXPECT_EQ(run_sweep(s, cases, options_for(d / "out", 1, 1)).done, 2u);
}

TEST(SweepRun, OneSweepPerFolderAtATime) {
  const fs::path d = fresh("lock");
  SweepSpec s = spec_of(d, "[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.2]\n");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  fs::create_directories(d / "out");
  const int fd = ::open((d / "out/.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  try {
    run_sweep(s, cases, options_for(d / "out", 1, 1));
    ADD_FAILURE() << "a locked folder was used";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("in use by another htmsph sweep"), std::string::npos) << e.what();
  }
  ::close(fd);
  EXPECT_EQ(run_sweep(s, cases, options_for(d / "out", 1, 1)).done, 1u);
}

TEST(SweepFiles, AtomicWritesLeaveNoTemporaryBehind) {
  const fs::path d = fresh("atomic");
  write_file_atomic(d / "a.txt", "first");
  write_file_atomic(d / "a.txt", "second");
  EXPECT_EQ(read(d / "a.txt"), "second");
  EXPECT_FALSE(fs::exists(d / "a.txt.tmp"));
  EXPECT_THROW(write_file_atomic(d / "no/such/folder/a.txt", "x"), SweepError);
}

// ---------------------------------------------------------------- link reuse

namespace {

void expect_same_links(const Links& a, const Links& b) {
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.neighbour, b.neighbour);
  EXPECT_EQ(a.twin, b.twin);
  EXPECT_EQ(a.W, b.W);
  EXPECT_EQ(a.dWx, b.dWx);
  EXPECT_EQ(a.dWy, b.dWy);
  EXPECT_EQ(a.intact, b.intact);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.broken_step, b.broken_step);
  EXPECT_EQ(a.Bxx, b.Bxx);
  EXPECT_EQ(a.Bxy, b.Bxy);
  EXPECT_EQ(a.Byx, b.Byx);
  EXPECT_EQ(a.Byy, b.Byy);
  EXPECT_EQ(a.singular_corrections, b.singular_corrections);
}

}  // namespace

TEST(SweepLinks, TheCacheGivesWhatBuildLinksGivesAndRebuildsADamagedFile) {
  const fs::path d = fresh("cache");
  // a 12 x 10 square lattice with a flaw across it, links kept across the flaw (contact)
  std::vector<double> X, Y, area;
  for (int j = 0; j < 10; ++j) {
    for (int i = 0; i < 12; ++i) {
      X.push_back(0.1 * i + 0.01 * (j % 2));
      Y.push_back(0.1 * j);
      area.push_back(0.01);
    }
  }
  const std::vector<Flaw> flaws{Flaw{{0.35, 0.2}, {0.75, 0.6}, {}}};
  LinkOptions o{SphKernel{KernelShape::cubic_spline, 0.3}, true, {flaws.data(), flaws.size()}, true};
  const Links reference = build_links(X, Y, area, o);
  ASSERT_GT(reference.size(), 0u);

  LinkCacheUse use;
  expect_same_links(cached_links(d, X, Y, area, o, &use), reference);
  EXPECT_TRUE(use.built);
  EXPECT_TRUE(fs::exists(use.file));
  const fs::path file = use.file;
  expect_same_links(cached_links(d, X, Y, area, o, &use), reference);
  EXPECT_FALSE(use.built);
  EXPECT_EQ(use.file, file);
  EXPECT_EQ(use.note, "");

  // other inputs, another key: another support, a moved particle, no flaw links
  LinkOptions wider = o;
  wider.kernel.support = 0.31;
  EXPECT_NE(link_key(X, Y, area, wider), link_key(X, Y, area, o));
  std::vector<double> moved = X;
  moved[5] = std::nextafter(moved[5], 1.0);
  EXPECT_NE(link_key(moved, Y, area, o), link_key(X, Y, area, o));
  LinkOptions no_flaw_links = o;
  no_flaw_links.keep_flaw_links = false;
  expect_same_links(cached_links(d, X, Y, area, no_flaw_links, &use), build_links(X, Y, area, no_flaw_links));
  EXPECT_TRUE(use.built);
  EXPECT_NE(use.file, file);
  const fs::path other = use.file;

  // a damaged file (one byte changed) is rebuilt and replaced
  {
    std::string bytes = read(file);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
    write(file, bytes);
  }
  expect_same_links(cached_links(d, X, Y, area, o, &use), reference);
  EXPECT_TRUE(use.built);
  EXPECT_NE(use.note.find("checksum"), std::string::npos) << use.note;
  expect_same_links(cached_links(d, X, Y, area, o, &use), reference);
  EXPECT_FALSE(use.built);
  // a whole file of other inputs under this key (a hash collision) is not taken
  fs::copy_file(other, file, fs::copy_options::overwrite_existing);
  expect_same_links(cached_links(d, X, Y, area, o, &use), reference);
  EXPECT_TRUE(use.built);
  EXPECT_NE(use.note.find("other particles"), std::string::npos) << use.note;
}

TEST(SweepLinks, CasesSharingADiscretisationReadItsLinksWithBitwiseTheSameResults) {
  const fs::path d = fresh("reuse");
  // three materials on one discretisation, and one case at another spacing
  SweepSpec s = spec_of(d, "[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.2, 0.3, 0.25]\n"
                           "[[axis]]\nkey = \"discretisation.spacing\"\nvalues = [\"0.05 m\", \"0.04 m\"]\n");
  auto cases = expand_cases(s);
  resolve_cases(s, cases);
  ASSERT_EQ(cases.size(), 6u);
  SweepOptions with = options_for(d / "with", 1, 1);
  SweepOptions without = options_for(d / "without", 2, 1);
  without.link_reuse = false;
  ASSERT_EQ(run_sweep(s, cases, with).done, 6u);
  ASSERT_EQ(run_sweep(s, cases, without).done, 6u);
  // one cache file per discretisation; the first case of each builds, the others read
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(d / "with/links")) files += e.path().extension() == ".links";
  EXPECT_EQ(files, 2u);
  EXPECT_FALSE(fs::exists(d / "without/links"));
  EXPECT_NE(read(d / "with/cases/0000/log.txt").find("links: built"), std::string::npos);
  EXPECT_NE(read(d / "with/cases/0001/log.txt").find("links: built"), std::string::npos);
  for (const char* id : {"0002", "0003", "0004", "0005"}) {
    EXPECT_NE(read(d / "with/cases" / id / "log.txt").find("links: read from"), std::string::npos) << id;
  }
  // bitwise the same: every frame's fields and the monitor table
  for (const Case& c : cases) {
    const fs::path a = d / "with/cases" / c.id, b = d / "without/cases" / c.id;
    for (const char* frame : {"000000", "000001", "000002"}) {
      for (const char* field : {"u", "v", "sigma"}) {
        const std::string path = std::string("/frames/") + frame + "/" + field;
        const std::vector<double> va = read_dataset(a / "run.h5", path);
        EXPECT_FALSE(va.empty()) << c.id << path;
        EXPECT_EQ(va, read_dataset(b / "run.h5", path)) << c.id << path;
      }
    }
    EXPECT_EQ(read(a / "monitors/top.csv"), read(b / "monitors/top.csv")) << c.id;
  }
}
