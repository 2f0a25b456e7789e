#include "kernels/simd.hpp"

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <stdexcept>

#if defined(__x86_64__) || defined(__i386__) || defined(__aarch64__)
#include <xsimd/config/xsimd_cpuid.hpp>
#define HTMSPH_HAVE_CPUID 1
#endif

#include "kernels/simd/paths.hpp"

namespace htmsph {

namespace {

std::vector<SimdPath> detect() {
  std::vector<SimdPath> out{SimdPath::scalar};
#if defined(HTMSPH_HAVE_CPUID)
  [[maybe_unused]] const auto cpu = xsimd::available_architectures();
#endif
#if HTMSPH_SIMD_SSE2
  if (cpu.sse2 != 0) out.push_back(SimdPath::sse2);
#endif
#if HTMSPH_SIMD_AVX2
  if (cpu.avx2 != 0) out.push_back(SimdPath::avx2);
#endif
#if HTMSPH_SIMD_NEON
  if (cpu.neon64 != 0) out.push_back(SimdPath::neon);
#endif
  return out;
}

std::string allowed_names() {
  std::string s;
  for (const SimdPath p : simd_paths_available()) {
    s += (s.empty() ? "" : ", ") + std::string(simd_path_name(p));
  }
  return s;
}

std::atomic<int> chosen{-1};
std::mutex choosing;

}  // namespace

std::string_view simd_path_name(SimdPath p) {
  switch (p) {
    case SimdPath::scalar: return "scalar";
    case SimdPath::sse2: return "sse2";
    case SimdPath::avx2: return "avx2";
    case SimdPath::neon: return "neon";
  }
  return "scalar";
}

const std::vector<SimdPath>& simd_paths_available() {
  static const std::vector<SimdPath> paths = detect();
  return paths;
}

SimdPath simd_path() {
  const int c = chosen.load(std::memory_order_acquire);
  if (c >= 0) return static_cast<SimdPath>(c);
  const std::lock_guard<std::mutex> lock(choosing);
  if (chosen.load() >= 0) return static_cast<SimdPath>(chosen.load());
  SimdPath p = simd_paths_available().back();
  if (const char* env = std::getenv("HTMSPH_SIMD"); env != nullptr && *env != '\0') {
    bool found = false;
    for (const SimdPath q : simd_paths_available()) {
      if (simd_path_name(q) == env) {
        p = q;
        found = true;
      }
    }
    if (!found) {
      throw std::invalid_argument("environment variable HTMSPH_SIMD = '" + std::string(env) +
                                  "': not a SIMD path of this build and CPU; allowed: " +
                                  allowed_names());
    }
  }
  chosen.store(static_cast<int>(p), std::memory_order_release);
  return p;
}

void set_simd_path(SimdPath p) {
  for (const SimdPath q : simd_paths_available()) {
    if (q == p) {
      const std::lock_guard<std::mutex> lock(choosing);
      chosen.store(static_cast<int>(p), std::memory_order_release);
      return;
    }
  }
  throw std::invalid_argument("SIMD path '" + std::string(simd_path_name(p)) +
                              "' is not available; allowed: " + allowed_names());
}

const simd::Kernels* simd::kernels() {
  switch (simd_path()) {
#if HTMSPH_SIMD_SSE2
    case SimdPath::sse2: return &kSse2;
#endif
#if HTMSPH_SIMD_AVX2
    case SimdPath::avx2: return &kAvx2;
#endif
#if HTMSPH_SIMD_NEON
    case SimdPath::neon: return &kNeon;
#endif
    default: return nullptr;
  }
}

std::string_view simd_instruction_set() { return simd_path_name(simd_path()); }

std::vector<std::string> kernel_simd_paths() {
  const std::string taken(simd::kernels() != nullptr ? simd_path_name(simd_path()) : "scalar");
  std::vector<std::string> out;
  for (const char* k : {"momentum", "deformation gradient", "stress", "link failure",
                        "contact", "explicit Laplacian", "scalar gradients (Darcy velocity)",
                        "upwind advection", "implicit solves' matrix product"}) {
    out.push_back(std::string(k) + ": " + taken);
  }
  return out;
}

}  // namespace htmsph
