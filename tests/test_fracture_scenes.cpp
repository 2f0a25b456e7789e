// The fracture scenes of scenarios/ (brazilian_disc.toml, uniaxial_compression_flaw.toml,
// uniaxial_tension.toml) at a coarser spacing, set by --set style overrides, against the
// laboratory tests they stand for. The measured numbers at both spacings are in
// docs/VALIDATION.md, "Fracture scenes".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "tests/sim_test_support.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/fracture.hpp"
#include "engine/sim/simulation.hpp"
#include "kernels/link_failure.hpp"

using namespace htmsph;

namespace {

std::filesystem::path scene_file(const std::string& name) {
  return std::filesystem::path(HTMSPH_SOURCE_DIR) / "scenarios" / name;
}

std::filesystem::path fresh_dir(const std::string& name) { return test::fresh_dir(name); }

RunSummary run(Simulation& sim, const std::string& name) {
  RunOptions o;
  o.out_dir = fresh_dir(name);
  return sim.run(o);
}

/// A monitor's CSV: one row of doubles per sample (time, step, values...).
std::vector<std::vector<double>> read_monitor(const RunSummary& s, const std::string& name) {
  std::ifstream f(s.result.parent_path() / "monitors" / (name + ".csv"));
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(std::move(row));
  }
  return rows;
}

/// The force through a section sampled by a line monitor with one point per particle of a
/// lattice row (or column): t dx sum of the sampled stress component (N, tension positive).
double section_force(const std::vector<double>& row, double dx, double thickness) {
  double s = 0;
  for (std::size_t k = 2; k < row.size(); ++k) s += row[k];
  return thickness * dx * s;
}

/// "{ start = [...], end = [...], points = n }" through n particles of a lattice row at
/// y = `at` (or a column at x = `at` when `column`), from `from` + dx/2 on, dx apart.
std::string lattice_line(double from, int n, double at, double dx, bool column) {
  const double a = from + 0.5 * dx, b = from + (n - 0.5) * dx;
  std::ostringstream o;
  o.precision(17);
  if (column) {
    o << "{ start = [" << at << ", " << a << "], end = [" << at << ", " << b << "], points = " << n << " }";
  } else {
    o << "{ start = [" << a << ", " << at << "], end = [" << b << ", " << at << "], points = " << n << " }";
  }
  return o.str();
}

/// Marks the lattice rows (y = (r + 1/2) dx, r >= 0) a pair's midpoint height y touches:
/// its row, or the two rows it lies between.
void mark_rows(double y, double dx, std::vector<int>& rows) {
  const double u = y / dx - 0.5;
  const double r = std::round(u);
  auto mark = [&rows](double k) {
    if (k >= 0 && k < static_cast<double>(rows.size())) rows[static_cast<std::size_t>(k)] = 1;
  };
  if (std::abs(u - r) < 1e-6) {
    mark(r);
  } else {
    mark(std::floor(u));
    mark(std::floor(u) + 1);
  }
}

struct BrokenPair {
  std::int32_t step;
  double x, y;  // midpoint of the reference positions (m)
};

/// Pairs broken by tension or shear, in the order they broke (then pair order).
std::vector<BrokenPair> broken_pairs(const Simulation& sim) {
  const LinkTable t = sim.fracture()->link_table();
  const Particles& P = sim.state().particles;
  std::vector<BrokenPair> out;
  for (std::size_t k = 0; k < t.i.size(); ++k) {
    const auto m = static_cast<LinkFailureMode>(t.mode[k]);
    if (m != LinkFailureMode::tension && m != LinkFailureMode::shear) continue;
    out.push_back({t.broken_step[k], 0.5 * (P.X[t.i[k]] + P.X[t.j[k]]),
                   0.5 * (P.Y[t.i[k]] + P.Y[t.j[k]])});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const BrokenPair& a, const BrokenPair& b) { return a.step < b.step; });
  return out;
}

}  // namespace

