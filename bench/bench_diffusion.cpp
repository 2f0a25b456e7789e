// The diffusion operator shared by heat and seepage (kernels/diffusion.hpp, the link
// Laplacian of the paper's Eq. 18) and the CG of engine/sim/diffusion_solve.hpp, on a square
// lattice: dx = 0.01 m, support radius delta = 3.015 dx (about 28 links per interior
// particle), cubic spline, raw kernel gradient (the heat default), lambda = 1 W/(m K),
// rho c = 1 J/(m^3 K) (a = 1 m^2/s), thickness 1 m; the left column held at 1, the right
// column at 0 (Dirichlet rows), every other side insulated; a smooth start field. Three
// operations, each over the engine's for_rows under a tbb::global_control thread limit:
//   explicit_step    one forward-Euler step at the stable limit dx^2 / (4 a), on the widest
//                    run-time SIMD path (kernels/simd.hpp); explicit_step_sse2 on SSE2;
//                    explicit_step_scalar the scalar reference (every path the same bits)
//   implicit_solve   one backward-Euler solve, dt = 100 x the explicit limit, from the start
//                    field, CG to 1e-10 (the [heat] tolerance default)
//   steady_solve     the steady state from the start field, CG to 1e-10
//   *_two_level      the same solves with the two-level preconditioner (the engine's
//                    default solver = "cg"); the plain ones are Jacobi alone ("cg_jacobi")
//   implicit_steps_two_level  backward-Euler steps one after another (dt as above), each
//                    solve started from the latest step's change, as the engine's implicit
//                    heat steps run: the cost of a CG solve per implicit step
// Counters (rates over wall time, all benchmarks UseRealTime):
//   unknowns            particles (Dirichlet rows included)
//   time/unknown        seconds per unknown per call (the console prints ns, us)
//   cg_iterations       CG iterations per solve
//   time/unknown/iter   seconds per unknown per CG iteration: the cost of one matrix-free
//                       apply plus the vector updates and three dot products
//   time/link           seconds per link per call (explicit step) or per iteration (solves)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "kernels/simd.hpp"
#include "bench/bench_support.hpp"
#include "engine/links/links.hpp"
#include "engine/sim/diffusion_solve.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/diffusion.hpp"

namespace htmsph {
namespace {

constexpr double kDx = 0.01;              // m
constexpr double kSupport = 3.015 * kDx;  // m
constexpr double kThickness = 1.0;        // m
constexpr double kTolerance = 1e-10;      // CG: |r| <= tolerance |b|

struct Problem {
  std::size_t n = 0;
  std::vector<double> X, Y, area, volume, capacity, conductivity, radial, source, start;
  std::vector<std::uint8_t> fixed;
  Links links;
  double dt_explicit = 0;  // s, dx^2 / (4 a)

