// The mechanics kernels (kernels/) on a square lattice of rock: dx = 0.2 m, support radius
// delta = 3.015 dx (about 28 links per interior particle), cubic spline, gradient correction
// on, E = 3.6 GPa, nu = 0.3, rho = 2600 kg/m^3, thickness 1 m; a small random displacement
// and velocity field (fixed seed). Each kernel alone, and a full velocity-Verlet mechanics
// step (kick + drift, F, stress, momentum, kick) run over row ranges with the engine's
// for_rows (engine/sim/parallel.hpp), under a tbb::global_control thread limit.
//
// momentum_* run the kernel's SIMD path, momentum_*_scalar its scalar reference
// (momentum_reference) on the same problem.
//
// Counters (rates over wall time, all benchmarks UseRealTime):
//   link-updates/s    links x iterations / time (for the per-particle kernels too, so that
//                     the parts of a step compare on one scale)
//   particle-steps/s  particles x iterations / time
//   time/link, time/particle   seconds (the console prints them as ns, us)
//   B/link            estimated memory traffic per link: every array element the kernel
//                     reads or writes counted once per call (per-particle arrays spread over
//                     the links), i.e. what a sweep must move at the least when the gathered
//                     neighbour values (j) hit cache. Write-allocate reads are not counted.
//   touched_B/link    every load and store the loop issues, the gathers of j counted per link
//   B/s               B/link x link-updates/s: the bandwidth that the first figure implies
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "bench/bench_support.hpp"
#include "engine/links/links.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/contact.hpp"
#include "kernels/deformation_gradient.hpp"
#include "kernels/integrate.hpp"
#include "kernels/momentum.hpp"
#include "kernels/stress.hpp"

namespace htmsph {
namespace {

constexpr double kDx = 0.2;               // m
constexpr double kSupport = 3.015 * kDx;  // m
constexpr double kYoungs = 3.6e9;         // Pa
constexpr double kPoisson = 0.3;
constexpr double kDensity = 2600;         // kg/m^3
constexpr double kThickness = 1.0;        // m
constexpr double kViscosityAlpha = 1.0;   // the scene default
constexpr double kHourglass = 1.0;        // gamma, when on
constexpr std::uint64_t kSeed = 20261214;

/// The fields a mechanics step reads and writes, as the engine's Particles holds them.
struct Fields {
  std::vector<double> ux, uy, vx, vy, fx, fy;
  std::vector<double> Fxx, Fxy, Fyx, Fyy;
  std::vector<double> sxx, syy, sxy, szz;
  std::vector<double> Pxx, Pxy, Pyx, Pyy;
  std::vector<double> Qxx, Qxy, Qyx, Qyy;  // P B, for the momentum kernel
};

struct Problem {
  long side = 0;
  std::size_t n = 0;
  std::vector<double> X, Y, area, volume, mass, density;
  std::vector<double> s0xx, s0yy, s0xy, s0zz;
  std::vector<std::uint16_t> material;
  std::vector<std::uint8_t> active;
  std::vector<ElasticConstants> constants;
  Links links;
  Fields f;
  Fields initial;  // the state after set-up, restored before each step benchmark
  double dt = 0;   // s
  double h = 0.5 * kSupport;
  bool float_links = false;  // the views carry the links' float copies (link_precision float)

