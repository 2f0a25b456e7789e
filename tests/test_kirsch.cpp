// Kirsch validation: scenarios/kirsch_hole.toml (a circular hole of radius a = 1 m, a / dx =
// 10, excavated in a 24 m x 24 m plate prestressed to sigma_v = 10 MPa, K0 = 1.2, with
// far-field tractions on its edges) run through htmsph::Simulation, and its settled state
// compared with the analytic solution.
//
// Reference: G. Kirsch (1898), Z. VDI 42, 797-807: an infinite, linear elastic plate, plane
// strain. Tension positive, far field Sx = -K0 sigma_v, Sy = -sigma_v, theta from +x,
// m = (Sx + Sy) / 2, d = (Sx - Sy) / 2, G = E / (2 (1 + nu)), kappa = 3 - 4 nu:
//   sigma_tt(r, theta) = m (1 + a^2/r^2) - d (1 + 3 a^4/r^4) cos 2theta
//   excavation-induced radial displacement (the Kirsch displacement minus that of the
//   uniform far field, since the run starts from the prestress at u = 0):
//   du_r(r, theta) = [2 m a^2 + 2 d ((kappa + 1) a^2 - a^4/r^2) cos 2theta] / (4 G r)
// (tools/kirsch.py derives both and draws the comparison.) Every particle is compared with
// the analytic value at its own (r, theta): the particle rows nearest the axes lie dx / 2 off
// them, and the wall particles 0 to dx outside r = a (those nearest the axes at 1.051 a).
//
// The scene treats the hole wall with [mechanics] surface = "consistent" (the quadratic
// gradient correction at one-sided neighbourhoods and the surface-consistency force,
// docs/MECHANICS.md, "Free surfaces"). Measured here (the means below): hoop stress of the
// wall row +2.60% (x axis) and +2.15% (y axis), against -5.0% / -5.4% with surface = "none";
// from the second row (r = 1.15 a) to r = 4 a within 2.1% on both axes; wall radial
// displacement +1.7% (theta = 0) and +1.2% (theta = 90 deg). Of these, the finite plate
// accounts for (plane-strain finite elements of the same square plate) +0.2% / +0.9% on the
// wall hoop stress, up to +0.9% along the axes, and +1.4% / +0.3% on the wall displacement.
// The wall-row error falls with the spacing (docs/VALIDATION.md, "Kirsch": +1.7% / +1.9% at
// a / dx = 20, where surface = "none" stays at -5.6%).
//
// Run time, Release, 2 threads (1061 steps of 57600 particles): 42 s on a 2-core machine
// that other builds shared (load 9).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <unistd.h>

#include "engine/scene/load.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/validate/references.hpp"

using namespace htmsph;

namespace {

// The reference, shared with `htmsph validate`.
using Kirsch = htmsph::reference::KirschHole;

/// Mean computed and analytic values over a set of particles.
struct Pair {
  double computed = 0, analytic = 0;
  int count = 0;
  void add(double c, double an) {
    computed += c;
    analytic += an;
    ++count;
  }
  [[nodiscard]] double error() const { return (computed - analytic) / analytic; }
};

}  // namespace

