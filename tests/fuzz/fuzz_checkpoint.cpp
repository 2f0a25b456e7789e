// libFuzzer target: what `htmsph run --resume DIR` reads from a file, on arbitrary bytes
// written to a file: the checkpoint reader (engine/io/checkpoint_file.hpp, every array
// checked against its checksum) and the result-file reader of a resumed run
// (engine/io/resume_source.hpp: the frames and monitor rows it keeps). A file that cannot be
// used must end in a CheckpointError or a ResultFileError; any other exception, a crash, a
// hang or a runaway allocation is a finding (tools/fuzz, docs/ROBUSTNESS.md).
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/checkpoint_file.hpp"
#include "engine/io/result_file.hpp"
#include "engine/io/resume_source.hpp"

namespace {

const std::filesystem::path& scratch_file() {
  static const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                         ("htmsph-fuzz-ckpt-" + std::to_string(::getpid()) + ".h5");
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
    const htmsph::CheckpointData ckpt = htmsph::read_checkpoint(file);
    for (const htmsph::StateRecord& s : ckpt.sections) {
      // What a resume asks of the run section; a missing or odd array is a CheckpointError.
      if (s.name == "run") (void)s.get_int("step");
    }
  } catch (const htmsph::CheckpointError&) {
    // the expected outcome for a damaged or foreign file
  }
  try {
    const htmsph::h5::ResumeSource source(file);
    // The particle count comes from the file itself, as the run's own would match it.
    std::size_t n = 1;
    try {
      n = std::max<std::size_t>(1, htmsph::read_dataset(file, "/particles/volume").size());
    } catch (const htmsph::ResultFileError&) {
    }
    const std::int64_t frames = std::min<std::int64_t>(source.frames(), 4);
    for (std::int64_t k = 0; k < frames; ++k) (void)source.frame(k, n);
    (void)source.monitor_rows("centre", 2, 5, "time,step,ux,uy,T");
  } catch (const htmsph::ResultFileError&) {
    // the expected outcome for a damaged or foreign file
  }
  return 0;
}
