// Heat conduction (kernels/diffusion.hpp, engine/sim/thermal.cpp) end to end: validation
// against analytic solutions and the discrete properties of the link Laplacian. Each test
// names its reference and tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/scene/load.hpp"
#include "tests/laplace_inversion.hpp"
#include "tests/sim_test_support.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/sim/thermal.hpp"
#include "engine/sim/time_step.hpp"
#include "kernels/diffusion.hpp"
#include "kernels/simd.hpp"

using namespace htmsph;
using namespace htmsph::test;

namespace {

// A strip L = 1 m long, H = 0.5 m high (the insulated sides' truncated supports lower
// the conduction of the rows beside them: a wide strip keeps that out of the 1D figure), a = lambda / (rho c) = 1 m^2/s; the left column at
// T1 = 1, initial T0 = 0, every other side insulated (natural: no links leave the rock).
std::string strip(double dx, const std::string& method, double duration, double heat_dt,
                  bool correction = false) {
  std::string s = R"(
title = "1D conduction into a half-space"
[domain]
origin = [0.0, 0.0]
width = 1.0
height = 0.5
[discretisation]
spacing = )" + fmt(dx) + R"(
support_factor = 3.015
[materials.rock]
density = 1.0
specific_heat = 1.0
thermal_conductivity = 1.0
[physics]
heat = true
[heat]
method = ")" + method + R"("
)";
  if (heat_dt > 0) s += "dt = " + fmt(heat_dt) + "\n";
  if (correction) s += "correction = true\n";
  s += R"(
[initial]
temperature = 0.0
[[boundary]]
region = "left"
field = "temperature"
value = 1.0
[[stage]]
name = "conduct"
kind = "transient"
duration = )" + fmt(duration) + R"(
cfl = 0.5
)";
  if (heat_dt > 0) s += "dt = " + fmt(heat_dt) + "\n";
  s += R"(
[output]
fields = ["T"]
every = 1000000
)";
  return s;
}

/// L2 error of T against erfc_strip, relative to the L2 norm of the exact profile, over
/// the particles; x from the fixed column's particle centres.
double erfc_error(const Simulation& sim, double t) {
  const Particles& P = sim.state().particles;
  return erfc_strip_error(P, P.T, sim.thermal()->fixed(), sim.scene().discretisation.spacing, t);
}

}  // namespace

// The sign and scale of the link Laplacian: for phi = x^2/2 on an interior lattice particle,
// (L phi)_i ~ lambda (the continuum integral of x^2 (-W'/r) is 1/pi times pi); heat flows
// from hot to cold (a hot particle's L is negative). Reference: the continuum value 1,
// tolerance 2% (lattice sum at support 3.015 dx).
TEST(DiffusionKernel, LaplacianOfAQuadraticAndSign) {
  auto sim = make(strip(0.02, "explicit", 1e-4, 0));
  const Particles& P = sim->state().particles;
  const Links& L = sim->state().links;
  const ThermalModel& th = *sim->thermal();
  std::vector<double> c(L.size());
  const SphKernel kernel{KernelShape::cubic_spline, sim->scene().discretisation.support_radius};
  radial_factors(L.offsets, L.neighbour, P.X, P.Y, kernel, c, 0, P.n);
  std::vector<double> area(P.n);
  for (std::size_t i = 0; i < P.n; ++i) area[i] = P.volume[i];
  const DiffusionOperator op{L.offsets, L.neighbour, L.intact, c, area, th.conductivity(), {},
                             LinkMean::arithmetic};
  std::size_t mid = 0;
  double best = INFINITY;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double d = std::hypot(P.X[i] - 0.5, P.Y[i] - 0.15);
    if (d < best) best = d, mid = i;
  }
  std::vector<double> phi(P.n), out(P.n);
  for (std::size_t i = 0; i < P.n; ++i) phi[i] = 0.5 * (P.X[i] - P.X[mid]) * (P.X[i] - P.X[mid]);
  diffusion_apply(op, phi, out, mid, mid + 1);
  std::cout << "[ heat ] L(x^2/2) at an interior particle = " << out[mid] << " (continuum 1)\n";
  EXPECT_NEAR(out[mid], 1.0, 0.02);
  std::fill(phi.begin(), phi.end(), 0.0);
  phi[mid] = 1.0;
  diffusion_apply(op, phi, out, 0, P.n);
  EXPECT_LT(out[mid], 0.0);
  for (std::uint32_t k = L.offsets[mid]; k < L.offsets[mid + 1]; ++k) {
    EXPECT_GT(out[L.neighbour[k]], 0.0);
  }
}

// [heat] normalise (docs/HEAT.md, "Normalised Laplacian"): on a lattice the raw link Laplacian
// of x^2/2 at an interior particle is its second moment n = sum_j A_j c_ij r_ij^2 / 4, a
// constant of the lattice, kernel and support (1 in the continuum; the square lattice at 3.015
// dx 1.0056, the hexagonal 0.9860: a diffusivity off by that factor at every resolution);
// normalised it is 1 to rounding, for x^2/2 and y^2/2. Reference: the continuum value 1.
TEST(DiffusionKernel, NormalisedLaplacianIsExactForAQuadratic) {
  for (const std::string lattice : {"square", "hexagonal"}) {
    for (const bool normalise : {false, true}) {
      auto sim = make(strip(0.02, "explicit", 1e-4, 0),
                      {"discretisation.lattice=\"" + lattice + "\"",
                       std::string("heat.normalise=") + (normalise ? "true" : "false")});
      const Particles& P = sim->state().particles;
      const DiffusionOperator op = sim->thermal()->diffusion_operator();
      const std::size_t mid = test::nearest(P, 0.5, 0.25);
      std::vector<double> phi(P.n), out(P.n);
      double lap[2];
      for (int axis = 0; axis < 2; ++axis) {
        for (std::size_t i = 0; i < P.n; ++i) {
          const double d = axis == 0 ? P.X[i] - P.X[mid] : P.Y[i] - P.Y[mid];
          phi[i] = 0.5 * d * d;
        }
        diffusion_apply(op, phi, out, mid, mid + 1);
        lap[axis] = out[mid];
      }
      std::cout << "[ heat ] " << lattice << (normalise ? ", normalised" : ", raw")
                << ": L(x^2/2) = " << lap[0] << ", L(y^2/2) = " << lap[1] << "\n";
      if (normalise) {
        EXPECT_NEAR(lap[0], 1.0, 1e-12) << lattice;
        EXPECT_NEAR(lap[1], 1.0, 1e-12) << lattice;
      } else {
        EXPECT_NEAR(lap[0], lattice == "square" ? 1.0056 : 0.9860, 1e-4) << lattice;
        EXPECT_NEAR(lap[1], lap[0], 1e-12) << lattice;
      }
    }
  }
}