// Brazilian disc (scenarios/brazilian_disc.toml: granite, D = 50 mm, t = 25 mm, sigma_t =
// 10 MPa, frictionless rigid platens over a 12-degree arc) at 40 particles across
// (dx = 1.25 mm instead of 1 mm). Runs in 4.5-10 s on 2 cores.
//
// The load P is the force through the section of the row next to the horizontal diameter
// (y = 24.375 mm): P = -t dx sum(sigma_yy) over its 40 particles (monitor load_section).
// The upper half-disc is in equilibrium between the platen's reaction and that section, so
// in quasi-static loading it is the platen force. While the split runs, the section is
// cut and the stress of its particles rings for a fraction of a wave transit; the load
// is therefore averaged over one P-wave transit of the diameter, D / c_p = 10.5 us (a
// load cell does the same): the raw maximum is printed too (0.8% above here, 0.9% at 1 mm;
// also within 15%).
TEST(FractureScenes, BrazilianDiscSplitsAlongTheLoadedDiameterAtTheBrazilianLoad) {
  const double dx = 1.25e-3, D = 0.05, R = D / 2, t = 0.025, sigma_t = 10e6;
  const double centre = 0.025;  // cx = cy (m)
  const Scene scene = load_scene(
      scene_file("brazilian_disc.toml"),
      {"discretisation.spacing = \"1.25 mm\"",
       "monitor[0].line = " + lattice_line(0, 40, centre - 0.5 * dx, dx, false),
       "stage[0].duration = \"1.35 ms\"",  // the split is at 1.23 ms at this spacing
       "output.every = 100000"});
  Simulation sim(scene);
  const RunSummary s = run(sim, "brazilian");

  // Reference: Hondros (1959): with the load spread over an arc 2 alpha, the centre of the
  // disc has sigma_xx = (2 P / (pi D t)) (sin 2 alpha / alpha - 1), 0.985 x 2P/(pi D t) for
  // alpha = asin(2.6 / 25) = 6 degrees. Checked within 3% during the elastic loading: from
  // 30% of the peak load to the first broken pair (at the platen edges, 60% of the peak)
  // (measured: 1.016 to 1.018 x Hondros here, 1.006 to 1.008 at 1 mm).
  const auto load = read_monitor(s, "load_section");
  const auto centre_stress = read_monitor(s, "centre");
  ASSERT_EQ(load.size(), centre_stress.size());
  std::vector<double> time, P;
  for (const auto& row : load) {
    time.push_back(row[0]);
    P.push_back(-section_force(row, dx, t));
  }
  const double P_brazil = std::numbers::pi * D * t * sigma_t / 2;  // 19.63 kN
  const double alpha = std::asin(2.6 / 25.0);
  const double hondros = std::sin(2 * alpha) / alpha - 1;
  const std::size_t raw_peak = static_cast<std::size_t>(std::max_element(P.begin(), P.end()) - P.begin());
  const std::vector<BrokenPair> broken = broken_pairs(sim);
  ASSERT_FALSE(broken.empty()) << "nothing broke";
  int checked = 0;
  double lo = INFINITY, hi = -INFINITY, at_first_break = NAN;
  for (std::size_t k = 0; k < raw_peak; ++k) {
    if (load[k][1] < broken.front().step) at_first_break = P[k];
    if (P[k] < 0.3 * P[raw_peak] || load[k][1] >= broken.front().step) continue;
    const double ratio = centre_stress[k][2] / (2 * P[k] / (std::numbers::pi * D * t)) / hondros;
    EXPECT_NEAR(ratio, 1.0, 0.03) << "step " << load[k][1];
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
    ++checked;
  }
  std::cout << "Brazilian disc: centre sigma_xx / Hondros " << lo << " to " << hi << " over "
            << checked << " samples; first broken pair at P = " << at_first_break << " N\n";
  EXPECT_GT(checked, 50);

  // Reference: the Brazilian formula sigma_t = 2 P / (pi D t): the peak load is within
  // 15% of pi D t sigma_t / 2 (measured: 0.986 at this spacing, 0.998 at 1 mm; 0.981 to
  // 0.993 for platen speeds of 10 to 40 mm/s and damping of 3e4 to 3e5 1/s).
  const double transit = D / 4760.0;  // s, c_p = sqrt((lambda + 2 mu) / rho) of the granite
  double peak = 0;
  std::size_t peak_at = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    double sum = 0;
    int n = 0;
    for (std::size_t j = 0; j < P.size(); ++j) {
      if (std::abs(time[j] - time[k]) <= 0.5 * transit + 1e-12) {
        sum += P[j];
        ++n;
      }
    }
    if (sum / n > peak) {
      peak = sum / n;
      peak_at = k;
    }
  }
  std::cout << "Brazilian disc: peak load " << peak << " N (transit average), " << P[raw_peak]
            << " N (raw) at step " << load[raw_peak][1] << "; pi D t sigma_t / 2 = " << P_brazil
            << " N; ratio " << peak / P_brazil << " (raw " << P[raw_peak] / P_brazil << ")\n";
  EXPECT_NEAR(peak / P_brazil, 1.0, 0.15);

  // The split: the load falls below half its peak within the run, and the pairs broken
  // until then (the crack that broke the disc; after the load drop the halves, still
  // squeezed, crack again) that lie in the central half of the loaded diameter,
  // |y - cy| <= R / 2 (away from the platens, where the contact crushes), lie within
  // 3 dx of x = cx: at least 80% of them (measured: 91.2% at this spacing, 99.7% at 1 mm;
  // 83.5% to 100% here for the speeds and damping above),
  // and the band holds a broken pair in every row of that half: one crack through it.
  std::size_t drop = P.size();
  for (std::size_t k = peak_at; k < P.size(); ++k) {
    if (P[k] < 0.5 * peak) {
      drop = k;
      break;
    }
  }
  ASSERT_LT(drop, P.size()) << "the load did not drop: the disc did not split";
  const auto drop_step = static_cast<std::int32_t>(load[drop][1]);
  std::size_t central = 0, in_band = 0;
  std::vector<int> rows_hit(static_cast<std::size_t>(std::lround(D / dx)), 0);
  for (const BrokenPair& b : broken) {
    const double eps = 1e-9 * dx;  // midpoints lie on a dx/2 grid: "within" includes the edge
    if (b.step > drop_step || std::abs(b.y - centre) > R / 2 + eps) continue;
    ++central;
    if (std::abs(b.x - centre) > 3 * dx + eps) continue;
    ++in_band;
    mark_rows(b.y, dx, rows_hit);
  }
  std::cout << "Brazilian disc: " << in_band << " of " << central
            << " pairs broken in the central half by the load drop (step " << drop_step
            << ") lie within 3 dx of the loaded diameter\n";
  ASSERT_GT(central, 0u);
  EXPECT_GE(static_cast<double>(in_band) / static_cast<double>(central), 0.8);
  for (std::size_t r = 0; r < rows_hit.size(); ++r) {
    const double y = (static_cast<double>(r) + 0.5) * dx;
    if (std::abs(y - centre) <= R / 2 - dx) {
      EXPECT_EQ(rows_hit[r], 1) << "no broken pair in the row y = " << y;
    }
  }
}

