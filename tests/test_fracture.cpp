// Virtual-link failure (kernels/link_failure.hpp, engine/sim/fracture.cpp): criteria,
// damage, Weibull strengths, invariants, and the failure of simple specimens against
// strength of materials.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/scene/load.hpp"
#include "tests/sim_test_support.hpp"
#include "engine/sim/fracture.hpp"
#include "engine/sim/simulation.hpp"
#include "kernels/gradient_correction.hpp"
#include "kernels/link_failure.hpp"
#include "kernels/simd.hpp"
#include "kernels/weibull.hpp"

using namespace htmsph;
using namespace htmsph::test;

namespace {

/// A block under a uniform prestress, balanced, for the criteria.
const char* kBlock = R"(
title = "stressed block"
[domain]
origin = [0.0, 0.0]
width = "1 m"
height = "1 m"
[discretisation]
spacing = "0.05 m"
support_factor = 3.015
[materials.rock]
density = "2600 kg/m^3"
youngs_modulus = "10 GPa"
poisson_ratio = 0.25
tensile_strength = "2 MPa"
cohesion = "5 MPa"
friction_angle = "30 deg"
[physics]
mechanics = true
fracture = true
[initial]
stress = ["-10 MPa", "-10 MPa", "0 MPa"]
[[stage]]
name = "hold"
kind = "loading"
steps = 5
[output]
fields = ["sigma", "D"]
every = 1000
)";

}  // namespace

// Mohr-Coulomb (Eq. 28) on the critical plane, tension positive: with p the mean pressure
// and tau the radius of the Mohr circle, shear failure when tau >= c cos(phi) + p sin(phi).
// Hydrostatic compression (tau = 0) is below it; a pure-shear state on top of p = 10 MPa
// just above (1.02x) breaks links in shear, just below (0.98x) breaks none. Both readings.
TEST(Fracture, MohrCoulombLimitOnHydrostaticAndShearStates) {
  const double c = 5e6, phi = 30 * std::acos(-1.0) / 180, p = 10e6;
  const double limit = c * std::cos(phi) + p * std::sin(phi);
  for (const std::string plane : {"principal", "link"}) {
    {
      auto sim = make(kBlock, {"fracture.plane = \"" + plane + "\""});
      run(*sim, "hydro");
      EXPECT_EQ(sim->fracture()->stats().broken, 0) << plane;
    }
    for (const double f : {0.98, 1.02}) {
      // On the link plane at angle theta from a principal axis, tau sin(2 theta) >=
      // c + (p - tau cos(2 theta)) tan(phi) first holds at the critical angle, for the same
      // tau: the two readings share the limit when a link lies near that angle.
      const double tau = f * limit;
      std::ostringstream s;
      s.precision(17);
      s << "initial.stress = [" << -p + tau << ", " << -p - tau << ", 0]";
      auto sim = make(kBlock, {"fracture.plane = \"" + plane + "\"", s.str()});
      run(*sim, "shear");
      const FractureStats& st = sim->fracture()->stats();
      if (f < 1) {
        EXPECT_EQ(st.broken, 0) << plane;
      } else {
        EXPECT_GT(st.shear, 0) << plane;
        // The first breaks are in shear; the redistribution may add tension later.
        const Links& L = sim->state().links;
        std::int32_t first = INT32_MAX;
        for (std::size_t k = 0; k < L.size(); ++k) {
          if (L.mode[k] != 0) first = std::min(first, L.broken_step[k]);
        }
        for (std::size_t k = 0; k < L.size(); ++k) {
          if (L.broken_step[k] == first) {
            EXPECT_EQ(L.mode[k], 2) << plane;
          }
        }
      }
    }
  }
}

// Terzaghi's effective stress (docs/FRACTURE.md, "Which stress"): the block's in-plane
// isotropic total stress -10 MPa with a uniform pore pressure p (alpha = 1, no flow: p
// stays) has the effective in-plane stress p - 10 MPa, which breaks links in tension once
// it reaches the tensile strength 2 MPa (a hydraulic fracture): with the in-plane stresses
// alone (`out_of_plane_stress = "ignored"`, the criteria before plane strain's sigma_zz
// entered them) none at p = 11.9 MPa, tension at 12.1 MPa; read on the total stress
// (`stress = "total"`) nothing breaks at 12.1 MPa, nor with the Biot stress term off (the
// mechanics does not see p). The plane-strain prestress sigma_zz = nu (sxx + syy) = -5 MPa
// is the least compression, and with it (the default) the same pore-pressure shift makes it
// the largest effective principal stress: tension at p = 7.1 MPa, none at 6.9 MPa, and
// none on the total stress at 12.1 MPa.
TEST(Fracture, PorePressureBreaksLinksThroughTheEffectiveStress) {
  auto with_p = [](double p, std::vector<std::string> more) {
    std::vector<std::string> o{"physics.seepage = true",
                               "materials.rock.hydraulic_conductivity = \"1e-12 m/s\"",
                               "materials.rock.porosity = 0.1",
                               "initial.pore_pressure = \"" + std::to_string(p / 1e6) + " MPa\""};
    o.insert(o.end(), more.begin(), more.end());
    auto sim = make(kBlock, o);
    run(*sim, "effective");
    return sim->fracture()->stats();
  };
  const std::string in_plane = "fracture.out_of_plane_stress = \"ignored\"";
  EXPECT_EQ(with_p(11.9e6, {in_plane}).broken, 0);
  const FractureStats above = with_p(12.1e6, {in_plane});
  EXPECT_GT(above.tension, 0);
  EXPECT_EQ(above.shear, 0);
  EXPECT_EQ(with_p(12.1e6, {in_plane, "fracture.stress = \"total\""}).broken, 0);
  EXPECT_EQ(with_p(12.1e6, {in_plane, "physics.coupling = \"TM\""}).broken, 0);

  EXPECT_EQ(with_p(6.9e6, {}).broken, 0);
  const FractureStats plane_strain = with_p(7.1e6, {});
  EXPECT_GT(plane_strain.tension, 0);
  EXPECT_EQ(plane_strain.shear, 0);
  EXPECT_EQ(with_p(12.1e6, {"fracture.stress = \"total\""}).broken, 0);
}