// The explicit step's run-time SIMD paths (kernels/simd.hpp: sse2 and avx2 on x86-64, over
// pack_diffusion's records, the links in quads) against the scalar reference, on the strip's
// links at dx = 0.02 (rows of every length at its edges): random phi and conductivities,
// every 9th pair broken, every 17th particle inactive, every 23rd fixed; arithmetic and
// harmonic means, with and without a broken-link conductivity. Every path the build and CPU
// have gives the reference's bits, for any split of the rows (the reference sums in the
// paths' order without fused multiply-adds).
TEST(DiffusionKernel, ExplicitPathsGiveTheReferenceBitwise) {
  auto sim = make(strip(0.02, "explicit", 1e-4, 0));
  const Particles& P = sim->state().particles;
  Links L = sim->state().links;
  const std::size_t n = P.n;
  std::vector<double> c(L.size());
  const SphKernel kernel{KernelShape::cubic_spline, sim->scene().discretisation.support_radius};
  radial_factors(L.offsets, L.neighbour, P.X, P.Y, kernel, c, 0, n);
  for (std::size_t k = 0; k < L.size(); k += 9) {
    if (L.twin[k] > k) L.intact[k] = L.intact[L.twin[k]] = 0;
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  std::vector<double> phi(n), lam(n), broken(n), area(n), volume(n), cap(n), src(n);
  std::vector<std::uint8_t> active(n, 1), fixed(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    phi[i] = 20 + 10 * u(rng);
    lam[i] = u(rng);
    broken[i] = 0.1 * u(rng);
    area[i] = P.volume[i] * u(rng);
    volume[i] = P.volume[i];
    cap[i] = 1e3 * u(rng);
    src[i] = u(rng) - 1.0;
    if (i % 17 == 5) active[i] = 0;
    if (i % 23 == 7) fixed[i] = 1;
  }
  alignas(32) static double storage[4 * 2000];
  ASSERT_LE(4 * n, std::size(storage));
  const std::span<double> records(storage, 4 * n);
  const double dt = 100;  // one step, not a stable run: the increment as large as phi, so
  // that the sums' rounding shows in out
  int compared = 0;
  for (const LinkMean mean : {LinkMean::arithmetic, LinkMean::harmonic}) {
    for (const bool with_broken : {false, true}) {
      SCOPED_TRACE(std::string(mean == LinkMean::harmonic ? "harmonic" : "arithmetic") +
                   (with_broken ? ", broken conductivity" : ""));
      DiffusionOperator op{L.offsets, L.neighbour, L.intact, c, area, lam, active, mean};
      if (with_broken) op.broken_conductivity = broken;
      pack_diffusion(op, phi, records, 0, n);
      std::vector<double> ref(n);
      diffusion_explicit_reference(op, phi, volume, cap, src, fixed, dt, ref, 0, n);
      EXPECT_NE(ref, phi);
      for (const SimdPath path : simd_paths_available()) {
        SCOPED_TRACE(std::string(simd_path_name(path)));
        const SimdPathScope scope(path);
        std::vector<double> simd(n), split(n);
        diffusion_explicit(op, phi, volume, cap, src, fixed, dt, simd, 0, n, records);
        for (std::size_t b = 0; b < n; b += 7) {
          diffusion_explicit(op, phi, volume, cap, src, fixed, dt, split, b,
                             std::min(n, b + 7), records);
        }
        EXPECT_EQ(0, std::memcmp(simd.data(), ref.data(), n * sizeof(double)));
        EXPECT_EQ(0, std::memcmp(split.data(), ref.data(), n * sizeof(double)));
        // without records: the reference
        diffusion_explicit(op, phi, volume, cap, src, fixed, dt, simd, 0, n);
        EXPECT_EQ(0, std::memcmp(simd.data(), ref.data(), n * sizeof(double)));
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 4 * static_cast<int>(simd_paths_available().size()));
}

// csr_apply, the implicit solves' matrix product (every CG iteration), on each run-time path
// against the scalar path bitwise, double and float entries: a synthetic matrix whose rows
// hold 0 to 10 entries (every length of the last quad), random signed values and some signed
// zeros, the rows whole and split in blocks of 7; y and the returned x . y the same bits.
TEST(DiffusionKernel, MatrixProductPathsGiveTheReferenceBitwise) {
  const std::size_t n = 300;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::uniform_int_distribution<std::uint32_t> pick(0, n - 1);
  std::vector<std::uint32_t> offsets{0}, neighbour;
  std::vector<double> off, diag(n), x(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < i % 11; ++k) {
      neighbour.push_back(pick(rng));
      off.push_back(neighbour.size() % 13 == 0 ? -0.0 : u(rng));
    }
    offsets.push_back(static_cast<std::uint32_t>(neighbour.size()));
    diag[i] = 3 + u(rng);
    x[i] = i % 17 == 0 ? -0.0 : u(rng);
  }
  const std::vector<float> off_f(off.begin(), off.end());
  auto apply = [&](auto entries, std::size_t block, std::vector<double>& y) {
    double xy = 0;
    for (std::size_t b = 0; b < n; b += block) {
      xy += csr_apply(offsets, neighbour, diag, entries, x, y, b, std::min(n, b + block));
    }
    return xy;
  };
  int compared = 0;
  for (const bool single : {false, true}) {
    std::vector<double> ref(n);
    double ref_xy = 0;
    {
      const SimdPathScope scalar(SimdPath::scalar);
      ref_xy = single ? apply(std::span<const float>(off_f), n, ref)
                      : apply(std::span<const double>(off), n, ref);
    }
    for (const SimdPath path : simd_paths_available()) {
      SCOPED_TRACE(std::string(simd_path_name(path)) + (single ? ", float entries" : ""));
      const SimdPathScope scope(path);
      for (const std::size_t block : {n, std::size_t{7}}) {
        std::vector<double> y(n);
        const double xy = single ? apply(std::span<const float>(off_f), block, y)
                                 : apply(std::span<const double>(off), block, y);
        EXPECT_EQ(0, std::memcmp(y.data(), ref.data(), n * sizeof(double))) << "block " << block;
        if (block == n) {
          EXPECT_EQ(0, std::memcmp(&xy, &ref_xy, sizeof xy));
        }
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 2 * static_cast<int>(simd_paths_available().size()));
}

// The whole run under each run-time SIMD path (kernels/simd.hpp, forced as HTMSPH_SIMD forces
// one): the explicit strip, whose only SIMD kernel is the explicit Laplacian, to its end
// (about 1000 steps); the final T bitwise the same on every path the build and CPU have.
TEST(HeatScene, EveryRunTimeSimdPathGivesTheSameBits) {
  std::vector<double> first;
  for (const SimdPath path : simd_paths_available()) {
    const SimdPathScope scope(path);
    auto sim = make(strip(0.02, "explicit", 0.05, 0));
    run(*sim, std::string("paths_") + std::string(simd_path_name(path)));
    const std::vector<double> T(sim->state().particles.T);
    if (first.empty()) {
      first = T;
      continue;
    }
    ASSERT_EQ(T.size(), first.size());
    EXPECT_EQ(0, std::memcmp(T.data(), first.data(), T.size() * sizeof(double)))
        << simd_path_name(path) << " differs from scalar";
  }
  EXPECT_GT(*std::max_element(first.begin(), first.end()), 0.5);
}

// 1D transient conduction into a half-space: T = T1 erfc(x / (2 sqrt(a t))) (Carslaw &
// Jaeger 2.5) with its images for the insulated far end (erfc_strip), x from the fixed
// column's centres; at t = 0.09 s (diffusion length sqrt(a t) = 0.3 L). Relative L2 error < 1% at dx = L/100 for explicit and implicit,
// and the measured order of convergence with dx (L/25, L/50, L/100) > 0.8.
TEST(HeatValidation, HalfSpaceErfcExplicitAndImplicit) {
  const double t_end = 0.09;
  for (const std::string method : {"explicit", "implicit"}) {
    std::vector<double> dxs{0.04, 0.02, 0.01}, errs;
    for (const double dx : dxs) {
      // implicit: a heat step of a quarter of the explicit limit x 4 (time error small)
      const double heat_dt = method == "implicit" ? dx * dx : 0.0;
      auto sim = make(strip(dx, method, t_end, heat_dt));
      run(*sim, "erfc_" + method);
      errs.push_back(erfc_error(*sim, t_end));
    }
    const double order = std::log(errs[1] / errs[2]) / std::log(2.0);
    const double order_all = std::log(errs[0] / errs[2]) / std::log(4.0);
    std::cout << "[ heat ] erfc " << method << ": L2 rel. error dx=L/25 " << errs[0]
              << ", L/50 " << errs[1] << ", L/100 " << errs[2] << "; order " << order
              << " (L/50->L/100), " << order_all << " (L/25->L/100)\n";
    EXPECT_LT(errs[2], 0.01) << method;
    EXPECT_GT(order_all, 0.8) << method;
  }
}

// Steady conduction between two fixed temperatures: T linear between the left (0) and the
// right (100) columns, insulated top and bottom. Tolerance 1% of the difference.
TEST(HeatValidation, SteadyLinearProfile) {
  std::string s = strip(0.02, "steady", 1.0, 1.0);
  s += R"(
[[boundary]]
region = "right"
field = "temperature"
value = 100.0
)";
  s.replace(s.find("value = 1.0"), 11, "value = 0.0");
  auto sim = make(s);
  run(*sim, "steady");
  const Particles& P = sim->state().particles;
  double x0 = INFINITY, x1 = -INFINITY;
  for (std::size_t i = 0; i < P.n; ++i) x0 = std::min(x0, P.X[i]), x1 = std::max(x1, P.X[i]);
  double worst = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    worst = std::max(worst, std::abs(P.T[i] - 100.0 * (P.X[i] - x0) / (x1 - x0)));
  }
  std::cout << "[ heat ] steady linear profile: max error " << worst << " degC of 100 ("
            << sim->thermal()->stats().iterations << " CG iterations)\n";
  EXPECT_LT(worst, 1.0);
}

namespace {

// A closed square (every side insulated) with a random initial temperature.
std::string closed_box(const std::string& method, const std::string& extra = "") {
  return R"x(
[domain]
origin = [0.0, 0.0]
width = 0.4
height = 0.4
[discretisation]
spacing = 0.01
support_factor = 3.015
[materials.rock]
density = "2600 kg/m^3"
specific_heat = "790 J/(kg K)"
thermal_conductivity = "2.78 W/(m K)"
porosity = 0.1
[physics]
heat = true
[heat]
method = ")x" + method + R"x("
tolerance = 1e-13
)x" + extra + R"x(
[[stage]]
name = "relax"
kind = "transient"
steps = 200
[output]
fields = ["T"]
every = 1000000
)x";
}

void randomise(Simulation& sim, std::uint32_t seed) {
  Particles& P = sim.mutable_state().particles;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (std::size_t i = 0; i < P.n; ++i) P.T[i] = u(rng);
}

}  // namespace

// Conservation: in a closed domain sum rho c V T is constant (the link fluxes are
// antisymmetric). Tolerance 1e-10 relative, explicit (at cfl 0.5) and implicit (a heat
// step 50 x the explicit limit, CG tolerance 1e-13), and with [heat] correction = true.
TEST(HeatValidation, ClosedDomainConservesHeat) {
  for (const std::string method : {"explicit", "implicit", "explicit+correction"}) {
    std::string extra = method == "implicit" ? "dt = 1000.0\n" : "";
    if (method == "explicit+correction") extra = "correction = true\n";
    auto sim = make(closed_box(method.substr(0, method.find('+')), extra));
    randomise(*sim, 7);
    const ThermalModel& th = *sim->thermal();
    const double before = th.heat_content();
    const Particles& P = sim->state().particles;
    const std::vector<double> T0 = P.T;
    run(*sim, "conserve_" + method);
    const double after = th.heat_content();
    double change = 0;
    for (std::size_t i = 0; i < P.n; ++i) change = std::max(change, std::abs(P.T[i] - T0[i]));
    std::cout << "[ heat ] closed box " << method << ": relative heat change "
              << std::abs(after - before) / before << " (max |dT| " << change << " K)\n";
    EXPECT_GT(change, 1.0);  // it did diffuse
    EXPECT_LT(std::abs(after - before), 1e-10 * before) << method;
  }
}

// A maximum principle: fixed 0 and 100 degC on the left and right, a conductivity
// contrast of 1e6 between the two halves (harmonic link mean); every temperature stays in
// [0, 100] within 1e-12, explicit, implicit and steady.
TEST(HeatValidation, MaximumPrincipleWithContrast) {
  const std::string base = R"(
[domain]
origin = [0.0, 0.0]
width = 0.4
height = 0.1
[discretisation]
spacing = 0.01
support_factor = 3.015
[[region]]
name = "stiff"
shape = "box"
min = [0.2, -1.0]
max = [1.0, 1.0]
[materials.soft]
density = 1.0
specific_heat = 1.0
thermal_conductivity = 1e-6
[materials.hard]
region = "stiff"
density = 1.0
specific_heat = 1.0
thermal_conductivity = 1.0
[physics]
heat = true
[initial]
temperature = 50.0
[[boundary]]
region = "left"
field = "temperature"
value = 0.0
[[boundary]]
region = "right"
field = "temperature"
value = 100.0
[[stage]]
name = "run"
kind = "transient"
steps = 300
[output]
fields = ["T"]
every = 1000000
)";
  for (const std::string method : {"explicit", "implicit", "steady"}) {
    std::string heat = "[heat]\nmethod = \"" + method + "\"\nlink_mean = \"harmonic\"\n";
    if (method != "explicit") heat += "dt = 0.01\n";
    auto sim = make(base + heat);
    run(*sim, "maxp_" + method);
    const Particles& P = sim->state().particles;
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < P.n; ++i) lo = std::min(lo, P.T[i]), hi = std::max(hi, P.T[i]);
    std::cout << "[ heat ] contrast 1e6 " << method << ": T in [" << lo << ", " << hi << "]\n";
    EXPECT_GE(lo, -1e-12) << method;
    EXPECT_LE(hi, 100.0 + 1e-12) << method;
  }
}

