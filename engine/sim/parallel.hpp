#pragma once
// Row-parallel loops with results that do not depend on the thread count: for_rows hands
// disjoint particle ranges to a kernel that writes only its own rows; sum_rows reduces over
// fixed chunks (independent of the threads) and adds the chunk sums in chunk order.
// For engine .cpp files only (pulls in oneTBB).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <cstddef>
#include <vector>

namespace htmsph {

inline constexpr std::size_t kRowGrain = 1024;  // rows per task (docs/PERFORMANCE.md, "Grain")
inline constexpr std::size_t kSumChunk = 4096;  // rows per partial sum

/// f(begin, end) over [0, n) in chunks of kRowGrain rows, concurrently. No result depends
/// on the chunks: its kernels write their own rows only.
template <class F>
void for_rows(std::size_t n, F&& f) {
  if (n == 0) return;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, n, kRowGrain),
      [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end()); },
      tbb::simple_partitioner());
}

/// The sum of f(begin, end) -> T over fixed chunks of [0, n), added in chunk order.
template <class T, class F>
T sum_rows(std::size_t n, F&& f) {
  const std::size_t chunks = (n + kSumChunk - 1) / kSumChunk;
  std::vector<T> partial(chunks);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    const std::size_t b = c * kSumChunk;
    partial[c] = f(b, b + kSumChunk < n ? b + kSumChunk : n);
  });
  T total{};
  for (const T& p : partial) total = total + p;
  return total;
}

}  // namespace htmsph
