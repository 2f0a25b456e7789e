// Bad input and a failing disk at the level of the result and checkpoint files
// (docs/ROBUSTNESS.md, "Bad input catalogue"): a full disk mid-run stops the writer with a
// message naming the file and the reason, and every frame written before reads back
// exactly; truncated and foreign files given to a resume end in the error naming the file;
// scenes whose geometry or discretisation cannot work (overlapping holes, a support radius
// that reaches no neighbour, a region without particles) end in a SceneError naming the
// file, line and key.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "engine/io/checkpoint_file.hpp"
#include "engine/io/result_file.hpp"
#include "engine/io/resume_source.hpp"
#include "engine/scene/load.hpp"

namespace htmsph {
namespace {
namespace fs = std::filesystem;

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("htmsph_test_bad_input_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  fs::path root_;
};

constexpr std::size_t n_particles = 400;

Particles make_particles() {
  Particles p;
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < n_particles; ++i) {
    xs.push_back(0.01 * static_cast<double>(i % 20));
    ys.push_back(0.01 * static_cast<double>(i / 20));
  }
  p.set_positions(xs, ys);
  for (std::size_t i = 0; i < p.n; ++i) {
    p.volume.push_back(1e-4);
    p.mass.push_back(0.26);
    p.material.push_back(0);
    p.groups.push_back(1u);
  }
  return p;
}

GroupTable make_groups() {
  GroupTable g;
  g.add("all");
  return g;
}

RunMeta make_meta() {
  RunMeta m;
  m.scene_path = "bad_input.toml";
  m.scene_text = "title = \"bad input\"\n";
  m.resolved_scene = m.scene_text;
  m.version = "0.1.0";
  m.git_revision = "0123456789ab";
  return m;
}

/// Column c of frame k: distinct values, none exactly representable in decimal.
double value(std::int64_t k, std::size_t i, std::size_t c) {
  return static_cast<double>(k) + 1e-4 * static_cast<double>(i) + 0.1 * static_cast<double>(c) +
         1.0 / 7.0;
}

struct Frame {
  std::vector<std::vector<double>> u, T;
  explicit Frame(std::int64_t k) : u(2, std::vector<double>(n_particles)), T(1, std::vector<double>(n_particles)) {
    for (std::size_t i = 0; i < n_particles; ++i) {
      u[0][i] = value(k, i, 0);
      u[1][i] = value(k, i, 1);
      T[0][i] = value(k, i, 2);
    }
  }
  [[nodiscard]] std::vector<FrameColumns> columns() const {
    return {FrameColumns{"u", {u[0], u[1]}}, FrameColumns{"T", {T[0]}}};
  }
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The disk fills mid-run: a child process writes frames and monitor rows under a file-size
// limit (RLIMIT_FSIZE with SIGXFSZ ignored: every write past the limit fails with EFBIG, as
// a full disk fails with ENOSPC) until the writer refuses. The refusal names run.h5, the
// frame and the system's reason; every frame written before reads back exactly, and the
// file still opens (describe_result lists those frames).
TEST_F(BadInput, FullDiskMidRunKeepsTheFramesWrittenBefore) {
  const fs::path dir = root_ / "run";
  const fs::path message_file = root_ / "message.txt";
  constexpr rlim_t limit = 400 * 1024;  // /meta and /particles (about 20 KiB), then frames of 9.6 KB
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::string message = "no error";
    std::int64_t written = 0;
    {
      // The message file is opened before the limit, and is small.
      std::FILE* out = std::fopen(message_file.c_str(), "w");
      if (out == nullptr) _exit(3);
      ::signal(SIGXFSZ, SIG_IGN);
      const rlimit rl{limit, limit};
      if (::setrlimit(RLIMIT_FSIZE, &rl) != 0) _exit(4);
      try {
        ResultWriter w(dir, make_meta(), make_particles(), make_groups());
        w.add_monitor("probe", {"T"});
        for (std::int64_t k = 0; k < 1000; ++k) {
          const Frame f(k);
          const std::vector<FrameColumns> cols = f.columns();
          const std::array<double, 1> row{static_cast<double>(k)};
          w.append_monitor("probe", static_cast<double>(k), k, row);
          w.write_frame(k, 0.5 * static_cast<double>(k), cols);
          written = k + 1;
        }
      } catch (const ResultFileError& e) {
        message = e.what();
      } catch (const std::exception& e) {
        message = std::string("other exception: ") + e.what();
      }
      std::fprintf(out, "%lld\n%s", static_cast<long long>(written), message.c_str());
      std::fclose(out);
    }
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "the writer died by signal " << WTERMSIG(status);
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const std::string text = read_text(message_file);
  const std::size_t nl = text.find('\n');
  ASSERT_NE(nl, std::string::npos) << text;
  const std::int64_t written = std::stoll(text.substr(0, nl));
  const std::string message = text.substr(nl + 1);
  // 400 KiB hold a dozen or more frames of 9.6 KB, and not 1000.
  EXPECT_GE(written, 10) << message;
  EXPECT_LT(written, 1000) << message;
  const std::string h5 = (dir / "run.h5").string();
  EXPECT_EQ(message.rfind(h5 + ": ", 0), 0u) << message;
  EXPECT_NE(message.find(": cannot write /frames/"), std::string::npos) << message;
  EXPECT_NE(message.find("File too large"), std::string::npos) << message;
  EXPECT_NE(message.find("the file keeps the " + std::to_string(written) + " frame(s) written before"),
            std::string::npos)
      << message;

  // Every frame written before the refusal reads back exactly.
  for (std::int64_t k = 0; k < written; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/frames/%06lld/u", static_cast<long long>(k));
    std::vector<double> u;
    ASSERT_NO_THROW(u = read_dataset(dir / "run.h5", name)) << name;
    ASSERT_EQ(u.size(), 2 * n_particles) << name;
    const Frame f(k);
    for (std::size_t i = 0; i < n_particles; ++i) {
      ASSERT_EQ(u[2 * i], f.u[0][i]) << name << " row " << i;
      ASSERT_EQ(u[2 * i + 1], f.u[1][i]) << name << " row " << i;
    }
  }
  std::string summary;
  ASSERT_NO_THROW(summary = describe_result(dir / "run.h5"));
  EXPECT_NE(summary.find(std::to_string(written)), std::string::npos) << summary;
  // The XDMF names no frame that is not in the file, and no temporary is left.
  EXPECT_FALSE(fs::exists(dir / "run.xdmf.tmp"));
}

// A checkpoint cut short (a disk that filled, a copy that stopped) is damaged: a resume
// skips it for an older one, naming the file.
TEST_F(BadInput, TruncatedCheckpointIsDamagedAndNamed) {
  const fs::path file = root_ / "ckpt_000000000010.h5";
  CheckpointData data;
  StateRecord& s = data.add("particles");
  s.put("ux", std::vector<double>(5000, 1.0 / 3.0));
  s.put_text("scene", "title = \"x\"\n");
  write_checkpoint(file, data);
  ASSERT_NO_THROW((void)read_checkpoint(file));
  for (const std::uintmax_t keep : {std::uintmax_t{0}, std::uintmax_t{100}, fs::file_size(file) / 2,
                                    fs::file_size(file) - 1}) {
    const fs::path cut = root_ / ("cut_" + std::to_string(keep) + ".h5");
    fs::copy_file(file, cut);
    fs::resize_file(cut, keep);
    try {
      (void)read_checkpoint(cut);
      ADD_FAILURE() << "no error for a checkpoint cut to " << keep << " bytes";
    } catch (const CheckpointError& e) {
      EXPECT_TRUE(e.damaged()) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(cut.string() + ": ", 0), 0u) << e.what();
    }
  }
}

// A result file given as a checkpoint, and a checkpoint given as the result file to
// resume: each refused, naming the file and what it is not.
TEST_F(BadInput, ForeignFilesForAResume) {
  const fs::path dir = root_ / "run";
  {
    ResultWriter w(dir, make_meta(), make_particles(), make_groups());
    const Frame f(0);
    w.write_frame(0, 0.0, f.columns());
  }
  try {
    (void)read_checkpoint(dir / "run.h5");
    ADD_FAILURE() << "a result file read as a checkpoint";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("run.h5: not an htmsph checkpoint"), std::string::npos)
        << e.what();
  }
  const fs::path ckpt = root_ / "ckpt.h5";
  CheckpointData data;
  data.add("run").put("step", std::int64_t{10});
  write_checkpoint(ckpt, data);
  try {
    const h5::ResumeSource source(ckpt);
    (void)source.frames();
    ADD_FAILURE() << "a checkpoint read as a result file";
  } catch (const ResultFileError& e) {
    EXPECT_NE(std::string(e.what()).find("ckpt.h5: not an htmsph result file: cannot open /frames"),
              std::string::npos)
        << e.what();
  }
  const fs::path text = root_ / "notes.h5";
  std::ofstream(text) << "not HDF5 at all\n";
  EXPECT_THROW(h5::ResumeSource{text}, ResultFileError);
}

