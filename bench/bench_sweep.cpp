// Throughput of a sweep of small cases: cases per minute on this machine, with and without
// link reuse (docs/SWEEP.md). Each iteration runs a whole sweep into a fresh folder with
// run_sweep, as `htmsph sweep` does: one htmsph process per case (the htmsph binary of this
// build, or $HTMSPH), as many cases at a time as cores, one thread each.
//
// The case: an elastic block under a top traction (the block of tests/test_sweep.cpp, 1 m x
// 0.5 m) at spacing dx, 20 loading steps (or 1,000: the small cases of a study, about 2,500
// particles at dx = 14 mm, for which the target is 60 cases a minute on 2 cores), one frame
// at the end; the cases differ in the
// rock's Poisson ratio only, so with reuse the first case builds the links and the others
// read them. Counters: cases_per_min (wall), particles, links_share (the fraction of a
// case's wall time its links took when built, from the cases' logs). Beside it, in one
// process on one thread: build_links against reading the same links from a cache file, on
// square lattices of 70^2, 141^2 and 316^2 particles (5e3, 2e4, 1e5).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "engine/links/links.hpp"
#include "engine/sweep/files.hpp"
#include "engine/sweep/link_cache.hpp"
#include "engine/sweep/sweep_file.hpp"
#include "engine/sweep/sweep_run.hpp"

namespace fs = std::filesystem;
using namespace htmsph::sweep;

