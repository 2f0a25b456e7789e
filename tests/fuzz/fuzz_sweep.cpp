// libFuzzer target: the sweep-file reader (engine/sweep/sweep_file.hpp) on arbitrary bytes,
// then the expansion into cases and, for sweeps of a few cases over a scene of scenarios/,
// the resolution of every case's scene (the overrides applied, the summaries checked).
// A sweep that cannot be used must end in a SceneError (or a SweepError); any other
// exception, a crash, a hang or a runaway allocation is a finding (tools/fuzz,
// docs/ROBUSTNESS.md).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

#include "engine/scene/load.hpp"
#include "engine/sweep/files.hpp"
#include "engine/sweep/sweep_file.hpp"

namespace {

// The expansion is linear in the case count and the resolution parses a scene per case:
// bounded so that one input stays well under the fuzzer's time limit.
constexpr std::size_t kMaxExpanded = 20000;
constexpr std::size_t kMaxResolved = 8;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    // Anchored in scenarios/ (tools/fuzz runs from the repository root), so that the seed
    // corpus's base scenes resolve.
    htmsph::sweep::SweepSpec spec = htmsph::sweep::parse_sweep(text, "scenarios/fuzz_sweep.toml");
    std::size_t cases = 1;
    for (const auto& axis : spec.axes) {
      cases *= std::max<std::size_t>(axis.values.size(), 1);
      if (cases > kMaxExpanded) return 0;
    }
    std::vector<htmsph::sweep::Case> expanded = htmsph::sweep::expand_cases(spec);
    // Only base scenes that are regular files of scenarios/ (not devices or whole trees).
    std::error_code ec;
    const fs::path scene = fs::weakly_canonical(spec.scene, ec);
    const fs::path root = fs::weakly_canonical("scenarios", ec);
    if (ec || !fs::is_regular_file(scene, ec) || scene.parent_path() != root) return 0;
    if (expanded.size() <= kMaxResolved) htmsph::sweep::resolve_cases(spec, expanded);
  } catch (const htmsph::SceneError&) {
    // the expected outcome for bad input
  } catch (const htmsph::sweep::SweepError&) {
    // a base scene that cannot be read
  }
  return 0;
}
