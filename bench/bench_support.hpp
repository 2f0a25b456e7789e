#pragma once
// What the kernel benchmarks share: the square lattice of their plates, the thread limit
// of a benchmark, the fastest repetition as a statistic and the problems kept by size.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace htmsph::bench {

/// side x side points dx apart from the origin, row by row (as the engine discretises), and
/// their areas dx^2.
struct SquareLattice {
  std::vector<double> X, Y, area;
};

inline SquareLattice square_lattice(long side, double dx) {
  SquareLattice p;
  const auto n = static_cast<std::size_t>(side * side);
  p.X.reserve(n);
  p.Y.reserve(n);
  p.area.assign(n, dx * dx);
  for (long b = 0; b < side; ++b)
    for (long a = 0; a < side; ++a) {
      p.X.push_back(static_cast<double>(a) * dx);
      p.Y.push_back(static_cast<double>(b) * dx);
    }
  return p;
}

/// At most `threads` threads for oneTBB while the result lives.
inline std::unique_ptr<tbb::global_control> limit_threads(long threads) {
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               static_cast<std::size_t>(threads));
}

/// With --benchmark_repetitions: the fastest repetition too, the figure least disturbed by
/// the other work of a shared machine.
inline double fastest(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

/// One problem per lattice side, made by make(side) on first use and kept for the process.
template <class Problem>
Problem& cached_problem(long side, std::unique_ptr<Problem> (*make)(long)) {
  static std::map<long, std::unique_ptr<Problem>> cache;
  auto& slot = cache[side];
  if (!slot) slot = make(side);
  return *slot;
}

/// A benchmark program's main: the Google Benchmark flags, `context` (key, value) in the
/// report, every registered benchmark. Returns the exit code.
inline int run_benchmarks(int argc, char** argv,
                          std::initializer_list<std::pair<std::string, std::string>> context) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  for (const auto& [key, value] : context) benchmark::AddCustomContext(key, value);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace htmsph::bench