  [[nodiscard]] LinkView link_view() const {
    LinkView v{cspan(links.offsets), cspan(links.neighbour), cspan(links.twin),
               cspan(links.intact),  cspan(links.W),         cspan(links.dWx),
               cspan(links.dWy)};
    if (float_links) v.Wf = cspan(links.Wf), v.dWxf = cspan(links.dWxf), v.dWyf = cspan(links.dWyf);
    return v;
  }
  [[nodiscard]] VectorGradientInput gradient_input() const {
    return {link_view(), cspan(area), cspan(f.ux), cspan(f.uy)};
  }
  TensorOutput gradient_output() {
    return {mspan(f.Fxx), mspan(f.Fxy), mspan(f.Fyx), mspan(f.Fyy)};
  }
  [[nodiscard]] StressInput stress_input() const {
    return {cspan(f.Fxx),     cspan(f.Fxy),      cspan(f.Fyx), cspan(f.Fyy), cspan(s0xx),
            cspan(s0yy),      cspan(s0xy),       cspan(s0zz),  cspan(material),
            cspan(constants), {},                {},           0.0,          0.0,
            cspan(active)};
  }
  StressOutput stress_output() {
    return {mspan(f.sxx), mspan(f.syy), mspan(f.sxy), mspan(f.szz),
            mspan(f.Pxx), mspan(f.Pxy), mspan(f.Pyx), mspan(f.Pyy)};
  }
  [[nodiscard]] MomentumInput momentum_input() const {
    return {link_view(),    cspan(X),      cspan(Y),        cspan(f.ux),      cspan(f.uy),
            cspan(f.vx),    cspan(f.vy),   cspan(f.Fxx),    cspan(f.Fxy),     cspan(f.Fyx),
            cspan(f.Fyy),   cspan(f.Pxx),  cspan(f.Pxy),    cspan(f.Pyx),     cspan(f.Pyy),
            cspan(volume),  cspan(area),   cspan(mass),     cspan(material),  cspan(constants),
            cspan(links.Bxx), cspan(links.Bxy), cspan(links.Byx),
            cspan(links.Byy), cspan(f.Qxx), cspan(f.Qxy), cspan(f.Qyx), cspan(f.Qyy),
            cspan(density)};
  }
  void correct_piola_rows(std::size_t b, std::size_t e) {
    correct_piola(cspan(f.Pxx), cspan(f.Pxy), cspan(f.Pyx), cspan(f.Pyy), cspan(links.Bxx),
                  cspan(links.Bxy), cspan(links.Byx), cspan(links.Byy), mspan(f.Qxx),
                  mspan(f.Qxy), mspan(f.Qyx), mspan(f.Qyy), b, e);
  }
  [[nodiscard]] MomentumOptions momentum_options(bool hourglass) const {
    return {kViscosityAlpha, 0.0, h, hourglass ? kHourglass : 0.0};
  }
  [[nodiscard]] KickInput kick_input() const {
    return {cspan(f.fx), cspan(f.fy), cspan(mass), cspan(active)};
  }
  /// The engine's kick_drift node over a step: v += step/2 f/m, then u += step v (no
  /// constraints here).
  void kick_drift(double step) {
    const KickInput kin = kick_input();
    for_rows(n, [&](std::size_t b, std::size_t e) {
      kick(kin, 0.5 * step, mspan(f.vx), mspan(f.vy), b, e);
    });
    for_rows(n, [&](std::size_t b, std::size_t e) {
      drift(cspan(f.vx), cspan(f.vy), step, cspan(active), mspan(f.ux), mspan(f.uy), b, e);
    });
  }
};

/// The plate, its particles in lattice order (row by row, as the engine discretises).
std::unique_ptr<Problem> make_problem(long side) {
  auto p = std::make_unique<Problem>();
  p->side = side;
  const auto n = static_cast<std::size_t>(side * side);
  p->n = n;
  bench::SquareLattice lattice = bench::square_lattice(side, kDx);
  p->X = std::move(lattice.X);
  p->Y = std::move(lattice.Y);
  p->area = std::move(lattice.area);
  p->volume.assign(n, kDx * kDx * kThickness);
  p->mass.assign(n, kDensity * kDx * kDx * kThickness);
  p->s0xx.assign(n, 0.0);
  p->s0yy.assign(n, 0.0);
  p->s0xy.assign(n, 0.0);
  p->s0zz.assign(n, 0.0);
  p->material.assign(n, 0);
  p->active.assign(n, 1);
  p->constants.push_back(ElasticConstants::from(kYoungs, kPoisson, kDensity, 1.0, 0.0));
  p->dt = 0.1 * kDx / p->constants[0].wave_speed;  // well inside the stable limit

  LinkOptions options;
  options.kernel = SphKernel{KernelShape::cubic_spline, kSupport};
  options.gradient_correction = true;
  p->links = build_links(p->X, p->Y, p->area, options);
  set_float_copies(p->links, true);  // read only by the *_float benchmarks

  Fields& f = p->f;
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1e-4 * kDx, 1e-4 * kDx);  // strain ~ 1e-4
  std::uniform_real_distribution<double> v(-1e-2, 1e-2);              // m/s
  f.ux.resize(n);
  f.uy.resize(n);
  f.vx.resize(n);
  f.vy.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    f.ux[i] = u(rng);
    f.uy[i] = u(rng);
    f.vx[i] = v(rng);
    f.vy[i] = v(rng);
  }
  for (auto* a : {&f.fx, &f.fy, &f.Fxx, &f.Fxy, &f.Fyx, &f.Fyy, &f.sxx, &f.syy, &f.sxy, &f.szz,
                  &f.Pxx, &f.Pxy, &f.Pyx, &f.Pyy, &f.Qxx, &f.Qxy, &f.Qyx, &f.Qyy})
    a->assign(n, 0.0);
  p->density.resize(n);
  for (std::size_t i = 0; i < n; ++i) p->density[i] = p->mass[i] / p->volume[i];
  // Consistent F, stress and forces for the state, as begin_stage leaves them.
  vector_gradient(p->gradient_input(), p->gradient_output(), true, 0, n);
  htmsph::stress(p->stress_input(), p->stress_output(), StrainKind::euler_almansi, 0, n);
  p->correct_piola_rows(0, n);
  const MomentumInput in = p->momentum_input();
  momentum(in, p->momentum_options(false), mspan(f.fx), mspan(f.fy), 0, n);
  p->initial = p->f;
  return p;
}