// Broken links conduct nothing: every link crossing x = 0.2 m broken by hand (both
// directions); the left column at 100 degC. The right half stays at its initial 20 degC to
// 1e-12, explicit and implicit.
TEST(HeatValidation, BrokenLinksBlockHeat) {
  for (const std::string method : {"explicit", "implicit"}) {
    std::string s = strip(0.01, method, 0.01, method == "implicit" ? 1e-3 : 0.0);
    s.replace(s.find("temperature = 0.0"), 17, "temperature = 20.0");
    s.replace(s.find("value = 1.0"), 11, "value = 100.0");
    auto sim = make(s);
    SimState& st = sim->mutable_state();
    const Particles& P = st.particles;
    const double cut = 0.2;
    std::size_t broken = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      for (std::uint32_t k = st.links.offsets[i]; k < st.links.offsets[i + 1]; ++k) {
        const std::uint32_t j = st.links.neighbour[k];
        if ((P.X[i] < cut) != (P.X[j] < cut)) st.links.intact[k] = 0, ++broken;
      }
    }
    ASSERT_GT(broken, 0u);
    run(*sim, "broken_" + method);
    double far = 0, near_max = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.X[i] > cut) far = std::max(far, std::abs(P.T[i] - 20.0));
      else near_max = std::max(near_max, P.T[i] - 20.0);
    }
    std::cout << "[ heat ] broken line " << method << ": far side max |T - 20| = " << far
              << ", near side heated by up to " << near_max << " K\n";
    EXPECT_GT(near_max, 10.0);
    EXPECT_LE(far, 1e-12) << method;
  }
}

