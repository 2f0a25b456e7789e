#pragma once
// Spans over the engine's vectors for the kernels of kernels/: cspan reads, mspan writes.
#include <span>
#include <vector>

namespace htmsph {

template <class T>
std::span<const T> cspan(const std::vector<T>& v) {
  return {v.data(), v.size()};
}
template <class T>
std::span<T> mspan(std::vector<T>& v) {
  return {v.data(), v.size()};
}

}  // namespace htmsph
