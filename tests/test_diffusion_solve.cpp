// The linear solvers of the implicit and steady diffusion methods (engine/sim/
// diffusion_solve.hpp): the sparse LDL^T factorisation against CG and against an exact
// tridiagonal solve, the reuse of the factor, and the scene's `solver` choice end to end.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "engine/scene/load.hpp"
#include "engine/sim/diffusion_solve.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/diffusion.hpp"
#include "tests/sim_test_support.hpp"

using namespace htmsph;
using namespace htmsph::test;

namespace {

// A chain of n particles, each linked to its two neighbours (CSR, both directions), unit
// areas, volumes and link factors, random conductivities: M = d I + tridiagonal.
struct Chain {
  std::size_t n;
  std::vector<std::uint32_t> offsets, neighbour;
  std::vector<std::uint8_t> intact, fixed;
  std::vector<double> radial, area, lambda, volume, diagonal;

  explicit Chain(std::size_t count, double d, std::uint32_t seed = 7) : n(count) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.5, 2.0);
    offsets.push_back(0);
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) neighbour.push_back(static_cast<std::uint32_t>(i - 1));
      if (i + 1 < n) neighbour.push_back(static_cast<std::uint32_t>(i + 1));
      offsets.push_back(static_cast<std::uint32_t>(neighbour.size()));
      lambda.push_back(u(rng));
    }
    intact.assign(neighbour.size(), 1);
    radial.assign(neighbour.size(), 1.0);
    area.assign(n, 1.0);
    volume.assign(n, 1.0);
    diagonal.assign(n, d);
    fixed.assign(n, 0);
  }

  [[nodiscard]] DiffusionSystem system() const {
    DiffusionSystem s;
    s.op.offsets = cspan(offsets);
    s.op.neighbour = cspan(neighbour);
    s.op.intact = cspan(intact);
    s.op.radial = cspan(radial);
    s.op.area = cspan(area);
    s.op.conductivity = cspan(lambda);
    s.volume = cspan(volume);
    s.diagonal = cspan(diagonal);
    s.fixed = cspan(fixed);
    return s;
  }

  // The exact solution of M x = b by the Thomas algorithm (fixed rows: identity).
  [[nodiscard]] std::vector<double> thomas(const std::vector<double>& b) const {
    std::vector<double> lo(n, 0), di(n, 0), up(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (fixed[i] != 0) {
        di[i] = 1;
        continue;
      }
      di[i] = diagonal[i];
      for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
        const std::uint32_t j = neighbour[k];
        const double w = 0.5 * (lambda[i] + lambda[j]);
        di[i] += w;
        if (fixed[j] == 0) (j < i ? lo[i] : up[i]) = -w;
      }
    }
    std::vector<double> c(n), d(n), x(n);
    c[0] = up[0] / di[0];
    d[0] = b[0] / di[0];
    for (std::size_t i = 1; i < n; ++i) {
      const double m = di[i] - lo[i] * c[i - 1];
      c[i] = up[i] / m;
      d[i] = (b[i] - lo[i] * d[i - 1]) / m;
    }
    x[n - 1] = d[n - 1];
    for (std::size_t i = n - 1; i-- > 0;) x[i] = d[i] - c[i] * x[i + 1];
    return x;
  }
};

/// n values uniform in [-1, 1) from `seed`: a start field.
std::vector<double> random_field(std::size_t n, std::uint32_t seed) {
  std::vector<double> v(n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double& x : v) x = u(rng);
  return v;
}

}  // namespace