// A truncated result file given to a resume: refused at open or at the first frame it
// cannot read, naming the file; never a crash.
TEST_F(BadInput, TruncatedResultFileForAResume) {
  const fs::path dir = root_ / "run";
  {
    ResultWriter w(dir, make_meta(), make_particles(), make_groups());
    for (std::int64_t k = 0; k < 3; ++k) {
      const Frame f(k);
      w.write_frame(k, static_cast<double>(k), f.columns());
    }
  }
  const std::uintmax_t size = fs::file_size(dir / "run.h5");
  for (const std::uintmax_t keep : {std::uintmax_t{512}, size / 3, size / 2, size - 8}) {
    const fs::path cut = root_ / ("run_" + std::to_string(keep) + ".h5");
    fs::copy_file(dir / "run.h5", cut);
    fs::resize_file(cut, keep);
    try {
      const h5::ResumeSource source(cut);
      for (std::int64_t k = 0; k < source.frames(); ++k) (void)source.frame(k, n_particles);
      ADD_FAILURE() << "no error for a result file cut to " << keep << " of " << size << " bytes";
    } catch (const ResultFileError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(cut.string() + ": ", 0), 0u) << e.what();
    }
  }
}

// A monitor table that is not rows x columns (here rank 3, as a damaged or foreign file may
// hold) is refused by name; reading its extent into two numbers would overrun them.
TEST_F(BadInput, MonitorTableOfTheWrongRankForAResume) {
  const fs::path file = root_ / "run.h5";
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t g = H5Gcreate2(f, "monitors", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const std::array<hsize_t, 3> dims{4, 3, 2};
    const hid_t sp = H5Screate_simple(3, dims.data(), nullptr);
    const hid_t d = H5Dcreate2(g, "probe", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const std::vector<double> zeros(24, 0.0);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros.data());
    const std::string columns = "time,step,T";
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, columns.size() + 1);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(d, "columns", t, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, columns.c_str());
    H5Aclose(a);
    H5Sclose(scalar);
    H5Tclose(t);
    H5Dclose(d);
    H5Sclose(sp);
    H5Gclose(g);
    H5Fclose(f);
  }
  const h5::ResumeSource source(file);
  try {
    (void)source.monitor_rows("probe", 2, 3, "time,step,T");
    ADD_FAILURE() << "a rank-3 monitor table was read";
  } catch (const ResultFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/monitors/probe is not a table of rows"), std::string::npos)
        << e.what();
  }
}


