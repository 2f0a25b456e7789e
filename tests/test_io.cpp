// The result file (engine/io): what is written reads back exactly, the XDMF points at what
// exists, monitors land in both the table and the CSV, a killed writer leaves its flushed
// frames readable, and every bad file gives a ResultFileError naming the file.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/result_file.hpp"

namespace htmsph {
namespace {
namespace fs = std::filesystem;

constexpr std::size_t n_particles = 50;

/// A fresh directory per test, removed afterwards.
class ResultFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("htmsph_test_io_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(root_, fs::perms::owner_all, fs::perm_options::add, ec);
    for (const auto& e : fs::recursive_directory_iterator(root_, ec)) {
      fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
    }
    fs::remove_all(root_, ec);
  }
  fs::path root_;
};

GroupTable make_groups() {
  GroupTable g;
  g.add("domain");
  g.add("left");
  g.add("right");
  g.add("hole");
  return g;
}

Particles make_particles() {
  Particles p;
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < n_particles; ++i) {
    xs.push_back(0.1 * static_cast<double>(i % 10));
    ys.push_back(0.1 * static_cast<double>(i / 10) + 1.0 / 3.0);
  }
  p.set_positions(xs, ys);
  for (std::size_t i = 0; i < p.n; ++i) {
    const double x = xs[i];
    p.volume.push_back(1e-2 + 1e-4 * static_cast<double>(i));
    p.mass.push_back(0.0);
    p.material.push_back(static_cast<std::uint16_t>(i % 3));
    std::uint64_t bits = 1u | (x < 0.5 ? 2u : 4u);
    if (i == 25) bits |= 8u;
    p.groups.push_back(bits);
  }
  return p;
}

RunMeta make_meta() {
  RunMeta m;
  m.scene_path = "scenarios/test.toml";
  m.scene_text = "[domain]\nwidth = 1.0\n";
  m.resolved_scene = "[domain]\nwidth = 1.0\nheight = 0.5\n";
  m.overrides = {"domain.width=1.0", "output.every=10"};
  m.version = "0.1.0";
  m.git_revision = "0123456789ab";
  m.seed = 0xFEDCBA9876543210ULL;
  m.threads = 3;
  m.precision = "double";
  m.simd = "avx2";
  return m;
}

/// Column c of field `field` in frame k: distinct, not exactly representable in decimal.
double value(int k, int field, std::size_t i, std::size_t c) {
  return 100.0 * k + 10.0 * field + 1e-3 * static_cast<double>(i) + 0.1 * static_cast<double>(c) +
         1.0 / 7.0;
}

/// The arrays behind one frame: u (2 columns), sigma (4), T (1).
struct FrameData {
  std::vector<std::vector<double>> u, sigma, T;
  explicit FrameData(int k) {
    auto fill = [&](std::vector<std::vector<double>>& f, int field, std::size_t columns) {
      f.assign(columns, std::vector<double>(n_particles));
      for (std::size_t c = 0; c < columns; ++c) {
        for (std::size_t i = 0; i < n_particles; ++i) f[c][i] = value(k, field, i, c);
      }
    };
    fill(u, 0, 2);
    fill(sigma, 1, 4);
    fill(T, 2, 1);
  }
  std::vector<FrameColumns> columns() const {
    auto spans = [](const std::vector<std::vector<double>>& f) {
      std::vector<std::span<const double>> out;
      for (const auto& c : f) out.emplace_back(c);
      return out;
    };
    return {{"u", spans(u)}, {"sigma", spans(sigma)}, {"T", spans(T)}};
  }
};

/// Row-major n x c expectation for field `field` of frame k.
std::vector<double> expected(int k, int field, std::size_t columns) {
  std::vector<double> out;
  for (std::size_t i = 0; i < n_particles; ++i) {
    for (std::size_t c = 0; c < columns; ++c) out.push_back(value(k, field, i, c));
  }
  return out;
}