/// One problem per lattice side, built on first use and kept for the process (the 1e6
/// case holds about 1.2 GB: 0.94 GB of links and the particle fields).
Problem& problem(long side) { return bench::cached_problem(side, make_problem); }

// ---------------------------------------------------------------- traffic estimates
// Bytes per call, from the kernels' loops (kernels/*.cpp); n particles, L links.
struct Traffic {
  double min_bytes = 0;      // every element read or written once
  double touched_bytes = 0;  // every load and store of the loop
  Traffic& operator+=(const Traffic& o) {
    min_bytes += o.min_bytes;
    touched_bytes += o.touched_bytes;
    return *this;
  }
};

// vector_gradient: per link offsets-driven neighbour (4), intact (1), dWx, dWy (16) streamed,
// area_j, ax_j, ay_j (24) gathered; per particle offsets (4), a_i (16), G written (32).
Traffic gradient_traffic(double n, double L, bool single = false) {
  const double link = single ? 13 : 21;  // dWx, dWy in float: 8 B
  return {L * link + n * 52, L * (link + 24) + n * 52};
}
// stress: per particle F (32), s0 (32), material (2), active (1), sigma and P written (64).
Traffic stress_traffic(double n, double /*L*/) { return {n * 131, n * 131}; }
// momentum, the SIMD path with its records (pack_momentum, counted in the benchmark): per link
// intact (1), neighbour (4), dWx, dWy (16; 8 in float) streamed, W (8; 4) with the hourglass
// control, and the neighbour's record (128 B; 192 with the hourglass control) gathered. Per
// particle the packing reads 130 B (162) and writes the record (128; 192); the kernel reads
// offsets (4), its own record, P_i and B_i (64), volume and mass (16), and writes f (16).
// The scalar reference gathers 106 B per link (138 with the hourglass control) instead.
Traffic momentum_traffic(double n, double L, bool hourglass, bool single = false) {
  const double link = 5 + (single ? 8 : 16) + (hourglass ? (single ? 4 : 8) : 0);
  const double rec = hourglass ? 192 : 128;
  const double particle = (hourglass ? 162 : 130) + rec + 4 + rec + 64 + 32;
  return {L * link + n * particle, L * (link + rec) + n * particle};
}
// kick: fx, fy, mass (24), active (1), v read and written (32). drift: v (16), active (1),
// u read and written (32).
Traffic kick_traffic(double n) { return {n * 57, n * 57}; }
Traffic drift_traffic(double n) { return {n * 49, n * 49}; }

