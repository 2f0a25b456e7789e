#pragma once
// Files a sweep writes so that no reader, and no restarted sweep, ever sees half of one:
// write a temporary beside the target, flush it to disk, rename it over the target, flush
// the folder.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace htmsph::sweep {

/// A sweep that cannot go on (a folder that cannot be written, a lock another sweep holds,
/// results of another sweep in DIR). `bad_input` marks what the user asked for (exit code 2)
/// against what failed (exit code 1).
class SweepError : public std::runtime_error {
 public:
  SweepError(const std::string& what, bool bad_input) : std::runtime_error(what), bad_input_(bad_input) {}
  [[nodiscard]] bool bad_input() const { return bad_input_; }

 private:
  bool bad_input_;
};

/// Write `text` to `path` atomically: PATH + tmp_suffix, fsync, rename, fsync of the folder.
/// Throws SweepError naming the file. Writers that may race for one path (the link cache's
/// processes) give suffixes of their own.
void write_file_atomic(const std::filesystem::path& path, std::string_view text,
                       std::string_view tmp_suffix = ".tmp");

/// Flush a file or folder to disk (fsync). Throws SweepError naming it.
void sync_path(const std::filesystem::path& path);

/// A file's text; nullopt-like empty result and false when it cannot be read.
bool read_text(const std::filesystem::path& path, std::string& text);

}  // namespace htmsph::sweep
