#pragma once
// The result file contract (DESIGN.md "Output file"): DIR/run.h5, DIR/run.xdmf and
// DIR/monitors/*.csv.
//   /meta                 attributes: scene_text, resolved_scene, scene_path, overrides,
//                         version, git_revision, seed, threads, precision, units = "SI"
//   /particles/X          n x 2 reference positions (m)
//   /particles/group      n region bitmask (uint64); attribute group_names
//   /particles/volume     n (m^3)
//   /particles/material   n
//   /frames/<k>           attributes step, time (s); datasets u (n x 2), v, sigma (n x 4:
//                         xx, yy, xy, zz), p, T, D, vw (n x 2), kappa: those written
//   /monitors/<name>      rows x columns table (time, step, quantities...), attribute columns
// Frames are flushed to disk as they are written, so a run that stops keeps them.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/state/particles.hpp"

namespace htmsph {

/// A result file that cannot be written or read; what() names the file and the object.
class ResultFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunMeta {
  std::string scene_path;
  std::string scene_text;
  std::string resolved_scene;
  std::vector<std::string> overrides;
  std::string version;
  std::string git_revision;
  std::uint64_t seed = 0;
  int threads = 1;
  std::string precision = "double";
};

/// One frame dataset: `components` columns of n values each (n x components in the file).
struct FrameColumns {
  std::string name;                          // "u", "sigma", "p", ...
  std::vector<std::span<const double>> columns;
};

class ResultWriter {
 public:
  /// Create DIR (and DIR/monitors), DIR/run.h5 with /meta and /particles. Replaces an
  /// existing run.h5.
  ResultWriter(const std::filesystem::path& dir, const RunMeta& meta, const Particles& particles,
               const GroupTable& groups);
  ~ResultWriter();
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  /// Append /frames/<k> (k = 0, 1, ...), flush the file and rewrite DIR/run.xdmf.
  void write_frame(std::int64_t step, double time, std::span<const FrameColumns> fields);

  /// Declare a monitor table: /monitors/<name> and DIR/monitors/<name>.csv with the header
  /// "time,step,<columns...>".
  void add_monitor(const std::string& name, const std::vector<std::string>& columns);
  /// Append one row (time, step, values...) to a monitor's table and CSV.
  void append_monitor(const std::string& name, double time, std::int64_t step,
                      std::span<const double> values);

  [[nodiscard]] std::int64_t frames() const;
  /// Flush and close; called by the destructor too.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A readable summary of a result file (htmsph info): meta attributes, particle count,
/// datasets with shapes, frames with step and time, monitors with rows. Throws
/// ResultFileError for a file that is missing, not HDF5, truncated or lacks /meta.
std::string describe_result(const std::filesystem::path& file);

/// Read one dataset of doubles (any shape, row-major) from a result file.
std::vector<double> read_dataset(const std::filesystem::path& file, const std::string& path);

}  // namespace htmsph
