// Whole steps and each step node alone, as users run them: a scene (text below) read by the
// engine's scene parser, built by Simulation and advanced by Simulation::run, so the figures
// include the step graph, the engine's node bodies, the constraints and the stability guards.
//
// The plate: a square lattice, side x side particles, dx = 0.2 m, support radius 3.015 dx
// (28 links per interior particle: 1.106 M links at 40,000 particles), cubic spline,
// corrected gradients, one material (a sandstone, E = 3.6 GPa), rollers on the left and
// bottom sides. Strengths are set high enough that no link breaks, so every step does the
// same work (the failure test of every pair included). The particles start with a random
// velocity, |v| <= 1e-4 m/s per component (fixed seed), so that every pair moves and the
// viscous term is evaluated as in a deforming body. Seepage and heat are explicit, every
// step, with every coupling term of [coupling] on (its default).
//
// Kinds (the physics switched on):
//   mechanics      mechanics + fracture: kick_drift, F, stress, link failure, momentum, kick
//   hm             the same with seepage
//   tm             the same with heat
//   htm            the same with seepage and heat
//   ht             seepage and heat without mechanics (a transient stage)
//   mechanics_float, htm_float
//                  mechanics and htm with discretisation.link_precision = "float" (the F and
//                  momentum loops read W, dWx, dWy in float)
//   mechanics_hourglass, mechanics_hourglass_float
//                  mechanics (and with float links) with [mechanics] hourglass = 1.0, as
//                  smd/tlsph's force has hourglass control (bench/peers)
// Each whole-step benchmark is step/KIND/side:S/threads:T; each node alone (taken from the
// htm scene) is node/NAME/side:S/threads:T: the node's body called on its own between two
// steps of a running simulation (all nodes of one size and thread count are measured in one
// simulation, interleaved round by round). The smoke variants (side 20, a few steps) are
// what CTest runs (`--benchmark_filter=/smoke`).
//
// Timing: the run's after_step hook takes a clock reading after every step; a step's time
// is the interval between two readings (the step, its guards, and no frame: the first frame
// is written before the timed steps and the last step, which writes the final frame, is not
// timed). Google Benchmark gets these as manual times, one iteration per step; the
// iterations are fixed per size (--steps=N overrides them).
//
// Counters: particles, links, link-updates/s (links x steps / time), particle-steps/s,
// bytes_per_step (bench/layout.hpp: every array element a step reads or writes, once), B/s
// (bytes_per_step x steps / time), setup_s (scene to a simulation ready to run: particles,
// links, graph), fastest_s (the fastest timed step: on a shared machine the least disturbed
// figure), cpu_s (process CPU time per step, all threads: with one thread the work itself,
// less inflated by other processes than the wall time; with more, idle TBB workers spinning
// count too).
//
// Extra flags (among the Google Benchmark ones): --steps=N (timed steps per benchmark),
// --threads=LIST (comma-separated thread counts; default 1 and the machine's cores).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <time.h>
#include <tuple>
#include <unistd.h>
#include <utility>
#include <vector>

#include "bench/layout.hpp"
#include "engine/graph/step_graph.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/assemble.hpp"
#include "engine/sim/simulation.hpp"