namespace {

/// Runs sim with its result in a temporary directory, removed afterwards (one directory per
/// process and run: another build's test_kirsch may run at the same time).
RunSummary run_in_scratch(Simulation& sim, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("htmsph_test_kirsch_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  RunOptions opt;
  opt.out_dir = dir;
  const RunSummary summary = sim.run(opt);
  std::filesystem::remove_all(dir);
  return summary;
}

/// Kirsch's solution for the scene's hole, far field and rock.
Kirsch kirsch_of(const Scene& scene) {
  const double E = *scene.materials[0][Prop::youngs_modulus];
  const double nu = *scene.materials[0][Prop::poisson_ratio];
  Kirsch K;
  K.a = scene.domain.holes.at(0).radius;
  K.Sy = -*scene.initial.vertical_stress;
  K.Sx = scene.initial.lateral_coefficient * K.Sy;
  K.G = E / (2 * (1 + nu));
  K.kappa = 3 - 4 * nu;
  return K;
}

/// What run_kirsch measures, per axis ([0]: x, [1]: y), and the final stresses.
struct KirschRun {
  Pair wall_hoop[2], second_hoop[2], wall_ur[2];
  double max_err[2] = {0, 0};  // from the second row to r = 4a, relative to the local value
  std::vector<double> sxx, syy, sxy;
  std::vector<std::uint8_t> active;
  double far_field = 0;        // |Sy| (Pa)
};

/// The Kirsch scene run to its stop rule with the links' gradients in double or float
/// (discretisation.link_precision), measured against Kirsch (1898).
void run_kirsch(Precision link_precision, KirschRun& out) {
  const auto t0 = std::chrono::steady_clock::now();
  Scene scene = load_scene(std::filesystem::path(HTMSPH_SOURCE_DIR) / "scenarios/kirsch_hole.toml");
  scene.discretisation.link_precision = link_precision;
  ASSERT_EQ(scene.domain.holes.size(), 1u);
  const Hole hole = scene.domain.holes[0];
  const double dx = scene.discretisation.spacing;
  ASSERT_GE(hole.radius / dx, 10.0 - 1e-9);  // a / dx >= 10
  ASSERT_TRUE(scene.initial.vertical_stress.has_value());
  ASSERT_EQ(scene.mechanics.surface, SurfaceTreatment::consistent);
  const Kirsch K = kirsch_of(scene);

  Simulation sim(std::move(scene));
  const RunSummary summary = run_in_scratch(sim, "lattice");
  ASSERT_EQ(summary.stage_steps.size(), 1u);
  // The stop rule (residual 1e-5) ended the stage, well before its cap of 6000 steps.
  EXPECT_LT(summary.stage_steps[0], sim.scene().stages[0].steps);

  const Particles& P = sim.state().particles;
  const int wall_bit = sim.state().groups.bit("wall:" + hole.name);
  ASSERT_GE(wall_bit, 0);
  const double pi = std::numbers::pi;

  // The rows nearest each half-axis, |offset| <= dx / 2, out to r = 4a; their particles
  // counted by the distance along the axis from the wall row.
  Pair wall_hoop[2], second_hoop[2];  // [0]: x axis, [1]: y axis
  double max_err[2] = {0, 0};         // from the second row to r = 4a
  double wall_along[2] = {1e300, 1e300}, wall_r[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < P.n; ++i) {
      if (!P.active[i]) continue;
      const double x = P.X[i] - hole.centre[0], y = P.Y[i] - hole.centre[1];
      const double r = std::hypot(x, y), th = std::atan2(y, x);
      for (int ax = 0; ax < 2; ++ax) {
        const double off = ax == 0 ? std::abs(y) : std::abs(x);
        const double along = ax == 0 ? std::abs(x) : std::abs(y);
        if (off > 0.5 * dx * (1 + 1e-6) || r > 4 * K.a + 1e-9) continue;
        if (pass == 0) {
          if (along < wall_along[ax]) wall_along[ax] = along, wall_r[ax] = r;
          continue;
        }
        const double stt = htmsph::reference::polar_stress(P.sxx[i], P.syy[i], P.sxy[i], th).tt;
        const double ana = K.hoop(r, th);
        const double row = (along - wall_along[ax]) / dx;
        if (row < 0.5) {
          wall_hoop[ax].add(stt, ana);
        } else {
          if (row < 1.5) second_hoop[ax].add(stt, ana);
          // Hoop stress on the axes is never small here (at least |Sy| = 10 MPa), so the
          // error is relative to the local analytic value.
          max_err[ax] = std::max(max_err[ax], std::abs(stt - ana) / std::abs(ana));
        }
      }
    }
  }
  // Wall radial displacement: the wall particles within 10 deg of each axis (both sides).
  Pair wall_ur[2];
  out.far_field = std::abs(K.Sy);
  out.sxx.assign(P.sxx.begin(), P.sxx.end());
  out.syy.assign(P.syy.begin(), P.syy.end());
  out.sxy.assign(P.sxy.begin(), P.sxy.end());
  out.active = P.active;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.active[i] || !P.in_group(i, wall_bit)) continue;
    const double x = P.X[i] - hole.centre[0], y = P.Y[i] - hole.centre[1];
    const double r = std::hypot(x, y), th = std::atan2(y, x);
    const double ur = P.ux[i] * std::cos(th) + P.uy[i] * std::sin(th);
    for (int ax = 0; ax < 2; ++ax) {
      const double axis = ax == 0 ? 0.0 : 0.5 * pi;
      // distance of theta from the axis modulo pi (both sides of the hole)
      const double dth = std::abs(std::remainder(th - axis, pi));
      if (dth <= 10 * pi / 180) wall_ur[ax].add(ur, K.induced_ur(r, th));
    }
  }
  for (int ax = 0; ax < 2; ++ax) {
    ASSERT_GT(wall_hoop[ax].count, 0);
    ASSERT_GT(second_hoop[ax].count, 0);
    ASSERT_GT(wall_ur[ax].count, 0);
  }
  const char* axis_name[2] = {"x axis (theta = 0)", "y axis (theta = 90 deg)"};
  for (int ax = 0; ax < 2; ++ax) {
    std::printf("%s: wall row r = %.3f a: hoop %.3f MPa vs Kirsch %.3f MPa (%+.2f%%); second row "
                "%+.2f%%; max error from the second row to 4a %.2f%%; wall u_r %.4f mm vs %.4f mm "
                "(%+.2f%%)\n",
                axis_name[ax], wall_r[ax] / K.a, wall_hoop[ax].computed / wall_hoop[ax].count / 1e6,
                wall_hoop[ax].analytic / wall_hoop[ax].count / 1e6, 100 * wall_hoop[ax].error(),
                100 * second_hoop[ax].error(), 100 * max_err[ax],
                wall_ur[ax].computed / wall_ur[ax].count * 1e3,
                wall_ur[ax].analytic / wall_ur[ax].count * 1e3, 100 * wall_ur[ax].error());
  }

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("Kirsch (%s link data): %lld steps, %.1f s\n",
              link_precision == Precision::float32 ? "float" : "double",
              static_cast<long long>(summary.steps), seconds);
  for (int ax = 0; ax < 2; ++ax) {
    out.wall_hoop[ax] = wall_hoop[ax];
    out.second_hoop[ax] = second_hoop[ax];
    out.wall_ur[ax] = wall_ur[ax];
    out.max_err[ax] = max_err[ax];
  }
}