// An explicit heat dt above dx^2/(4a) is refused at planning, naming the limit; implicit
// takes it. A heat-only stage without dt takes cfl x the limit.
TEST(HeatScene, ExplicitLimitRefusedImplicitAccepted) {
  const double dx = 0.02, limit = dx * dx / 4.0;
  {
    auto sim = make(strip(dx, "explicit", 0.01, 2 * limit));
    try {
      (void)plan_stage(sim->scene(), 0);
      FAIL() << "an explicit heat dt above the limit was accepted";
    } catch (const SceneError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("heat"), std::string::npos) << m;
      EXPECT_NE(m.find("0.0001 s"), std::string::npos) << m;
    }
  }
  {
    auto sim = make(strip(dx, "implicit", 0.01, 2 * limit));
    EXPECT_NO_THROW((void)plan_stage(sim->scene(), 0));
  }
  {
    auto sim = make(strip(dx, "explicit", 0.01, 0));
    const StagePlan p = plan_stage(sim->scene(), 0);
    EXPECT_NEAR(p.dt, 0.5 * limit, 1e-15);
    EXPECT_EQ(p.governed_by, "heat");
  }
  EXPECT_THROW(make(strip(dx, "explicit", 0.01, 0) + "\n[heat2]\n"), SceneError);
  EXPECT_THROW(make(strip(dx, "sideways", 0.01, 0)), SceneError);
}