Traffic step_traffic(double n, double L, bool hourglass) {
  Traffic t = kick_traffic(n);
  t += drift_traffic(n);
  t += gradient_traffic(n, L);
  t += stress_traffic(n, L);
  t += momentum_traffic(n, L, hourglass);
  t += kick_traffic(n);
  return t;
}

void set_counters(benchmark::State& state, const Problem& p, const Traffic& t) {
  using benchmark::Counter;
  const auto n = static_cast<double>(p.n);
  const auto L = static_cast<double>(p.links.size());
  state.counters["particles"] = n;
  state.counters["links"] = L;
  state.counters["link-updates/s"] = Counter(L, Counter::kIsIterationInvariantRate);
  state.counters["particle-steps/s"] = Counter(n, Counter::kIsIterationInvariantRate);
  state.counters["time/link"] = Counter(L, Counter::kIsIterationInvariantRate | Counter::kInvert);
  state.counters["time/particle"] =
      Counter(n, Counter::kIsIterationInvariantRate | Counter::kInvert);
  state.counters["B/link"] = t.min_bytes / L;
  state.counters["touched_B/link"] = t.touched_bytes / L;
  state.counters["B/s"] = Counter(t.min_bytes, Counter::kIsIterationInvariantRate);
}

// ---------------------------------------------------------------- each kernel alone
// range(0): lattice side; range(1): threads. The kernel runs over for_rows as in the engine.

void vector_gradient_run(benchmark::State& state, bool single, bool reference = false) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  p.float_links = single;
  VectorGradientInput in = p.gradient_input();
  p.float_links = false;
  // the SIMD path's records, packed in every iteration as the engine does
  std::vector<double> storage;
  const std::span<double> records = aligned_records(storage, 4 * p.n);
  in.packed = records;
  const TensorOutput out = p.gradient_output();
  for (auto _ : state) {
    if (!reference) {
      for_rows(p.n, [&](std::size_t b, std::size_t e) { pack_vector_gradient(in, records, b, e); });
    }
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      if (reference) vector_gradient_reference(in, out, true, b, e);
      else vector_gradient(in, out, true, b, e);
    });
    benchmark::ClobberMemory();
  }
  set_counters(state, p,
               gradient_traffic(static_cast<double>(p.n), static_cast<double>(p.links.size()),
                                single));
}

void stress_bench(benchmark::State& state) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  const StressInput in = p.stress_input();
  const StressOutput out = p.stress_output();
  std::atomic<std::size_t> bad{StressStatus::none};
  for (auto _ : state) {
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      const StressStatus st = htmsph::stress(in, out, StrainKind::euler_almansi, b, e);
      if (!st.ok()) bad.store(st.particle);
    });
    benchmark::ClobberMemory();
  }
  if (bad.load() != StressStatus::none) state.SkipWithError("stress: det F <= 0 or not finite");
  set_counters(state, p,
               stress_traffic(static_cast<double>(p.n), static_cast<double>(p.links.size())));
}