/// The tolerances against Kirsch (1898), per axis.
void expect_kirsch(const KirschRun& k) {
  const char* axis_name[2] = {"x axis (theta = 0)", "y axis (theta = 90 deg)"};
  const auto& wall_hoop = k.wall_hoop;
  const auto& second_hoop = k.second_hoop;
  const auto& wall_ur = k.wall_ur;
  const auto& max_err = k.max_err;
  for (int ax = 0; ax < 2; ++ax) {
    SCOPED_TRACE(axis_name[ax]);
    // Hoop stress of the wall row (the particles nearest the hole on the rows beside the
    // axis), at the particles' radius: 3.5% (measured +2.60% / +2.15%; with surface =
    // "none" -5.0% / -5.4%, which this tolerance rejects).
    EXPECT_LT(std::abs(wall_hoop[ax].error()), 0.035);
    // Hoop stress along the axes from the second row (r = a + 1.5 dx) out to r = 4a: 3% of the
    // local analytic value (measured up to 2.1%, up to 0.9% of it the finite plate).
    EXPECT_LT(std::abs(second_hoop[ax].error()), 0.03);
    EXPECT_LT(max_err[ax], 0.03);
    // Excavation-induced radial displacement of the wall particles near each axis: 3%
    // (measured +1.7% / +1.2%; 1.4% / 0.3% of it is the finite plate).
    EXPECT_LT(std::abs(wall_ur[ax].error()), 0.03);
    // The wall moves into the hole.
    EXPECT_LT(wall_ur[ax].computed, 0.0);
  }
}

}  // namespace