  [[nodiscard]] DiffusionOperator op() const {
    return {cspan(links.offsets), cspan(links.neighbour), cspan(links.intact), cspan(radial), cspan(area),
            cspan(conductivity), {}, LinkMean::arithmetic};
  }
};

std::unique_ptr<Problem> make_problem(long side) {
  auto p = std::make_unique<Problem>();
  const auto n = static_cast<std::size_t>(side * side);
  p->n = n;
  bench::SquareLattice lattice = bench::square_lattice(side, kDx);
  p->X = std::move(lattice.X);
  p->Y = std::move(lattice.Y);
  p->area = std::move(lattice.area);
  p->volume.assign(n, kDx * kDx * kThickness);
  p->capacity.assign(n, kDx * kDx * kThickness);  // rho c V, rho c = 1
  p->conductivity.assign(n, 1.0);
  p->source.assign(n, 0.0);
  p->fixed.assign(n, 0);
  p->start.resize(n);
  const double L = static_cast<double>(side - 1) * kDx;
  for (std::size_t i = 0; i < n; ++i) {
    const long col = static_cast<long>(i) % side;
    if (col == 0 || col == side - 1) p->fixed[i] = 1;
    p->start[i] = col == 0 ? 1.0 : (col == side - 1 ? 0.0 : 0.5 + 0.3 * std::sin(7 * p->Y[i] / L));
  }
  LinkOptions options;
  options.kernel = SphKernel{KernelShape::cubic_spline, kSupport};
  options.gradient_correction = false;
  p->links = build_links(p->X, p->Y, p->area, options);
  p->radial.resize(p->links.size());
  radial_factors(cspan(p->links.offsets), cspan(p->links.neighbour), cspan(p->X), cspan(p->Y),
                 options.kernel, mspan(p->radial), 0, n);
  p->dt_explicit = kDx * kDx / 4.0;
  return p;
}

Problem& problem(long side) { return bench::cached_problem(side, make_problem); }

void set_counters(benchmark::State& state, const Problem& p, double iterations) {
  using benchmark::Counter;
  const auto n = static_cast<double>(p.n);
  const auto L = static_cast<double>(p.links.size());
  const double per = std::max(1.0, iterations);
  state.counters["unknowns"] = n;
  state.counters["links"] = L;
  state.counters["time/unknown"] =
      Counter(n, Counter::kIsIterationInvariantRate | Counter::kInvert);
  if (iterations > 0) {
    state.counters["cg_iterations"] = iterations;
    state.counters["time/unknown/iter"] =
        Counter(n * per, Counter::kIsIterationInvariantRate | Counter::kInvert);
  }
  state.counters["time/link"] =
      Counter(L * per, Counter::kIsIterationInvariantRate | Counter::kInvert);
}

// range(0): lattice side; range(1): threads.
// The explicit step as the engine runs it: the neighbours' records (pack_diffusion), then the
// SIMD link sums; reference: the scalar loop without records.
void explicit_step_run(benchmark::State& state, bool reference) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  const DiffusionOperator op = p.op();
  std::vector<double> phi = p.start, next(p.n, 0.0);
  std::vector<double> storage;
  const std::span<double> records = aligned_records(storage, 4 * p.n);
  for (auto _ : state) {
    if (!reference) {
      for_rows(p.n, [&](std::size_t b, std::size_t e) { pack_diffusion(op, cspan(phi), records, b, e); });
    }
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      if (reference) {
        diffusion_explicit_reference(op, cspan(phi), cspan(p.volume), cspan(p.capacity), cspan(p.source),
                                     cspan(p.fixed), p.dt_explicit, mspan(next), b, e);
      } else {
        diffusion_explicit(op, cspan(phi), cspan(p.volume), cspan(p.capacity), cspan(p.source), cspan(p.fixed),
                           p.dt_explicit, mspan(next), b, e, records);
      }
    });
    phi.swap(next);
    benchmark::ClobberMemory();
  }
  set_counters(state, p, 0);
}
void explicit_step_bench(benchmark::State& state) { explicit_step_run(state, false); }
void explicit_step_scalar_bench(benchmark::State& state) { explicit_step_run(state, true); }
void explicit_step_sse2_bench(benchmark::State& state) {
  const auto& paths = simd_paths_available();
  if (std::find(paths.begin(), paths.end(), SimdPath::sse2) == paths.end()) {
    state.SkipWithError("no sse2 path in this build");
    return;
  }
  const SimdPathScope scope(SimdPath::sse2);
  explicit_step_run(state, false);
}

// One solve per benchmark iteration from the start field (the copy is outside the timing).
void solve_bench(benchmark::State& state, bool steady, bool two_level = false) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  const DiffusionOperator op = p.op();
  const double dt = 100 * p.dt_explicit;
  std::vector<double> diag(p.n, 0.0);
  if (!steady) {
    for (std::size_t i = 0; i < p.n; ++i) diag[i] = p.capacity[i] / dt;
  }
  const DiffusionSystem sys{op, cspan(p.volume), cspan(diag), cspan(p.fixed)};
  DiffusionScratch scratch;
  // the two-level preconditioner of the engine's default solver = "cg" (cells of 4 x 4
  // spacings); without it Jacobi alone, solver = "cg_jacobi"
  if (two_level) set_coarse_grid(scratch, cspan(p.X), cspan(p.Y), kDx);
  std::vector<double> x;
  std::int64_t iterations = 0;
  bool converged = true;
  for (auto _ : state) {
    state.PauseTiming();
    x = p.start;
    state.ResumeTiming();
    const DiffusionSolveResult r = solve_diffusion_system(sys, mspan(x), cspan(p.source), kTolerance,
                                                          scratch);
    iterations = r.iterations;
    converged = converged && r.converged;
    benchmark::ClobberMemory();
  }
  if (!converged) state.SkipWithError("CG did not converge");
  set_counters(state, p, static_cast<double>(iterations));
}
// Implicit steps one after another, as the engine's implicit heat runs them: each solve
// starts from the latest step's change (solve_diffusion_system with dt), the field evolving
// from the start field; ten steps before the timing so that the start guess is warm.
void implicit_steps_bench(benchmark::State& state) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  const DiffusionOperator op = p.op();
  const double dt = 100 * p.dt_explicit;
  std::vector<double> diag(p.n, 0.0);
  for (std::size_t i = 0; i < p.n; ++i) diag[i] = p.capacity[i] / dt;
  const DiffusionSystem sys{op, cspan(p.volume), cspan(diag), cspan(p.fixed)};
  DiffusionScratch scratch;
  set_coarse_grid(scratch, cspan(p.X), cspan(p.Y), kDx);
  std::vector<double> x = p.start;
  bool converged = true;
  for (int s = 0; s < 10; ++s) {
    converged = converged && solve_diffusion_system(sys, mspan(x), cspan(p.source), kTolerance,
                                                    scratch, dt).converged;
  }
  std::int64_t iterations = 0, steps = 0;
  for (auto _ : state) {
    const DiffusionSolveResult r = solve_diffusion_system(sys, mspan(x), cspan(p.source),
                                                          kTolerance, scratch, dt);
    iterations += r.iterations;
    ++steps;
    converged = converged && r.converged;
    benchmark::ClobberMemory();
  }
  if (!converged) state.SkipWithError("CG did not converge");
  set_counters(state, p, steps > 0 ? static_cast<double>(iterations) / static_cast<double>(steps) : 0.0);
}
void implicit_solve_bench(benchmark::State& state) { solve_bench(state, false); }
void steady_solve_bench(benchmark::State& state) { solve_bench(state, true); }
void implicit_two_level_bench(benchmark::State& state) { solve_bench(state, false, true); }
void steady_two_level_bench(benchmark::State& state) { solve_bench(state, true, true); }

