#pragma once
// Private to engine/io: the result file of a run being resumed, read back frame by frame and
// monitor by monitor so that ResultWriter can rebuild it up to the checkpoint
// (result_writer.cpp, ResultWriter's resume constructor). Every failure throws
// ResultFileError naming the file and the object.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/h5_handle.hpp"
#include "engine/io/result_file.hpp"

namespace htmsph::h5 {

/// One stored frame: attributes and datasets (each n x columns, row-major) in the order the
/// writer created them.
struct StoredFrame {
  std::int64_t step = 0;
  double time = 0;
  std::vector<FrameScalar> scalars;
  std::vector<std::string> names;
  std::vector<std::size_t> columns;
  std::vector<std::vector<double>> data;
};

class ResumeSource {
 public:
  /// Open `file` read-only (no file lock: the run that wrote it was killed or stopped).
  explicit ResumeSource(const std::filesystem::path& file);
  [[nodiscard]] const std::string& file() const { return file_; }
  /// Frames the file holds.
  [[nodiscard]] std::int64_t frames() const;
  /// Frame k (0-based), checked to hold n rows per dataset.
  [[nodiscard]] StoredFrame frame(std::int64_t k, std::size_t n) const;
  /// The first `rows` rows of /monitors/<name> (row-major, `columns` values a row, time and
  /// step included), checked against the header `columns_text` ("time,step,...").
  [[nodiscard]] std::vector<double> monitor_rows(const std::string& name, std::int64_t rows,
                                                 std::size_t columns,
                                                 const std::string& columns_text) const;

 private:
  std::string file_;
  Handle id_;
};

}  // namespace htmsph::h5