// The bound that skips pairs far from failure (LinkFailureInput::bounds: the
// largest principal stress and radius + sin(phi) centre are convex in the stress, and the
// link stress is the mean of its ends'; per-particle slacks for mean strengths) changes no
// decision: on random stress fields that
// break 5-50% of the pairs, with Weibull-like strengths, two materials, both
// readings and both strength rules, without and with an out-of-plane stress szz (a field
// that is the largest principal stress in places and the least in others), the links,
// modes and steps with the bound are those of the full reading, and the bound skips some
// pairs' full reading (the count of pairs whose mean bound is below both limits is > 0).
// Reference: the full reading itself. With szz the principal reading breaks other pairs
// than without it (the field matters), the link reading the same ones (it does not read
// szz).
namespace {

/// Stresses and strengths near failure on the particles P (Pa): smooth fields plus noise,
/// neighbours alike, so that some pairs are far from failure and some fail.
struct NearFailure {
  std::vector<double> sxx, syy, sxy, szz, ft, c;
  NearFailure(const Particles& P, std::uint32_t seed)
      : sxx(P.n), syy(P.n), sxy(P.n), szz(P.n), ft(P.n), c(P.n) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    for (std::size_t i = 0; i < P.n; ++i) {
      const double x = P.X[i], y = P.Y[i];
      sxx[i] = (-10 + 14 * x + 2 * u(rng)) * 1e6;
      syy[i] = (-12 + 6 * y + 2 * u(rng)) * 1e6;
      sxy[i] = (4 * (x - y) + u(rng)) * 1e6;
      ft[i] = (1.5 + u(rng)) * 1e6;
      c[i] = (4 + 2 * u(rng)) * 1e6;
      szz[i] = (-16 + 20 * x * y + 2 * u(rng)) * 1e6;  // -16 .. +6 MPa
    }
  }
};

}  // namespace

TEST(Fracture, FailureBoundSkipsOnlyPairsThatCannotFail) {
  auto sim = make(kBlock);
  const Links& L0 = sim->state().links;
  const Particles& P = sim->state().particles;
  const std::size_t n = P.n;
  const NearFailure f(P, 7);
  const std::vector<double>&sxx = f.sxx, &syy = f.syy, &sxy = f.sxy, &szz = f.szz, &ft = f.ft,
                           &c = f.c;
  const std::vector<double> zero(n, 0.0);
  std::vector<std::uint16_t> mat(n);
  for (std::size_t i = 0; i < n; ++i) mat[i] = P.Y[i] > 0.7 ? 1 : 0;
  const std::vector<double> sin_phi{std::sin(0.5), std::sin(0.7)}, cos_phi{std::cos(0.5), std::cos(0.7)};
  std::size_t skippable[2] = {0, 0};  // without, with szz
  for (const bool link_plane : {false, true}) {
    for (const bool minimum : {false, true}) {
      std::vector<std::uint8_t> mode_in_plane;
      for (const bool out_of_plane : {false, true}) {
        SCOPED_TRACE(std::string(link_plane ? "link" : "principal") +
                     (minimum ? " minimum" : " mean") + (out_of_plane ? " szz" : ""));
        LinkFailureInput in{L0.offsets, L0.neighbour, L0.twin, sxx,     syy,     sxy,
                            P.X,        P.Y,          zero,    zero,    ft,      c,
                            mat,        sin_phi,      cos_phi, {},      link_plane, minimum};
        if (out_of_plane) in.szz = szz;
        std::vector<std::uint8_t> intact_a(L0.intact), mode_a(L0.size(), 0);
        std::vector<std::int32_t> step_a(L0.size(), -1);
        const std::size_t broken_a = fail_links(in, {intact_a, mode_a, step_a}, 3, 0, n);
        std::vector<double> bounds(2 * n);
        failure_bounds(in, bounds, 0, n);
        in.bounds = bounds;
        std::vector<std::uint8_t> intact_b(L0.intact), mode_b(L0.size(), 0);
        std::vector<std::int32_t> step_b(L0.size(), -1);
        std::size_t broken_b = 0;
        for (std::size_t b = 0; b < n; b += 13) {
          broken_b += fail_links(in, {intact_b, mode_b, step_b}, 3, b, std::min(n, b + 13));
        }
        const std::size_t pairs = L0.size() / 2;
        EXPECT_GT(broken_a, pairs / 20);
        EXPECT_LT(broken_a, pairs / 2);
        EXPECT_EQ(broken_b, broken_a);
        EXPECT_EQ(intact_b, intact_a);
        EXPECT_EQ(mode_b, mode_a);
        EXPECT_EQ(step_b, step_a);
        if (!out_of_plane) {
          mode_in_plane = mode_a;
        } else if (link_plane) {
          EXPECT_EQ(mode_a, mode_in_plane);
        } else {
          std::size_t differ = 0;
          for (std::size_t k = 0; k < mode_a.size(); ++k) differ += mode_a[k] != mode_in_plane[k];
          EXPECT_GT(differ, pairs / 100);
        }
        for (std::size_t i = 0; i < n; ++i) {
          for (std::uint32_t k = L0.offsets[i]; k < L0.offsets[i + 1]; ++k) {
            const std::uint32_t j = L0.neighbour[k];
            if (j < i || mat[i] != mat[j]) continue;
            if (!minimum) {  // the slacks' test
              skippable[out_of_plane] +=
                  bounds[2 * i] + bounds[2 * j] < 0 && bounds[2 * i + 1] + bounds[2 * j + 1] < 0;
              continue;
            }
            const double t = std::min(ft[i], ft[j]), cc = std::min(c[i], c[j]);
            skippable[out_of_plane] +=
                0.5 * (bounds[2 * i] + bounds[2 * j]) < 0.999 * t &&
                0.5 * (bounds[2 * i + 1] + bounds[2 * j + 1]) < 0.999 * cc * cos_phi[mat[i]];
          }
        }
      }
    }
  }
  EXPECT_GT(skippable[0], 0u);
  EXPECT_GT(skippable[1], 0u);
}