// Reference: the Thomas algorithm on the same tridiagonal system. Tolerance: 1e-12 relative
// for the factorisation (a direct method), 1e-9 for CG at tolerance 1e-12.
TEST(DiffusionSolve, DirectAndCgMatchTheExactTridiagonalSolve) {
  Chain chain(400, 0.01);
  chain.fixed[0] = 1;  // a Dirichlet end
  const std::vector<double> old = random_field(chain.n, 3);
  std::vector<double> source(chain.n, 0.0);
  const DiffusionSystem sys = chain.system();

  std::vector<double> b(chain.n);
  diffusion_system_rhs(sys, old, source, b, 0, chain.n);
  const std::vector<double> exact = chain.thomas(b);

  std::vector<double> direct = old, cg = old;
  DiffusionScratch ws_direct, ws_cg;
  ws_direct.direct = true;
  const DiffusionSolveResult rd = solve_diffusion_system(sys, direct, source, 1e-12, ws_direct);
  const DiffusionSolveResult rc = solve_diffusion_system(sys, cg, source, 1e-12, ws_cg);
  EXPECT_TRUE(rd.converged);
  EXPECT_TRUE(rd.factorised);
  EXPECT_EQ(rd.iterations, 0);
  EXPECT_LT(rd.residual, 1e-13);
  EXPECT_TRUE(rc.converged);
  double scale = 0, ed = 0, ec = 0;
  for (std::size_t i = 0; i < chain.n; ++i) {
    scale = std::max(scale, std::abs(exact[i]));
    ed = std::max(ed, std::abs(direct[i] - exact[i]));
    ec = std::max(ec, std::abs(cg[i] - exact[i]));
  }
  EXPECT_EQ(direct[0], old[0]);  // the fixed row keeps its value
  EXPECT_LT(ed / scale, 1e-12);
  EXPECT_LT(ec / scale, 1e-9);
}

// The two-level preconditioner (DiffusionScratch::aggregate: here chain cells of 16
// particles) against Jacobi alone, on a near-steady system (small capacity, the case where
// Jacobi-CG needs many iterations: the smooth error decays slowly). Reference: the Thomas
// algorithm; both within 1e-9 at tolerance 1e-12, the two-level solve in at most half the
// iterations (measured, 400 particles: 171 against 403), and the CSR product and coarse level
// give the same result on 1 and 2 threads (bitwise).
TEST(DiffusionSolve, TwoLevelCgNeedsFewerIterationsThanJacobi) {
  Chain chain(400, 1e-4);
  chain.fixed[0] = 1;
  const std::vector<double> old = random_field(chain.n, 5);
  std::vector<double> source(chain.n, 0.0);
  source[200] = 1.0;
  const DiffusionSystem sys = chain.system();
  std::vector<double> b(chain.n);
  diffusion_system_rhs(sys, old, source, b, 0, chain.n);
  const std::vector<double> exact = chain.thomas(b);
  std::vector<double> jac = old, two = old;
  DiffusionScratch wj, wt;
  wt.aggregate.resize(chain.n);
  for (std::size_t i = 0; i < chain.n; ++i) wt.aggregate[i] = static_cast<std::int32_t>(i / 16);
  wt.aggregates = static_cast<std::int32_t>((chain.n + 15) / 16);
  const DiffusionSolveResult rj = solve_diffusion_system(sys, jac, source, 1e-12, wj);
  const DiffusionSolveResult rt = solve_diffusion_system(sys, two, source, 1e-12, wt);
  ASSERT_TRUE(rj.converged);
  ASSERT_TRUE(rt.converged);
  EXPECT_LE(2 * rt.iterations, rj.iterations) << rt.iterations << " against " << rj.iterations;
  double scale = 0, ej = 0, et = 0;
  for (std::size_t i = 0; i < chain.n; ++i) {
    scale = std::max(scale, std::abs(exact[i]));
    ej = std::max(ej, std::abs(jac[i] - exact[i]));
    et = std::max(et, std::abs(two[i] - exact[i]));
  }
  EXPECT_LT(ej / scale, 1e-9);
  EXPECT_LT(et / scale, 1e-9);
  EXPECT_EQ(two[0], old[0]);
  std::vector<double> again = old;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    DiffusionScratch w1 = wt;
    w1.coarse.reset();
    (void)solve_diffusion_system(sys, again, source, 1e-12, w1);
  }
  EXPECT_EQ(again, two);
}