// The heat node joins the graph and the 'no heat kernel yet' note goes.
TEST(HeatScene, NodeInGraph) {
  auto sim = make(strip(0.04, "explicit", 0.001, 0));
  EXPECT_TRUE(sim->notes().empty());
  EXPECT_TRUE(has(sim->graph().written(), Field::temperature));
}

// A heat flux (W/m^2, outward positive) on an insulated box: the heat content changes by
// -q x length x thickness x time exactly (explicit, implicit). Tolerance 1e-9 relative.
TEST(HeatValidation, HeatFluxBalance) {
  for (const std::string method : {"explicit", "implicit"}) {
    std::string extra = "[[boundary]]\nregion = \"top\"\nfield = \"heat_flux\"\nvalue = -50.0\n";
    const std::string hdt = method == "implicit" ? "dt = 100.0\n" : "";
    std::string s = closed_box(method, hdt);
    s += extra;
    auto sim = make(s);
    const double before = sim->thermal()->heat_content();
    const RunSummary r = run(*sim, "flux_" + method);
    const double added = sim->thermal()->heat_content() - before;
    const double expected = 50.0 * 0.4 * 1.0 * r.time;
    const double heat_time = method == "implicit" ? 100.0 * 200 : r.time;
    std::cout << "[ heat ] flux " << method << ": heat added " << added << " J, expected "
              << 50.0 * 0.4 * heat_time << " J\n";
    (void)expected;
    EXPECT_NEAR(added / (50.0 * 0.4 * heat_time), 1.0, 1e-9) << method;
  }
}

namespace {

// A square of half width `half` (m) with a central circular hole of radius rb (m), a = 1
// m^2/s, initial 0 degC; the wall layer (`wall:bore`) held at `wall` from t = 0 and, when
// `outer` is given, the four sides held at it.
std::string borehole(double half, double rb, double dx, const std::string& heat,
                     const std::string& stage, double wall, const std::string& outer = "",
                     bool disc = false) {
  std::string s = R"(
[domain]
origin = [)" + fmt(-half) + ", " + fmt(-half) + R"(]
width = )" + fmt(2 * half) + R"(
height = )" + fmt(2 * half) + "\n";
  if (disc) s += "shape = \"disc\"\n";
  s += R"([[domain.hole]]
name = "bore"
shape = "circle"
centre = [0.0, 0.0]
radius = )" + fmt(rb) + R"(
[discretisation]
spacing = )" + fmt(dx) + R"(
lattice = "hexagonal"
support_factor = 3.015
[materials.rock]
density = 1.0
specific_heat = 1.0
thermal_conductivity = 1.0
[physics]
heat = true
[heat]
)" + heat + R"(
[initial]
temperature = 0.0
[[boundary]]
region = "wall:bore"
field = "temperature"
value = )" + fmt(wall) + "\n";
  if (!outer.empty()) {
    for (const char* side : {"left", "right", "bottom", "top"}) {
      s += std::string("[[boundary]]\nregion = \"") + side +
           "\"\nfield = \"temperature\"\nvalue = " + outer + "\n";
    }
  }
  s += stage + "[output]\nfields = [\"T\"]\nevery = 1000000\n";
  return s;
}


/// The borehole's wall held at dT from t = 0 for `duration` s, explicit (cfl 0.5) or implicit
/// (heat dt 2.5e-4 s).
std::string borehole_cooling(double half, double rb, double dx, double duration, double dT,
                             const std::string& method) {
  const std::string heat = "method = \"" + method + "\"\n" + (method == "implicit" ? "dt = 2.5e-4\n" : "");
  std::string stage = "[[stage]]\nname = \"cool\"\nkind = \"transient\"\nduration = " + fmt(duration) +
                      "\ncfl = 0.5\n";
  if (method == "implicit") stage += "dt = 2.5e-4\n";
  return borehole(half, rb, dx, heat, stage, dT);
}
}  // namespace