// Uniaxial compression of a prism with an inclined flaw (scenarios/
// uniaxial_compression_flaw.toml: granite, 50 mm x 100 mm, a 20 mm open flaw at 45 degrees
// through the centre) at 2 mm (25 x 50 particles instead of 50 x 100), loaded to 0.8 ms.
// Runs in 2-4 s on 2 cores.
//
// Reference: the stress concentration at the tips of a flaw in compression (the wing
// cracks of Bobet & Einstein 1998, Wong & Einstein 2009): the first 10 pairs to break lie
// within 3 dx of a flaw tip (measured: all 27 pairs broken by 0.8 ms here; all of the
// first 20 and 44 of the first 50 at 1 mm), both tips crack, and it happens far below the specimen's compressive strength
// (UCS = 2 c cos(phi) / (1 - sin(phi)) = 165 MPa): below 20% of it (measured: 9.5 MPa mean
// axial stress here, 7.5 MPa at 1 mm, where the tip is sharper).
TEST(FractureScenes, CompressionWithAnInclinedFlawCracksAtTheFlawTips) {
  const double dx = 2e-3, W = 0.05, t = 0.05;
  const Scene scene = load_scene(scene_file("uniaxial_compression_flaw.toml"),
                                 {"discretisation.spacing = \"2 mm\"",
                                  "monitor[0].line = " + lattice_line(0, 25, 0.011, dx, false),
                                  "stage[0].duration = \"0.8 ms\"", "output.every = 100000"});
  ASSERT_EQ(scene.flaws.size(), 1u);
  const Vec2 tips[2] = {scene.flaws[0].start, scene.flaws[0].end};
  Simulation sim(scene);
  const RunSummary s = run(sim, "compression");

  const std::vector<BrokenPair> broken = broken_pairs(sim);
  ASSERT_GE(broken.size(), 10u) << "the specimen did not crack";
  int near[2] = {0, 0};
  for (std::size_t k = 0; k < 10; ++k) {
    const BrokenPair& b = broken[k];
    const double d0 = std::hypot(b.x - tips[0][0], b.y - tips[0][1]);
    const double d1 = std::hypot(b.x - tips[1][0], b.y - tips[1][1]);
    EXPECT_LE(std::min(d0, d1), 3 * dx) << "broken pair " << k << " at (" << b.x << ", " << b.y
                                        << ") m, step " << b.step;
    ++near[d0 < d1 ? 0 : 1];
  }
  EXPECT_GT(near[0], 0);
  EXPECT_GT(near[1], 0);
  std::size_t near_50 = 0;
  for (std::size_t k = 0; k < std::min<std::size_t>(50, broken.size()); ++k) {
    const BrokenPair& b = broken[k];
    near_50 += std::min(std::hypot(b.x - tips[0][0], b.y - tips[0][1]),
                        std::hypot(b.x - tips[1][0], b.y - tips[1][1])) <= 3 * dx;
  }

  const auto load = read_monitor(s, "load_section");
  double at_first = NAN;
  for (const auto& row : load) {
    if (row[1] <= broken.front().step) at_first = -section_force(row, dx, t) / (W * t);  // Pa
  }
  std::cout << "Compression with a flaw: first break at step " << broken.front().step
            << ", mean axial stress " << at_first / 1e6 << " MPa; " << near_50
            << " of the first 50 broken pairs within 3 dx of a tip; " << broken.size()
            << " pairs broken by 0.8 ms\n";
  EXPECT_GT(at_first, 0.0);
  EXPECT_LT(at_first, 0.2 * 165e6);
}