namespace htmsph {
namespace {

using Clock = std::chrono::steady_clock;

/// Process CPU time (s), all threads.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
constexpr double kDx = 0.2;  // m
constexpr std::uint64_t kSeed = 20261215;
constexpr double kVelocity = 1e-4;  // m/s, the largest initial velocity component

enum class Kind { mechanics, hm, tm, htm, ht };

struct KindInfo {
  Kind kind;
  const char* name;
  bench::StepTerms terms;
};

const std::vector<KindInfo>& kinds() {
  static const std::vector<KindInfo> k{
      {Kind::mechanics, "mechanics", {true, true, false, false, false}},
      {Kind::hm, "hm", {true, true, true, false, false}},
      {Kind::tm, "tm", {true, true, false, true, false}},
      {Kind::htm, "htm", {true, true, true, true, false}},
      {Kind::ht, "ht", {false, false, true, true, false}},
      {Kind::mechanics, "mechanics_float", {true, true, false, false, false, true}},
      // with hourglass control, as smd/tlsph's force has it (bench/peers)
      {Kind::mechanics, "mechanics_hourglass", {true, true, false, false, true}},
      {Kind::mechanics, "mechanics_hourglass_float", {true, true, false, false, true, true}},
      {Kind::htm, "htm_float", {true, true, true, true, false, true}},
  };
  return k;
}

/// The scene of a kind at side x side particles, `steps` steps in one stage.
std::string scene_text(const KindInfo& k, long side, long steps) {
  const bench::StepTerms& t = k.terms;
  std::ostringstream s;
  s << "title = \"benchmark plate: " << k.name << ", " << side << " x " << side << "\"\n"
    << "seed = 1\n"
    << "[domain]\norigin = [0.0, 0.0]\nwidth = \"" << static_cast<double>(side) * kDx
    << " m\"\nheight = \"" << static_cast<double>(side) * kDx << " m\"\n"
    << "[discretisation]\nspacing = \"" << kDx << " m\"\nlattice = \"square\"\n"
    << "kernel = \"cubic_spline\"\nsupport_factor = 3.015\ngradient_correction = true\n"
    << "link_precision = \"" << (t.float_links ? "float" : "double") << "\"\n"
    << "thickness = \"1 m\"\n"
    << "[materials.rock]\ndensity = \"2600 kg/m^3\"\nyoungs_modulus = \"3.6 GPa\"\n"
    << "poisson_ratio = 0.3\nporosity = 0.1\nbiot_coefficient = 1.0\n"
    << "thermal_expansion = \"5e-6 1/K\"\ntensile_strength = \"20 MPa\"\n"
    << "cohesion = \"40 MPa\"\nfriction_angle = \"30 deg\"\n"
    << "hydraulic_conductivity = \"3.0e-9 m/s\"\nthermal_conductivity = \"2.78 W/(m K)\"\n"
    << "specific_heat = \"840 J/(kg K)\"\nwater_density = \"1000 kg/m^3\"\n"
    << "water_compressibility = \"4.4e-10 1/Pa\"\n"
    << "water_thermal_conductivity = \"0.6 W/(m K)\"\nwater_specific_heat = \"4200 J/(kg K)\"\n"
    << "[physics]\nmechanics = " << (t.mechanics ? "true" : "false")
    << "\nfracture = " << (t.fracture ? "true" : "false")
    << "\nseepage = " << (t.seepage ? "true" : "false")
    << "\nheat = " << (t.heat ? "true" : "false") << "\ngravity = [0.0, 0.0]\n";
  if (t.hourglass) s << "[mechanics]\nhourglass = 1.0\n";  // the roadway scenes' gamma
  if (t.seepage) s << "[seepage]\nmethod = \"explicit\"\n";
  if (t.heat) s << "[heat]\nmethod = \"explicit\"\n";
  s << "[initial]\n";
  if (t.seepage) s << "pore_pressure = \"0.5 MPa\"\n";
  if (t.heat) s << "temperature = \"50 degC\"\n";
  if (t.mechanics) {
    s << "[[boundary]]\nregion = \"left\"\nfield = \"normal_displacement\"\nvalue = 0.0\n"
      << "[[boundary]]\nregion = \"bottom\"\nfield = \"normal_displacement\"\nvalue = 0.0\n";
  }
  if (t.seepage) {
    s << "[[boundary]]\nregion = \"left\"\nfield = \"pore_pressure\"\nvalue = \"1 MPa\"\n"
      << "[[boundary]]\nregion = \"right\"\nfield = \"pore_pressure\"\nvalue = \"0 MPa\"\n";
  }
  if (t.heat) {
    s << "[[boundary]]\nregion = \"left\"\nfield = \"temperature\"\nvalue = \"20 degC\"\n";
  }
  s << "[[stage]]\nname = \"run\"\nkind = \"" << (t.mechanics ? "loading" : "transient")
    << "\"\nsteps = " << steps << "\ncfl = 0.5\noutput_every = 100000000\n"
    << "[output]\nfields = [\"" << (t.mechanics ? "u" : "T") << "\"]\nxdmf = false\n";
  return s.str();
}

/// A result directory of its own, removed at the end.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("htmsph-bench-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct Built {
  std::unique_ptr<Simulation> sim;
  double setup_s = 0;
  std::size_t particles = 0;
  std::size_t links = 0;
};

Built build(const KindInfo& k, long side, long steps) {
  Built b;
  const auto t0 = Clock::now();
  Scene scene = parse_scene(scene_text(k, side, steps), std::string("bench:") + k.name);
  b.sim = std::make_unique<Simulation>(std::move(scene));
  b.setup_s = std::chrono::duration<double>(Clock::now() - t0).count();
  Particles& p = b.sim->mutable_state().particles;
  b.particles = p.n;
  b.links = b.sim->state().links.neighbour.size();
  if (k.terms.mechanics) {
    std::mt19937_64 rng(kSeed);
    std::uniform_real_distribution<double> v(-kVelocity, kVelocity);
    for (std::size_t i = 0; i < p.n; ++i) {
      p.vx[i] = v(rng);
      p.vy[i] = v(rng);
    }
  }
  return b;
}

struct Measured {
  std::vector<double> seconds;  // per timed step (or node call)
  std::vector<double> cpu;      // process CPU seconds of each, all threads
  double setup_s = 0;
  std::size_t particles = 0;
  std::size_t links = 0;
};

constexpr long kWarmup = 2;  // untimed steps before the timed ones

/// Every step must have done the same work: a broken link would change it.
void check_no_breaks(const Simulation& sim) {
  const auto& intact = sim.state().links.intact;
  const auto broken = static_cast<std::size_t>(std::count(intact.begin(), intact.end(), 0));
  if (broken != 0) {
    throw std::runtime_error(std::to_string(broken) +
                             " links broke during the benchmark: raise the strengths");
  }
}

/// `steps` timed steps of the kind's scene.
Measured measure_steps(const KindInfo& k, long side, int threads, long steps) {
  // warm-up steps, then `steps` timed intervals, then the last step (the final frame).
  Built b = build(k, side, kWarmup + steps + 1);
  TempDir dir;
  std::vector<Clock::time_point> marks;
  std::vector<double> cpu_marks;
  marks.reserve(static_cast<std::size_t>(kWarmup + steps + 2));
  cpu_marks.reserve(marks.capacity());
  RunOptions o;
  o.out_dir = dir.path();
  o.threads = threads;
  o.after_step = [&marks, &cpu_marks] {
    marks.push_back(Clock::now());
    cpu_marks.push_back(cpu_seconds());
  };
  b.sim->run(o);
  check_no_breaks(*b.sim);
  Measured m;
  m.setup_s = b.setup_s;
  m.particles = b.particles;
  m.links = b.links;
  for (long s = kWarmup; s < kWarmup + steps; ++s) {
    const auto i = static_cast<std::size_t>(s);
    m.seconds.push_back(std::chrono::duration<double>(marks[i] - marks[i - 1]).count());
    m.cpu.push_back(cpu_marks[i] - cpu_marks[i - 1]);
  }
  return m;
}

/// The nodes measured alone (the htm scene's graph, without the clock).
const std::vector<std::string>& node_names() {
  static const std::vector<std::string> names{"kick_drift", "deformation_gradient", "stress",
                                              "link_failure", "momentum", "kick",
                                              "seepage", "heat"};
  return names;
}

bench::NodeBytes node_bytes(const std::string& name, const bench::StepTerms& t) {
  if (name == "kick_drift") return bench::kick_drift_bytes();
  if (name == "deformation_gradient") return bench::deformation_gradient_bytes(t);
  if (name == "stress") return bench::stress_bytes(t);
  if (name == "link_failure") return bench::link_failure_bytes();
  if (name == "momentum") return bench::momentum_bytes(t);
  if (name == "kick") return bench::kick_bytes();
  if (name == "seepage") return bench::seepage_bytes(t);
  if (name == "heat") return bench::heat_bytes(t);
  throw std::logic_error("no byte count for node " + name);
}

/// Every node of node_names() called `calls` times, round by round, between the warm-up
/// steps and the last step of a running htm simulation.
std::map<std::string, Measured> measure_nodes(long side, int threads, long calls) {
  const KindInfo& k = kinds()[3];  // htm
  Built b = build(k, side, kWarmup + 1);
  TempDir dir;
  Simulation& sim = *b.sim;
  std::map<std::string, Measured> out;
  std::vector<const KernelNode*> nodes;
  for (const std::string& name : node_names()) {
    const KernelNode* found = nullptr;
    for (const KernelNode& node : sim.graph().nodes())
      if (node.name == name) found = &node;
    if (!found) throw std::logic_error("the htm step has no node " + name);
    nodes.push_back(found);
  }
  long seen = 0;
  double last_time = 0;
  RunOptions o;
  o.out_dir = dir.path();
  o.threads = threads;
  o.after_step = [&] {
    const SimState& st = sim.state();
    ++seen;
    if (seen == kWarmup) {
      const StepContext ctx{st.step, st.time, st.time - last_time, stage_physics(sim.scene(), 0)};
      for (long r = 0; r < calls; ++r) {
        for (std::size_t n = 0; n < nodes.size(); ++n) {
          const double c0 = cpu_seconds();
          const auto t0 = Clock::now();
          nodes[n]->run(ctx);
          Measured& m = out[node_names()[n]];
          m.seconds.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
          m.cpu.push_back(cpu_seconds() - c0);
        }
      }
    }
    last_time = st.time;
  };
  sim.run(o);
  check_no_breaks(sim);
  for (auto& [name, m] : out) {
    m.setup_s = b.setup_s;
    m.particles = b.particles;
    m.links = b.links;
  }
  return out;
}

void report(benchmark::State& state, const Measured& m, const bench::NodeBytes& bytes) {
  using benchmark::Counter;
  std::size_t i = 0;
  for (auto _ : state) {
    state.SetIterationTime(m.seconds[i % m.seconds.size()]);
    ++i;
  }
  const auto n = static_cast<double>(m.particles);
  const auto L = static_cast<double>(m.links);
  state.counters["particles"] = n;
  state.counters["links"] = L;
  state.counters["link-updates/s"] = Counter(L, Counter::kIsIterationInvariantRate);
  state.counters["particle-steps/s"] = Counter(n, Counter::kIsIterationInvariantRate);
  state.counters["bytes_per_step"] = bytes.total(n, L);
  state.counters["B/s"] = Counter(bytes.total(n, L), Counter::kIsIterationInvariantRate);
  state.counters["setup_s"] = m.setup_s;
  double cpu = 0;
  for (const double c : m.cpu) cpu += c;
  state.counters["cpu_s"] = m.cpu.empty() ? 0.0 : cpu / static_cast<double>(m.cpu.size());
  state.counters["fastest_s"] = *std::min_element(m.seconds.begin(), m.seconds.end());
}

void step_bench(benchmark::State& state, const KindInfo& k, long side, int threads,
                long steps) {
  Measured m;
  try {
    m = measure_steps(k, side, threads, steps);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  report(state, m, bench::step_bytes(k.terms));
}

/// The node measurements of one size and thread count, shared by that size's node
/// benchmarks: each node's figures are used once, then a new simulation measures again
/// (so --benchmark_repetitions repeats the measurement).
void node_bench(benchmark::State& state, const std::string& name, long side, int threads,
                long calls) {
  static std::map<std::tuple<long, int, long>, std::map<std::string, Measured>> cache;
  auto& slot = cache[{side, threads, calls}];
  if (slot.find(name) == slot.end()) {
    try {
      slot = measure_nodes(side, threads, calls);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return;
    }
  }
  const Measured m = slot.at(name);
  slot.erase(name);
  report(state, m, node_bytes(name, kinds()[3].terms));
}

struct Size {
  long side;
  long steps;  // timed steps (node calls) per benchmark
  const char* label;
};

}  // namespace
}  // namespace htmsph