// The Stehfest inversion itself (tests/laplace_inversion.hpp), N = 14: 1/(s+1) -> exp(-t)
// to 2e-4 relative (measured 7.5e-5 at t = 2: a decaying exponential is Stehfest's hard
// case) and 1/s^2 -> t to 1e-5, at t = 0.5, 1, 2.
TEST(AnalyticReference, StehfestInversion) {
  for (const double t : {0.5, 1.0, 2.0}) {
    EXPECT_NEAR(stehfest_invert([](double s) { return 1 / (s + 1); }, t), std::exp(-t),
                2e-4 * std::exp(-t));
    EXPECT_NEAR(stehfest_invert([](double s) { return 1 / (s * s); }, t), t, 1e-5 * t);
  }
  // The borehole step against tools/plot_profiles.py (an independent K0, by quadrature, and
  // scipy's k0e agree): 0.4878275 at r = 2 rb, a = 1 m^2/s, t = 0.025 s. 1 at the wall,
  // falling with r, and rising with t.
  EXPECT_NEAR(borehole_wall_step(0.2, 0.1, 1.0, 0.025), 0.4878275, 2e-6);
  EXPECT_NEAR(borehole_wall_step(0.1, 0.1, 1.0, 0.01), 1.0, 1e-4);
  EXPECT_LT(borehole_wall_step(0.3, 0.1, 1.0, 0.01), borehole_wall_step(0.2, 0.1, 1.0, 0.01));
  EXPECT_LT(borehole_wall_step(0.3, 0.1, 1.0, 0.01), borehole_wall_step(0.3, 0.1, 1.0, 0.02));
}

namespace {

// The equivalent radii (a, b) of a steady radial profile T = Ta at r = a, Tb at r = b: the
// least-squares line T = A + B ln r through the particles with a0 + 2 dx <= r <= b0 - 2 dx.
std::pair<double, double> equivalent_radii(const Particles& P, double a0, double b0, double dx,
                                           double Ta, double Tb) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double r = std::hypot(P.X[i], P.Y[i]);
    if (r < a0 + 2 * dx || r > b0 - 2 * dx) continue;
    const double x = std::log(r);
    sx += x, sy += P.T[i], sxx += x * x, sxy += x * P.T[i], ++m;
  }
  const double B = (m * sxy - sx * sy) / (m * sxx - sx * sx), A = (sy - B * sx) / m;
  return {std::exp((Ta - A) / B), std::exp((Tb - A) / B)};
}

}  // namespace

// Radial cooling of a borehole wall in an infinite medium (Carslaw & Jaeger 13.5): the
// wall layer held at dT = -100 K from t = 0 (the far field at 0); T(r, t) / dT is the
// Stehfest inverse of K0(r q) / (s K0(r_w q)), q = sqrt(s / a). rb = 0.1 m, dx = rb / 10
// (hexagonal), a = 1 m^2/s, square of half width 0.8 m, t = 0.04 s: diffusion length
// sqrt(a t) = 0.2 m, the outer sides 3.5 lengths beyond the wall (reference change there
// 0.5% of dT, and no more than that inside r <= 4 rb). r_w is the discrete wall's equivalent radius, measured independently:
// the log fit of the steady solution between this wall and the outer ring of a disc on the
// same lattice (as SteadyRadialConduction; the fixed layer acts about 0.2 dx inside its
// particles' mean radius, the first-order boundary offset of docs/VALIDATION.md). Tolerance:
// 2% of |dT| at every free particle with r <= 4 rb, explicit (cfl 0.5) and implicit (heat
// dt 2.5e-4 s = 10x the explicit limit).
TEST(HeatValidation, BoreholeWallCoolingStehfest) {
  const double rb = 0.1, dx = 0.01, t = 0.04, dT = -100.0, half = 0.8;
  double rw = 0, rw_mean = 0;
  {
    auto steady = make(borehole(half, rb, dx, "method = \"steady\"\n",
                                "[[stage]]\nname = \"s\"\nkind = \"transient\"\nsteps = 1\n"
                                "dt = 1.0\n",
                                100.0, "0.0", true));
    run(*steady, "borehole_steady");
    rw = equivalent_radii(steady->state().particles, rb, half, dx, 100.0, 0.0).first;
  }
  for (const std::string method : {"explicit", "implicit"}) {
    auto sim = make(borehole_cooling(half, rb, dx, t, dT, method));
    const RunSummary r = run(*sim, "borehole_" + method);
    const Particles& P = sim->state().particles;
    const auto& fixed = sim->thermal()->fixed();
    int nw = 0;
    rw_mean = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (fixed[i]) rw_mean += std::hypot(P.X[i], P.Y[i]), ++nw;
    }
    ASSERT_GT(nw, 0);
    rw_mean /= nw;
    double worst = 0, worst_r = 0, worst_mean = 0, at_4 = 0;
    int compared = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double ri = std::hypot(P.X[i], P.Y[i]);
      if (fixed[i] || ri > 4 * rb) continue;
      const double exact = dT * borehole_wall_step(std::max(ri, rw), rw, 1.0, r.time);
      const double e = std::abs(P.T[i] - exact) / std::abs(dT);
      if (e > worst) worst = e, worst_r = ri;
      const double exact_m = dT * borehole_wall_step(std::max(ri, rw_mean), rw_mean, 1.0, r.time);
      worst_mean = std::max(worst_mean, std::abs(P.T[i] - exact_m) / std::abs(dT));
      if (std::abs(ri - 4 * rb) < dx) at_4 = exact;
      ++compared;
    }
    std::cout << "[ heat ] borehole cooling " << method << " at t = " << r.time
              << " s: equivalent wall radius " << rw << " m (fixed particles' mean " << rw_mean
              << " m, " << nw << " of them); max |T - T_ref| = " << worst << " of |dT| at r = "
              << worst_r << " m over " << compared << " particles (with the mean radius: "
              << worst_mean << "); T_ref(4 rb) = " << at_4 << " degC\n";
    EXPECT_NEAR(r.time, t, 1e-12);
    EXPECT_NEAR(rw, rb, dx);
    EXPECT_LT(at_4, 0.05 * dT);  // the front has passed 4 rb: the comparison means something
    EXPECT_LT(worst, 0.02) << method;
  }
}

