// libFuzzer target: the result-file reader behind `htmsph info` (engine/io/result_file.hpp)
// on arbitrary bytes written to a file. A file that is not a readable htmsph result must end
// in a ResultFileError; any other exception or a crash is a finding (tools/fuzz).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/result_file.hpp"

namespace {

const std::filesystem::path& scratch_file() {
  static const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("htmsph-fuzz-" + std::to_string(::getpid()) + ".h5");
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& file = scratch_file();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)htmsph::describe_result(file);
    (void)htmsph::read_dataset(file, "/particles/X");
  } catch (const htmsph::ResultFileError&) {
    // the expected outcome for a damaged or foreign file
  }
  return 0;
}