void write_frames(ResultWriter& w, int first, int count) {
  for (int k = first; k < first + count; ++k) {
    const FrameData data(k);
    const auto cols = data.columns();
    w.write_frame(10 * k, 0.5 * k, cols);
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// An HDF5 file opened read-only for inspection, closed at scope exit.
struct H5File {
  hid_t id;
  explicit H5File(const fs::path& p) {
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_file_locking(fapl, 0, 1);
    id = H5Fopen(p.c_str(), H5F_ACC_RDONLY, fapl);
    H5Pclose(fapl);
    // a file this process has open for writing opens only with its (default) locking setting
    if (id < 0) id = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  }
  ~H5File() {
    if (id >= 0) H5Fclose(id);
  }
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
};

template <typename T>
T read_attr(hid_t file, const char* object, const char* name, hid_t type) {
  T v{};
  const hid_t a = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << object << "@" << name;
  EXPECT_GE(H5Aread(a, type, &v), 0) << object << "@" << name;
  H5Aclose(a);
  return v;
}

/// A fixed-size string attribute, as the writer stores them.
std::string read_string_attr(hid_t file, const char* object, const char* name) {
  const hid_t a = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << object << "@" << name;
  const hid_t t = H5Aget_type(a);
  EXPECT_EQ(H5Tget_class(t), H5T_STRING);
  EXPECT_EQ(H5Tis_variable_str(t), 0);
  std::string out(H5Tget_size(t), '\0');
  EXPECT_GE(H5Aread(a, t, out.data()), 0);
  out.resize(out.find('\0') == std::string::npos ? out.size() : out.find('\0'));
  H5Tclose(t);
  H5Aclose(a);
  return out;
}

/// Every link on the way to `path` exists and the last one names an object.
bool exists_in(hid_t file, const std::string& path) {
  for (std::size_t at = path.find('/', 1);; at = path.find('/', at + 1)) {
    const std::string prefix = path.substr(0, at);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (at == std::string::npos) break;
  }
  return H5Oexists_by_name(file, path.c_str(), H5P_DEFAULT) > 0;
}

void write_run(const fs::path& dir, int frames) {
  ResultWriter w(dir, make_meta(), make_particles(), make_groups());
  w.add_monitor("crown", {"u_x", "u_y"}, {"m", "m"});
  write_frames(w, 0, frames);
  for (int r = 0; r < 3; ++r) {
    const std::array<double, 2> v{0.25 * r, -0.5 * r + 1.0 / 3.0};
    w.append_monitor("crown", 0.1 * r, r, v);
  }
  w.close();
}

/// Kills and reaps a forked child that the test did not reap itself (a failed assertion).
struct ChildGuard {
  pid_t pid;
  ~ChildGuard() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
  /// waitpid for the child; it is then no longer the guard's.
  int wait() {
    int status = 0;
    const pid_t got = waitpid(pid, &status, 0);
    pid = -1;
    return got > 0 ? status : -1;
  }
};

/// `call` throws ResultFileError naming `file` (and `part`, when given).
void expect_error(const std::function<void()>& call, const fs::path& file,
                  const std::string& part = "") {
  try {
    call();
    ADD_FAILURE() << "no ResultFileError for " << file;
  } catch (const ResultFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    if (!part.empty()) {
      EXPECT_NE(what.find(part), std::string::npos) << what;
    }
  }
}

/// `call` either succeeds or throws ResultFileError naming `file`; nothing else.
void expect_no_crash(const std::function<void()>& call, const fs::path& file) {
  try {
    call();
  } catch (const ResultFileError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

// --- writing and reading back -------------------------------------------------------------

TEST_F(ResultFileTest, FramesReadBackExactly) {
  write_run(root_, 3);
  const fs::path h5 = root_ / "run.h5";
  for (int k = 0; k < 3; ++k) {
    const std::string frame = "/frames/00000" + std::to_string(k);
    EXPECT_EQ(read_dataset(h5, frame + "/u"), expected(k, 0, 2)) << frame;
    EXPECT_EQ(read_dataset(h5, frame + "/sigma"), expected(k, 1, 4)) << frame;
    EXPECT_EQ(read_dataset(h5, frame + "/T"), expected(k, 2, 1)) << frame;
  }
  const Particles p = make_particles();
  std::vector<double> xy;
  for (std::size_t i = 0; i < p.n; ++i) {
    xy.push_back(p.X[i]);
    xy.push_back(p.Y[i]);
  }
  EXPECT_EQ(read_dataset(h5, "/particles/X"), xy);
  EXPECT_EQ(read_dataset(h5, "/particles/volume"), p.volume);
  const std::vector<double> groups(p.groups.begin(), p.groups.end());
  EXPECT_EQ(read_dataset(h5, "/particles/group"), groups);
  const std::vector<double> material(p.material.begin(), p.material.end());
  EXPECT_EQ(read_dataset(h5, "/particles/material"), material);
}

TEST_F(ResultFileTest, ShapesAndFrameAttributes) {
  write_run(root_, 3);
  const H5File f(root_ / "run.h5");
  ASSERT_GE(f.id, 0);
  for (int k = 0; k < 3; ++k) {
    const std::string frame = "/frames/00000" + std::to_string(k);
    EXPECT_EQ(read_attr<std::int64_t>(f.id, frame.c_str(), "step", H5T_NATIVE_INT64), 10 * k);
    EXPECT_EQ(read_attr<double>(f.id, frame.c_str(), "time", H5T_NATIVE_DOUBLE), 0.5 * k);
  }
  auto dims = [&](const char* path) {
    const hid_t d = H5Dopen2(f.id, path, H5P_DEFAULT);
    const hid_t s = H5Dget_space(d);
    std::vector<hsize_t> out(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
    H5Sget_simple_extent_dims(s, out.data(), nullptr);
    H5Sclose(s);
    H5Dclose(d);
    return out;
  };
  EXPECT_EQ(dims("/particles/X"), (std::vector<hsize_t>{50, 2}));
  EXPECT_EQ(dims("/particles/group"), (std::vector<hsize_t>{50}));
  EXPECT_EQ(dims("/frames/000001/u"), (std::vector<hsize_t>{50, 2}));
  EXPECT_EQ(dims("/frames/000001/sigma"), (std::vector<hsize_t>{50, 4}));
  EXPECT_EQ(dims("/frames/000001/T"), (std::vector<hsize_t>{50}));
  EXPECT_EQ(read_string_attr(f.id, "/frames/000001/sigma", "components"), "xx,yy,xy,zz");
  EXPECT_EQ(read_string_attr(f.id, "/particles/group", "group_names"), "domain\nleft\nright\nhole");
}

TEST_F(ResultFileTest, MetaAttributes) {
  write_run(root_, 1);
  const H5File f(root_ / "run.h5");
  ASSERT_GE(f.id, 0);
  for (const char* name : {"scene_text", "resolved_scene", "scene_path", "overrides", "version",
                           "git_revision", "seed", "threads", "precision", "simd", "units"}) {
    EXPECT_GT(H5Aexists_by_name(f.id, "/meta", name, H5P_DEFAULT), 0) << name;
  }
  const RunMeta m = make_meta();
  EXPECT_EQ(read_string_attr(f.id, "/meta", "scene_text"), m.scene_text);
  EXPECT_EQ(read_string_attr(f.id, "/meta", "resolved_scene"), m.resolved_scene);
  EXPECT_EQ(read_string_attr(f.id, "/meta", "scene_path"), m.scene_path);
  EXPECT_EQ(read_string_attr(f.id, "/meta", "overrides"), "domain.width=1.0\noutput.every=10");
  EXPECT_EQ(read_string_attr(f.id, "/meta", "version"), "0.1.0");
  EXPECT_EQ(read_string_attr(f.id, "/meta", "git_revision"), "0123456789ab");
  EXPECT_EQ(read_string_attr(f.id, "/meta", "precision"), "double");
  EXPECT_EQ(read_string_attr(f.id, "/meta", "simd"), "avx2");
  EXPECT_EQ(read_string_attr(f.id, "/meta", "units"), "SI");
  EXPECT_EQ(read_attr<std::uint64_t>(f.id, "/meta", "seed", H5T_NATIVE_UINT64), m.seed);
  EXPECT_EQ(read_attr<int>(f.id, "/meta", "threads", H5T_NATIVE_INT), 3);
  // seed is stored as an unsigned 64-bit integer, threads as a signed int
  const hid_t a = H5Aopen_by_name(f.id, "/meta", "seed", H5P_DEFAULT, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  EXPECT_EQ(H5Tget_class(t), H5T_INTEGER);
  EXPECT_EQ(H5Tget_sign(t), H5T_SGN_NONE);
  EXPECT_EQ(H5Tget_size(t), 8u);
  H5Tclose(t);
  H5Aclose(a);
}

TEST_F(ResultFileTest, DescribeListsFramesDatasetsAndMonitors) {
  write_run(root_, 3);
  const std::string d = describe_result(root_ / "run.h5");
  for (const char* part : {"run.h5",
                           "0.1.0",
                           "0123456789ab",
                           "18364758544493064720",
                           "threads",
                           "double",
                           "scenarios/test.toml",
                           "particles:",
                           " 50\n",
                           "/particles/X",
                           "50 x 2",
                           "/particles/group",
                           "domain,left,right,hole",
                           "/particles/volume",
                           "/particles/material",
                           "frames:",
                           "000000",
                           "000001",
                           "000002",
                           "step 20",
                           "time 1 s",
                           "u (50 x 2)",
                           "sigma (50 x 4)",
                           "T (50)",
                           "monitors:",
                           "crown",
                           "3 rows x 4 columns",
                           "time [s],step,u_x [m],u_y [m]"}) {
    EXPECT_NE(d.find(part), std::string::npos) << "missing '" << part << "' in\n" << d;
  }
  // a run directory stands for its run.h5
  EXPECT_EQ(describe_result(root_), d);
}

TEST_F(ResultFileTest, DescribeShowsFirstAndLastOfManyFrames) {
  {
    ResultWriter w(root_, make_meta(), make_particles(), make_groups());
    const std::vector<double> T(n_particles, 1.0);
    for (int k = 0; k < 25; ++k) {
      const std::vector<FrameColumns> f{{"T", {std::span<const double>(T)}}};
      w.write_frame(k, k, f);
    }
    EXPECT_EQ(w.frames(), 25);
  }
  const std::string d = describe_result(root_ / "run.h5");
  for (const char* shown : {"000000", "000004", "...", "000020", "000024"}) {
    EXPECT_NE(d.find(shown), std::string::npos) << shown << " in\n" << d;
  }
  for (const char* hidden : {"000005", "000012", "000019"}) {
    EXPECT_EQ(d.find(hidden), std::string::npos) << hidden << " in\n" << d;
  }
}

TEST_F(ResultFileTest, MonitorsCsvAndTable) {
  write_run(root_, 1);
  EXPECT_EQ(slurp(root_ / "monitors" / "crown.csv"),
            "time [s],step,u_x [m],u_y [m]\n"
            "0,0,0,0.3333333333333333\n"
            "0.1,1,0.25,-0.16666666666666669\n"
            "0.2,2,0.5,-0.6666666666666667\n");
  const std::vector<double> table = read_dataset(root_ / "run.h5", "/monitors/crown");
  std::vector<double> rows;
  for (int r = 0; r < 3; ++r) {
    rows.insert(rows.end(), {0.1 * r, static_cast<double>(r), 0.25 * r, -0.5 * r + 1.0 / 3.0});
  }
  EXPECT_EQ(table, rows);
  const H5File f(root_ / "run.h5");
  EXPECT_EQ(read_string_attr(f.id, "/monitors/crown", "columns"), "time,step,u_x,u_y");
  EXPECT_EQ(read_string_attr(f.id, "/monitors/crown", "units"), "s,,m,m");
  EXPECT_EQ(monitor_column_of("u_x [m]"), "u_x");
  EXPECT_EQ(monitor_column_of("T[3] [degC]"), "T[3]");
  EXPECT_EQ(monitor_column_of("step"), "step");
  EXPECT_EQ(monitor_header_cell("D", ""), "D");
}

TEST_F(ResultFileTest, XdmfReferencesWhatExists) {
  write_run(root_, 3);
  EXPECT_FALSE(fs::exists(root_ / "run.xdmf.tmp"));
  const std::string x = slurp(root_ / "run.xdmf");
  EXPECT_NE(x.find("<Xdmf Version=\"3.0\""), std::string::npos);
  EXPECT_EQ(count(x, "CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(count(x, "GridType=\"Uniform\""), 3u);
  EXPECT_EQ(count(x, "<Time Value="), 3u);
  EXPECT_NE(x.find("<Time Value=\"1\"/>"), std::string::npos);
  EXPECT_EQ(count(x, "TopologyType=\"Polyvertex\" NumberOfElements=\"50\""), 3u);
  // the vertex cells' connectivity: without it Xdmf3 (ParaView's default reader) has no cells
  EXPECT_EQ(count(x, "run.h5:/particles/vertex</DataItem>\n        </Topology>"), 3u);
  EXPECT_EQ(count(x, "GeometryType=\"XY\""), 3u);
  EXPECT_EQ(count(x, "run.h5:/particles/X<"), 3u);  // no frame holds x: the reference geometry
  // whole datasets only: Xdmf3 drops hyperslabs; components and vectors are /views datasets
  EXPECT_EQ(x.find("HyperSlab"), std::string::npos);
  EXPECT_NE(x.find("run.h5:/views/000002/u<"), std::string::npos);
  EXPECT_NE(x.find("run.h5:/frames/000002/T<"), std::string::npos);
  EXPECT_EQ(count(x, "Name=\"u\" AttributeType=\"Vector\""), 3u);
  for (const char* name : {"\"u_x\"", "\"u_y\"", "\"sigma_xx\"", "\"sigma_yy\"", "\"sigma_xy\"",
                           "\"sigma_zz\"", "\"T\"", "\"group\"", "\"material\"",
                           "\"region_domain\"", "\"region_left\"", "\"region_right\"",
                           "\"region_hole\""}) {
    EXPECT_EQ(count(x, std::string("Attribute Name=") + name), 3u) << name;
  }
  // balanced elements
  EXPECT_EQ(count(x, "<Grid "), count(x, "</Grid>"));
  EXPECT_EQ(count(x, "<Attribute "), count(x, "</Attribute>"));
  EXPECT_EQ(count(x, "<DataItem "), count(x, "</DataItem>"));
  EXPECT_EQ(count(x, "<Geometry "), count(x, "</Geometry>"));

  const H5File f(root_ / "run.h5");
  ASSERT_GE(f.id, 0);
  const std::regex ref("run\\.h5:(/[^<\\s]*)");
  std::set<std::string> paths;
  for (auto it = std::sregex_iterator(x.begin(), x.end(), ref); it != std::sregex_iterator();
       ++it) {
    paths.insert((*it)[1].str());
  }
  EXPECT_GE(paths.size(), 3u * 3u + 4u);
  for (const std::string& p : paths) EXPECT_TRUE(exists_in(f.id, p)) << p;
}

// /views: each multi-column field's components (n) and two-column fields as n x 3 vectors,
// virtual datasets that read back as the frame's own columns; /particles/regions: the group
// bits as 0/1 masks; /particles/vertex: 0 .. n-1.
TEST_F(ResultFileTest, ViewsReadAsTheFrameColumns) {
  write_run(root_, 3);
  const fs::path h5 = root_ / "run.h5";
  const std::vector<double> sigma = read_dataset(h5, "/frames/000002/sigma");
  const std::vector<double> u = read_dataset(h5, "/frames/000002/u");
  const char* parts[] = {"xx", "yy", "xy", "zz"};
  for (std::size_t c = 0; c < 4; ++c) {
    const std::vector<double> v = read_dataset(h5, std::string("/views/000002/sigma_") + parts[c]);
    ASSERT_EQ(v.size(), n_particles) << parts[c];
    for (std::size_t i = 0; i < n_particles; ++i) EXPECT_EQ(v[i], sigma[4 * i + c]) << parts[c];
  }
  const std::vector<double> u3 = read_dataset(h5, "/views/000002/u");
  ASSERT_EQ(u3.size(), 3 * n_particles);
  for (std::size_t i = 0; i < n_particles; ++i) {
    EXPECT_EQ(u3[3 * i], u[2 * i]);
    EXPECT_EQ(u3[3 * i + 1], u[2 * i + 1]);
    EXPECT_EQ(u3[3 * i + 2], 0.0);
  }
  const std::vector<double> uy = read_dataset(h5, "/views/000002/u_y");
  ASSERT_EQ(uy.size(), n_particles);
  for (std::size_t i = 0; i < n_particles; ++i) EXPECT_EQ(uy[i], u[2 * i + 1]);
  const H5File f(h5);
  EXPECT_FALSE(exists_in(f.id, "/views/000002/T"));  // scalars are named in /frames directly
  const Particles p = make_particles();
  const GroupTable g = make_groups();
  for (std::size_t b = 0; b < g.names.size(); ++b) {
    const std::vector<double> mask = read_dataset(h5, "/particles/regions/" + g.names[b]);
    ASSERT_EQ(mask.size(), n_particles) << g.names[b];
    for (std::size_t i = 0; i < n_particles; ++i) {
      EXPECT_EQ(mask[i], static_cast<double>(p.groups[i] >> b & 1U)) << g.names[b] << " " << i;
    }
  }
  const std::vector<double> vertex = read_dataset(h5, "/particles/vertex");
  ASSERT_EQ(vertex.size(), n_particles);
  for (std::size_t i = 0; i < n_particles; ++i) EXPECT_EQ(vertex[i], static_cast<double>(i));
}

// A frame holding x (the current positions) is drawn on them: the deformed configuration.
TEST_F(ResultFileTest, XdmfGeometryFollowsCurrentPositions) {
  ResultWriter w(root_, make_meta(), make_particles(), make_groups());
  const FrameData data(1);
  std::vector<FrameColumns> cols = data.columns();
  cols.push_back({"x", {std::span<const double>(data.u[0]), std::span<const double>(data.u[1])}});
  w.write_frame(0, 0.0, cols);
  w.close();
  const std::string x = slurp(root_ / "run.xdmf");
  EXPECT_NE(x.find("<Geometry GeometryType=\"XY\">\n          <DataItem Dimensions=\"50 2\" "
                   "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">run.h5:/frames/000000/x<"),
            std::string::npos)
      << x;
  EXPECT_EQ(x.find("Attribute Name=\"x"), std::string::npos);  // the geometry, no attribute
  EXPECT_EQ(read_dataset(root_ / "run.h5", "/frames/000000/x"), expected(1, 0, 2));
}

TEST_F(ResultFileTest, XdmfFollowsEachFrame) {
  ResultWriter w(root_, make_meta(), make_particles(), make_groups());
  EXPECT_EQ(count(slurp(root_ / "run.xdmf"), "GridType=\"Uniform\""), 0u);
  write_frames(w, 0, 1);
  EXPECT_EQ(count(slurp(root_ / "run.xdmf"), "GridType=\"Uniform\""), 1u);
  write_frames(w, 1, 1);
  EXPECT_EQ(count(slurp(root_ / "run.xdmf"), "GridType=\"Uniform\""), 2u);
  // the open file is already readable
  EXPECT_EQ(read_dataset(root_ / "run.h5", "/frames/000001/u"), expected(1, 0, 2));
}

TEST_F(ResultFileTest, SameRunGivesTheSameBytes) {
  write_run(root_ / "a", 3);
  write_run(root_ / "b", 3);
  EXPECT_EQ(slurp(root_ / "a" / "run.h5"), slurp(root_ / "b" / "run.h5"));
  EXPECT_EQ(slurp(root_ / "a" / "run.xdmf"), slurp(root_ / "b" / "run.xdmf"));
  // No object carries a timestamp (two runs a second apart would differ otherwise).
  const H5File f(root_ / "a" / "run.h5");
  ASSERT_GE(f.id, 0);
  struct Seen {
    int objects = 0;
    std::vector<std::string> stamped;
  } seen;
  auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    auto* s = static_cast<Seen*>(data);
    ++s->objects;
    if (info->atime != 0 || info->mtime != 0 || info->ctime != 0 || info->btime != 0) {
      s->stamped.emplace_back(name);
    }
    return 0;
  };
  ASSERT_GE(H5Ovisit2(f.id, H5_INDEX_NAME, H5_ITER_INC, visit, &seen, H5O_INFO_TIME), 0);
  // /, meta particles frames views monitors; X group volume material vertex, regions and its
  // 4 masks; 3 frames of 3; 3 views of 7 (u_x u_y u, sigma_xx .. sigma_zz); one monitor
  EXPECT_EQ(seen.objects, 1 + 5 + (5 + 1 + 4) + 3 * (1 + 3) + 3 * (1 + 7) + 1);
  EXPECT_TRUE(seen.stamped.empty()) << seen.stamped.front();
}

TEST_F(ResultFileTest, ReplacesAPreviousRun) {
  write_run(root_, 3);
  {
    std::ofstream(root_ / "monitors" / "stale.csv") << "time,step\n";
    ResultWriter w(root_, make_meta(), make_particles(), make_groups());
    write_frames(w, 0, 1);
  }
  EXPECT_NE(describe_result(root_ / "run.h5").find("frames:          1\n"), std::string::npos);
  EXPECT_FALSE(fs::exists(root_ / "monitors" / "stale.csv"));
  EXPECT_FALSE(fs::exists(root_ / "monitors" / "crown.csv"));
}

TEST_F(ResultFileTest, BadCallsLeaveTheFileAsItWas) {
  ResultWriter w(root_, make_meta(), make_particles(), make_groups());
  const fs::path h5 = root_ / "run.h5";
  const std::vector<double> short_column(n_particles - 1, 0.0);
  const std::vector<FrameColumns> bad{{"p", {std::span<const double>(short_column)}}};
  expect_error([&] { w.write_frame(0, 0.0, bad); }, h5, "/frames/000000/p");
  const std::vector<FrameColumns> bad_name{{"a/b", {std::span<const double>(short_column)}}};
  expect_error([&] { w.write_frame(0, 0.0, bad_name); }, h5);
  EXPECT_EQ(w.frames(), 0);
  write_frames(w, 0, 1);
  EXPECT_EQ(w.frames(), 1);
  expect_error([&] { w.append_monitor("nope", 0.0, 0, {}); }, h5, "nope");
  w.add_monitor("m", {"a"});
  expect_error([&] { w.add_monitor("m", {"a"}); }, h5, "/monitors/m");
  expect_error([&] { w.add_monitor("bad", {"a,b"}); }, h5, "a,b");
  const std::array<double, 2> two{1.0, 2.0};
  expect_error([&] { w.append_monitor("m", 0.0, 0, two); }, h5, "/monitors/m");
  w.close();
  w.close();  // idempotent
  expect_error([&] { write_frames(w, 1, 1); }, h5, "closed");
  EXPECT_NE(describe_result(h5).find("m                   0 rows x 3 columns"), std::string::npos)
      << describe_result(h5);
}

// --- frame scalars and the link table ------------------------------------------------------

/// A link table over the 50 test particles: pairs (a, a+1) and (a, a+10), some broken by
/// tension, shear or excavation, one crack face per tension or shear pair. `variant` shifts
/// which pairs broke, so that two tables differ.
LinkTable make_links(int variant) {
  LinkTable t;
  const auto n = static_cast<std::uint32_t>(n_particles);
  for (std::uint32_t a = 0; a < n; ++a) {
    for (const std::uint32_t b : {a + 1, a + 10}) {
      if (b >= n) continue;
      const auto k = static_cast<int>(t.i.size()) + variant;
      t.i.push_back(a);
      t.j.push_back(b);
      std::uint8_t mode = 0;
      if (k % 7 == 1) mode = 1;
      if (k % 7 == 3) mode = 2;
      if (mode == 0 && k % 11 == 5) mode = 3;
      t.mode.push_back(mode);
      t.broken_step.push_back(mode == 0 ? -1 : 100 + k);
      if (mode == 1 || mode == 2) {
        const double x = 0.1 * a + 1.0 / 3.0, y = 0.1 * b - 1.0 / 7.0;
        t.segments.insert(t.segments.end(), {x, y, x + 0.125, y - 0.0625});
        (mode == 1 ? t.tension : t.shear) += 1;
      }
    }
  }
  t.face_length = 0.125;
  t.crack_length = 0.125 * static_cast<double>(t.tension + t.shear);
  for (int b = 0; b < 18; ++b) t.orientation.push_back((b + variant) % 4);
  return t;
}

template <typename T>
std::vector<double> as_doubles(const std::vector<T>& v) {
  return {v.begin(), v.end()};
}

/// Dimensions, type class, size and signedness of a dataset.
struct DatasetInfo {
  std::vector<hsize_t> dims;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t bytes = 0;
  bool is_signed = false;
};

DatasetInfo dataset_info(hid_t file, const char* path) {
  DatasetInfo info;
  const hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  if (d < 0) return info;
  const hid_t s = H5Dget_space(d);
  info.dims.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
  H5Sget_simple_extent_dims(s, info.dims.data(), nullptr);
  const hid_t t = H5Dget_type(d);
  info.type_class = H5Tget_class(t);
  info.bytes = H5Tget_size(t);
  info.is_signed = H5Tget_sign(t) == H5T_SGN_2;
  H5Tclose(t);
  H5Sclose(s);
  H5Dclose(d);
  return info;
}

void expect_links_read_back(const fs::path& h5, const LinkTable& t) {
  EXPECT_EQ(read_dataset(h5, "/links/i"), as_doubles(t.i));
  EXPECT_EQ(read_dataset(h5, "/links/j"), as_doubles(t.j));
  EXPECT_EQ(read_dataset(h5, "/links/broken_step"), as_doubles(t.broken_step));
  EXPECT_EQ(read_dataset(h5, "/links/mode"), as_doubles(t.mode));
  EXPECT_EQ(read_dataset(h5, "/links/segments"), t.segments);
  EXPECT_EQ(read_dataset(h5, "/links/orientation"), as_doubles(t.orientation));
  const H5File f(h5);
  ASSERT_GE(f.id, 0);
  EXPECT_EQ(read_attr<double>(f.id, "/links", "face_length", H5T_NATIVE_DOUBLE), t.face_length);
  EXPECT_EQ(read_attr<double>(f.id, "/links", "crack_length", H5T_NATIVE_DOUBLE), t.crack_length);
  EXPECT_EQ(read_attr<std::int64_t>(f.id, "/links", "tension", H5T_NATIVE_INT64), t.tension);
  EXPECT_EQ(read_attr<std::int64_t>(f.id, "/links", "shear", H5T_NATIVE_INT64), t.shear);
  EXPECT_EQ(H5Lexists(f.id, "links.new", H5P_DEFAULT), 0);  // no staging group left behind
}

/// Two frames with scalars, one without, then the link table.
void write_run_with_links(const fs::path& dir, const LinkTable& links) {
  ResultWriter w(dir, make_meta(), make_particles(), make_groups());
  for (int k = 0; k < 3; ++k) {
    const FrameData data(k);
    const auto cols = data.columns();
    const std::vector<FrameScalar> scalars{{"broken_links", 12.0 * k},
                                           {"broken_tension", 7.0 * k},
                                           {"broken_shear", 5.0 * k}};
    if (k == 1) {
      w.write_frame(10 * k, 0.5 * k, cols);
    } else {
      w.write_frame(10 * k, 0.5 * k, cols, scalars);
    }
  }
  w.write_links(links);
  w.close();
}

TEST_F(ResultFileTest, FrameScalarsAreFloat64Attributes) {
  write_run_with_links(root_ / "a", make_links(0));
  write_run(root_ / "b", 3);
  const fs::path h5 = root_ / "a" / "run.h5";
  {
    const H5File f(h5);
    ASSERT_GE(f.id, 0);
    EXPECT_EQ(read_attr<double>(f.id, "/frames/000002", "broken_links", H5T_NATIVE_DOUBLE), 24.0);
    EXPECT_EQ(read_attr<double>(f.id, "/frames/000002", "broken_tension", H5T_NATIVE_DOUBLE),
              14.0);
    EXPECT_EQ(read_attr<double>(f.id, "/frames/000000", "broken_shear", H5T_NATIVE_DOUBLE), 0.0);
    EXPECT_EQ(H5Aexists_by_name(f.id, "/frames/000001", "broken_links", H5P_DEFAULT), 0);
    const hid_t a = H5Aopen_by_name(f.id, "/frames/000002", "broken_links", H5P_DEFAULT,
                                    H5P_DEFAULT);
    const hid_t t = H5Aget_type(a);
    EXPECT_EQ(H5Tget_class(t), H5T_FLOAT);
    EXPECT_EQ(H5Tget_size(t), 8u);
    H5Tclose(t);
    H5Aclose(a);
  }
  // the frames themselves, and the XDMF, are those of a run without scalars or links
  EXPECT_EQ(read_dataset(h5, "/frames/000002/sigma"), expected(2, 1, 4));
  EXPECT_EQ(slurp(root_ / "a" / "run.xdmf"), slurp(root_ / "b" / "run.xdmf"));
}

TEST_F(ResultFileTest, BadFrameScalarsLeaveNoFrame) {
  ResultWriter w(root_, make_meta(), make_particles(), make_groups());
  const fs::path h5 = root_ / "run.h5";
  const FrameData data(0);
  const auto cols = data.columns();
  const std::vector<FrameScalar> bad_name{{"broken links", 1.0}};
  expect_error([&] { w.write_frame(0, 0.0, cols, bad_name); }, h5,
               "/frames/000000@broken links");
  const std::vector<FrameScalar> reserved{{"time", 1.0}};
  expect_error([&] { w.write_frame(0, 0.0, cols, reserved); }, h5, "/frames/000000@time");
  const std::vector<FrameScalar> twice{{"broken_links", 1.0}, {"broken_links", 2.0}};
  expect_error([&] { w.write_frame(0, 0.0, cols, twice); }, h5, "given twice");
  EXPECT_EQ(w.frames(), 0);
  const std::vector<FrameScalar> good{{"broken_links", 3.0}};
  w.write_frame(0, 0.0, cols, good);
  EXPECT_EQ(w.frames(), 1);
  w.close();
  const H5File f(h5);
  EXPECT_EQ(read_attr<double>(f.id, "/frames/000000", "broken_links", H5T_NATIVE_DOUBLE), 3.0);
  H5G_info_t info{};
  ASSERT_GE(H5Gget_info_by_name(f.id, "/frames", &info, H5P_DEFAULT), 0);
  EXPECT_EQ(info.nlinks, 1u);
}

TEST_F(ResultFileTest, LinksReadBackExactly) {
  const LinkTable t = make_links(0);
  ASSERT_GT(t.tension, 0);
  ASSERT_GT(t.shear, 0);
  write_run_with_links(root_, t);
  const fs::path h5 = root_ / "run.h5";
  expect_links_read_back(h5, t);
  const H5File f(h5);
  ASSERT_GE(f.id, 0);
  const auto pairs = static_cast<hsize_t>(t.i.size());
  const auto segments = static_cast<hsize_t>(t.segments.size() / 4);
  struct Expect {
    const char* path;
    std::vector<hsize_t> dims;
    H5T_class_t type_class;
    std::size_t bytes;
    bool is_signed;
  };
  for (const Expect& e : std::vector<Expect>{
           {"/links/i", {pairs}, H5T_INTEGER, 4, false},
           {"/links/j", {pairs}, H5T_INTEGER, 4, false},
           {"/links/broken_step", {pairs}, H5T_INTEGER, 4, true},
           {"/links/mode", {pairs}, H5T_INTEGER, 1, false},
           {"/links/segments", {segments, 4}, H5T_FLOAT, 8, true},
           {"/links/orientation", {18}, H5T_INTEGER, 8, true}}) {
    const DatasetInfo info = dataset_info(f.id, e.path);
    EXPECT_EQ(info.dims, e.dims) << e.path;
    EXPECT_EQ(info.type_class, e.type_class) << e.path;
    EXPECT_EQ(info.bytes, e.bytes) << e.path;
    if (e.type_class == H5T_INTEGER) {
      EXPECT_EQ(info.is_signed, e.is_signed) << e.path;
    }
  }
  EXPECT_EQ(read_string_attr(f.id, "/links/segments", "components"), "x0,y0,x1,y1");
  EXPECT_EQ(read_string_attr(f.id, "/links/mode", "mode_names"),
            "intact\ntension\nshear\nexcavated\nflaw\nreleased");
  // the segments belong to the pairs of mode 1 or 2, in pair order
  EXPECT_EQ(segments, static_cast<hsize_t>(t.tension + t.shear));
}

TEST_F(ResultFileTest, EmptyLinkTable) {
  {
    ResultWriter w(root_, make_meta(), make_particles(), make_groups());
    write_frames(w, 0, 1);
    w.write_links(LinkTable{});
  }
  const fs::path h5 = root_ / "run.h5";
  expect_links_read_back(h5, LinkTable{});
  {
    const H5File f(h5);
    EXPECT_EQ(dataset_info(f.id, "/links/segments").dims, (std::vector<hsize_t>{0, 4}));
    EXPECT_EQ(dataset_info(f.id, "/links/i").dims, (std::vector<hsize_t>{0}));
    EXPECT_EQ(dataset_info(f.id, "/links/orientation").dims, (std::vector<hsize_t>{0}));
  }
  const std::string d = describe_result(h5);
  for (const char* part : {"links:           0 pairs, 0 broken: 0 tension, 0 shear, 0 excavated\n",
                           "crack length:  0 m, 0 crack faces of 0 m\n",
                           "orientation:   0 bins over [0, 180) deg\n", "/links/segments",
                           "0 x 4"}) {
    EXPECT_NE(d.find(part), std::string::npos) << "missing '" << part << "' in\n" << d;
  }
}

TEST_F(ResultFileTest, SecondWriteLinksReplacesTheFirst) {
  const LinkTable first = make_links(0);
  LinkTable second = make_links(3);
  second.i.resize(20);
  second.j.resize(20);
  second.broken_step.resize(20);
  second.mode.resize(20);
  second.orientation.resize(6);
  auto write = [&](const fs::path& dir) {
    ResultWriter w(dir, make_meta(), make_particles(), make_groups());
    write_frames(w, 0, 1);
    w.write_links(first);
    write_frames(w, 1, 1);
    w.write_links(second);
    write_frames(w, 2, 1);  // frames after a replacement are unaffected
  };
  write(root_ / "a");
  write(root_ / "b");
  const fs::path h5 = root_ / "a" / "run.h5";
  expect_links_read_back(h5, second);
  EXPECT_EQ(read_dataset(h5, "/frames/000002/u"), expected(2, 0, 2));
  EXPECT_EQ(read_dataset(h5, "/frames/000000/u"), expected(0, 0, 2));
  {
    const H5File f(h5);
    H5G_info_t info{};
    ASSERT_GE(H5Gget_info_by_name(f.id, "/links", &info, H5P_DEFAULT), 0);
    EXPECT_EQ(info.nlinks, 6u);
    ASSERT_GE(H5Gget_info(f.id, &info), 0);
    EXPECT_EQ(info.nlinks, 6u);  // meta particles frames views monitors links
  }
  // deterministic with replacement too
  EXPECT_EQ(slurp(root_ / "a" / "run.h5"), slurp(root_ / "b" / "run.h5"));
}

TEST_F(ResultFileTest, BadLinkTableKeepsThePrevious) {
  ResultWriter w(root_, make_meta(), make_particles(), make_groups());
  const fs::path h5 = root_ / "run.h5";
  const LinkTable good = make_links(0);
  w.write_links(good);
  LinkTable bad = make_links(1);
  bad.j.pop_back();
  expect_error([&] { w.write_links(bad); }, h5, "LinkTable::j");
  bad = make_links(1);
  bad.mode.push_back(0);
  expect_error([&] { w.write_links(bad); }, h5, "LinkTable::mode");
  bad = make_links(1);
  bad.segments.push_back(1.0);
  expect_error([&] { w.write_links(bad); }, h5, "/links/segments");
  expect_links_read_back(h5, good);
  w.close();
  expect_links_read_back(h5, good);
  expect_error([&] { w.write_links(good); }, h5, "closed");
}

TEST_F(ResultFileTest, DescribeShowsLinksAndFrameScalars) {
  const LinkTable t = make_links(0);
  write_run_with_links(root_, t);
  const std::string d = describe_result(root_ / "run.h5");
  std::int64_t excavated = 0;
  for (const std::uint8_t m : t.mode) excavated += m == 3 ? 1 : 0;
  const std::int64_t broken = t.tension + t.shear + excavated;
  const std::string summary = "links:           " + std::to_string(t.i.size()) + " pairs, " +
                              std::to_string(broken) + " broken: " + std::to_string(t.tension) +
                              " tension, " + std::to_string(t.shear) + " shear, " +
                              std::to_string(excavated) + " excavated\n";
  ASSERT_GT(excavated, 0);
  const double length = t.crack_length;  // k / 8: printed exactly
  std::ostringstream crack_line;
  crack_line << "crack length:  " << length << " m, " << t.tension + t.shear
             << " crack faces of 0.125 m\n";
  const std::string segments = std::to_string(t.tension + t.shear) + " x 4";
  for (const std::string& part :
       {summary, crack_line.str(), std::string("orientation:   18 bins over [0, 180) deg, most in "
                                               "30-40 deg (3)\n"),
        std::string("/links/i"), std::string("uint32"), std::string("/links/broken_step"),
        std::string("int32"), std::string("/links/mode"), std::string("uint8"),
        std::string("/links/segments"), segments, std::string("/links/orientation"),
        std::string("int64"),
        std::string("000000  step 0  time 0 s  broken_links=0 broken_shear=0 broken_tension=0  "
                    "u (50 x 2)"),
        std::string("000001  step 10  time 0.5 s  u (50 x 2)"),
        std::string("000002  step 20  time 1 s  broken_links=24 broken_shear=10 "
                    "broken_tension=14  u (50 x 2), sigma (50 x 4), T (50)\n")}) {
    EXPECT_NE(d.find(part), std::string::npos) << "missing '" << part << "' in\n" << d;
  }
  // the links come after the frames and before the monitors
  EXPECT_LT(d.find("frames:"), d.find("links:"));
  EXPECT_LT(d.find("links:"), d.find("monitors:"));
  // a run without a link table shows none
  write_run(root_ / "plain", 1);
  EXPECT_EQ(describe_result(root_ / "plain").find("links:"), std::string::npos);
}

// --- a writer that dies -------------------------------------------------------------------

TEST_F(ResultFileTest, ExitAfterWriteLinksKeepsThem) {
  const fs::path dir = root_ / "crashed";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      auto* w = new ResultWriter(dir, make_meta(), make_particles(), make_groups());
      write_frames(*w, 0, 2);
      w->write_links(make_links(0));
      _exit(0);  // no close: as if the process were killed
    } catch (...) {
      _exit(1);
    }
  }
  ChildGuard guard{child};
  const int status = guard.wait();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  expect_links_read_back(dir / "run.h5", make_links(0));
  EXPECT_EQ(read_dataset(dir / "run.h5", "/frames/000001/u"), expected(1, 0, 2));
}

TEST_F(ResultFileTest, ExitWithoutCloseKeepsFlushedFrames) {
  write_run(root_ / "earlier", 2);  // a finished run beside, untouched by the crash
  const fs::path dir = root_ / "crashed";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      auto* w = new ResultWriter(dir, make_meta(), make_particles(), make_groups());
      w->add_monitor("crown", {"ux"});
      write_frames(*w, 0, 2);
      const std::array<double, 1> v{1.5};
      w->append_monitor("crown", 1.0, 20, v);
      _exit(0);  // no close, no destructor, no HDF5 shutdown: as if the process were killed
    } catch (...) {
      _exit(1);
    }
  }
  ChildGuard guard{child};
  const int status = guard.wait();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;

  const std::string d = describe_result(dir / "run.h5");
  EXPECT_NE(d.find("frames:          2\n"), std::string::npos) << d;
  EXPECT_NE(d.find("000001  step 10"), std::string::npos) << d;
  EXPECT_EQ(read_dataset(dir / "run.h5", "/frames/000001/sigma"), expected(1, 1, 4));
  EXPECT_EQ(read_dataset(dir / "run.h5", "/frames/000000/u"), expected(0, 0, 2));
  EXPECT_EQ(count(slurp(dir / "run.xdmf"), "GridType=\"Uniform\""), 2u);
  EXPECT_EQ(slurp(dir / "monitors" / "crown.csv"), "time [s],step,ux\n1,20,1.5\n");
  EXPECT_NO_THROW(describe_result(root_ / "earlier" / "run.h5"));
}

TEST_F(ResultFileTest, SigkillKeepsFlushedFramesAndEveryCsvRow) {
  const fs::path dir = root_ / "killed";
  std::array<int, 2> ready{};
  ASSERT_EQ(pipe(ready.data()), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(ready[0]);
    try {
      auto* w = new ResultWriter(dir, make_meta(), make_particles(), make_groups());
      w->add_monitor("crown", {"ux"});
      for (int r = 0; r < 5; ++r) {  // before the last frame: flushed with it
        const std::array<double, 1> v{0.5 * r};
        w->append_monitor("crown", r, r, v);
      }
      write_frames(*w, 0, 2);
      for (int r = 5; r < 1000; ++r) {  // after the last frame: only the CSV has them
        const std::array<double, 1> v{0.5 * r};
        w->append_monitor("crown", r, r, v);
      }
      const char byte = 1;
      if (write(ready[1], &byte, 1) != 1) _exit(1);
      for (;;) pause();  // still holding the file open
    } catch (...) {
      _exit(1);
    }
  }
  ChildGuard guard{child};
  close(ready[1]);
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  close(ready[0]);

  // a live run can be inspected, and a second writer cannot take it over
  EXPECT_NE(describe_result(dir).find("frames:          2\n"), std::string::npos);
  const auto size = fs::file_size(dir / "run.h5");
  expect_error([&] { ResultWriter w(dir, make_meta(), make_particles(), make_groups()); },
               dir / "run.h5", "in use by another process");
  EXPECT_EQ(fs::file_size(dir / "run.h5"), size);
  EXPECT_TRUE(fs::exists(dir / "monitors" / "crown.csv"));

  kill(child, SIGKILL);
  const int status = guard.wait();
  ASSERT_TRUE(WIFSIGNALED(status)) << status;

  const std::string d = describe_result(dir / "run.h5");
  EXPECT_NE(d.find("frames:          2\n"), std::string::npos) << d;
  EXPECT_EQ(read_dataset(dir / "run.h5", "/frames/000001/u"), expected(1, 0, 2));
  const std::vector<double> table = read_dataset(dir / "run.h5", "/monitors/crown");
  ASSERT_EQ(table.size(), 5u * 3u);
  EXPECT_EQ(table[4 * 3 + 2], 2.0);  // row 4, column ux
  const std::string csv = slurp(dir / "monitors" / "crown.csv");
  EXPECT_EQ(count(csv, "\n"), 1001u);
  EXPECT_NE(csv.find("\n999,999,499.5\n"), std::string::npos);
}

// --- files that are not (whole) result files ----------------------------------------------

void truncate_to(const fs::path& file, std::uintmax_t size) { fs::resize_file(file, size); }

void expect_read_errors(const fs::path& file, const std::string& part) {
  expect_error([&] { describe_result(file); }, file, part);
  expect_error([&] { read_dataset(file, "/frames/000000/u"); }, file, part);
}

TEST_F(ResultFileTest, MissingFile) { expect_read_errors(root_ / "nothing.h5", "no such file"); }

TEST_F(ResultFileTest, RandomBytes) {
  const fs::path file = root_ / "random.h5";
  std::ofstream out(file, std::ios::binary);
  std::uint64_t x = 0x9E3779B97F4A7C15ULL;
  for (int i = 0; i < 4096; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    out.put(static_cast<char>(x & 0xFF));
  }
  out.close();
  expect_read_errors(file, "not an HDF5 file");
}

TEST_F(ResultFileTest, TruncatedToHalf) {
  write_run(root_, 3);
  const fs::path file = root_ / "run.h5";
  truncate_to(file, fs::file_size(file) / 2);
  expect_read_errors(file, "damaged or truncated");
}

TEST_F(ResultFileTest, TruncatedToNinetyPercent) {
  write_run(root_, 3);
  const fs::path file = root_ / "run.h5";
  truncate_to(file, fs::file_size(file) * 9 / 10);
  expect_read_errors(file, "damaged or truncated");
}

TEST_F(ResultFileTest, TruncatedToTenBytes) {
  write_run(root_, 3);
  const fs::path file = root_ / "run.h5";
  truncate_to(file, 10);
  expect_read_errors(file, "");
}

TEST_F(ResultFileTest, MiddleBytesOverwritten) {
  write_run(root_, 3);
  const fs::path file = root_ / "run.h5";
  const auto size = static_cast<std::streamoff>(fs::file_size(file));
  {
    std::fstream io(file, std::ios::binary | std::ios::in | std::ios::out);
    io.seekp(size / 3);
    for (std::streamoff i = size / 3; i < 2 * size / 3; ++i) io.put('\x5A');
  }
  // Raw data may be hit without a trace; metadata damage is caught by its checksums.
  expect_no_crash([&] { describe_result(file); }, file);
  for (const char* path : {"/particles/X", "/particles/group", "/frames/000000/u",
                           "/frames/000001/sigma", "/frames/000002/T", "/monitors/crown"}) {
    expect_no_crash([&] { read_dataset(file, path); }, file);
  }
}

TEST_F(ResultFileTest, FrameHeaderOverwritten) {
  write_run(root_, 3);
  const fs::path file = root_ / "run.h5";
  haddr_t addr = 0;
  {
    const H5File f(file);
    H5O_info_t info{};
    ASSERT_GE(H5Oget_info_by_name2(f.id, "/frames/000001", &info, H5O_INFO_BASIC, H5P_DEFAULT), 0);
    addr = info.addr;
  }
  {
    std::fstream io(file, std::ios::binary | std::ios::in | std::ios::out);
    io.seekp(static_cast<std::streamoff>(addr) + 8);
    for (int i = 0; i < 16; ++i) io.put('\x5A');
  }
  expect_error([&] { describe_result(file); }, file, "damaged or truncated");
  expect_error([&] { read_dataset(file, "/frames/000001/u"); }, file, "damaged or truncated");
  EXPECT_EQ(read_dataset(file, "/frames/000002/u"), expected(2, 0, 2));
}

TEST_F(ResultFileTest, HdfFileWithoutMeta) {
  const fs::path file = root_ / "other.h5";
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Gclose(H5Gcreate2(f, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Fclose(f);
  expect_error([&] { describe_result(file); }, file, "not an htmsph result file: no /meta");
}

TEST_F(ResultFileTest, MissingDataset) {
  write_run(root_, 1);
  const fs::path file = root_ / "run.h5";
  expect_error([&] { read_dataset(file, "/frames/000007/u"); }, file,
               "no dataset /frames/000007/u");
  expect_error([&] { read_dataset(file, "/frames"); }, file, "no dataset /frames");
}

// --- directories that cannot be written -----------------------------------------------------

TEST_F(ResultFileTest, DirectoryUnderAFile) {
  const fs::path blocker = root_ / "blocker";
  std::ofstream(blocker) << "a file, not a directory\n";
  expect_error(
      [&] { ResultWriter w(blocker / "out", make_meta(), make_particles(), make_groups()); },
      blocker / "out");
}

TEST_F(ResultFileTest, RunFileThatCannotBeCreated) {
  fs::create_directories(root_ / "run.h5");  // a directory where the file should go
  expect_error([&] { ResultWriter w(root_, make_meta(), make_particles(), make_groups()); },
               root_ / "run.h5", "cannot create");
}

TEST_F(ResultFileTest, ReadOnlyDirectory) {
  if (geteuid() == 0) GTEST_SKIP() << "root writes into read-only directories";
  const fs::path dir = root_ / "ro";
  fs::create_directories(dir / "monitors");
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  expect_error([&] { ResultWriter w(dir, make_meta(), make_particles(), make_groups()); },
               dir / "run.h5", "cannot create");
}

TEST_F(ResultFileTest, ParticlesArraysMustMatchN) {
  Particles p = make_particles();
  p.volume.pop_back();
  expect_error([&] { ResultWriter w(root_, make_meta(), p, make_groups()); }, root_ / "run.h5",
               "volume");
}

}  // namespace
}  // namespace htmsph