// failure_bounds and fail_links on every run-time SIMD path (the slacks' screen W links at a
// time) against their references (the bounds bitwise, both strength rules; the links with
// the same bounds): the block's stresses near failure, every 17th
// pair already broken, every 23rd particle inactive, one material and two, the principal
// reading with and without sigma_zz and the link reading, whole and split ranges (rows of
// every length, so every tail of a register): the same count, intact flags, modes and steps.
TEST(Fracture, FailureTestOnEveryPathGivesTheReference) {
  auto sim = make(kBlock);
  const Links& L0 = sim->state().links;
  const Particles& P = sim->state().particles;
  const std::size_t n = P.n;
  const NearFailure f(P, 9);
  const std::vector<double>&sxx = f.sxx, &syy = f.syy, &sxy = f.sxy, &szz = f.szz, &ft = f.ft,
                           &c = f.c;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> ux(n), uy(n);
  std::vector<std::uint16_t> two(n), one(n, 0);
  std::vector<std::uint8_t> active(n, 1), intact0(L0.intact);
  for (std::size_t i = 0; i < n; ++i) {
    ux[i] = 1e-4 * u(rng);
    uy[i] = 1e-4 * u(rng);
    two[i] = P.X[i] > 0.6 ? 1 : 0;
    if (i % 23 == 5) active[i] = 0;
  }
  for (std::size_t k = 0; k < L0.size(); k += 17) intact0[k] = intact0[L0.twin[k]] = 0;
  const std::vector<double> sin2{std::sin(0.5), std::sin(0.7)}, cos2{std::cos(0.5), std::cos(0.7)};
  const std::vector<double> sin1{std::sin(0.5)}, cos1{std::cos(0.5)};
  int compared = 0;
  for (const bool several : {false, true}) {
    for (const int reading : {0, 1, 2}) {  // principal, principal with szz, link
      SCOPED_TRACE(std::string(several ? "two materials" : "one material") + " reading " +
                   std::to_string(reading));
      LinkFailureInput in{L0.offsets, L0.neighbour, L0.twin, sxx, syy, sxy, P.X, P.Y, ux, uy,
                          ft, c, several ? two : one, several ? sin2 : sin1,
                          several ? cos2 : cos1, active, reading == 2, false};
      if (reading == 1) in.szz = szz;
      for (const bool minimum : {true, false}) {  // the bounds of both rules, bitwise
        in.minimum = minimum;
        std::vector<double> ref(2 * n), got(2 * n);
        failure_bounds_reference(in, ref, 0, n);
        for (const SimdPath path : simd_paths_available()) {
          const SimdPathScope scope(path);
          std::fill(got.begin(), got.end(), -1.0);
          for (std::size_t b = 0; b < n; b += 13) failure_bounds(in, got, b, std::min(n, b + 13));
          EXPECT_EQ(0, std::memcmp(got.data(), ref.data(), ref.size() * sizeof(double)))
              << simd_path_name(path) << (minimum ? " minimum" : " mean");
        }
      }
      std::vector<double> bounds(2 * n);
      failure_bounds_reference(in, bounds, 0, n);
      in.bounds = bounds;
      std::vector<std::uint8_t> intact_r(intact0), mode_r(L0.size(), 0);
      std::vector<std::int32_t> step_r(L0.size(), -1);
      const std::size_t broken_r = fail_links_reference(in, {intact_r, mode_r, step_r}, 4, 0, n);
      EXPECT_GT(broken_r, L0.size() / 40);
      EXPECT_LT(broken_r, L0.size() / 4);
      for (const SimdPath path : simd_paths_available()) {
        SCOPED_TRACE(std::string(simd_path_name(path)));
        const SimdPathScope scope(path);
        for (const std::size_t part : {n, std::size_t{13}}) {
          std::vector<std::uint8_t> intact(intact0), mode(L0.size(), 0);
          std::vector<std::int32_t> step(L0.size(), -1);
          std::size_t broken = 0;
          for (std::size_t b = 0; b < n; b += part) {
            broken += fail_links(in, {intact, mode, step}, 4, b, std::min(n, b + part));
          }
          EXPECT_EQ(broken, broken_r);
          EXPECT_EQ(intact, intact_r);
          EXPECT_EQ(mode, mode_r);
          EXPECT_EQ(step, step_r);
        }
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 6 * static_cast<int>(simd_paths_available().size()));
}

namespace {

struct UniformFailure {
  std::size_t broken = 0, tension = 0, shear = 0, pairs = 0;
};

/// fail_links on the stressed block's links under one uniform stress (Pa), tensile strength
/// 2 MPa, cohesion 5 MPa, phi 30 deg: szz NaN passes no out-of-plane stress (the reading
/// "ignored"); bounded: with the failure bounds' skip.
UniformFailure fail_uniform(double sxx, double syy, double sxy, double szz, bool link_plane,
                            bool bounded) {
  static const std::unique_ptr<Simulation> sim = make(kBlock);
  const Links& L0 = sim->state().links;
  const Particles& P = sim->state().particles;
  const std::size_t n = P.n;
  const std::vector<double> xx(n, sxx), yy(n, syy), xy(n, sxy), zz(n, szz), zero(n, 0.0);
  const std::vector<double> ft(n, 2e6), c(n, 5e6);
  const std::vector<std::uint16_t> mat(n, 0);
  const std::vector<double> sin_phi{0.5}, cos_phi{std::sqrt(0.75)};
  LinkFailureInput in{L0.offsets, L0.neighbour, L0.twin, xx,      yy, xy,
                      P.X,        P.Y,          zero,    zero,    ft, c,
                      mat,        sin_phi,      cos_phi, {},      link_plane};
  if (!std::isnan(szz)) in.szz = zz;
  std::vector<double> bounds(2 * n);
  if (bounded) {
    failure_bounds(in, bounds, 0, n);
    in.bounds = bounds;
  }
  std::vector<std::uint8_t> intact(L0.intact), mode(L0.size(), 0);
  std::vector<std::int32_t> step(L0.size(), -1);
  UniformFailure f;
  f.broken = fail_links(in, {intact, mode, step}, 1, 0, n);
  f.pairs = L0.size() / 2;
  for (std::size_t k = 0; k < L0.size(); ++k) {
    f.tension += mode[k] == static_cast<std::uint8_t>(LinkFailureMode::tension);
    f.shear += mode[k] == static_cast<std::uint8_t>(LinkFailureMode::shear);
  }
  f.tension /= 2;  // each pair's link and twin
  f.shear /= 2;
  return f;
}

}  // namespace

// Plane strain (docs/FRACTURE.md, "The out-of-plane stress"): in-plane compression -1 MPa
// with 0.5 MPa of shear (in-plane s1 = -0.5 MPa, far from the tensile strength 2 MPa and
// from the Mohr-Coulomb line) and sigma_zz = 2.04 MPa, the largest principal stress: the
// principal reading with szz breaks every pair in tension; at szz = 1.96 MPa none; without
// szz (the reading "ignored") none; the link reading (which does not read szz) none. With
// and without the bounds' skip.
TEST(Fracture, OutOfPlaneTensionBreaksLinksOnlyWithTheOutOfPlaneStress) {
  const double ft = 2e6;
  for (const bool bounded : {false, true}) {
    SCOPED_TRACE(bounded ? "bounded" : "full");
    const UniformFailure above = fail_uniform(-1e6, -1e6, 0.5e6, 1.02 * ft, false, bounded);
    EXPECT_EQ(above.broken, above.pairs);
    EXPECT_EQ(above.tension, above.pairs);
    EXPECT_EQ(fail_uniform(-1e6, -1e6, 0.5e6, 0.98 * ft, false, bounded).broken, 0u);
    EXPECT_EQ(fail_uniform(-1e6, -1e6, 0.5e6, NAN, false, bounded).broken, 0u);
    EXPECT_EQ(fail_uniform(-1e6, -1e6, 0.5e6, 1.02 * ft, true, bounded).broken, 0u);
  }
}

// Plane strain, the Mohr circle: in-plane s1 = -2 MPa, s2 = -12 MPa (radius 5 MPa, below the
// Mohr-Coulomb line's 7.83 MPa at its centre, c = 5 MPa, phi = 30 deg) and sigma_zz the least
// principal stress: the circle from szz to s1 reaches the line at
// szz = (s1 (1 + sin phi) - 2 c cos phi) / (1 - sin phi) = -23.32 MPa. At 1.02x that the
// principal reading with szz breaks every pair in shear (none in tension), at 0.98x none;
// without szz none; the link reading (szz does not enter the stress on the link's plane)
// none. With and without the bounds' skip.
TEST(Fracture, OutOfPlaneStressWidensTheMohrCircleToShearFailure) {
  const double s1 = -2e6, c = 5e6, sp = 0.5, cp = std::sqrt(0.75);
  const double limit = (s1 * (1 + sp) - 2 * c * cp) / (1 - sp);
  EXPECT_NEAR(limit, -23.32e6, 0.01e6);
  for (const bool bounded : {false, true}) {
    SCOPED_TRACE(bounded ? "bounded" : "full");
    const UniformFailure above = fail_uniform(s1, -12e6, 0.0, 1.02 * limit, false, bounded);
    EXPECT_EQ(above.broken, above.pairs);
    EXPECT_EQ(above.shear, above.pairs);
    EXPECT_EQ(above.tension, 0u);
    EXPECT_EQ(fail_uniform(s1, -12e6, 0.0, 0.98 * limit, false, bounded).broken, 0u);
    EXPECT_EQ(fail_uniform(s1, -12e6, 0.0, NAN, false, bounded).broken, 0u);
    EXPECT_EQ(fail_uniform(s1, -12e6, 0.0, 1.02 * limit, true, bounded).broken, 0u);
  }
}

// Where sigma_zz lies between the in-plane principal stresses the reading with it is the
// in-plane reading bit for bit (kernels/link_failure.cpp, largest_circle): on a random
// field that breaks about a third of the pairs, szz at each particle the centre of its
// in-plane Mohr circle (so the link's mean lies on the link's circle too) gives the same
// links, modes and steps as no szz, with and without the bounds.
TEST(Fracture, IntermediateOutOfPlaneStressChangesNoDecision) {
  auto sim = make(kBlock);
  const Links& L0 = sim->state().links;
  const Particles& P = sim->state().particles;
  const std::size_t n = P.n;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> sxx(n), syy(n), sxy(n), szz(n), ft(n), c(n), zero(n, 0.0);
  const std::vector<std::uint16_t> mat(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    sxx[i] = (-10 + 14 * P.X[i] + 2 * u(rng)) * 1e6;
    syy[i] = (-12 + 6 * P.Y[i] + 2 * u(rng)) * 1e6;
    sxy[i] = (2 + 4 * (P.X[i] - P.Y[i]) + u(rng)) * 1e6;  // radius >= 1 MPa mostly
    szz[i] = 0.5 * (sxx[i] + syy[i]);
    ft[i] = (1.5 + u(rng)) * 1e6;
    c[i] = (4 + 2 * u(rng)) * 1e6;
  }
  const std::vector<double> sin_phi{std::sin(0.5)}, cos_phi{std::cos(0.5)};
  for (const bool bounded : {false, true}) {
    std::vector<std::uint8_t> mode[2];
    std::vector<std::int32_t> step[2];
    std::size_t broken[2];
    for (const int with : {0, 1}) {
      LinkFailureInput in{L0.offsets, L0.neighbour, L0.twin, sxx,     syy, sxy,
                          P.X,        P.Y,          zero,    zero,    ft,  c,
                          mat,        sin_phi,      cos_phi, {}};
      if (with) in.szz = szz;
      std::vector<double> bounds(2 * n);
      if (bounded) {
        failure_bounds(in, bounds, 0, n);
        in.bounds = bounds;
      }
      std::vector<std::uint8_t> intact(L0.intact);
      mode[with].assign(L0.size(), 0);
      step[with].assign(L0.size(), -1);
      broken[with] = fail_links(in, {intact, mode[with], step[with]}, 2, 0, n);
    }
    EXPECT_GT(broken[0], L0.size() / 2 / 10) << bounded;
    EXPECT_EQ(broken[1], broken[0]) << bounded;
    EXPECT_EQ(mode[1], mode[0]) << bounded;
    EXPECT_EQ(step[1], step[0]) << bounded;
  }
}

// Invariants: a link and its twin are broken together with one mode and step; D is in
// [0, 1], zero without broken links and never decreases; a broken link never heals.
// Critical stretch (LinkFailureInput::critical_stretch): under a uniform compression that
// breaks nothing by the stress criteria, particle q moved right by 1.1% of the spacing
// stretches its pair with the left nearest neighbour by 1.1% (every other pair by 0.55% or
// less, or shortens it): with critical_stretch 0.01 exactly that pair breaks, in tension,
// also with the bounds' skip on (the stretch is read first); with 0.012 or 0 none does.
TEST(Fracture, CriticalStretchBreaksTheOverstretchedPairWhateverTheStress) {
  auto sim = make(kBlock);
  const Links& L0 = sim->state().links;
  const Particles& P = sim->state().particles;
  const std::size_t n = P.n;
  const double dx = 0.05;
  const std::size_t q = nearest(P, 0.525, 0.525), left = nearest(P, 0.475, 0.525);
  std::vector<double> sxx(n, -10e6), syy(n, -10e6), sxy(n, 0.0), ux(n, 0.0), uy(n, 0.0);
  ux[q] = 0.011 * dx;
  const std::vector<double> ft(n, 2e6), c(n, 5e6);
  const std::vector<std::uint16_t> mat(n, 0);
  const std::vector<double> sin_phi{0.5}, cos_phi{std::sqrt(0.75)};
  for (const double stretch : {0.01, 0.012, 0.0}) {
    for (const bool bounded : {false, true}) {
      SCOPED_TRACE(std::to_string(stretch) + (bounded ? " bounded" : ""));
      LinkFailureInput in{L0.offsets, L0.neighbour, L0.twin, sxx,     syy,   sxy,
                          P.X,        P.Y,          ux,      uy,      ft,    c,
                          mat,        sin_phi,      cos_phi, {},      false, false,
                          stretch};
      std::vector<double> bounds(2 * n);
      if (bounded) {
        failure_bounds(in, bounds, 0, n);
        in.bounds = bounds;
      }
      std::vector<std::uint8_t> intact(L0.intact), mode(L0.size(), 0);
      std::vector<std::int32_t> step(L0.size(), -1);
      const std::size_t broken = fail_links(in, {intact, mode, step}, 4, 0, n);
      if (stretch != 0.01) {
        EXPECT_EQ(broken, 0u);
        continue;
      }
      ASSERT_EQ(broken, 1u);
      for (std::uint32_t k = L0.offsets[q]; k < L0.offsets[q + 1]; ++k) {
        const bool the_pair = L0.neighbour[k] == left;
        EXPECT_EQ(intact[k], the_pair ? 0 : 1);
        EXPECT_EQ(intact[L0.twin[k]], intact[k]);
        if (the_pair) {
          EXPECT_EQ(mode[k], static_cast<std::uint8_t>(LinkFailureMode::tension));
          EXPECT_EQ(step[L0.twin[k]], 4);
        }
      }
    }
  }
}

TEST(Fracture, TwinsBreakTogetherAndDamageIsBounded) {
  const double c = 5e6, phi = 30 * std::acos(-1.0) / 180, p = 10e6;
  const double tau = 1.1 * (c * std::cos(phi) + p * std::sin(phi));
  std::ostringstream s;
  s << "initial.stress = [" << -p + tau << ", " << -p - tau << ", 0]";
  auto sim = make(kBlock, {s.str(), "stage[0].steps = 20"});
  run(*sim, "twins");
  const SimState& st = sim->state();
  const Links& L = st.links;
  std::size_t broken = 0;
  for (std::size_t k = 0; k < L.size(); ++k) {
    EXPECT_EQ(L.intact[k], L.intact[L.twin[k]]);
    EXPECT_EQ(L.mode[k], L.mode[L.twin[k]]);
    EXPECT_EQ(L.broken_step[k], L.broken_step[L.twin[k]]);
    EXPECT_EQ(L.intact[k] == 0, L.mode[k] != 0);
    broken += L.intact[k] == 0;
  }
  EXPECT_GT(broken, 0u);
  for (std::size_t i = 0; i < st.particles.n; ++i) {
    EXPECT_GE(st.particles.D[i], 0.0);
    EXPECT_LE(st.particles.D[i], 1.0);
  }
  EXPECT_EQ(static_cast<std::size_t>(2 * sim->fracture()->stats().broken), broken);
}

// Weibull strengths (Eq. 33): with the mean given, the sample mean and the modulus fitted
// from 10^5 samples (maximum likelihood, Newton on the profile equation) match the
// requested values within 3%; samples are a pure function of (seed, index).
TEST(Fracture, WeibullSamplesHaveTheRequestedMeanAndModulus) {
  const double m = 8, mean = 6e6;
  const double x0 = weibull_scale_for_mean(mean, m);
  const int n = 100000;
  std::vector<double> x(n);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = weibull_sample(7, static_cast<std::uint64_t>(i), 1, m, x0);
    sum += x[static_cast<std::size_t>(i)];
  }
  EXPECT_NEAR(sum / n / mean, 1.0, 0.03);
  // MLE of the modulus: 1/k + mean(ln x) - sum(x^k ln x) / sum(x^k) = 0.
  double mlnx = 0;
  for (double v : x) mlnx += std::log(v / x0);
  mlnx /= n;
  double k = 1;
  for (int it = 0; it < 50; ++it) {
    double a = 0, b = 0, c2 = 0;
    for (double v : x) {
      const double l = std::log(v / x0), p = std::pow(v / x0, k);
      a += p;
      b += p * l;
      c2 += p * l * l;
    }
    const double g = 1 / k + mlnx - b / a;
    const double dg = -1 / (k * k) - (c2 * a - b * b) / (a * a);
    k -= g / dg;
  }
  EXPECT_NEAR(k / m, 1.0, 0.03);
  EXPECT_EQ(weibull_sample(7, 123, 1, m, x0), weibull_sample(7, 123, 1, m, x0));
  EXPECT_NE(weibull_sample(7, 123, 1, m, x0), weibull_sample(8, 123, 1, m, x0));
  EXPECT_NE(weibull_sample(7, 123, 1, m, x0), weibull_sample(7, 123, 2, m, x0));
}

// The strength field of a scene is the same for any thread count and any coupling
// condition (it depends on the seed and the particle only).
TEST(Fracture, StrengthFieldIndependentOfThreadsAndCoupling) {
  std::string text = kBlock;
  text += "\n[heterogeneity]\nmodulus = 5\ngiven = \"mean\"\ntensile_strength = true\nseed = 99\n";
  std::vector<double> c1, c2, t1;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto sim = make(text);
    c1 = sim->fracture()->cohesion();
    t1 = sim->fracture()->tensile();
  }
  {
    auto sim = make(text, {"physics.heat = true", "materials.rock.thermal_conductivity = 2.0",
                           "materials.rock.specific_heat = 800.0"});
    c2 = sim->fracture()->cohesion();
  }
  EXPECT_EQ(c1, c2);
  EXPECT_NE(c1, t1);
  const double mean = std::accumulate(c1.begin(), c1.end(), 0.0) / static_cast<double>(c1.size());
  EXPECT_NEAR(mean / 5e6, 1.0, 0.1);  // 400 samples of modulus 5: sd of the mean ~1.1%
}