// ---------------------------------------------------------------- scenes

/// tests/data/small_block.toml (1 m x 0.5 m at 0.05 m, a box region "core") with `from`
/// replaced by `to`.
std::string small_block(const std::string& from = {}, const std::string& to = {}) {
  std::ifstream in(std::string(HTMSPH_SOURCE_DIR) + "/tests/data/small_block.toml");
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (!from.empty()) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  return text;
}

int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

void expect_scene_error(const std::string& text, int line, const std::string& key,
                        const std::vector<std::string>& parts) {
  try {
    (void)parse_scene(text, "bad.toml");
    ADD_FAILURE() << "no error; expected one at bad.toml:" << line << " key '" << key << "'";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.key(), key) << what;
    EXPECT_EQ(what.rfind("bad.toml:" + std::to_string(line) + ": key '" + key + "': found ", 0), 0u)
        << what;
    for (const auto& p : parts) EXPECT_NE(what.find(p), std::string::npos) << p << " not in: " << what;
  }
}

TEST(BadScene, SmallBlockIsValid) { EXPECT_NO_THROW((void)parse_scene(small_block(), "bad.toml")); }

TEST(BadScene, OverlappingCircleHoles) {
  const std::string holes =
      "[[domain.hole]]\nname = \"a\"\nshape = \"circle\"\ncentre = [0.3, 0.1]\nradius = \"0.1 m\"\n\n"
      "[[domain.hole]]\nname = \"b\"\nshape = \"circle\"\ncentre = [0.45, 0.1]\nradius = \"0.1 m\"\n\n"
      "[discretisation]";
  const std::string t = small_block("[discretisation]", holes);
  expect_scene_error(t, line_of(t, "centre = [0.45"), "domain.hole[1].centre",
                     {"a hole overlapping hole \"a\"", "holes that do not overlap"});
  // Apart by more than the radii: fine.
  std::string apart = t;
  apart.replace(apart.find("[0.45, 0.1]"), 11, "[0.75, 0.1]");
  EXPECT_NO_THROW((void)parse_scene(apart, "bad.toml"));
}

