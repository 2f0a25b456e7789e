// The paper's Daqiang roadway case (Sect. 3.3, Figs. 27-30), reduced: the scene
// scenarios/daqiang_hydro_thermal.toml at 0.4 m spacing (2,292 particles), its stages to
// 50,000 h as they are. Qualitative claims of the paper on the temperature along the 6 m
// monitoring line: symmetric about the roadway's centre line (x = 12 m) without coupling;
// with the advection of heat by the water from the left boundary, warmer on the left and
// increasingly so with the boundary pressure, the trough moving right; the coupled pore
// pressure at 10 h above the uncoupled (Fig. 30; docs/CASES.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sim_test_support.hpp"

namespace htmsph {
namespace {

namespace fs = std::filesystem;
using test::fresh_dir;
using test::read_csv;

struct Line {
  std::vector<double> x, T;  // T at 50,000 h
  std::vector<double> p;     // p at 10 h
};

/// The temperature at 50,000 h and the pore pressure at 10 h (the monitor's row at the end
/// of the stage "to_10h") along the 300-point line 6 m below the top.
Line daqiang_line(const std::string& coupling, const std::string& pressure) {
  const fs::path scene = fs::path(HTMSPH_SOURCE_DIR) / "scenarios" / "daqiang_hydro_thermal.toml";
  Simulation sim(load_scene(scene, {"discretisation.spacing=0.4 m", "physics.coupling=" + coupling,
                                    "boundary[0].value=" + pressure}));
  RunOptions o;
  o.out_dir = fresh_dir(coupling + "_" + pressure.substr(0, pressure.find(' ')));
  o.threads = 1;
  sim.run(o);
  const auto csv = read_csv(o.out_dir / "monitors" / "line_6m.csv");
  const auto time = csv.column("time");
  const auto at_10h = std::find_if(time.begin(), time.end(),
                                   [](double t) { return std::abs(t - 36000.0) < 1.0; });
  EXPECT_NE(at_10h, time.end()) << "no monitor row at 10 h";
  const auto row = static_cast<std::size_t>(at_10h - time.begin());
  Line l;
  for (int i = 0; i < 300; ++i) {
    const auto col = csv.column("T[" + std::to_string(i) + "]");
    const auto pc = csv.column("p[" + std::to_string(i) + "]");
    EXPECT_FALSE(col.empty()) << i;
    l.x.push_back(0.04 + 0.08 * i);  // the line's points: from 0.04 to 23.96 m
    l.T.push_back(col.empty() ? 0.0 : col.back());
    l.p.push_back(row < pc.size() ? pc[row] : 0.0);
  }
  return l;
}

double trough_x(const Line& l) {
  const auto k = std::min_element(l.T.begin(), l.T.end()) - l.T.begin();
  return l.x[static_cast<std::size_t>(k)];
}

/// T_i - T_{299-i}: the line's points i and 299 - i mirror each other about x = 12 m.
double asymmetry(const Line& l, int i) { return l.T[static_cast<std::size_t>(i)] - l.T[static_cast<std::size_t>(299 - i)]; }

// Without coupling nothing distinguishes left from right in the heat problem (the water
// pressure on the left does not reach the temperature): the line is symmetric about the
// roadway's centre line to the CG tolerance (1e-10 relative; measured 0.00 K at 2 decimals).
TEST(DaqiangCase, TemperatureSymmetricWithoutCoupling) {
  const Line l = daqiang_line("none", "10 MPa");
  double worst = 0.0;
  for (int i = 0; i < 150; ++i) worst = std::max(worst, std::abs(asymmetry(l, i)));
  EXPECT_LT(worst, 1e-6);
  EXPECT_NEAR(trough_x(l), 12.0, 0.4);  // a point on the particles beside the centre line
  EXPECT_LT(*std::min_element(l.T.begin(), l.T.end()), 40.0);  // the roadway cooled the line
}

// With HTM coupling (advection of heat by the Darcy flow from the left), at 50,000 h:
// measured at 0.4 m on the particle row above the line (tools/daqiang.py), T(8 m) - T(16 m)
// = 2.30, 3.61, 4.13 K and the trough at x = 12.6, 12.6, 13.0 m for 5, 10, 15 MPa. The
// monitor samples the row below (y = 9.8 m), where the trough sits on the particle at
// x = 12.2 m at 5 MPa. Asserted: the left side warmer by more than 1 K, the asymmetry
// growing with the pressure, the trough right of the centre line (without coupling the
// first minimum is the point on the particle left of it) and not moving left.
TEST(DaqiangCase, TroughMovesRightWithBoundaryPressure) {
  const Line p5 = daqiang_line("HTM", "5 MPa");
  const Line p15 = daqiang_line("HTM", "15 MPa");
  // Point 99 (x = 7.96 m) and its mirror 200 (x = 16.04 m).
  const double a5 = asymmetry(p5, 99);
  const double a15 = asymmetry(p15, 99);
  EXPECT_GT(a5, 1.0);
  EXPECT_GT(a15, a5 + 0.5);
  EXPECT_GT(trough_x(p5), 12.0);
  EXPECT_GE(trough_x(p15), trough_x(p5));
}

// The paper's Fig. 30: at 10 h the coupled pore pressure is above the uncoupled one along
// the line, because the rock at up to 46 degC conducts water better than Table 3's
// kappa at 25 degC (Eq. 6, the thermal_permeability term: u(25)/u(46) = 1.53); the
// difference is largest on the left, in front of the roadway, and small right of its
// centre line. Measured at 0.4 m, 10 MPa: largest difference 0.72 MPa at x = 6.2 m; at
// x = 16 m 0.15 MPa. Asserted: coupled >= uncoupled at every point (to 1 Pa), the largest
// difference above 0.3 MPa and left of the roadway's left wall (x = 10.1 m), the
// difference 4 m right of the centre line below half the largest.
TEST(DaqiangCase, CoupledPorePressureAboveUncoupled) {
  const Line none = daqiang_line("none", "10 MPa");
  const Line htm = daqiang_line("HTM", "10 MPa");
  double largest = 0, at = 0;
  for (std::size_t i = 0; i < 300; ++i) {
    const double d = htm.p[i] - none.p[i];
    EXPECT_GE(d, -1.0) << "x = " << none.x[i];
    if (d > largest) largest = d, at = none.x[i];
  }
  EXPECT_GT(largest, 0.3e6);
  EXPECT_LT(at, 10.1);
  EXPECT_GT(at, 2.0);
  EXPECT_LT(htm.p[200] - none.p[200], 0.5 * largest);  // x = 16.04 m
}

}  // namespace
}  // namespace htmsph