namespace {

const char* kTensionBar = R"(
title = "bar in uniaxial tension"
[domain]
origin = [0.0, 0.0]
width = "1 m"
height = "0.1 m"
[discretisation]
spacing = "0.01 m"
support_factor = 3.015
[materials.rock]
density = "2500 kg/m^3"
youngs_modulus = "10 GPa"
poisson_ratio = 0.25
tensile_strength = "1 MPa"
cohesion = "20 MPa"
friction_angle = "30 deg"
[materials.grip_left]
region = "grip_left"
tensile_strength = "100 MPa"
[materials.grip_right]
region = "grip_right"
tensile_strength = "100 MPa"
[[region]]
name = "grip_left"
shape = "box"
min = [-0.1, -0.1]
max = [0.1, 0.2]
[[region]]
name = "grip_right"
shape = "box"
min = [0.9, -0.1]
max = [1.1, 0.2]
[physics]
mechanics = true
fracture = true
[[boundary]]
region = "left"
field = "displacement_x"
value = 0
[[boundary]]
region = "right"
field = "velocity_x"
value = 0.005
[[stage]]
name = "pull"
kind = "loading"
duration = "0.03 s"
viscous_damping = "2000 1/s"
[[monitor]]
name = "mid"
point = [0.505, 0.055]
quantities = ["sxx"]
[output]
fields = ["u", "sigma", "D"]
every = 100000
)";

}  // namespace

