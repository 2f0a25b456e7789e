// htmsph sweep under mpirun -np 2 (docs/SWEEP.md, "Across machines"): the summary equals a
// plain --jobs 1 run's, both ranks ran cases, a failing case is recorded and the sweep goes
// on, and a restart skips the finished cases. Built without MPI: mpirun -np 2 is refused
// with a message, not run twice. Skipped where mpirun is missing.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/result_file.hpp"
#include "engine/sweep/files.hpp"
#include "tests/block_scene.hpp"

namespace fs = std::filesystem;

namespace {

// The tiny block (tests/block_scene.hpp) at 600 steps.
const std::string block_scene = htmsph::test::block_scene(600, 100, 300);

const char* const sweep_file = R"(scene = "base.toml"
[[axis]]
key = "boundary[1].value"
values = ["1 MPa", "1e13 Pa", "2 MPa", "3 MPa", "4 MPa", "5 MPa", "6 MPa", "7 MPa"]
[[summary]]
name = "uy_top"
monitor = "top"
column = "uy"
[[summary]]
name = "syy_max"
field = "sigma"
component = "yy"
stat = "max"
)";

fs::path fresh(const std::string& name) {
  // The process id: concurrent ctest runs of several build trees do not share folders.
  const fs::path d = fs::temp_directory_path() /
                     ("htmsph_test_sweep_mpi_" + std::to_string(::getpid()) + "_" + name);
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
  htmsph::sweep::read_text(p, t);
  return t;
}

/// The exit code of a shell command (-1 when it did not exit).
int shell(const std::string& command) {
  const int st = std::system(command.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

bool have_mpirun() { return shell("command -v mpirun > /dev/null 2>&1") == 0; }

std::string binary() { return (fs::path(HTMSPH_BINARY_DIR) / "htmsph").string(); }

/// mpirun with 2 ranks on a machine of any size, as root too (the options belong here, not
/// in the engine).
std::string mpirun2() {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
         "mpirun -np 2 --oversubscribe ";
}

/// sweep.csv without its wall_s column (the one column that differs between two runs).
std::string table_without_wall_time(const fs::path& csv) {
  std::istringstream in(read(csv));
  std::string out, line;
  std::getline(in, line);
  const auto header_cells = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  const auto header = header_cells(line);
  std::size_t wall = header.size();
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == "wall_s") wall = k;
  }
  EXPECT_LT(wall, header.size());
  auto drop = [wall](const std::string& l) {  // the wall column precedes any quoted cell
    std::size_t start = 0;
    for (std::size_t k = 0; k < wall; ++k) start = l.find(',', start) + 1;
    const std::size_t end = l.find(',', start);
    return l.substr(0, start) + l.substr(end + 1);
  };
  out += drop(line) + "\n";
  while (std::getline(in, line)) out += drop(line) + "\n";
  return out;
}

}  // namespace