// Uniaxial tension of a sandstone bar (scenarios/uniaxial_tension.toml: 100 mm x 25 mm,
// Weibull tensile strength of mean 4 MPa, modulus 10) at 2 mm (50 x 13 particles instead
// of 100 x 25; the 13th row lies on the top edge). Runs in 2-4 s on 2 cores.
//
// Reference: strength of materials and the weakest link. The bar breaks across: the
// broken pairs hold a band at most 6 dx wide that has a broken pair in every row of
// particles, and the load falls to nearly nothing after the peak. The peak mean stress
// is below the mean tensile strength (a heterogeneous bar fails at its weakest section)
// and above half of it (measured: 3.04 MPa = 0.76 x 4 MPa here, 2.92 MPa at 1 mm).
TEST(FractureScenes, TensionBarBreaksAcrossAtItsWeakestSection) {
  const double dx = 2e-3, L_bar = 0.1;
  const int rows = 13;
  const Scene scene = load_scene(scene_file("uniaxial_tension.toml"),
                                 {"discretisation.spacing = \"2 mm\"",
                                  "monitor[0].line = " + lattice_line(0, rows, 0.011, dx, true),
                                  "stage[0].duration = \"2.6 ms\"",  // breaks at 1.95 ms here
                                  "output.every = 100000"});
  Simulation sim(scene);
  const RunSummary s = run(sim, "tension");
  ASSERT_EQ(sim.state().particles.n, 50u * rows);

  // A band across: some window of 6 dx in x holds a broken pair in each row.
  const std::vector<BrokenPair> broken = broken_pairs(sim);
  ASSERT_FALSE(broken.empty());
  bool band = false;
  double band_x = NAN;
  for (double x0 = 0; x0 + 6 * dx <= L_bar && !band; x0 += 0.5 * dx) {
    std::vector<int> hit(rows, 0);
    for (const BrokenPair& b : broken) {
      if (b.x >= x0 && b.x <= x0 + 6 * dx) mark_rows(b.y, dx, hit);
    }
    band = std::all_of(hit.begin(), hit.end(), [](int v) { return v == 1; });
    if (band) band_x = x0 + 3 * dx;
  }
  EXPECT_TRUE(band) << "no band of broken pairs across the bar";

  // The mean stress over the section x = 11 mm: the mean sigma_xx of its 13 particles.
  double peak = 0, last = 0;
  for (const auto& row : read_monitor(s, "load_section")) {
    double sum = 0;
    for (std::size_t k = 2; k < row.size(); ++k) sum += row[k];
    last = sum / rows;
    peak = std::max(peak, last);
  }
  std::cout << "Tension bar: peak mean stress " << peak / 1e6 << " MPa, at the end "
            << last / 1e6 << " MPa; band at x = " << band_x << " m, " << broken.size()
            << " pairs broken\n";
  EXPECT_LT(peak, 4e6);
  EXPECT_GT(peak, 2e6);
  // Broken: the bar no longer carries the load. A few long links survive across the
  // tortuous crack; what they carry at the end is below 10% of the peak (measured: 1.2%
  // here, 0.07% at 1 mm).
  EXPECT_LT(std::abs(last), 0.1 * peak);
}