// A bar in uniaxial tension with uniform strength, pulled slowly (quasi-static: the pull
// lasts ~70 wave transits, with viscous damping) by strong grips (the end tenths, as a
// dog-bone specimen: the SPH rows next to a constrained end carry ~7% more than the gauge
// section): the first link breaks when the stress in the gauge section reaches the
// tensile strength, within 5%, and none before. Reference: strength of
// materials, sigma = sigma_t at failure.
TEST(FractureValidation, TensionBarFailsAtTheTensileStrength) {
  auto sim = make(kTensionBar);
  const RunSummary s = run(*sim, "tension");
  const Links& L = sim->state().links;
  std::int32_t first = -1;
  for (std::size_t k = 0; k < L.size(); ++k) {
    if (L.mode[k] == 1 && (first < 0 || L.broken_step[k] < first)) first = L.broken_step[k];
  }
  ASSERT_GE(first, 0) << "the bar did not break";
  // The stress at mid-bar at the step the first link broke.
  std::ifstream f(s.result.parent_path() / "monitors/mid.csv");
  std::string line;
  std::getline(f, line);
  double at_failure = NAN, before = -INFINITY;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::string a, b, c;
    std::getline(ls, a, ',');
    std::getline(ls, b, ',');
    std::getline(ls, c, ',');
    const long step = std::strtol(b.c_str(), nullptr, 10);
    const double sxx = std::strtod(c.c_str(), nullptr);
    if (step < first) before = std::max(before, sxx);
    if (step == first) at_failure = sxx;
  }
  EXPECT_NEAR(at_failure / 1e6, 1.0, 0.05) << "first break at step " << first;
  EXPECT_LT(before, 1e6 * 1.05);
  EXPECT_EQ(sim->fracture()->stats().shear, 0);
}