constexpr long k10k = 100, k40k = 200, k160k = 400, kSmoke = 30;

void size_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"side", "threads"})
      ->Args({k10k, 1})->Args({k10k, 2})->Args({k40k, 1})->Args({k40k, 2})
      ->Args({k160k, 1})->Args({k160k, 2})
      ->UseRealTime()->ComputeStatistics("min", bench::fastest);
}
void smoke_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"side", "threads"})->Args({kSmoke, 2})->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
}

BENCHMARK(explicit_step_scalar_bench)->Name("explicit_step_scalar")->Apply(size_args)
    ->MinTime(0.3)->Unit(benchmark::kMicrosecond);
BENCHMARK(explicit_step_bench)->Name("explicit_step")->Apply(size_args)
    ->MinTime(0.3)->Unit(benchmark::kMicrosecond);
BENCHMARK(explicit_step_sse2_bench)->Name("explicit_step_sse2")->Apply(size_args)
    ->MinTime(0.3)->Unit(benchmark::kMicrosecond);
BENCHMARK(implicit_solve_bench)->Name("implicit_solve")->Apply(size_args)
    ->MinTime(0.3)->Unit(benchmark::kMillisecond);
// The steady solve at 160k takes seconds (CG iterations grow with the side): few iterations.
BENCHMARK(steady_solve_bench)->Name("steady_solve")->Apply(size_args)
    ->Iterations(2)->Unit(benchmark::kMillisecond);
BENCHMARK(implicit_two_level_bench)->Name("implicit_solve_two_level")->Apply(size_args)
    ->MinTime(0.3)->Unit(benchmark::kMillisecond);
BENCHMARK(steady_two_level_bench)->Name("steady_solve_two_level")->Apply(size_args)
    ->Iterations(2)->Unit(benchmark::kMillisecond);
BENCHMARK(implicit_steps_bench)->Name("implicit_steps_two_level")->Apply(size_args)
    ->MinTime(0.3)->Unit(benchmark::kMillisecond);

BENCHMARK(explicit_step_bench)->Name("explicit_step/smoke")->Apply(smoke_args);
BENCHMARK(implicit_solve_bench)->Name("implicit_solve/smoke")->Apply(smoke_args);
BENCHMARK(steady_solve_bench)->Name("steady_solve/smoke")->Apply(smoke_args);
BENCHMARK(steady_two_level_bench)->Name("steady_solve_two_level/smoke")->Apply(smoke_args);

}  // namespace
}  // namespace htmsph

int main(int argc, char** argv) {
  return htmsph::bench::run_benchmarks(
      argc, argv,
      {{"lattice", "square, dx 0.01 m, support 3.015 dx, cubic spline, raw kernel gradient"},
       {"problem", "a = 1 m^2/s, left column 1, right column 0, insulated top and "
                   "bottom; implicit dt = 100 x dx^2/(4a); CG tolerance 1e-10"}});
}
