#pragma once
// The result file contract (DESIGN.md "Output file"): DIR/run.h5, DIR/run.xdmf and
// DIR/monitors/*.csv.
//   /meta                 attributes: scene_text, resolved_scene, scene_path, overrides
//                         (newline-joined), version, git_revision (strings), seed (uint64),
//                         threads (int32), precision, simd (the link loops' instruction set,
//                         kernels/simd.hpp), units = "SI", format_version (int32, 1)
//   /particles/X          n x 2 reference positions (m)
//   /particles/group      n region bitmask (uint64); attribute group_names (newline-joined,
//                         bit b is line b)
//   /particles/volume     n (m^3)
//   /particles/material   n (uint16)
//   /frames/<k>           k zero-padded to 6 digits ("000000"); attributes step (int64),
//                         time (s, double); datasets u (n x 2), v, sigma (n x 4: xx, yy, xy,
//                         zz), p, T, D, vw (n x 2), kappa: those written, float64, n x c for
//                         c columns and n for one; a multi-column dataset has attribute
//                         components ("x,y", "xx,yy,xy,zz"), a known field attribute units
//                         Frame scalars (FrameScalar: broken_links, broken_tension, ...) are
//                         further float64 attributes of /frames/<k>.
//   /monitors/<name>      rows x columns table of float64 (time, step, quantities...),
//                         attribute columns ("time,step,..."); DIR/monitors/<name>.csv holds
//                         the same header and rows
//   /links                (runs with fracture; written by write_links) the link state at the
//                         end: datasets i, j (N, uint32: pairs i < j, in CSR order of i),
//                         broken_step (N, int32, -1 intact), mode (N, uint8: 0 intact,
//                         1 tension, 2 shear, 3 excavated, 4 flaw, 5 released; attribute
//                         mode_names), segments
//                         (S x 4 float64 x0,y0,x1,y1 in m, S may be 0: one crack face per pair
//                         of mode 1 or 2, in pair order), orientation (B, int64: histogram of
//                         crack-face angles, B bins of equal width over [0, 180) deg);
//                         attributes face_length, crack_length (m, double), tension, shear
//                         (int64, broken pairs by mode)
// Each frame is flushed to disk before write_frame returns, and only then does run.xdmf
// (rewritten atomically) refer to it. A run that is killed keeps every frame whose
// write_frame returned, the monitor table rows appended before that frame, and every CSV row
// (each line is flushed); docs/ARCHITECTURE.md, "Writing the result file", says what this
// rests on.
// Readers do not take HDF5's file lock, so a live run can be inspected.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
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
  std::string simd = "none";  // the link loops' SIMD instruction set (kernels/simd.hpp)
};

/// One frame dataset: `components` columns of n values each (n x components in the file).
/// A monitor CSV header cell: "name [unit]", or "name" without a unit.
std::string monitor_header_cell(const std::string& column, const std::string& unit);
/// The column name of a header cell: the cell less a trailing " [unit]".
std::string monitor_column_of(const std::string& header_cell);

struct FrameColumns {
  std::string name;                          // "u", "sigma", "p", ...
  std::vector<std::span<const double>> columns;
};

/// The link state at the end of a run, for the /links group (written by write_links(); a
/// later call replaces it): every reference pair once (i < j), the step it broke at (-1:
/// intact) and how (LinkFailureMode: 0 intact, 1 tension, 2 shear, 3 excavated), and the
/// crack summary.
struct LinkTable {
  std::vector<std::uint32_t> i, j;          // reference pairs, i < j, in CSR order of i
  std::vector<std::int32_t> broken_step;    // per pair
  std::vector<std::uint8_t> mode;           // per pair
  // cracks: one face segment per pair broken by tension or shear, through the midpoint of
  // the pair's current positions, perpendicular to it, of length `face_length`
  std::vector<double> segments;             // 4 per segment: x0, y0, x1, y1 (m)
  double face_length = 0;                   // m, the crack length one broken pair stands for
  double crack_length = 0;                  // m, total
  std::int64_t tension = 0, shear = 0;      // broken pairs by mode (excavation not counted)
  std::vector<std::int64_t> orientation;    // histogram of crack-face angles in [0, 180) deg
};

/// Scalars of one frame, written as attributes of /frames/<k> (e.g. broken_links).
struct FrameScalar {
  std::string name;
  double value = 0;
};

/// Where a resumed run takes up its result files: the frames and monitor rows that its
/// checkpoint counted (docs/CHECKPOINT.md).
struct ResumePoint {
  std::int64_t frames = 0;
  std::vector<std::pair<std::string, std::int64_t>> monitor_rows;  // per monitor: rows kept
};

