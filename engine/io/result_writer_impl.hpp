#pragma once
// Private to engine/io: the state of an open ResultWriter and the helpers its parts share.
// The writer is one class in six files: result_writer.cpp (open, resume, close),
// result_h5_objects.cpp (attributes, datasets, /meta, /particles, room on the disk),
// result_frames.cpp (frames, /links), result_monitors.cpp (monitor tables and CSVs),
// result_xdmf.cpp (run.xdmf); result_names.cpp holds the names and number text they share.
#include <hdf5.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/io/h5_handle.hpp"
#include "engine/io/result_file.hpp"
#include "engine/io/resume_source.hpp"

namespace htmsph {

namespace result_names {

/// Frame k's group name: six digits, zero-padded.
std::string frame_name(std::int64_t k);

/// The shortest text that reads back as `value` (std::to_chars).
std::string number(double value);

std::string join(const std::vector<std::string>& parts, char separator);

/// Names of the columns of a multi-column field: x, y for two, xx yy xy zz for sigma.
std::vector<std::string> component_names(const std::string& field, std::size_t columns);

/// Letters, digits, '_', '-' and '.', not starting with '.': safe as an HDF5 link name, a
/// file name and XML text.
bool valid_name(const std::string& name);

/// `name` with every character valid_name() refuses replaced by '_' ("_" when empty).
std::string safe_name(const std::string& name);

}  // namespace result_names

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using CFile = std::unique_ptr<std::FILE, FileCloser>;

struct FieldShape {
  std::string name;
  std::size_t columns = 1;
};

struct ResultWriter::Impl {
  std::filesystem::path dir;
  std::filesystem::path h5_path;
  std::filesystem::path xdmf_path;
  std::string file;  // h5_path as text, for messages
  std::size_t n = 0;
  h5::Handle h5file;
  h5::Handle gcpl;  // groups: no timestamps, links in creation order
  h5::Handle dcpl;  // fixed-size datasets: contiguous, no timestamps
  h5::Handle frames_group;
  h5::Handle views_group;  // /views/<k>: a frame's components and vectors as virtual datasets
  h5::Handle monitors_group;
  std::vector<std::string> region_masks;  // the names under /particles/regions
  std::int64_t frame_count = 0;
  std::string xdmf_text;        // run.xdmf up to the closing tags: header and one <Grid> per frame
  std::vector<double> scratch;  // row-major n x c staging for multi-column fields

  struct Monitor {
    std::string name;
    std::size_t columns = 0;  // including time and step
    h5::Handle dataset;
    hsize_t rows = 0;
    std::filesystem::path csv_path;
    std::filesystem::path final_csv;  // resuming: the CSV that csv_path replaces at finish_resume
    CFile csv;
  };
  std::vector<Monitor> monitors;
  std::string line;  // CSV line staging
  bool closed = false;
  // resuming: the old run.h5, the rows to keep per monitor, and the file h5_path replaces
  std::unique_ptr<h5::ResumeSource> resume;
  std::vector<std::pair<std::string, std::int64_t>> resume_rows;
  std::filesystem::path final_h5;

  // --- opening (result_writer.cpp) -------------------------------------------------------

  /// Resuming: open the old run.h5, checked to hold the frames the checkpoint counts.
  void open_resume_source(const std::filesystem::path& old_h5, const ResumePoint& point);

  /// Create run.h5 (or run.h5.resume) truncated, with the format bounds and no timestamps.
  void create_file();
  /// The group and dataset creation properties every object of the file is made with.
  void create_plists();
  /// /frames and /views (dense link storage) and /monitors.
  void create_top_groups();

  // --- HDF5 objects naming this file and the object in their errors (result_h5_objects.cpp)

  [[nodiscard]] h5::Handle scalar_space() const;

  /// A fixed-size string attribute (UTF-8, null-terminated). Fixed rather than
  /// variable-length: a variable-length string lives in the global heap, which carries no
  /// checksum, and HDF5 1.10 reads a damaged one out of bounds; a fixed string lives in the
  /// checksummed object header (h5py reads it as bytes: .decode()).
  void string_attr(hid_t obj, const std::string& obj_path, const char* name,
                   const std::string& value) const;

  void number_attr(hid_t obj, const std::string& obj_path, const char* name, hid_t file_type,
                   hid_t mem_type, const void* value) const;

  [[nodiscard]] h5::Handle make_group(hid_t parent, const std::string& path,
                                      const std::string& name) const;

  /// A contiguous dataset of `rows` values (`columns` == 0) or `rows` x `columns` written
  /// from `data` (row-major; unread when empty).
  h5::Handle write_array(hid_t parent, const std::string& path, const std::string& name,
                         std::size_t rows, std::size_t columns, hid_t file_type, hid_t mem_type,
                         const void* data) const;

