// build_links on square lattices at delta = 3.015 dx (the paper's support), cubic spline,
// gradient correction on. Counters: particles/s, links/s (built per second of wall time)
// and the bytes of the result.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include "bench/bench_support.hpp"
#include "engine/links/links.hpp"

namespace htmsph {
namespace {

// range(0): lattice side; range(1): threads (0: as many as the machine has).
void build_links_square(benchmark::State& state) {
  const long side = state.range(0);
  const auto threads = state.range(1) > 0 ? bench::limit_threads(state.range(1)) : nullptr;
  const double dx = 0.08;  // m, as in the paper's roadway case
  const bench::SquareLattice p = bench::square_lattice(side, dx);
  LinkOptions options;
  options.kernel = SphKernel{KernelShape::cubic_spline, 3.015 * dx};
  options.gradient_correction = true;
  std::size_t links = 0, bytes = 0;
  // One untimed build first: on a VM the first touch of memory the process has never
  // used pays the host's page backing, once per process rather than once per build.
  benchmark::DoNotOptimize(build_links(p.X, p.Y, p.area, options).size());
  for (auto _ : state) {
    Links l = build_links(p.X, p.Y, p.area, options);
    links = l.size();
    bytes = l.bytes();
    benchmark::DoNotOptimize(l.dWx.data());
    benchmark::ClobberMemory();
  }
  const auto n = static_cast<double>(p.X.size());
  state.counters["particles"] = n;
  state.counters["links"] = static_cast<double>(links);
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["bytes_per_particle"] = static_cast<double>(bytes) / n;
  state.counters["particles/s"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["links/s"] =
      benchmark::Counter(static_cast<double>(links), benchmark::Counter::kIsIterationInvariantRate);
}

// side^2 = 1e4, 4e4, 2.5e5, 1e6 particles. Wall time (the build is threaded).
// One thread as well at 1e6: the per-core figure, and one that a shared machine disturbs less.
BENCHMARK(build_links_square)->ArgNames({"side", "threads"})
    ->Args({100, 0})->Args({200, 0})->Args({500, 0})->Args({1000, 0})->Args({1000, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
// CTest smoke run (--benchmark_filter=/smoke)
BENCHMARK(build_links_square)->Name("build_links/smoke")->ArgNames({"side", "threads"})
    ->Args({30, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace htmsph

BENCHMARK_MAIN();