// The accuracy cost of the float link data (docs/PERFORMANCE.md, "Float link data"): the F
// and momentum loops read W, dWx, dWy rounded to float (relative 6e-8). The same run to the
// same stop rule meets the same tolerances against Kirsch (1898), and its stresses differ
// from the double run's by at most 1e-6 of the far field (measured 1.4e-8: F reads the
// rounding through the displacement gradient, not through F itself). The double run is the
// validation itself; both in one test, so that the plate runs twice rather than three times.
TEST(Kirsch, CircularHoleMatchesKirsch1898AndFloatLinkDataMeetsTheSameTolerances) {
  KirschRun d, f;
  run_kirsch(Precision::float64, d);
  if (HasFatalFailure()) return;
  {
    SCOPED_TRACE("double link data");
    expect_kirsch(d);
  }
  run_kirsch(Precision::float32, f);
  if (HasFatalFailure()) return;
  SCOPED_TRACE("float link data");
  expect_kirsch(f);
  ASSERT_EQ(f.sxx.size(), d.sxx.size());
  double diff = 0;
  for (std::size_t i = 0; i < d.sxx.size(); ++i) {
    if (!d.active[i]) continue;
    diff = std::max({diff, std::abs(f.sxx[i] - d.sxx[i]), std::abs(f.syy[i] - d.syy[i]),
                     std::abs(f.sxy[i] - d.sxy[i])});
  }
  const double rel = diff / d.far_field;
  std::printf("float - double link data: largest stress difference %.3g of the far field\n", rel);
  EXPECT_GT(rel, 0.0);  // the float copies were read
  EXPECT_LT(rel, 1e-6);
  for (int ax = 0; ax < 2; ++ax) {
    EXPECT_NEAR(f.wall_hoop[ax].error(), d.wall_hoop[ax].error(), 1e-6) << ax;
    EXPECT_NEAR(f.wall_ur[ax].error(), d.wall_ur[ax].error(), 1e-6) << ax;
  }
}

// Fitted walls (docs/SCENE_FORMAT.md, "Fitted walls"): the same plate with [discretisation]
// walls = "fitted", its first layer of particles on the circle r = a + dx / 2 and the next at
// a + 3 dx / 2, and surface = "quadratic" (the quadratic gradient correction without the
// consistency force, whose neighbourhood-averaged stress holds the first layer at the radial
// stress of the rows inside it: -3.2 MPa where Kirsch has -1.0, and the hoop stress 2.0-4.45%
// too compressive). Reference: Kirsch (1898) at each particle's (r, theta). The issue's
// target: the first layer within 3% of the analytic hoop stress at every angle (measured
// +0.96% to +1.66%; the lattice's wall row: -11.9% to +3.0%), the second too (a regression
// bound; measured -0.83% to +0.00%).
TEST(Kirsch, FittedWallsReadTheSameHoopStressAllRound) {
  Scene scene = load_scene(std::filesystem::path(HTMSPH_SOURCE_DIR) / "scenarios/kirsch_hole.toml",
                           {"discretisation.walls=\"fitted\"", "mechanics.surface=\"quadratic\""});
  const Hole hole = scene.domain.holes.at(0);
  const double dx = scene.discretisation.spacing;
  const Kirsch K = kirsch_of(scene);
  Simulation sim(std::move(scene));
  (void)run_in_scratch(sim, "fitted");
  const Particles& P = sim.state().particles;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  int count[2] = {0, 0};
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.active[i]) continue;
    const double x = P.X[i] - hole.centre[0], y = P.Y[i] - hole.centre[1];
    const double r = std::hypot(x, y), th = std::atan2(y, x);
    for (int layer = 0; layer < 2; ++layer) {
      if (std::abs(r - (K.a + (layer + 0.5) * dx)) > 1e-9) continue;
      const double stt = htmsph::reference::polar_stress(P.sxx[i], P.syy[i], P.sxy[i], th).tt;
      const double err = (stt - K.hoop(r, th)) / std::abs(K.hoop(r, th));
      lo[layer] = std::min(lo[layer], err);
      hi[layer] = std::max(hi[layer], err);
      ++count[layer];
    }
  }
  std::printf("fitted walls: first layer (%d particles) hoop stress %+.2f%% to %+.2f%%, second (%d) "
              "%+.2f%% to %+.2f%%\n",
              count[0], 100 * lo[0], 100 * hi[0], count[1], 100 * lo[1], 100 * hi[1]);
  ASSERT_GT(count[0], 60);
  ASSERT_GT(count[1], 60);
  EXPECT_GT(lo[0], -0.03);
  EXPECT_LT(hi[0], 0.03);
  EXPECT_GT(lo[1], -0.03);
  EXPECT_LT(hi[1], 0.03);
}