  /// A particle dataset: n x `columns` (n when columns == 1), with its components and units.
  void write_dataset(hid_t parent, const std::string& path, const std::string& name,
                     std::size_t columns, hid_t file_type, hid_t mem_type, const void* data) const;

  void write_meta(const RunMeta& meta) const;
  /// /particles: X, group, volume, material, and for the XDMF readers vertex (0 .. n-1) and
  /// regions/<name> (0/1 a particle).
  void write_particles(const Particles& particles, const GroupTable& groups);

  /// A virtual dataset `path` (no data of its own) over columns `columns` of the n x
  /// `source_columns` dataset `source` of this file: n values for one column, or with
  /// `vector` an n x 3 vector whose missing columns read 0. For the XDMF readers, which read
  /// whole datasets only (Xdmf3 has no hyperslabs).
  void write_view(hid_t parent, const std::string& path, const std::string& name,
                  const std::string& source, std::size_t source_columns,
                  std::span<const std::size_t> columns, bool vector) const;

  void require_open() const {
    if (closed) throw ResultFileError(file + ": the result file is closed");
  }

  // --- room on the disk (result_h5_objects.cpp) -----------------------------------------
  // A full disk inside an HDF5 flush leaves the file's metadata half updated: the frames
  // already written become unreadable. So the room a frame needs is claimed first
  // (posix_fallocate past the end HDF5 knows), and a disk that cannot give it stops the
  // write before HDF5 touches the file. After each flush the file is cut back to HDF5's end
  // plus `close_reserve()`, allocated room that the monitor rows appended until the next
  // flush and the final flush at close write into.

  /// The run.h5 descriptor and the end of the file as HDF5 knows it (its allocated end or
  /// the end of its writes); false where the driver gives neither.
  bool file_end(int& fd, hsize_t& end) const;

  [[nodiscard]] hsize_t close_reserve() const { return hsize_t{65536} * (1 + monitors.size()); }

  /// Claim `bytes` (plus the close reserve) past HDF5's end of run.h5; throws
  /// ResultFileError naming `what` and the system's reason when the disk refuses.
  void claim_room(hsize_t bytes, const std::string& what);

  /// Cut run.h5 back to HDF5's end plus `keep` bytes of the room claimed.
  void trim_room(hsize_t keep = 0) const;

  // --- frames (result_frames.cpp) --------------------------------------------------------

  /// Check a frame's fields and scalars before anything is written, so a bad call leaves the
  /// file as it was; the fields' names and column counts.
  std::vector<FieldShape> check_frame(const std::string& base, std::span<const FrameColumns> fields,
                                      std::span<const FrameScalar> scalars) const;
  /// The group /frames/`name`: step, time and scalars as attributes, a dataset a field.
  void write_frame_group(const std::string& name, std::int64_t step, double time,
                         std::span<const FrameColumns> fields,
                         std::span<const FrameScalar> scalars);
  /// The group /views/`name`: each multi-column field's components as `<field>_<part>` (n)
  /// and each two-column field as an n x 3 vector `<field>` (z = 0), all virtual.
  void write_frame_views(const std::string& name, std::span<const FrameColumns> fields);

  // --- monitors (result_monitors.cpp) ----------------------------------------------------

  Monitor& monitor(const std::string& name);
  /// The chunked, extendible table /monitors/`name` of `columns` columns, 0 rows.
  [[nodiscard]] h5::Handle create_monitor_dataset(const std::string& name, const std::string& path,
                                                  std::size_t columns) const;
  /// DIR/monitors/<name>.csv (.csv.resume when resuming) with its header line, flushed.
  void open_monitor_csv(Monitor& m, const std::string& header) const;
  /// One row appended to `m`'s table.
  void append_h5_row(Monitor& m, const std::string& path, const std::vector<double>& row) const;

  // --- XDMF (result_xdmf.cpp) ------------------------------------------------------------

  /// The <Grid> of one frame: particles' geometry and attributes, a Scalar a field column.
  [[nodiscard]] std::string xdmf_grid(const std::string& name, double time,
                                      const std::vector<FieldShape>& fields) const;
  static const char* const xdmf_header;
  /// Rewrite run.xdmf through run.xdmf.tmp and a rename, so a reader never sees half a file.
  /// The text grows by one grid per frame and is written as it stands (no copy per frame).
  void write_xdmf() const;

  // --- closing (result_writer.cpp) -------------------------------------------------------

  /// Close everything; the first failure is reported after all handles were released.
  void close_all();
};

}  // namespace htmsph