// The start of a transient solve from the latest change (dt > 0): twenty backward-Euler
// steps of a chain cooling from a held end, with a steady heat source, each solved with and
// without the extrapolated start. Reference: the Thomas algorithm per step, both within
// 1e-9 at tolerance 1e-12; from the second step on the extrapolated start needs fewer
// iterations in total (a field that changes smoothly in time); a steady solve (dt = 0)
// clears the change, so the next transient solve starts from the old values.
TEST(DiffusionSolve, TransientSolvesStartFromTheLatestChange) {
  Chain chain(400, 0.02);
  chain.fixed[0] = 1;
  std::vector<double> plain(chain.n, 1.0), guessed(chain.n, 1.0), source(chain.n, 0.0);
  plain[0] = guessed[0] = 0.0;
  source[300] = 0.05;
  const DiffusionSystem sys = chain.system();
  DiffusionScratch wp, wg;
  std::int64_t iterations_plain = 0, iterations_guessed = 0;
  double worst = 0;
  for (int step = 0; step < 20; ++step) {
    std::vector<double> b(chain.n);
    diffusion_system_rhs(sys, plain, source, b, 0, chain.n);
    const std::vector<double> exact = chain.thomas(b);
    const DiffusionSolveResult rp = solve_diffusion_system(sys, plain, source, 1e-12, wp);
    const DiffusionSolveResult rg = solve_diffusion_system(sys, guessed, source, 1e-12, wg, 50.0);
    ASSERT_TRUE(rp.converged && rg.converged) << step;
    if (step > 0) iterations_plain += rp.iterations, iterations_guessed += rg.iterations;
    for (std::size_t i = 0; i < chain.n; ++i) {
      worst = std::max(worst, std::abs(guessed[i] - exact[i]));
      worst = std::max(worst, std::abs(plain[i] - exact[i]));
    }
    guessed = plain;  // both go on from the same state
    EXPECT_EQ(wg.last_dt, 50.0);
    EXPECT_EQ(wg.last_change.size(), chain.n);
  }
  std::cout << "[diffusion solve] 19 transient steps: " << iterations_guessed
            << " CG iterations from the extrapolated start against " << iterations_plain << "\n";
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(iterations_guessed, iterations_plain);
  EXPECT_EQ(wp.last_dt, 0.0);
  (void)solve_diffusion_system(sys, guessed, source, 1e-12, wg, 0.0);
  EXPECT_EQ(wg.last_dt, 0.0);
}

// The single-precision matrix (DiffusionScratch::single_matrix, [discretisation] precision =
// "float"): the off-diagonal entries are rounded to float (relative 6e-8) and the diagonal
// takes their rounding. References: (1) the Thomas algorithm: the solution within 1e-8
// relative at tolerance 1e-13 (the float matrix is another matrix by 6e-8 per entry, acting
// on the field's differences only since the row sums are kept; measured 4e-12); (2) conservation: with no fixed row the operator's row and column sums stay
// those of the capacity, so sum_i d_i x_i = sum_i b_i to 1e-12 relative, where rounding the
// entries alone would move it by the sum of their rounding (checked to be above 1e-9, so the
// test can fail); (3) the CSR product in float within 1e-7 of the sum of its terms' sizes.
TEST(DiffusionSolve, SingleMatrixKeepsRowSumsAndTheSolution) {
  Chain chain(400, 0.01, 11);
  std::vector<double> old = random_field(chain.n, 9), source(chain.n, 0.0);
  for (double& v : old) v += 300.0;  // an absolute temperature, as the heat solves see it
  const DiffusionSystem sys = chain.system();
  std::vector<double> b(chain.n);
  diffusion_system_rhs(sys, old, source, b, 0, chain.n);
  const std::vector<double> exact = chain.thomas(b);
  std::vector<double> x = old;
  DiffusionScratch ws;
  ws.single_matrix = true;
  const DiffusionSolveResult r = solve_diffusion_system(sys, x, source, 1e-13, ws);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(ws.off_single.size(), chain.neighbour.size());
  double worst = 0, held = 0, given = 0, rounding = 0;
  for (std::size_t i = 0; i < chain.n; ++i) {
    worst = std::max(worst, std::abs(x[i] - exact[i]) / std::abs(exact[i]));
    held += chain.diagonal[i] * x[i];
    given += b[i];
    for (std::uint32_t k = chain.offsets[i]; k < chain.offsets[i + 1]; ++k) {
      rounding += (static_cast<double>(ws.off_single[k]) - ws.off[k]) * x[chain.neighbour[k]];
    }
  }
  std::cout << "[diffusion solve] single-precision matrix: largest relative change " << worst
            << ", heat balance " << std::abs(held - given) / given << " (entries' rounding "
            << std::abs(rounding) / given << ")\n";
  EXPECT_LT(worst, 1e-8);
  EXPECT_LT(std::abs(held - given), 1e-12 * given);
  EXPECT_GT(std::abs(rounding), 1e-9 * given);
  std::vector<double> yd(chain.n), yf(chain.n);
  const std::vector<double> diag(chain.n, 1.0);
  const double xyd = csr_apply(cspan(chain.offsets), cspan(chain.neighbour), cspan(diag),
                               cspan(ws.off), cspan(x), yd, 0, chain.n);
  const double xyf = csr_apply(cspan(chain.offsets), cspan(chain.neighbour), cspan(diag),
                               cspan(ws.off_single), cspan(x), yf, 0, chain.n);
  double xy_size = 0;
  for (std::size_t i = 0; i < chain.n; ++i) {
    double size = std::abs(x[i]);
    for (std::uint32_t k = chain.offsets[i]; k < chain.offsets[i + 1]; ++k) {
      size += std::abs(ws.off[k] * x[chain.neighbour[k]]);
    }
    EXPECT_NEAR(yf[i], yd[i], 1e-7 * size);
    xy_size += std::abs(x[i]) * size;
  }
  EXPECT_NEAR(xyf, xyd, 1e-7 * xy_size);
}