namespace {

/// The hoop-stress error range (relative to each particle's own value) of the rings of width
/// dx around the wall, a + k dx <= r < a + (k + 1) dx, k = 0..3, after one step from the
/// exact excavation-induced Kirsch displacement (a step of cfl 0.001: the displacement moves
/// by about 1e-8 of itself), so that the stress is the engine's F and stress law applied to
/// the exact field, without its equilibrium.
std::vector<std::pair<double, double>> hoop_of_exact_displacement(const std::string& walls) {
  Scene scene = load_scene(std::filesystem::path(HTMSPH_SOURCE_DIR) / "scenarios/kirsch_hole.toml",
                           {"discretisation.walls=\"" + walls + "\"", "stage[0].steps = 1",
                            "stage[0].cfl = 0.001"});
  const Hole hole = scene.domain.holes.at(0);
  const double dx = scene.discretisation.spacing;
  const Kirsch K = kirsch_of(scene);
  Simulation sim(std::move(scene));
  Particles& U = sim.mutable_state().particles;
  for (std::size_t i = 0; i < U.n; ++i) {
    const double x = U.X[i] - hole.centre[0], y = U.Y[i] - hole.centre[1];
    const double r = std::hypot(x, y), th = std::atan2(y, x);
    if (r < K.a) continue;  // excavated
    const double ur = K.induced_ur(r, th), ut = K.induced_ut(r, th);
    U.ux[i] = ur * std::cos(th) - ut * std::sin(th);
    U.uy[i] = ur * std::sin(th) + ut * std::cos(th);
  }
  (void)run_in_scratch(sim, "exact_" + walls);
  const Particles& P = sim.state().particles;
  std::vector<std::pair<double, double>> range(4, {1e300, -1e300});
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.active[i]) continue;
    const double x = P.X[i] - hole.centre[0], y = P.Y[i] - hole.centre[1];
    const double r = std::hypot(x, y), th = std::atan2(y, x);
    const auto k = static_cast<std::size_t>(std::floor((r - K.a) / dx));
    if (r < K.a || k >= range.size()) continue;
    const double stt = htmsph::reference::polar_stress(P.sxx[i], P.syy[i], P.sxy[i], th).tt;
    const double err = (stt - K.hoop(r, th)) / std::abs(K.hoop(r, th));
    range[k] = {std::min(range[k].first, err), std::max(range[k].second, err)};
  }
  return range;
}

}  // namespace

// The gradient and stress law on the exact Kirsch displacement (Kirsch 1898; the induced
// u_r, u_theta of engine/validate/references.hpp), a/dx = 10, every particle of the four
// rings of width dx around the wall at every angle: on fitted walls within 1% of the
// analytic hoop stress (measured +0.16% to +0.50% in the first ring, -0.34% to +0.10% in
// the rest); the lattice's first ring reads up to +2.7% at its staircase corners. So what
// the settled plate's first layer is off by (FittedWallsReadTheSameHoopStressAllRound) comes
// from the discrete equilibrium the forces reach, not from the stress operator.
TEST(Kirsch, TheExactDisplacementGivesKirschsHoopStressOnFittedWalls) {
  const auto fitted = hoop_of_exact_displacement("fitted");
  const auto lattice = hoop_of_exact_displacement("lattice");
  for (std::size_t k = 0; k < fitted.size(); ++k) {
    std::printf("ring %zu: fitted %+.2f%% to %+.2f%%, lattice %+.2f%% to %+.2f%%\n", k,
                100 * fitted[k].first, 100 * fitted[k].second, 100 * lattice[k].first,
                100 * lattice[k].second);
    EXPECT_GT(fitted[k].first, -0.01) << k;
    EXPECT_LT(fitted[k].second, 0.01) << k;
  }
  // The staircase: the lattice's first ring is further off than the fitted one.
  EXPECT_GT(std::max(-lattice[0].first, lattice[0].second),
            2 * std::max(-fitted[0].first, fitted[0].second));
}