/// Writes one run's result files. One writer per directory; calls on one writer must not
/// overlap (writers in different threads are fine: the HDF5 library is thread-safe).
/// Every failure throws ResultFileError naming the file and the object.
class ResultWriter {
 public:
  /// Create DIR (and DIR/monitors), DIR/run.h5 with /meta, /particles and empty /frames and
  /// /monitors, and DIR/run.xdmf with no frames. Replaces an existing run.h5 and removes the
  /// previous run's DIR/monitors/*.csv, but refuses a run.h5 that another process holds open
  /// (a live run, an HDF5 reader that locks). An empty meta.version or meta.git_revision is filled
  /// in from this build. The Particles arrays X, Y, volume, groups, material must hold n values.
  ///
  /// With `resume`, DIR/run.h5 must hold at least resume->frames frames: they are copied
  /// (datasets and attributes, exactly) into a new DIR/run.h5.resume, and add_monitor copies
  /// the first resume->monitor_rows rows of its table. finish_resume() then puts the new
  /// file and CSVs in place of the old ones by renames; until then these stay as they were.
  ResultWriter(const std::filesystem::path& dir, const RunMeta& meta, const Particles& particles,
               const GroupTable& groups, const ResumePoint* resume = nullptr);
  ~ResultWriter();
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  /// Append /frames/<k> (k = 0, 1, ...), flush the file and rewrite DIR/run.xdmf. Field
  /// names use letters, digits, '_', '-', '.'; every column holds n values. A call that
  /// throws leaves no frame behind, and the next call writes the same k. Each scalar becomes
  /// a float64 attribute of the frame; its name follows the field-name rule, differs from
  /// "step" and "time" and is given once.
  void write_frame(std::int64_t step, double time, std::span<const FrameColumns> fields,
                   std::span<const FrameScalar> scalars = {});

  /// Write (or replace) the /links group from `links` and flush. i, j, broken_step and mode
  /// hold one value per pair, segments 4 per segment. A call that throws leaves the previous
  /// /links (or none) in place.
  void write_links(const LinkTable& links);

  /// Declare a monitor table: /monitors/<name> (attributes columns "time,step,<columns...>"
  /// and units "s,,<units...>") and DIR/monitors/<name>.csv with the header
  /// "time [s],step,<column [unit]>..." (monitor_header_cell). A name uses letters, digits,
  /// '_', '-', '.'; a column name or unit holds no comma, quote, bracket or line break;
  /// `units` is empty (none known) or one a column ("" for a dimensionless one).
  void add_monitor(const std::string& name, const std::vector<std::string>& columns,
                   const std::vector<std::string>& units = {});
  /// Append one row (time, step, values...) to a monitor's table and CSV; values holds one
  /// number per declared column. CSV numbers are the shortest text that reads back exactly.
  void append_monitor(const std::string& name, double time, std::int64_t step,
                      std::span<const double> values);

  /// Replace DIR/run.h5, run.xdmf and the monitor CSVs with the resumed files (after every
  /// monitor of the ResumePoint was declared). Does nothing for a writer that does not resume.
  void finish_resume();
  /// Flush run.h5 to the operating system, so that a kill keeps every row appended so far.
  void flush();
  /// The run ended with its last stage (not stopped, not failed): /meta finished_step = `step`
  /// (int64), so that `run --resume` tells a finished run from one killed before its first
  /// checkpoint.
  void mark_finished(std::int64_t step);
  /// Rows appended to a monitor's table so far.
  [[nodiscard]] std::int64_t monitor_rows(const std::string& name) const;

  [[nodiscard]] std::int64_t frames() const;
  /// Flush and close; called by the destructor too (which swallows errors). Idempotent; the
  /// writer refuses further writes.
  void close();

 private:
  void copy_frames(std::int64_t frames);
  void append_frame(std::int64_t step, double time, std::span<const FrameColumns> fields,
                    std::span<const FrameScalar> scalars, bool publish);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A readable summary of a result file (htmsph info): meta attributes, particle count,
/// datasets with shapes, frames with step, time and their scalars (all up to 20, else the
/// first and last 5), the /links summary where there is one (pairs, broken by tension, shear
/// and excavation, crack length, orientation bins), monitors with rows and columns. `file`
/// may also be a run directory holding run.h5. Throws ResultFileError for a file that is
/// missing ("no such file"), not HDF5 ("not an HDF5 file"), truncated or damaged ("damaged
/// or truncated HDF5 file") or lacks /meta ("not an htmsph result file: no /meta").
std::string describe_result(const std::filesystem::path& file);

/// The scene a result file was run with (/meta scene_text, scene_path, overrides: one
/// "key=value" a line). Throws ResultFileError as describe_result does, and for a file
/// without the scene text.
struct StoredScene {
  std::string text, path, overrides;
  std::int64_t finished_step = -1;  // /meta finished_step; -1: the run did not finish
};
StoredScene stored_scene(const std::filesystem::path& file);

/// Read one numeric dataset (any shape, row-major) as doubles; integers are converted. Throws
/// ResultFileError as describe_result does, and "no dataset PATH" for a missing one.
std::vector<double> read_dataset(const std::filesystem::path& file, const std::string& path);

}  // namespace htmsph