namespace {

// Two halves of a block separated by a flaw across its whole width, pressed together.
const char* kSplitBlock = R"(
title = "split block"
[domain]
origin = [0.0, 0.0]
width = "1 m"
height = "1 m"
[discretisation]
spacing = "0.05 m"
support_factor = 3.015
[materials.rock]
density = "2600 kg/m^3"
youngs_modulus = "10 GPa"
poisson_ratio = 0.25
tensile_strength = "100 MPa"
cohesion = "100 MPa"
friction_angle = "30 deg"
[physics]
mechanics = true
fracture = true
[fracture]
contact = true
[[flaw]]
start = [0.0, 0.5]
end = [1.0, 0.5]
[[boundary]]
region = "bottom"
field = "normal_displacement"
value = 0
[[boundary]]
region = "left"
field = "normal_displacement"
value = 0
[[boundary]]
region = "right"
field = "normal_displacement"
value = 0
[[boundary]]
region = "top"
field = "normal_pressure"
value = "1 MPa"
[[stage]]
name = "press"
kind = "loading"
steps = 4000
kinetic_damping = true
stop = { residual = 1e-4 }
[output]
fields = ["u", "sigma"]
every = 100000
)";

}  // namespace

// Contact on closed cracks and flaws ([fracture] contact): a flaw across the block carries
// the compression of the top load to the lower half (uniaxial strain under rollers:
// sigma_yy = -1 MPa, within 10%), with an overlap across the flaw below 1% of a spacing.
// Without contact the links across it carry nothing (Eq. 32) and the lower half stays
// unloaded while the upper half sinks into it.
TEST(Fracture, ContactCarriesCompressionAcrossAClosedFlaw) {
  auto with = make(kSplitBlock);
  run(*with, "contact_on");
  const Particles& p = with->state().particles;
  const std::size_t low = nearest(p, 0.525, 0.225), below = nearest(p, 0.525, 0.475),
                    above = nearest(p, 0.525, 0.525);
  EXPECT_NEAR(p.syy[low], -1e6, 0.1e6);
  const double overlap = (p.uy[below] - p.uy[above]);  // > 0 when the faces overlap
  EXPECT_LT(overlap, 0.01 * 0.05);
  EXPECT_GT(with->state().links.size(), 0u);

  auto without = make(kSplitBlock, {"fracture.contact = false", "stage[0].steps = 400",
                                    "stage[0].stop = {}"});
  run(*without, "contact_off");
  const Particles& q = without->state().particles;
  EXPECT_NEAR(q.syy[nearest(q, 0.525, 0.225)], 0.0, 0.05e6);
  // The faces overlap by far more than with contact (8 mm, a sixth of a spacing, seen).
  EXPECT_GT(q.uy[nearest(q, 0.525, 0.475)] - q.uy[nearest(q, 0.525, 0.525)], 0.1 * 0.05);
}