namespace {

std::string block_scene(double dx, int steps) {
  std::ostringstream s;
  s.precision(17);
  s << "title = \"sweep throughput block\"\n"
       "[domain]\nwidth = \"1 m\"\nheight = \"0.5 m\"\n"
       "[discretisation]\nspacing = \""
    << dx
    << " m\"\n"
       "[materials.rock]\ndensity = 2600\nyoungs_modulus = \"3.6 GPa\"\npoisson_ratio = 0.3\n"
       "[physics]\nmechanics = true\n"
       "[[boundary]]\nregion = \"bottom\"\nfield = \"normal_displacement\"\nvalue = 0\n"
       "[[boundary]]\nregion = \"top\"\nfield = \"traction_y\"\nvalue = \"1 MPa\"\n"
       "[[stage]]\nname = \"load\"\nkind = \"loading\"\nsteps = "
    << steps << "\nviscous_damping = \"2000 1/s\"\n"
    << "[output]\nevery = " << steps << "\n";
  return s.str();
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

/// Seconds a case's log says its links took ("links: built ... in S s"); 0 when none.
double link_seconds(const fs::path& log) {
  std::string text;
  if (!read_text(log, text)) return 0;
  const std::size_t at = text.find("links: built");
  if (at == std::string::npos) return 0;
  const std::size_t in = text.find(" in ", at);
  return in == std::string::npos ? 0 : std::stod(text.substr(in + 4));
}

/// The htmsph binary that runs the cases: $HTMSPH, else the one of this build (BUILD/htmsph
/// beside BUILD/bench/bench_sweep).
fs::path htmsph_binary() {
  if (const char* env = std::getenv("HTMSPH"); env && *env) return env;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("htmsph") : self.parent_path().parent_path() / "htmsph";
}

void sweep_throughput(benchmark::State& state) {
  const bool reuse = state.range(0) != 0;
  const double dx = static_cast<double>(state.range(1)) * 1e-3;
  const int count = static_cast<int>(state.range(2));
  const int steps = static_cast<int>(state.range(3));
  const fs::path dir = fs::temp_directory_path() / ("htmsph_bench_sweep_" + std::to_string(state.range(0)) + "_" +
                                                    std::to_string(state.range(1)) + "_" + std::to_string(count) +
                                                    "_" + std::to_string(steps));
  fs::remove_all(dir);
  fs::create_directories(dir);
  write(dir / "base.toml", block_scene(dx, steps));
  std::ostringstream sweep;
  sweep << "scene = \"base.toml\"\n[[axis]]\nkey = \"materials.rock.poisson_ratio\"\n"
        << "range = { start = 0.2, stop = 0.3, count = " << count << " }\n";
  write(dir / "sweep.toml", sweep.str());
  SweepSpec spec = load_sweep(dir / "sweep.toml");
  std::vector<Case> cases = expand_cases(spec);
  resolve_cases(spec, cases);
  SweepOptions opt;
  opt.executable = htmsph_binary();
  if (!fs::exists(opt.executable)) {
    state.SkipWithError(("no htmsph binary at " + opt.executable.string() + " (build the htmsph target, or set HTMSPH)").c_str());
    return;
  }
  opt.threads = 1;
  opt.link_reuse = reuse;
  double wall = 0, links = 0, case_wall = 0;
  for (auto _ : state) {
    opt.out_dir = dir / "out";
    fs::remove_all(opt.out_dir);
    const SweepReport r = run_sweep(spec, cases, opt);
    if (r.done != cases.size()) state.SkipWithError("a case did not finish");
    wall += r.wall_seconds;
    for (const Case& c : cases) {
      const double l = link_seconds(opt.out_dir / "cases" / c.id / "log.txt");
      if (l > 0) {
        links += l;
        case_wall += r.records[c.index].wall_s;
      }
    }
  }
  state.counters["cases_per_min"] = wall > 0 ? static_cast<double>(count) * static_cast<double>(state.iterations()) * 60.0 / wall : 0;
  state.counters["links_share"] = case_wall > 0 ? links / case_wall : 0;
  std::string text;
  read_text(dir / "out/cases/0000/log.txt", text);
  const std::size_t p = text.find(": ", text.find("htmsph "));
  state.counters["particles"] = p == std::string::npos ? 0 : std::stod(text.substr(p + 2));
  state.SetLabel(reuse ? "link reuse" : "no link reuse");
  fs::remove_all(dir);
}

/// The square lattice of `side` x `side` particles at dx = 0.005 m, support 3.015 dx (28 links
/// per interior particle, as bench_links), corrected gradients.
struct Lattice {
  std::vector<double> X, Y, area;
  htmsph::LinkOptions options{htmsph::SphKernel{htmsph::KernelShape::cubic_spline, 3.015 * 0.005}, true, {}, false};
  explicit Lattice(int side) {
    for (int j = 0; j < side; ++j) {
      for (int i = 0; i < side; ++i) {
        X.push_back(0.005 * i);
        Y.push_back(0.005 * j);
        area.push_back(0.005 * 0.005);
      }
    }
  }
};

/// What a case without reuse spends on its links (one thread, as sweep cases run).
void links_build(benchmark::State& state) {
  const Lattice l(static_cast<int>(state.range(0)));
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  std::size_t links = 0;
  for (auto _ : state) {
    const htmsph::Links built = htmsph::build_links(l.X, l.Y, l.area, l.options);
    links = built.size();
    benchmark::DoNotOptimize(built.W.data());
  }
  state.counters["links"] = static_cast<double>(links);
}

/// What a case with reuse spends instead: the key, the file read, checked and unpacked.
void links_read_from_cache(benchmark::State& state) {
  const Lattice l(static_cast<int>(state.range(0)));
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const fs::path dir = fs::temp_directory_path() / ("htmsph_bench_link_cache_" + std::to_string(state.range(0)));
  fs::remove_all(dir);
  htmsph::sweep::LinkCacheUse use;
  cached_links(dir, l.X, l.Y, l.area, l.options, &use);  // written once
  for (auto _ : state) {
    const htmsph::Links read = cached_links(dir, l.X, l.Y, l.area, l.options, &use);
    if (use.built) state.SkipWithError("the cache file was not taken");
    benchmark::DoNotOptimize(read.W.data());
  }
  std::error_code ec;
  state.counters["file_MB"] = static_cast<double>(fs::file_size(use.file, ec)) / 1e6;
  fs::remove_all(dir);
}

}  // namespace

BENCHMARK(links_build)->ArgName("side")->Arg(70)->Arg(141)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(links_read_from_cache)->ArgName("side")->Arg(70)->Arg(141)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(links_read_from_cache)->Name("links_read_from_cache/smoke")->Arg(20)->Iterations(2);

// {reuse, dx (mm), cases, steps}: 5,000 and 20,000 particles, 8 cases of 20 steps; 2,485
// particles, 16 cases of 1,000 steps.
BENCHMARK(sweep_throughput)
    ->ArgNames({"reuse", "dx_mm", "cases", "steps"})
    ->Args({0, 10, 8, 20})
    ->Args({1, 10, 8, 20})
    ->Args({0, 5, 8, 20})
    ->Args({1, 5, 8, 20})
    ->Args({0, 14, 16, 1000})
    ->Args({1, 14, 16, 1000})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
// CTest smoke run (--benchmark_filter=/smoke): 200 particles, 2 cases.
BENCHMARK(sweep_throughput)
    ->Name("sweep_throughput/smoke")
    ->ArgNames({"reuse", "dx_mm", "cases", "steps"})
    ->Args({1, 50, 2, 20})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

BENCHMARK_MAIN();
