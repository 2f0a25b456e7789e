#pragma once
// Helpers shared by the engine's end-to-end test suites: scenes from text, runs into a
// fresh directory named after the running test, monitor CSVs, nearest particles, and the
// 1D diffusion reference of the heat and seepage validations.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/result_file.hpp"
#include "engine/quantities.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/state/nearest.hpp"
#include "engine/validate/references.hpp"

namespace htmsph::test {

/// An empty directory for `name` under the temporary directory, unique to the running test
/// (suite and test name) and process, so that suites running concurrently, and the same
/// suite of two build trees, never share one.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string tag = info ? std::string(info->test_suite_name()) + "." + info->name() : "none";
  auto d = std::filesystem::temp_directory_path() /
           ("htmsph_test_" + tag + "_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  return d;
}

/// A shipped file of scenarios/ or scenarios/validation/ and whether it is a sweep file (a
/// top-level `scene =` key).
struct ShippedFile {
  std::filesystem::path path;
  bool sweep = false;
};

/// Every shipped .toml file, in path order.
inline std::vector<ShippedFile> shipped_files() {
  namespace fs = std::filesystem;
  std::vector<ShippedFile> out;
  const fs::path root = fs::path(HTMSPH_SOURCE_DIR) / "scenarios";
  for (const fs::path& dir : {root, root / "validation"}) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() != ".toml") continue;
      std::ifstream in(e.path());
      bool sweep = false;
      for (std::string line; std::getline(in, line);) sweep = sweep || line.rfind("scene =", 0) == 0;
      out.push_back({e.path(), sweep});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const ShippedFile& a, const ShippedFile& b) { return a.path < b.path; });
  return out;
}

/// A scene text that load refuses: the SceneError names `file` and contains `expect`.
inline void expect_refused(const std::string& text, const std::string& expect,
                           const std::string& file = "test.toml") {
  try {
    (void)parse_scene(text, file);
    ADD_FAILURE() << "accepted; expected an error with: " << expect;
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

/// A simulation of the scene `text` (reported as test.toml) with --set overrides.
inline std::unique_ptr<Simulation> make(const std::string& text,
                                        const std::vector<std::string>& overrides = {}) {
  return std::make_unique<Simulation>(parse_scene(text, "test.toml", overrides));
}

/// Run into fresh_dir(name) on `threads` threads (0: all cores).
inline RunSummary run(Simulation& sim, const std::string& name, int threads = 0) {
  RunOptions o;
  o.out_dir = fresh_dir(name);
  o.threads = threads;
  return sim.run(o);
}

/// A number as TOML text that reads back exactly.
inline std::string fmt(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

/// The particle nearest to (x, y) in the reference configuration (first by index).
inline std::size_t nearest(const Particles& p, double x, double y) {
  return nearest_particle(p, x, y);
}

/// A monitor CSV as columns by name: the header's names less their units ("u_y [m]": name
/// "u_y", unit "m"); column() takes the short names too ("uy").
struct Csv {
  std::vector<std::string> names;
  std::vector<std::string> units;
  std::vector<std::vector<double>> rows;
  [[nodiscard]] std::vector<double> column(const std::string& n) const {
    const std::string name = htmsph::canonical_column(n);
    std::size_t c = 0;
    while (c < names.size() && names[c] != name) ++c;
    std::vector<double> out;
    if (c == names.size()) return out;
    for (const auto& r : rows) out.push_back(r[c]);
    return out;
  }
};

inline Csv read_csv(const std::filesystem::path& p) {
  Csv csv;
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) {
    const std::string name = htmsph::monitor_column_of(cell);
    csv.names.push_back(name);
    csv.units.push_back(name.size() < cell.size() ? cell.substr(name.size() + 2, cell.size() - name.size() - 3) : "");
  }
  while (std::getline(f, line)) {
    std::stringstream s(line);
    std::vector<double> row;
    for (std::string cell; std::getline(s, cell, ',');) {
      row.push_back(std::strtod(cell.c_str(), nullptr));  // subnormals too
    }
    csv.rows.push_back(row);
  }
  return csv;
}

/// The 1D diffusion reference (a strip insulated at its far end, unit diffusivity), shared
/// with `htmsph validate`: engine/validate/references.hpp.
using htmsph::reference::erfc_strip;

/// L2 error of `value` against erfc_strip, relative to the L2 norm of the exact profile,
/// over the particles; x from the innermost `fixed` column, the strip to the far face.
inline double erfc_strip_error(const Particles& P, std::span<const double> value,
                               const std::vector<std::uint8_t>& fixed, double spacing,
                               double t) {
  double x0 = -INFINITY, xmax = -INFINITY;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed[i]) x0 = std::max(x0, P.X[i]);
    xmax = std::max(xmax, P.X[i]);
  }
  const double Lp = xmax + 0.5 * spacing - x0;
  double e2 = 0, n2 = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double exact = erfc_strip(P.X[i] - x0, Lp, t);
    e2 += (value[i] - exact) * (value[i] - exact);
    n2 += exact * exact;
  }
  return std::sqrt(e2 / n2);
}

}  // namespace htmsph::test