// The split block free at its sides, its lower half held at the bottom, the upper half pressed
// onto the flaw by 1 MPa and pushed along it by a shear traction on the top (kSplitBlock's
// side rollers turned into the bottom's horizontal hold and the top's traction): Coulomb's
// block on a plane, at rest below tan(phi) sigma_n = 0.577 MPa.
/// The top's horizontal displacement (m) after `early` and after `steps` steps of local
/// damping 0.7 (one run, read at step `early` from RunOptions::after_step).
std::pair<double, double> top_slide(const std::string& shear, const std::string& stiffness,
                                    int early, int steps) {
  auto sim = make(kSplitBlock, {"fracture.contact_shear_stiffness = " + stiffness,
                                "boundary[1].region = \"bottom\"",
                                "boundary[1].field = \"displacement_x\"",
                                "boundary[2].region = \"top\"", "boundary[2].field = \"traction_x\"",
                                "boundary[2].value = \"" + shear + "\"",
                                "stage[0].steps = " + std::to_string(steps), "stage[0].stop = {}",
                                "stage[0].kinetic_damping = false", "stage[0].local_damping = 0.7"});
  const Particles& p = sim->state().particles;
  const std::size_t top = nearest(p, 0.525, 0.975);
  double at_early = std::numeric_limits<double>::quiet_NaN();
  RunOptions o;
  o.out_dir = fresh_dir("slide_" + shear.substr(0, 3) + "_" + stiffness);
  o.threads = 1;
  o.after_step = [&] {
    if (sim->state().step == early) at_early = p.ux[top];
  };
  sim->run(o);
  return {at_early, p.ux[top]};
}

// A closed flaw under shear (docs/FRACTURE.md, "Contact on closed cracks"): 0.3 MPa along
// the flaw under 1 MPa across it, below its friction tan(30 deg) = 0.577. Reference: Coulomb
// friction holds the upper half at rest; asserted: between steps 3000 and 6000 the top moves
// by less than 1% of its displacement, with the tangential springs (the default) and with the
// dashpot alone (contact_shear_stiffness = 0: the links across the flaw that lean against
// the load press harder as it shifts, so the flaw interlocks at the scale of the support
// radius whatever the friction law); the springs make the flaw stiffer (measured: top
// displacement 0.158 mm against 0.181 mm). Above the friction (0.8 MPa) the interlock holds
// it too (0.96 / 2.58 mm, at rest): the contact of reference pairs is rough, not Coulomb's
// plane (docs/FRACTURE.md says so); not asserted.
TEST(Fracture, ClosedFlawHoldsAShearLoadBelowItsFriction) {
  const auto [springs_3000, springs_6000] = top_slide("0.3 MPa", "0.5", 3000, 6000);
  EXPECT_GT(springs_3000, 0.0);
  EXPECT_LT(std::abs(springs_6000 - springs_3000), 0.01 * springs_3000)
      << springs_3000 << " " << springs_6000;
  const auto [dashpot_3000, dashpot_6000] = top_slide("0.3 MPa", "0", 3000, 6000);
  EXPECT_LT(std::abs(dashpot_6000 - dashpot_3000), 0.01 * dashpot_3000)
      << dashpot_3000 << " " << dashpot_6000;
  EXPECT_LT(springs_6000, 0.95 * dashpot_6000);  // the springs stiffen the flaw
}

// Invariants, continued: damage never decreases (a longer run's D is at least the shorter
// run's at every particle, the runs being identical up to the shorter one's end), and a
// broken link carries no force without contact: a particle whose links are all broken
// feels no link force.
TEST(Fracture, DamageNeverDecreasesAndBrokenLinksCarryNoForce) {
  std::vector<double> d_short, d_long;
  for (const char* duration : {"0.0176 s", "0.0179 s"}) {  // mid-rupture: 143, then 355 pairs
    auto sim = make(kTensionBar, {"discretisation.spacing = 0.02",
                                  std::string("stage[0].duration = \"") + duration + "\""});
    run(*sim, "monotone");
    (d_short.empty() ? d_short : d_long) = sim->state().particles.D;
  }
  ASSERT_EQ(d_short.size(), d_long.size());
  double grew = 0;
  for (std::size_t i = 0; i < d_short.size(); ++i) {
    EXPECT_GE(d_long[i], d_short[i]) << i;
    grew += d_long[i] - d_short[i];
  }
  EXPECT_GT(grew, 0);

  // All links of one particle broken by hand: it feels no force and stays put.
  auto sim = make(kBlock, {"stage[0].steps = 1"});
  SimState& st = sim->mutable_state();
  const std::size_t i = nearest(st.particles, 0.525, 0.525);
  for (std::uint32_t k = st.links.offsets[i]; k < st.links.offsets[i + 1]; ++k) {
    for (const std::uint32_t e : {k, st.links.twin[k]}) {
      st.links.intact[e] = 0;
      st.links.mode[e] = 1;
    }
  }
  run(*sim, "isolated");
  EXPECT_EQ(sim->state().particles.fx[i], 0.0);
  EXPECT_EQ(sim->state().particles.fy[i], 0.0);
  EXPECT_EQ(sim->state().particles.ux[i], 0.0);
}