// contact_forces (kernels/contact.hpp) on a cracked block: in a band of a third of the
// width, every pair (dense) or one pair in eight, at random (sparse), broken in tension (a
// damage zone), the block under 1e-4 compression with noise of 1e-3 dx, so that about half
// of the broken pairs are closed; tangential springs (k_t = 0.5 k_n) advanced each call.
// reference: contact_forces_reference.
void contact_bench(benchmark::State& state, bool reference, bool dense) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  const std::size_t n = p.n;
  std::vector<double> ux(n), uy(n), vx(n), vy(n), fx(n), fy(n);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> d(-1, 1);
  const double x0 = p.X[0], width = p.X[n - 1] - p.X[0];
  const double dx = std::sqrt(p.area[0]);
  for (std::size_t i = 0; i < n; ++i) {
    ux[i] = -1e-4 * p.X[i] + 1e-3 * dx * d(rng);
    uy[i] = -1e-4 * p.Y[i] + 1e-3 * dx * d(rng);
    vx[i] = 1e-4 * d(rng);
    vy[i] = 1e-4 * d(rng);
  }
  std::vector<std::uint8_t> mode(p.links.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = (p.X[i] - x0) / width;
    if (x < 1.0 / 3 || x > 2.0 / 3) continue;
    for (std::uint32_t k = p.links.offsets[i]; k < p.links.offsets[i + 1]; ++k) {
      if (p.links.neighbour[k] > i && (dense || d(rng) > 0.75)) mode[k] = mode[p.links.twin[k]] = 1;
    }
  }
  const std::vector<double> tan_phi{0.6};
  const ContactInput in{p.link_view(), cspan(p.X),  cspan(p.Y),        cspan(ux),
                        cspan(uy),     cspan(vx),   cspan(vy),         cspan(p.volume),
                        cspan(p.area), cspan(p.mass), cspan(p.material), cspan(p.constants),
                        cspan(mode),   cspan(tan_phi), cspan(p.active)};
  const ContactOptions opt{0.5, p.dt};
  std::vector<double> slip(2 * p.links.size(), 0.0);
  for (auto _ : state) {
    for_rows(n, [&](std::size_t b, std::size_t e) {
      if (reference) contact_forces_reference(in, opt, mspan(slip), mspan(fx), mspan(fy), b, e);
      else contact_forces(in, opt, mspan(slip), mspan(fx), mspan(fy), b, e);
    });
    benchmark::ClobberMemory();
  }
  std::size_t closed = 0, contacts = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = p.links.offsets[i]; k < p.links.offsets[i + 1]; ++k) {
      ClosedPair c;
      contacts += mode[k] != 0;
      closed += closed_pair(in, i, k, c) ? 1 : 0;
    }
  }
  state.counters["contact_links"] = static_cast<double>(contacts);
  state.counters["closed_links"] = static_cast<double>(closed);
  state.counters["links"] = static_cast<double>(p.links.size());
}
void contact_bench_simd(benchmark::State& state) { contact_bench(state, false, false); }
void contact_bench_reference(benchmark::State& state) { contact_bench(state, true, false); }
void contact_dense_bench_simd(benchmark::State& state) { contact_bench(state, false, true); }
void contact_dense_bench_reference(benchmark::State& state) { contact_bench(state, true, true); }

// reference: the scalar loop (momentum_reference) instead of the SIMD path. The SIMD path's
// time includes packing the neighbour records (pack_momentum), as the engine runs it.
void momentum_bench(benchmark::State& state, bool hourglass, bool reference = false,
                    bool single = false) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  p.float_links = single;
  MomentumInput in = p.momentum_input();
  p.float_links = false;
  const MomentumOptions opt = p.momentum_options(hourglass);
  std::vector<double> records(p.n * momentum_pack_stride(hourglass));
  in.packed = records;
  in.packed_stride = momentum_pack_stride(hourglass);
  for (auto _ : state) {
    if (!reference) {
      for_rows(p.n, [&](std::size_t b, std::size_t e) {
        pack_momentum(in, hourglass, records, b, e);
      });
    }
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      if (reference) momentum_reference(in, opt, mspan(p.f.fx), mspan(p.f.fy), b, e);
      else momentum(in, opt, mspan(p.f.fx), mspan(p.f.fy), b, e);
    });
    benchmark::ClobberMemory();
  }
  set_counters(state, p,
               momentum_traffic(static_cast<double>(p.n), static_cast<double>(p.links.size()),
                                hourglass, single));
}
void momentum_viscous_bench(benchmark::State& state) { momentum_bench(state, false); }
void momentum_hourglass_bench(benchmark::State& state) { momentum_bench(state, true); }
void momentum_viscous_reference_bench(benchmark::State& state) { momentum_bench(state, false, true); }
void momentum_hourglass_reference_bench(benchmark::State& state) {
  momentum_bench(state, true, true);
}
void momentum_viscous_float_bench(benchmark::State& state) {
  momentum_bench(state, false, false, true);
}
void momentum_hourglass_float_bench(benchmark::State& state) {
  momentum_bench(state, true, false, true);
}
void vector_gradient_bench(benchmark::State& state) { vector_gradient_run(state, false); }
void vector_gradient_reference_bench(benchmark::State& state) {
  vector_gradient_run(state, false, true);
}
void vector_gradient_float_bench(benchmark::State& state) { vector_gradient_run(state, true); }