// Strength against homogeneity (docs/SWEEP.md, "Strength against homogeneity"): the intact
// prism of scenarios/uniaxial_compression.toml at 5 mm (200 particles) with m = 1.5 and 50
// for three Weibull fields. Reference: the trend of heterogeneity studies of uniaxial
// compression (Tang et al. 2000, Int. J. Rock Mech. Min. Sci. 37, 555-569, RFPA): the
// strength rises with the homogeneity m, and a heterogeneous specimen cracks throughout
// before its peak where a homogeneous one stays nearly intact until it fails. Asserted for
// every seed: UCS(m = 50) > 1.3 UCS(m = 1.5) (measured 1.55-1.75), both below the
// mean-strength specimen's 2 c cos(phi) / (1 - sin(phi)) = 165 MPa, and the mean damage in
// the specimen's middle (20 mm < y < 80 mm, clear of the platens' contact damage) on the way
// to the peak (where the load first reaches 90% of it) at m = 1.5 more than twice that at
// m = 50. The 2 mm study's numbers are in the docs.
TEST(FractureScenes, CompressiveStrengthRisesWithHomogeneity) {
  struct Peak {
    double ucs = 0, damage = 0;
  };
  auto peak_of = [](const char* m, int seed) {
    auto sim = std::make_unique<Simulation>(load_scene(
        scene_file("uniaxial_compression.toml"),
        {"discretisation.spacing=\"5 mm\"", std::string("heterogeneity.modulus=") + m,
         "heterogeneity.seed=" + std::to_string(seed), "stage[0].duration=\"3.2 ms\"",
         "output.every=100000"}));
    const Particles& p = sim->state().particles;
    std::vector<std::size_t> row;   // the section y = 12.5 mm, above the lower platen
    std::vector<std::size_t> core;  // 20 mm < y < 80 mm: clear of the platens' contact damage
    for (std::size_t i = 0; i < p.n; ++i) {
      if (std::abs(p.Y[i] - 0.0125) < 1e-6) row.push_back(i);
      if (p.Y[i] > 0.02 && p.Y[i] < 0.08) core.push_back(i);
    }
    std::vector<double> load, damage;  // per step: the section's mean axial stress, core's D
    RunOptions o;
    o.out_dir = fresh_dir(std::string("homogeneity_") + m + "_" + std::to_string(seed));
    o.threads = 1;
    o.after_step = [&] {
      double s = 0;
      for (const std::size_t i : row) s += p.syy[i];
      load.push_back(-s / static_cast<double>(row.size()));
      double d = 0;
      for (const std::size_t i : core) d += p.D[i] / static_cast<double>(core.size());
      damage.push_back(d);
    };
    sim->run(o);
    // The peak, and the damage on the way to it: at the first step the load reaches 90% of it.
    Peak best;
    best.ucs = *std::max_element(load.begin(), load.end());
    for (std::size_t k = 0; k < load.size(); ++k) {
      if (load[k] >= 0.9 * best.ucs) {
        best.damage = damage[k];
        break;
      }
    }
    return best;
  };
  for (const int seed : {1, 2, 3}) {
    const Peak low = peak_of("1.5", seed), high = peak_of("50", seed);
    std::cout << "seed " << seed << ": UCS " << low.ucs / 1e6 << " MPa at m = 1.5 (mean D "
              << low.damage << " at 90% of it), " << high.ucs / 1e6 << " MPa at m = 50 (mean D "
              << high.damage << ")\n";
    EXPECT_GT(high.ucs, 1.3 * low.ucs) << "seed " << seed;
    EXPECT_LT(high.ucs, 165e6) << "seed " << seed;
    EXPECT_GT(low.ucs, 30e6) << "seed " << seed;
    EXPECT_GT(low.damage, 2 * high.damage) << "seed " << seed;
    EXPECT_GT(low.damage, 0.05) << "seed " << seed;  // measured 0.09-0.39; m = 50: 0
  }
}