// The factor is kept while the matrix is unchanged (a new right-hand side only), and made
// anew when a value changes (dt, however little) or the pattern changes (a row becomes
// fixed).
TEST(DiffusionSolve, DirectReusesItsFactorWhileTheMatrixIsUnchanged) {
  Chain chain(50, 0.1);
  std::vector<double> x(chain.n, 1.0), source(chain.n, 0.0);
  source[10] = 1.0;
  DiffusionScratch ws;
  ws.direct = true;
  EXPECT_TRUE(solve_diffusion_system(chain.system(), x, source, 1e-10, ws).factorised);
  EXPECT_FALSE(solve_diffusion_system(chain.system(), x, source, 1e-10, ws).factorised);
  chain.diagonal.assign(chain.n, 0.2);  // another dt
  EXPECT_TRUE(solve_diffusion_system(chain.system(), x, source, 1e-10, ws).factorised);
  EXPECT_FALSE(solve_diffusion_system(chain.system(), x, source, 1e-10, ws).factorised);
  // A small change of the values (a dt 0.1% longer) is factorised anew too, so that the
  // numbers depend on the matrix alone (a resumed run factorises afresh).
  chain.diagonal.assign(chain.n, 0.2002);
  std::vector<double> b(chain.n);
  const std::vector<double> before = x;
  diffusion_system_rhs(chain.system(), before, source, b, 0, chain.n);
  const std::vector<double> exact = chain.thomas(b);
  const DiffusionSolveResult changed = solve_diffusion_system(chain.system(), x, source, 1e-12, ws);
  EXPECT_TRUE(changed.factorised);
  EXPECT_TRUE(changed.converged);
  for (std::size_t i = 0; i < chain.n; ++i) EXPECT_NEAR(x[i], exact[i], 1e-12 * std::abs(exact[i]) + 1e-14);
  chain.fixed[25] = 1;  // another pattern
  const double held = x[25];
  const DiffusionSolveResult r = solve_diffusion_system(chain.system(), x, source, 1e-10, ws);
  EXPECT_TRUE(r.factorised);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(x[25], held);
}