int main(int argc, char** argv) {
  using namespace htmsph;
  long steps_override = 0;
  std::vector<int> threads;
  std::vector<char*> rest{argv[0]};
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    try {
      if (arg.rfind("--steps=", 0) == 0) {
        steps_override = std::stol(arg.substr(8));
        if (steps_override < 1) throw std::invalid_argument("");
        continue;
      }
      if (arg.rfind("--threads=", 0) == 0) {
        std::stringstream list(arg.substr(10));
        std::string item;
        while (std::getline(list, item, ',')) {
          const int t = std::stoi(item);
          if (t < 1) throw std::invalid_argument("");
          threads.push_back(t);
        }
        continue;
      }
    } catch (const std::exception&) {
      std::fprintf(stderr,
                   "bench_steps: bad value in '%s'; allowed: --steps=N (N >= 1), "
                   "--threads=T[,T...] (each >= 1)\n",
                   arg.c_str());
      return 2;
    }
    rest.push_back(argv[a]);
  }
  if (threads.empty()) {
    threads.push_back(1);
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (cores > 1) threads.push_back(cores);
  }
  const std::vector<Size> sizes{{20, 5, "smoke"},
                                {100, 40, "side:100"},
                                {200, 20, "side:200"},
                                {400, 10, "side:400"},
                                {1000, 4, "side:1000"}};
  for (const Size& size : sizes) {
    const bool smoke = size.side == 20;
    const long steps = steps_override > 0 && !smoke ? steps_override : size.steps;
    const std::vector<int> ts = smoke ? std::vector<int>{threads.back()} : threads;
    for (const int t : ts) {
      const std::string suffix =
          std::string("/") + size.label + "/threads:" + std::to_string(t);
      for (const KindInfo& k : kinds()) {
        benchmark::RegisterBenchmark(("step/" + std::string(k.name) + suffix).c_str(),
                                     [&k, size, t, steps](benchmark::State& s) {
                                       step_bench(s, k, size.side, t, steps);
                                     })
            ->Iterations(steps)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
      }
      for (const std::string& name : node_names()) {
        benchmark::RegisterBenchmark(("node/" + name + suffix).c_str(),
                                     [name, size, t, steps](benchmark::State& s) {
                                       node_bench(s, name, size.side, t, steps);
                                     })
            ->Iterations(steps)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
      }
    }
  }
  int bargc = static_cast<int>(rest.size());
  benchmark::Initialize(&bargc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(bargc, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