/// The engine's kick_drift node alone (Problem::kick_drift).
void kick_drift_bench(benchmark::State& state) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  const double dt = p.dt;
  for (auto _ : state) {
    p.kick_drift(dt);
    benchmark::ClobberMemory();
  }
  p.f.ux = p.initial.ux;
  p.f.uy = p.initial.uy;
  p.f.vx = p.initial.vx;
  p.f.vy = p.initial.vy;
  Traffic t = kick_traffic(static_cast<double>(p.n));
  t += drift_traffic(static_cast<double>(p.n));
  set_counters(state, p, t);
}

// ---------------------------------------------------------------- a full mechanics step
// range(0): side; range(1): threads; range(2): hourglass control on (1) or off (0); the
// viscosity is on. The order of MechanicsModel's nodes (engine/sim/mechanics/mechanics_model.hpp):
//   kick_drift -> deformation -> stress -> forces -> kick
// without the constraints, loads and the residual and kinetic-energy sums, which the
// engine adds per step (two more per-particle sweeps).
void mechanics_step_bench(benchmark::State& state) {
  Problem& p = problem(state.range(0));
  const auto threads = bench::limit_threads(state.range(1));
  const bool hourglass = state.range(2) != 0;
  p.f = p.initial;
  const KickInput kin = p.kick_input();
  VectorGradientInput gin = p.gradient_input();
  std::vector<double> grad_storage;
  const std::span<double> grad_records = aligned_records(grad_storage, 4 * p.n);
  gin.packed = grad_records;
  const TensorOutput gout = p.gradient_output();
  const StressInput s_in = p.stress_input();
  const StressOutput s_out = p.stress_output();
  MomentumInput m_in = p.momentum_input();
  const MomentumOptions mopt = p.momentum_options(hourglass);
  const bool hg = hourglass;
  std::vector<double> records(p.n * momentum_pack_stride(hg));
  m_in.packed = records;
  m_in.packed_stride = momentum_pack_stride(hg);
  const double dt = p.dt;
  std::atomic<std::size_t> bad{StressStatus::none};
  for (auto _ : state) {
    p.kick_drift(dt);
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      pack_vector_gradient(gin, grad_records, b, e);
    });
    for_rows(p.n, [&](std::size_t b, std::size_t e) { vector_gradient(gin, gout, true, b, e); });
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      const StressStatus st = htmsph::stress(s_in, s_out, StrainKind::euler_almansi, b, e);
      if (st.ok()) return;
      std::size_t cur = bad.load();
      while (st.particle < cur && !bad.compare_exchange_weak(cur, st.particle)) {
      }
    });
    for_rows(p.n, [&](std::size_t b, std::size_t e) { p.correct_piola_rows(b, e); });
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      pack_momentum(m_in, hg, records, b, e);
    });
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      momentum(m_in, mopt, mspan(p.f.fx), mspan(p.f.fy), b, e);
    });
    for_rows(p.n, [&](std::size_t b, std::size_t e) {
      kick(kin, 0.5 * dt, mspan(p.f.vx), mspan(p.f.vy), b, e);
    });
    benchmark::ClobberMemory();
  }
  if (bad.load() != StressStatus::none)
    state.SkipWithError("mechanics step: det F <= 0 or not finite (the run diverged)");
  p.f = p.initial;
  set_counters(state, p,
               step_traffic(static_cast<double>(p.n), static_cast<double>(p.links.size()),
                            hourglass));
  state.counters["steps"] = static_cast<double>(state.iterations());
}