// CG keeps its coarse level (and the float entries) while the assembled matrix is unchanged
// bitwise and prepares it anew when a value or the pattern changes, as the direct solver
// keeps its factor. Reference: a fresh scratch, which prepares everything: every solve,
// reused or not, gives its bits (the level is a function of the matrix alone, so a resumed
// run solves with the same numbers), on the double and on the float matrix.
TEST(DiffusionSolve, CgKeepsItsCoarseLevelWhileTheMatrixIsUnchanged) {
  for (const bool single : {false, true}) {
    SCOPED_TRACE(single ? "float matrix" : "double matrix");
    Chain chain(400, 1e-3);
    chain.fixed[0] = 1;
    std::vector<double> x = random_field(chain.n, 3), source(chain.n, 0.0);
    source[200] = 1.0;
    DiffusionScratch ws;
    const auto two_level = [&](DiffusionScratch& w) {
      w.single_matrix = single;
      w.aggregate.resize(chain.n);
      for (std::size_t i = 0; i < chain.n; ++i) w.aggregate[i] = static_cast<std::int32_t>(i / 16);
      w.aggregates = static_cast<std::int32_t>((chain.n + 15) / 16);
    };
    two_level(ws);
    // one solve with ws (reusing what it holds), one with a fresh scratch, bitwise the same
    const auto step = [&](bool expect_prepared) {
      std::vector<double> fresh = x;
      DiffusionScratch wf;
      two_level(wf);
      const DiffusionSolveResult rf = solve_diffusion_system(chain.system(), fresh, source, 1e-12, wf);
      const DiffusionSolveResult r = solve_diffusion_system(chain.system(), x, source, 1e-12, ws);
      EXPECT_TRUE(r.converged && rf.converged);
      EXPECT_EQ(r.factorised, expect_prepared);
      EXPECT_TRUE(rf.factorised);
      EXPECT_EQ(r.iterations, rf.iterations);
      EXPECT_EQ(x, fresh);
    };
    step(true);
    step(false);  // a new right-hand side only
    step(false);
    chain.diagonal.assign(chain.n, 1.001e-3);  // another dt
    step(true);
    step(false);
    chain.lambda[100] *= 1.5;  // another conductivity
    step(true);
    chain.fixed[300] = 1;  // another pattern
    step(true);
    step(false);
  }
}

// A steady solve (no capacity) of a chain with no fixed row is singular: the factorisation
// reports it as not converged instead of returning garbage as a solution.
TEST(DiffusionSolve, DirectReportsASingularSteadySystem) {
  Chain chain(20, 0.0);
  std::vector<double> x(chain.n, 0.0), source(chain.n, 0.0);
  source[3] = 1.0;  // heat in, none out: no steady state
  DiffusionScratch ws;
  ws.direct = true;
  const DiffusionSolveResult r = solve_diffusion_system(chain.system(), x, source, 1e-10, ws);
  EXPECT_FALSE(r.converged);
}

namespace {

std::string block(const std::string& solver) {
  return R"(
title = "implicit conduction with a source and a sink"
[domain]
origin = [0.0, 0.0]
width = 1.0
height = 0.6
[discretisation]
spacing = 0.05
[materials.rock]
density = 2600.0
specific_heat = 840.0
thermal_conductivity = 2.5
[physics]
heat = true
[heat]
method = "implicit"
solver = ")" + solver + R"("
tolerance = 1e-13
[initial]
temperature = 20.0
[[boundary]]
region = "left"
field = "temperature"
value = 80.0
[[boundary]]
region = "right"
field = "heat_flux"
value = 40.0
[[stage]]
name = "heat"
kind = "transient"
dt = 3600.0
steps = 30
)";
}

}  // namespace

// End to end: the three solvers give the same temperature field (tolerance 1e-9 K after 30
// implicit steps of one hour; CG at |r| <= 1e-13 |b|).
TEST(DiffusionSolve, SceneSolverChoiceGivesTheSameField) {
  auto direct = make(block("direct"));
  run(*direct, "direct", 2);
  for (const std::string solver : {"cg", "cg_jacobi"}) {
    auto cg = make(block(solver));
    run(*cg, solver, 2);
    const Particles& a = cg->state().particles;
    const Particles& b = direct->state().particles;
    ASSERT_EQ(a.n, b.n);
    double worst = 0, span = 0;
    for (std::size_t i = 0; i < a.n; ++i) {
      worst = std::max(worst, std::abs(a.T[i] - b.T[i]));
      span = std::max(span, std::abs(a.T[i] - 20.0));
    }
    EXPECT_GT(span, 1.0) << solver;  // the field moved
    EXPECT_LT(worst, 1e-9) << solver;
  }
}

TEST(DiffusionSolve, UnknownSolverIsRefusedWithItsChoices) {
  try {
    (void)parse_scene(block("gauss"), "test.toml");
    FAIL() << "accepted solver = \"gauss\"";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.key(), "heat.solver") << what;
    EXPECT_NE(what.find("cg"), std::string::npos) << what;
    EXPECT_NE(what.find("direct"), std::string::npos) << what;
    EXPECT_NE(what.find("cg_jacobi"), std::string::npos) << what;
  }
}