// The same cooling on fitted walls (docs/SCENE_FORMAT.md, "Fitted walls"): walls = "fitted",
// the held layer the ring r = rb + dx / 2, each of its particles the centre of the band from
// the wall to a spacing into the rock, and the reference Carslaw & Jaeger's at the geometric
// radius rb, no fitted wall radius. Tolerance: 2% of |dT| at every free particle with r <=
// 4 rb (the target for the borehole temperature), explicit and implicit as above (measured
// 1.65% and 1.63%, at r = 0.125 m; the hexagonal lattice above: 1.85% against the radius
// fitted from its steady run, 2.8% against its held particles' mean radius).
TEST(HeatValidation, FittedWallCoolingMatchesTheGeometricRadius) {
  const double rb = 0.1, dx = 0.01, t = 0.04, dT = -100.0, half = 0.8;
  for (const std::string method : {"explicit", "implicit"}) {
    std::string text = borehole_cooling(half, rb, dx, t, dT, method);
    const std::string lattice = "lattice = \"hexagonal\"\n";
    ASSERT_NE(text.find(lattice), std::string::npos);
    text.replace(text.find(lattice), lattice.size(), "walls = \"fitted\"\n");
    auto sim = make(text);
    const RunSummary r = run(*sim, "borehole_fitted_" + method);
    const Particles& P = sim->state().particles;
    const auto& fixed = sim->thermal()->fixed();
    int held = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (!fixed[i]) continue;
      EXPECT_NEAR(std::hypot(P.X[i], P.Y[i]), rb + 0.5 * dx, 1e-12) << i;
      ++held;
    }
    ASSERT_GT(held, 50);
    double worst = 0, worst_r = 0;
    int compared = 0;
    for (std::size_t i = 0; i < P.n; ++i) {
      const double ri = std::hypot(P.X[i], P.Y[i]);
      if (fixed[i] || ri > 4 * rb) continue;
      const double exact = dT * borehole_wall_step(ri, rb, 1.0, r.time);
      const double e = std::abs(P.T[i] - exact) / std::abs(dT);
      if (e > worst) worst = e, worst_r = ri;
      ++compared;
    }
    std::cout << "[ heat ] fitted borehole cooling " << method << ": " << held
              << " held particles on r = rb + dx / 2; max |T - T_ref(rb)| = " << worst
              << " of |dT| at r = " << worst_r << " m over " << compared << " particles\n";
    EXPECT_LT(worst, 0.02) << method;
  }
}

// Steady radial conduction between a hole wall at 100 degC and the outer ring of a disc at
// 0 degC: T(r) = 100 ln(b/r) / ln(b/a), a and b the equivalent radii (least-squares fit of
// T against ln r over the compared range; required within dx of the nominal 0.2 and 1 m).
// Tolerance 1% of the difference for a + 2 dx <= r <= b - 2 dx.
TEST(HeatValidation, SteadyRadialConduction) {
  const double dx = 0.02, a0 = 0.2, b0 = 1.0;
  auto sim = make(borehole(b0, a0, dx, "method = \"steady\"\n",
                           "[[stage]]\nname = \"steady\"\nkind = \"transient\"\nsteps = 1\n"
                           "dt = 1.0\n",
                           100.0, "0.0", true));
  run(*sim, "radial");
  const Particles& P = sim->state().particles;
  const auto [a, b] = equivalent_radii(P, a0, b0, dx, 100.0, 0.0);
  double worst = 0;
  int m = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double r = std::hypot(P.X[i], P.Y[i]);
    if (r < a0 + 2 * dx || r > b0 - 2 * dx) continue;
    worst = std::max(worst, std::abs(P.T[i] - 100.0 * std::log(b / r) / std::log(b / a)));
    ++m;
  }
  std::cout << "[ heat ] steady radial: equivalent a = " << a << " b = " << b
            << " m, max error " << worst << " degC of 100 over " << m << " particles ("
            << sim->thermal()->stats().iterations << " CG iterations)\n";
  EXPECT_NEAR(a, a0, dx);
  EXPECT_NEAR(b, b0, dx);
  EXPECT_LT(worst, 1.0);
}