TEST(SweepMpi, TwoRanksGiveThePlainSweepsSummaryAndIsolateAFailure) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun is not installed (openmpi-bin)";
  if (!HTMSPH_WITH_MPI) GTEST_SKIP() << "built without MPI (HTMSPH_MPI off): see BuiltWithoutMpi";
  const fs::path d = fresh("two_ranks");
  write(d / "base.toml", block_scene);
  write(d / "sweep.toml", sweep_file);
  ASSERT_EQ(shell(binary() + " sweep " + (d / "sweep.toml").string() + " --out " + (d / "plain").string() +
                  " --jobs 1 --quiet"),
            0);
  const std::string log = (d / "mpi.log").string();
  ASSERT_EQ(shell(mpirun2() + binary() + " sweep " + (d / "sweep.toml").string() + " --out " +
                  (d / "mpi").string() + " > " + log + " 2>&1"),
            0)
      << read(log);

  // the same table: every case's status, parameters, figures and error
  const std::string plain = table_without_wall_time(d / "plain/sweep.csv");
  EXPECT_EQ(table_without_wall_time(d / "mpi/sweep.csv"), plain);
  EXPECT_NE(plain.find("0001,failed,1e13 Pa,,,"), std::string::npos) << plain;
  EXPECT_NE(plain.find("inverted particle"), std::string::npos);
  EXPECT_NE(plain.find("0007,done,7 MPa,"), std::string::npos);
  for (const char* column : {"/table/uy_top", "/table/syy_max"}) {
    const std::vector<double> a = htmsph::read_dataset(d / "plain/sweep.h5", column);
    const std::vector<double> b = htmsph::read_dataset(d / "mpi/sweep.h5", column);
    ASSERT_EQ(a.size(), 8u);
    ASSERT_EQ(b.size(), 8u);
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (k == 1) {
        EXPECT_TRUE(std::isnan(b[k]));
      } else {
        EXPECT_EQ(a[k], b[k]) << column << " case " << k;
      }
    }
  }
  // both ranks ran cases (case.toml says where), and the log names them
  int on_rank[2] = {0, 0};
  const std::regex rank_line("\nrank = ([0-9]+)\n");
  for (int k = 0; k < 8; ++k) {
    const std::string record = read(d / "mpi/cases" / ("000" + std::to_string(k)) / "case.toml");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(record, m, rank_line)) << record;
    const int r = std::stoi(m[1]);
    ASSERT_TRUE(r == 0 || r == 1) << record;
    ++on_rank[r];
  }
  EXPECT_GT(on_rank[0], 0);
  EXPECT_GT(on_rank[1], 0);
  const std::string text = read(log);
  EXPECT_NE(text.find("to run over 2 MPI ranks"), std::string::npos) << text;
  EXPECT_NE(text.find("on rank 1"), std::string::npos) << text;
  EXPECT_NE(text.find("8 cases, 7 done, 1 failed"), std::string::npos) << text;

  // a restart under mpirun skips every finished case
  fs::remove_all(d / "mpi/cases/0005");
  ASSERT_EQ(shell(mpirun2() + binary() + " sweep " + (d / "sweep.toml").string() + " --out " +
                  (d / "mpi").string() + " > " + log + " 2>&1"),
            0)
      << read(log);
  EXPECT_NE(read(log).find("7 finished before, 1 to run"), std::string::npos) << read(log);
  EXPECT_EQ(table_without_wall_time(d / "mpi/sweep.csv"), plain);
}

TEST(SweepMpi, ABadSweepFileStopsEveryRankWithOneMessage) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun is not installed (openmpi-bin)";
  if (!HTMSPH_WITH_MPI) GTEST_SKIP() << "built without MPI (HTMSPH_MPI off): see BuiltWithoutMpi";
  const fs::path d = fresh("bad");
  write(d / "base.toml", block_scene);
  write(d / "sweep.toml", "scene = \"base.toml\"\n[[axis]]\nkey = \"materials.rock.poisson_ratio\"\nvalues = [0.7]\n");
  const std::string log = (d / "mpi.log").string();
  EXPECT_NE(shell(mpirun2() + binary() + " sweep " + (d / "sweep.toml").string() + " --out " +
                  (d / "out").string() + " > " + log + " 2>&1"),
            0);
  const std::string text = read(log);
  const std::string message = "key 'materials.rock.poisson_ratio': found 0.7";
  const std::size_t first = text.find(message);
  EXPECT_NE(first, std::string::npos) << text;
  EXPECT_EQ(text.find(message, first + 1), std::string::npos) << "printed by more than one rank:\n" << text;
  EXPECT_FALSE(fs::exists(d / "out/cases"));
}

TEST(SweepMpi, BuiltWithoutMpiARunUnderMpirunIsRefused) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun is not installed (openmpi-bin)";
  if (HTMSPH_WITH_MPI) GTEST_SKIP() << "built with MPI: the refusal is the build without it";
  const fs::path d = fresh("without");
  write(d / "base.toml", block_scene);
  write(d / "sweep.toml", sweep_file);
  const std::string log = (d / "mpi.log").string();
  EXPECT_NE(shell(mpirun2() + binary() + " sweep " + (d / "sweep.toml").string() + " --out " +
                  (d / "out").string() + " > " + log + " 2>&1"),
            0);
  EXPECT_NE(read(log).find("built without MPI"), std::string::npos) << read(log);
  EXPECT_FALSE(fs::exists(d / "out"));
}