// ---------------------------------------------------------------- registration
constexpr long kSmall = 200;    // 40,000 particles
constexpr long kLarge = 1000;   // 1,000,000 particles
constexpr long kSmoke = 50;     // 2,500 particles, CTest smoke run

void kernel_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"side", "threads"})
      ->Args({kSmall, 1})->Args({kSmall, 2})->Args({kLarge, 1})->Args({kLarge, 2})
      ->MinTime(0.5)->Unit(benchmark::kMicrosecond)->UseRealTime()
      ->ComputeStatistics("min", bench::fastest);
}
void smoke_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"side", "threads"})->Args({kSmoke, 1})->Args({kSmoke, 2})
      ->Unit(benchmark::kMicrosecond)->UseRealTime();
}

// Each kernel alone at every size; those marked smoke also in the CTest smoke run
// (--benchmark_filter=/smoke), as NAME/smoke.
struct KernelBench {
  const char* name;
  void (*run)(benchmark::State&);
  bool smoke;
};
constexpr KernelBench kKernels[] = {
    {"vector_gradient", vector_gradient_bench, true},
    {"stress_euler_almansi", stress_bench, true},
    {"momentum_viscous", momentum_viscous_bench, true},
    {"momentum_viscous_hourglass", momentum_hourglass_bench, true},
    {"momentum_viscous_scalar", momentum_viscous_reference_bench, true},
    {"momentum_viscous_hourglass_scalar", momentum_hourglass_reference_bench, false},
    {"vector_gradient_scalar", vector_gradient_reference_bench, false},
    {"vector_gradient_float", vector_gradient_float_bench, true},
    {"momentum_viscous_float", momentum_viscous_float_bench, false},
    {"momentum_viscous_hourglass_float", momentum_hourglass_float_bench, true},
    {"kick_drift", kick_drift_bench, true},
    {"contact_forces", contact_bench_simd, false},
    {"contact_forces_scalar", contact_bench_reference, false},
    {"contact_forces_dense", contact_dense_bench_simd, false},
    {"contact_forces_dense_scalar", contact_dense_bench_reference, false},
};

[[maybe_unused]] const bool registered = [] {
  for (const KernelBench& k : kKernels) {
    benchmark::RegisterBenchmark(k.name, k.run)->Apply(kernel_args);
  }
  benchmark::RegisterBenchmark("mechanics_step", mechanics_step_bench)
      ->ArgNames({"side", "threads", "hourglass"})
      ->Args({kSmall, 1, 0})->Args({kSmall, 2, 0})->Args({kSmall, 1, 1})->Args({kSmall, 2, 1})
      ->Args({kLarge, 1, 0})->Args({kLarge, 2, 0})
      ->MinTime(1.0)->Unit(benchmark::kMillisecond)->UseRealTime()
      ->ComputeStatistics("min", bench::fastest);
  for (const KernelBench& k : kKernels) {
    if (k.smoke) {
      benchmark::RegisterBenchmark((std::string(k.name) + "/smoke").c_str(), k.run)
          ->Apply(smoke_args);
    }
  }
  benchmark::RegisterBenchmark("mechanics_step/smoke", mechanics_step_bench)
      ->ArgNames({"side", "threads", "hourglass"})->Args({kSmoke, 2, 0})->Args({kSmoke, 2, 1})
      ->Unit(benchmark::kMillisecond)->UseRealTime();
  return true;
}();

}  // namespace
}  // namespace htmsph

int main(int argc, char** argv) {
  return htmsph::bench::run_benchmarks(
      argc, argv,
      {{"lattice", "square, dx 0.2 m, support 3.015 dx, cubic spline, corrected gradients"},
       {"material", "E 3.6 GPa, nu 0.3, rho 2600 kg/m^3, thickness 1 m"},
       {"momentum", "viscosity alpha 1 beta 0; hourglass gamma 1 where on"}});
}