namespace htmsph {
namespace {

// The borehole cooling of `htmsph validate` (scenarios/validation/borehole_cooling.toml:
// fitted walls, explicit, t = 0.04 s, skin 2 rb) held at the wall itself (at = "wall") at
// rb/dx = 4, 5, 8, 10 (the case's convergence levels), against the Stehfest inverse of the
// K0 solution at the geometric radius (engine/validate/references.hpp, borehole_wall_step):
// the L2 error over the particles within 4 rb, relative to the step, and its least-squares
// order in log-log. Target (issue's convergence order, the physics target): >= 1.8 with
// [heat] normalise. Measured: normalised 2.18 (0.066% at rb/10), raw 1.34 (0.13%), whose
// hexagonal lattice's moment 0.986 leaves a diffusivity error that refinement keeps.
TEST(HeatConvergence, BoreholeHeldAtTheWallNormalisedConvergesAtSecondOrder) {
  const auto scene = std::filesystem::path(HTMSPH_SOURCE_DIR) / "scenarios" / "validation" /
                     "borehole_cooling.toml";
  const double rb = 0.1, dT = -100.0;
  const auto order = [&](bool normalise) {
    std::vector<double> dx, l2;
    for (const int n : {4, 5, 8, 10}) {
      Simulation sim(load_scene(scene, {"discretisation.spacing=" + fmt(rb / n),
                                        "boundary[0].at=\"wall\"",
                                        std::string("heat.normalise=") + (normalise ? "true" : "false")}));
      const RunSummary r = test::run(sim, "bc_" + std::to_string(n) + (normalise ? "n" : "r"), 2);
      const Particles& P = sim.state().particles;
      double sum = 0, ref2 = 0;
      for (std::size_t i = 0; i < P.n; ++i) {
        const double ri = std::hypot(P.X[i], P.Y[i]);
        if (ri > 4 * rb) continue;
        const double e = P.T[i] - dT * reference::borehole_wall_step(std::max(ri, rb), rb, 1.0, r.time);
        sum += e * e;
        ref2 += dT * dT;
      }
      dx.push_back(rb / n);
      l2.push_back(std::sqrt(sum / ref2));
    }
    // least-squares slope of log(l2) against log(dx)
    double mx = 0, my = 0, sxy = 0, sxx = 0;
    for (std::size_t k = 0; k < dx.size(); ++k) mx += std::log(dx[k]) / 4, my += std::log(l2[k]) / 4;
    for (std::size_t k = 0; k < dx.size(); ++k) {
      sxy += (std::log(dx[k]) - mx) * (std::log(l2[k]) - my);
      sxx += (std::log(dx[k]) - mx) * (std::log(dx[k]) - mx);
    }
    const double p = sxy / sxx;
    std::cout << "[borehole convergence] " << (normalise ? "normalised" : "raw") << ": L2 "
              << l2[0] << " ... " << l2.back() << ", order " << p << "\n";
    return p;
  };
  EXPECT_GE(order(true), 1.8);
  EXPECT_LT(order(false), 1.8);  // the default operator's lattice moment: not second order
}

// The strip's left column held at T1 (the row, its particles at dx/2) against the same value
// held at the side x = 0 itself ([[boundary]] at = "wall": the field mirrored oddly across the
// side's line), then with the other three sides insulated at the wall too (heat_flux = 0,
// at = "wall": the even mirror, and the corners' double images), and each with [heat]
// normalise; t = 0.02 s (skin 0.14 m), dx = 0.05, 0.025, 0.0125 (rows at dx/2 from every
// side). Reference: the strip's erfc with images (Carslaw & Jaeger 3.3), from the fixed
// column's centres for the row, from x = 0 at the wall; relative L2 over every particle.
// Measured (L2 at the three sizes, order): the row 7.0 / 3.8 / 1.9%, 0.95; at the wall 3.2 /
// 1.3 / 0.51%, 1.34; the sides insulated at the wall too, normalised, 0.73 / 0.18 / 0.044%,
// 2.02 (raw 0.55 / 0.11 / 0.18%: the square lattice's moment 1.0056 stops it). Asserted: the
// insulated sides leave the field independent of y to 1e-12 (it is 1D, as the solution), and
// the normalised package converges at order >= 1.8 (the issue's target) to below a tenth of
// the row's error.
TEST(HeatConvergence, StripHeldAtTheSideItself) {
  struct Result {
    std::vector<double> l2;
    double order = 0, spread = 0;  // spread: the largest range of T along a column
  };
  const std::string insulated =
      "\n[[boundary]]\nregion = \"bottom\"\nfield = \"heat_flux\"\nvalue = 0.0\nat = \"wall\"\n"
      "\n[[boundary]]\nregion = \"top\"\nfield = \"heat_flux\"\nvalue = 0.0\nat = \"wall\"\n"
      "\n[[boundary]]\nregion = \"right\"\nfield = \"heat_flux\"\nvalue = 0.0\nat = \"wall\"\n";
  const std::vector<double> sizes{0.05, 0.025, 0.0125};
  const auto study = [&](const std::vector<std::string>& over, bool wall, bool sides) {
    Result res;
    for (const double h : sizes) {
      std::string text = strip(h, "explicit", 0.02, 0);
      if (sides) text.insert(text.find("[[stage]]"), insulated);
      auto sim = make(text, over);
      const RunSummary r = test::run(*sim, "strip_" + std::to_string(res.l2.size()), 2);
      const Particles& P = sim->state().particles;
      if (wall) {
        double e2 = 0, n2 = 0;
        for (std::size_t i = 0; i < P.n; ++i) {
          const double exact = erfc_strip(P.X[i], 1.0, r.time);
          e2 += (P.T[i] - exact) * (P.T[i] - exact);
          n2 += exact * exact;
        }
        res.l2.push_back(std::sqrt(e2 / n2));
      } else {
        res.l2.push_back(erfc_error(*sim, r.time));
      }
      std::map<long, std::pair<double, double>> column;  // by x in half spacings
      for (std::size_t i = 0; i < P.n; ++i) {
        auto [it, fresh] = column.try_emplace(std::lround(2 * P.X[i] / h), P.T[i], P.T[i]);
        it->second = {std::min(it->second.first, P.T[i]), std::max(it->second.second, P.T[i])};
      }
      for (const auto& [c, range] : column) {
        res.spread = std::max(res.spread, range.second - range.first);
      }
    }
    res.order = std::log(res.l2.front() / res.l2.back()) / std::log(sizes.front() / sizes.back());
    return res;
  };
  const std::string at_wall = "boundary[0].at=\"wall\"";
  const Result row = study({}, false, false);
  const Result wall = study({at_wall}, true, false);
  const Result sides = study({at_wall}, true, true);
  const Result both = study({at_wall, "heat.normalise=true"}, true, true);
  for (const auto& [name, r] : {std::pair{"row", row}, {"wall", wall},
                                {"wall, sides insulated at the wall", sides},
                                {"wall, sides insulated, normalised", both}}) {
    std::cout << "[strip held] " << name << ": L2 " << r.l2[0] << " / " << r.l2[1] << " / "
              << r.l2[2] << ", order " << r.order << ", spread along a column " << r.spread << "\n";
  }
  EXPECT_LT(sides.spread, 1e-12);
  EXPECT_LT(both.spread, 1e-12);
  EXPECT_GT(wall.spread, 1e-4);  // the truncated supports beside the natural sides
  EXPECT_GE(both.order, 1.8);
  EXPECT_LT(both.l2.back(), 0.1 * row.l2.back());
  EXPECT_LT(wall.l2.back(), row.l2.back());
}

}  // namespace
}  // namespace htmsph
