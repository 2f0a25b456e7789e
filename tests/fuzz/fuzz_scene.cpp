// libFuzzer target: the scene parser (engine/scene/load.hpp) on arbitrary bytes.
// A scene that cannot be used must end in a SceneError; any other exception, a crash, a hang
// or a runaway allocation is a finding (tools/fuzz, docs/ROBUSTNESS.md).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/scene/load.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)htmsph::parse_scene(text, "fuzz.toml");
  } catch (const htmsph::SceneError&) {
    // the expected outcome for bad input
  }
  return 0;
}