TEST(BadScene, RoadwayOverlappingACircleHole) {
  const std::string holes =
      "[[domain.hole]]\nname = \"bore\"\nshape = \"circle\"\ncentre = [0.5, 0.3]\nradius = \"0.05 m\"\n\n"
      "[[domain.hole]]\nname = \"drift\"\nshape = \"roadway\"\ncentre = [0.5, 0.1]\nwidth = \"0.2 m\"\n"
      "wall_height = \"0.1 m\"\n\n[discretisation]";
  const std::string t = small_block("[discretisation]", holes);
  // The drift's arch reaches y = 0.3: it cuts into the bore.
  expect_scene_error(t, line_of(t, "centre = [0.5, 0.1]"), "domain.hole[1].centre",
                     {"overlapping hole \"bore\""});
}

TEST(BadScene, SupportRadiusThatReachesNoNeighbour) {
  const std::string t = small_block("support_factor = 3.015", "support_factor = 1.0");
  expect_scene_error(t, line_of(t, "support_factor"), "discretisation.support_factor",
                     {"found 1 (a support radius equal to the spacing, 0.05 m",
                      "support_factor > 1"});
  const std::string r = small_block("support_factor = 3.015", "support_radius = \"5 cm\"");
  expect_scene_error(r, line_of(r, "support_radius"), "discretisation.support_radius",
                     {"found 0.05 m (a support radius equal to the spacing", "support_radius > spacing"});
  EXPECT_NO_THROW((void)parse_scene(small_block("support_factor = 3.015", "support_factor = 1.5"), "ok.toml"));
}

TEST(BadScene, RegionOutsideTheDomainHoldsNoParticle) {
  const std::string t = small_block("min = [0.4, 0.1]\nmax = [0.6, 0.4]", "min = [2.0, 2.0]\nmax = [3.0, 3.0]");
  expect_scene_error(t, line_of(t, "name = \"core\""), "region[0]",
                     {"region \"core\", which holds no particle at spacing 0.05 m",
                      "a region holding at least one particle"});
}

TEST(BadScene, RegionBetweenLatticePointsHoldsNoParticle) {
  // Particles sit at cell centres 0.025 + 0.05 k: a 1 cm box around (0.415, 0.115) holds none.
  const std::string t = small_block("min = [0.4, 0.1]\nmax = [0.6, 0.4]", "min = [0.41, 0.11]\nmax = [0.42, 0.12]");
  expect_scene_error(t, line_of(t, "name = \"core\""), "region[0]", {"holds no particle"});
}

}  // namespace
}  // namespace htmsph
