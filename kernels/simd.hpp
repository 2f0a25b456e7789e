#pragma once
// The SIMD path the link loops take, chosen once at run time: the widest instruction set
// that this build holds a path for and this CPU runs, or the one the environment variable
// HTMSPH_SIMD names (scalar, sse2, avx2, neon; for tests and comparisons). A run writes it to
// /meta/simd. Every kernel with a SIMD path (kernel_simd_paths() lists them) takes the chosen
// one through its table (simd::kernels(), kernels/simd/paths.hpp); every path gives its
// scalar reference's bits (kernels/simd/lanes.hpp says how).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace htmsph {

enum class SimdPath : std::uint8_t { scalar, sse2, avx2, neon };

[[nodiscard]] std::string_view simd_path_name(SimdPath p);

/// The paths this build holds and this CPU runs, narrowest (scalar) first.
[[nodiscard]] const std::vector<SimdPath>& simd_paths_available();

/// The path the kernels take. The first call reads HTMSPH_SIMD; a name that is not one of
/// simd_paths_available() throws std::invalid_argument naming the variable and those
/// allowed (Simulation's constructor makes that call).
[[nodiscard]] SimdPath simd_path();

/// Take path p from now on (tests, benchmarks); std::invalid_argument when it is not
/// available. Not while kernels run.
void set_simd_path(SimdPath p);

/// Takes path p for its lifetime, then the one before (tests, benchmarks).
class SimdPathScope {
 public:
  explicit SimdPathScope(SimdPath p) : before_(simd_path()) { set_simd_path(p); }
  ~SimdPathScope() { set_simd_path(before_); }
  SimdPathScope(const SimdPathScope&) = delete;
  SimdPathScope& operator=(const SimdPathScope&) = delete;

 private:
  SimdPath before_;
};

/// The chosen path's name (as simd_path_name(simd_path())).
[[nodiscard]] std::string_view simd_instruction_set();

/// "kernel: path" for each SIMD kernel under the chosen path (htmsph --version).
[[nodiscard]] std::vector<std::string> kernel_simd_paths();

}  // namespace htmsph
