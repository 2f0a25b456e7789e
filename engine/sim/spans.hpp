#pragma once
// Spans over the engine's vectors for the kernels of kernels/: cspan reads, mspan writes;
// aligned_records for the SIMD paths' neighbour records.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/state/column.hpp"

namespace htmsph {

template <class T>
std::span<const T> cspan(const std::vector<T>& v) {
  return {v.data(), v.size()};
}
template <class T>
std::span<T> mspan(std::vector<T>& v) {
  return {v.data(), v.size()};
}

inline std::span<const double> cspan(const Column& c) { return {c.data(), c.size()}; }
inline std::span<double> mspan(Column& c) { return {c.data(), c.size()}; }

/// `count` doubles of `storage` starting on a 64-byte boundary (a record's groups of four
/// then never straddle two cache lines).
inline std::span<double> aligned_records(std::vector<double>& storage, std::size_t count) {
  storage.resize(count + 8);
  const auto address = reinterpret_cast<std::uintptr_t>(storage.data());
  const std::size_t skip = ((64 - address % 64) % 64) / sizeof(double);
  return {storage.data() + skip, count};
}

}  // namespace htmsph