// The release (docs/FRACTURE.md, "Release"): a particle whose remaining links no longer span
// the plane loses them. Particle i keeps only its four links at 3 dx (the support's outer
// ring, a weakest moment of about 5e-5: kReleaseMoment is 0.01) and one to its right
// neighbour j; j is put in tension far beyond the strength, so every pair of j breaks in the
// step and i's recorrection is left with the outer ring. Released: i loses the four links
// (mode released, counted in D_i = 1 and in the stats), and no other particle follows (its
// outer neighbours lose one link each). Without the release i keeps the four links and a
// correction B_i that amplifies its gradients more than 1 / kReleaseMoment.
TEST(Fracture, ReleaseFreesAParticleWhoseLinksNoLongerSpanThePlane) {
  for (const bool release : {true, false}) {
    SCOPED_TRACE(release ? "release" : "no release");
    auto sim = make(kBlock, {"stage[0].steps = 1", std::string("fracture.release = ") +
                                                       (release ? "true" : "false")});
    SimState& st = sim->mutable_state();
    Particles& P = st.particles;
    Links& L = st.links;
    const double dx = 0.05;
    const std::size_t i = nearest(P, 0.525, 0.525), j = nearest(P, 0.575, 0.525);
    std::vector<std::uint32_t> outer;
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      const std::uint32_t n = L.neighbour[k];
      const double r = std::hypot(P.X[n] - P.X[i], P.Y[n] - P.Y[i]);
      if (n == j) continue;
      if (r > 2.9 * dx) {
        outer.push_back(n);
        continue;
      }
      for (const std::uint32_t e : {k, L.twin[k]}) {
        L.intact[e] = 0;
        L.mode[e] = 1;
        L.broken_step[e] = 0;
      }
    }
    ASSERT_EQ(outer.size(), 4u);
    P.s0xx[j] = P.s0yy[j] = 500e6;
    run(*sim, release ? "release" : "kept");
    const FractureStats& f = sim->fracture()->stats();
    std::size_t intact = 0, released = 0;
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      intact += L.intact[k];
      released += L.mode[k] == static_cast<std::uint8_t>(LinkFailureMode::released) ? 1 : 0;
      EXPECT_EQ(L.mode[k], L.mode[L.twin[k]]);
    }
    if (release) {
      EXPECT_EQ(intact, 0u);
      EXPECT_EQ(released, 4u);
      EXPECT_EQ(f.released, 4);
      EXPECT_EQ(f.released_particles, 1);
      EXPECT_DOUBLE_EQ(P.D[i], 1.0);
      for (const std::uint32_t n : outer) EXPECT_GT(P.D[n], 0.0) << n;
    } else {
      EXPECT_EQ(intact, 4u);
      EXPECT_EQ(released, 0u);
      EXPECT_EQ(f.released, 0);
      EXPECT_LT(weakest_moment(L.Bxx[i], L.Bxy[i], L.Byx[i], L.Byy[i]), kReleaseMoment);
    }
    // j broke away from everything in both runs; the criteria broke them, not the release.
    for (std::uint32_t k = L.offsets[j]; k < L.offsets[j + 1]; ++k) {
      EXPECT_EQ(L.intact[k], 0);
      EXPECT_NE(L.mode[k], static_cast<std::uint8_t>(LinkFailureMode::released));
    }
  }
}

// Determinism: the same scene and seed give bitwise the same fields and link states for 1,
// 2 and 4 threads (4 on fewer cores too: the rows are cut in the same fixed chunks), with
// Weibull strengths, failure spreading, recorrection and contact.
TEST(Fracture, SameResultsForAnyThreadCount) {
  std::string text = kTensionBar;
  text += "\n[heterogeneity]\nmodulus = 6\ngiven = \"mean\"\ntensile_strength = true\nseed = 5\n";
  text += "\n[fracture]\ncontact = true\n";
  std::vector<std::unique_ptr<Simulation>> sims;
  for (const int threads : {1, 2, 4}) {
    sims.push_back(make(text, {"discretisation.spacing = 0.01", "stage[0].duration = \"0.02 s\""}));
    run(*sims.back(), "threads" + std::to_string(threads), threads);
  }
  ASSERT_GT(sims[0]->fracture()->stats().broken, 0);
  const Particles& a = sims[0]->state().particles;
  for (std::size_t k = 1; k < sims.size(); ++k) {
    const Particles& b = sims[k]->state().particles;
    SCOPED_TRACE("run " + std::to_string(k));
    EXPECT_EQ(a.ux, b.ux);
    EXPECT_EQ(a.uy, b.uy);
    EXPECT_EQ(a.vx, b.vx);
    EXPECT_EQ(a.sxx, b.sxx);
    EXPECT_EQ(a.sxy, b.sxy);
    EXPECT_EQ(a.D, b.D);
    EXPECT_EQ(sims[0]->state().links.mode, sims[k]->state().links.mode);
    EXPECT_EQ(sims[0]->state().links.broken_step, sims[k]->state().links.broken_step);
    EXPECT_EQ(sims[0]->state().links.dWx, sims[k]->state().links.dWx);
  }
}

// Determinism across instruction sets: the same fracture scene (Weibull strengths, failure
// spreading, recorrection, contact) under each run-time SIMD path (kernels/simd.hpp: every
// link loop with a SIMD path sums in quads without fused multiply-adds) gives bitwise the
// same fields and link states as the scalar reference, so a failed state reproduces on
// machines of other instruction sets.
TEST(Fracture, SameResultsOnEverySimdPath) {
  std::string text = kTensionBar;
  text += "\n[heterogeneity]\nmodulus = 6\ngiven = \"mean\"\ntensile_strength = true\nseed = 5\n";
  text += "\n[fracture]\ncontact = true\n[mechanics]\nhourglass = 1.0\n";
  std::vector<std::unique_ptr<Simulation>> sims;
  for (const SimdPath path : simd_paths_available()) {
    const SimdPathScope scope(path);
    sims.push_back(make(text, {"discretisation.spacing = 0.02", "stage[0].duration = \"0.02 s\"",
                               "boundary[1].value = 0.02"}));
    run(*sims.back(), "simd_" + std::string(simd_path_name(path)), 1);
  }
  ASSERT_GT(sims.size(), 1u);
  std::cout << "broken pairs: " << sims[0]->fracture()->stats().broken << "\n";
  ASSERT_GT(sims[0]->fracture()->stats().broken, 20);
  const auto same = [](const auto& x, const auto& y) {
    using T = std::remove_cvref_t<decltype(x[0])>;
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(T)) == 0;
  };
  const Particles& a = sims[0]->state().particles;
  for (std::size_t k = 1; k < sims.size(); ++k) {
    const Particles& b = sims[k]->state().particles;
    SCOPED_TRACE(std::string(simd_path_name(simd_paths_available()[k])));
    EXPECT_TRUE(same(a.ux, b.ux));
    EXPECT_TRUE(same(a.uy, b.uy));
    EXPECT_TRUE(same(a.vx, b.vx));
    EXPECT_TRUE(same(a.sxx, b.sxx));
    EXPECT_TRUE(same(a.sxy, b.sxy));
    EXPECT_TRUE(same(a.D, b.D));
    EXPECT_TRUE(same(sims[0]->state().links.mode, sims[k]->state().links.mode));
    EXPECT_TRUE(same(sims[0]->state().links.broken_step, sims[k]->state().links.broken_step));
  }
}

