// build_links and segments_cross: pair set against brute force, CSR invariants, kernel
// sums, gradient correction, flaws, thread-count independence.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "engine/links/links.hpp"
#include "kernels/gradient_correction.hpp"

namespace htmsph {
namespace {

struct Points {
  std::vector<double> X, Y, area;
  double dx = 1;
  [[nodiscard]] std::size_t size() const { return X.size(); }
};

// nx x ny square lattice of spacing dx from (x0, y0).
Points lattice(int nx, int ny, double dx, double x0 = 0, double y0 = 0) {
  Points p;
  p.dx = dx;
  for (int b = 0; b < ny; ++b)
    for (int a = 0; a < nx; ++a) {
      p.X.push_back(x0 + a * dx);
      p.Y.push_back(y0 + b * dx);
      p.area.push_back(dx * dx);
    }
  return p;
}

// A jittered lattice with a circular hole and uneven areas, shuffled order.
Points irregular(int nx, int ny, double dx, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * dx, 0.3 * dx);
  std::uniform_real_distribution<double> scale(0.8, 1.2);
  const double cx = 0.4 * nx * dx, cy = 0.55 * ny * dx, radius = 0.2 * nx * dx;
  Points p;
  p.dx = dx;
  for (int b = 0; b < ny; ++b)
    for (int a = 0; a < nx; ++a) {
      const double x = a * dx + jitter(rng), y = b * dx + jitter(rng);
      const double s = scale(rng);
      if (std::hypot(x - cx, y - cy) < radius) continue;
      p.X.push_back(x);
      p.Y.push_back(y);
      p.area.push_back(s * dx * dx);
    }
  std::vector<std::size_t> order(p.X.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  Points q = p;
  for (std::size_t i = 0; i < order.size(); ++i) {
    q.X[i] = p.X[order[i]];
    q.Y[i] = p.Y[order[i]];
    q.area[i] = p.area[order[i]];
  }
  return q;
}

LinkOptions options_for(double delta, bool correction = true,
                        KernelShape shape = KernelShape::cubic_spline) {
  LinkOptions o;
  o.kernel = SphKernel{shape, delta};
  o.gradient_correction = correction;
  return o;
}

Links build(const Points& p, const LinkOptions& o) { return build_links(p.X, p.Y, p.area, o); }

using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

bool crosses_any(const Points& p, std::uint32_t i, std::uint32_t j, std::span<const Flaw> flaws) {
  const std::uint32_t lo = std::min(i, j), hi = std::max(i, j);
  for (const Flaw& f : flaws)
    if (segments_cross({p.X[lo], p.Y[lo]}, {p.X[hi], p.Y[hi]}, f.start, f.end)) return true;
  return false;
}

// All ordered pairs with 0 < r < delta, O(n^2), optionally split by the flaws.
PairSet brute_force(const Points& p, double delta, std::span<const Flaw> flaws = {},
                    PairSet* crossing = nullptr) {
  PairSet pairs;
  const auto n = static_cast<std::uint32_t>(p.size());
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = 0; j < n; ++j) {
      const double dx = p.X[j] - p.X[i], dy = p.Y[j] - p.Y[i];
      const double r2 = dx * dx + dy * dy;
      if (!(r2 > 0 && r2 < delta * delta)) continue;
      if (crosses_any(p, i, j, flaws)) {
        if (crossing) crossing->insert({i, j});
      } else {
        pairs.insert({i, j});
      }
    }
  return pairs;
}

PairSet link_pairs(const Links& l) {
  PairSet pairs;
  for (std::uint32_t i = 0; i < l.particles(); ++i)
    for (std::uint32_t k = l.offsets[i]; k < l.offsets[i + 1]; ++k)
      pairs.insert({i, l.neighbour[k]});
  return pairs;
}

void expect_csr_invariants(const Links& l, std::size_t n) {
  ASSERT_EQ(l.particles(), n);
  ASSERT_EQ(l.offsets.front(), 0u);
  ASSERT_EQ(l.offsets.back(), l.size());
  ASSERT_EQ(l.twin.size(), l.size());
  ASSERT_EQ(l.W.size(), l.size());
  ASSERT_EQ(l.dWx.size(), l.size());
  ASSERT_EQ(l.dWy.size(), l.size());
  ASSERT_EQ(l.intact.size(), l.size());
  ASSERT_EQ(l.Bxx.size(), n);
  for (std::uint32_t i = 0; i < n; ++i) {
    ASSERT_LE(l.offsets[i], l.offsets[i + 1]);
    for (std::uint32_t k = l.offsets[i]; k < l.offsets[i + 1]; ++k) {
      if (k > l.offsets[i]) {
        EXPECT_LT(l.neighbour[k - 1], l.neighbour[k]) << "row " << i;
      }
      EXPECT_NE(l.neighbour[k], i);
      const std::uint32_t t = l.twin[k];
      ASSERT_LT(t, l.size());
      EXPECT_EQ(l.twin[t], k);
      EXPECT_EQ(l.neighbour[t], i);
      EXPECT_GE(t, l.offsets[l.neighbour[k]]);
      EXPECT_LT(t, l.offsets[l.neighbour[k] + 1]);
      EXPECT_EQ(l.W[k], l.W[t]);
      EXPECT_EQ(l.intact[k], 1);
    }
  }
}

// Max over particles of |sum_j V_j (phi_j - phi_i) grad_i W_ij - grad phi| / |grad phi|
// for phi = a + b x + c y, over the particles selected by `pick`.
template <class Pick>
double linear_gradient_error(const Points& p, const Links& l, Pick pick) {
  const double a = 1.5, b = 2.0, c = -3.0;
  auto phi = [&](std::size_t i) { return a + b * p.X[i] + c * p.Y[i]; };
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!pick(i)) continue;
    double gx = 0, gy = 0;
    for (std::uint32_t k = l.offsets[i]; k < l.offsets[i + 1]; ++k) {
      const std::uint32_t j = l.neighbour[k];
      gx += p.area[j] * (phi(j) - phi(i)) * l.dWx[k];
      gy += p.area[j] * (phi(j) - phi(i)) * l.dWy[k];
    }
    worst = std::max(worst, std::hypot(gx - b, gy - c) / std::hypot(b, c));
  }
  return worst;
}

// ---------------------------------------------------------------- pair set, CSR

TEST(BuildLinks, SquareLatticeMatchesBruteForce) {
  const Points p = lattice(20, 17, 0.1);
  const double delta = 3.015 * p.dx;
  const Links l = build(p, options_for(delta));
  expect_csr_invariants(l, p.size());
  const PairSet expected = brute_force(p, delta);
  EXPECT_EQ(l.size(), expected.size());
  EXPECT_EQ(link_pairs(l), expected);
  // an interior particle of the lattice has the 28 points with a^2 + b^2 <= 9
  const std::size_t centre = 8 * 20 + 10;
  EXPECT_EQ(l.offsets[centre + 1] - l.offsets[centre], 28u);
  EXPECT_EQ(l.singular_corrections, 0u);
}

TEST(BuildLinks, IrregularPointSetWithAHoleMatchesBruteForce) {
  for (const double factor : {1.5, 2.0, 3.015}) {
    const Points p = irregular(32, 28, 0.05, 7);
    const double delta = factor * p.dx;
    const Links l = build(p, options_for(delta, true, KernelShape::wendland_c2));
    expect_csr_invariants(l, p.size());
    EXPECT_EQ(link_pairs(l), brute_force(p, delta)) << "delta/dx = " << factor;
  }
}

TEST(BuildLinks, SymmetricPairSet) {
  const Points p = irregular(25, 25, 1.0, 11);
  const Links l = build(p, options_for(2.6));
  const PairSet pairs = link_pairs(l);
  for (const auto& [i, j] : pairs) EXPECT_TRUE(pairs.count({j, i})) << i << " " << j;
}

TEST(BuildLinks, FarFlungAndDegenerateInput) {
  // Two clusters far apart (the cell grid must not blow up), a duplicate point (not
  // linked to its twin position), and a lone particle.
  Points p = lattice(6, 6, 1.0);
  const Points far = lattice(6, 6, 1.0, 1e7, -3e6);
  p.X.insert(p.X.end(), far.X.begin(), far.X.end());
  p.Y.insert(p.Y.end(), far.Y.begin(), far.Y.end());
  p.area.insert(p.area.end(), far.area.begin(), far.area.end());
  p.X.push_back(p.X[7]);
  p.Y.push_back(p.Y[7]);
  p.area.push_back(1.0);
  p.X.push_back(-5e5);
  p.Y.push_back(4e5);
  p.area.push_back(1.0);
  const double delta = 2.5;
  const Links l = build(p, options_for(delta));
  expect_csr_invariants(l, p.size());
  EXPECT_EQ(link_pairs(l), brute_force(p, delta));
  EXPECT_EQ(l.offsets[p.size()] - l.offsets[p.size() - 1], 0u);
  EXPECT_EQ(l.singular_corrections, 1u);  // the lone particle
  const std::size_t lone = p.size() - 1;
  EXPECT_EQ(l.Bxx[lone], 1.0);
  EXPECT_EQ(l.Byy[lone], 1.0);
}

TEST(BuildLinks, EmptyAndBadInput) {
  const Links l = build_links({}, {}, {}, options_for(1.0));
  EXPECT_EQ(l.particles(), 0u);
  EXPECT_EQ(l.size(), 0u);
  const std::vector<double> x{0, 1}, y{0}, a{1, 1};
  EXPECT_THROW((void)build_links(x, y, a, options_for(1.0)), std::invalid_argument);
  EXPECT_THROW((void)build_links(x, x, a, options_for(0.0)), std::invalid_argument);
  const std::vector<double> bad{0, std::nan("")};
  EXPECT_THROW((void)build_links(bad, x, a, options_for(1.0)), std::invalid_argument);
}

TEST(BuildLinks, RawGradientPointsFromJToI) {
  const Points p = lattice(5, 5, 1.0);
  const LinkOptions o = options_for(2.2, false);
  const Links l = build(p, o);
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t k = l.offsets[i]; k < l.offsets[i + 1]; ++k) {
      const std::uint32_t j = l.neighbour[k];
      const double dx = p.X[i] - p.X[j], dy = p.Y[i] - p.Y[j];
      const double r = std::hypot(dx, dy);
      // grad_i W_ij = W'(r) (X_i - X_j) / r, antisymmetric over the pair
      EXPECT_NEAR(l.dWx[k], o.kernel.derivative(r) * dx / r, 1e-15);
      EXPECT_NEAR(l.dWy[k], o.kernel.derivative(r) * dy / r, 1e-15);
      EXPECT_EQ(l.dWx[k], -l.dWx[l.twin[k]]);
      EXPECT_EQ(l.dWy[k], -l.dWy[l.twin[k]]);
      EXPECT_DOUBLE_EQ(l.W[k], o.kernel.value(r));
    }
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(l.Bxx[i], 1.0);
    EXPECT_EQ(l.Bxy[i], 0.0);
    EXPECT_EQ(l.Byx[i], 0.0);
    EXPECT_EQ(l.Byy[i], 1.0);
  }
}

// ---------------------------------------------------------------- kernel sums, gradients

TEST(BuildLinks, PartitionOfUnityInTheInterior) {
  // Cubic spline, delta = 3.015 dx, square lattice: sum_j V_j W_ij + V_i W(0) is
  // 1.0034672 (the lattice sum of the kernel), the same at every interior particle.
  const Points p = lattice(24, 24, 0.02);
  const double delta = 3.015 * p.dx;
  const LinkOptions o = options_for(delta);
  const Links l = build(p, o);
  int interior = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double margin = std::min({p.X[i], p.Y[i], 23 * p.dx - p.X[i], 23 * p.dx - p.Y[i]});
    if (margin < delta) continue;
    double sum = p.area[i] * o.kernel.value(0);
    for (std::uint32_t k = l.offsets[i]; k < l.offsets[i + 1]; ++k)
      sum += p.area[l.neighbour[k]] * l.W[k];
    EXPECT_NEAR(sum, 1.0034672, 1e-6);
    EXPECT_NEAR(sum, 1.0, 5e-3);
    ++interior;
  }
  EXPECT_GT(interior, 100);
}

TEST(BuildLinks, CorrectedGradientIsExactForALinearField) {
  for (const KernelShape shape : {KernelShape::cubic_spline, KernelShape::wendland_c2}) {
    const Points sq = lattice(30, 30, 1.0);
    const Links ls = build(sq, options_for(3.015, true, shape));
    EXPECT_EQ(ls.singular_corrections, 0u);
    EXPECT_LT(linear_gradient_error(sq, ls, [](std::size_t) { return true; }), 1e-12);

    const Points ir = irregular(30, 30, 1.0, 3);
    const Links li = build(ir, options_for(3.015, true, shape));
    EXPECT_EQ(li.singular_corrections, 0u);
    EXPECT_LT(linear_gradient_error(ir, li, [](std::size_t) { return true; }), 1e-12);
  }
}

TEST(BuildLinks, UncorrectedGradientFailsAtTheBoundaryOnly) {
  const Points p = lattice(30, 30, 1.0);
  const double delta = 3.015;
  const Links l = build(p, options_for(delta, false));
  const double top = 29.0;
  auto margin = [&](std::size_t i) {
    return std::min({p.X[i], p.Y[i], top - p.X[i], top - p.Y[i]});
  };
  // Every particle of the outer row: a one-sided neighbourhood, an O(1) error (>= 0.36
  // measured; the bar is 0.1).
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (margin(i) != 0) continue;
    EXPECT_GT(linear_gradient_error(p, l, [&](std::size_t q) { return q == i; }), 1e-1) << i;
  }
  // Interior: only the lattice's deviation of sum_j V_j |W'| x^2 / r from 1 (0.56 %).
  const double interior =
      linear_gradient_error(p, l, [&](std::size_t i) { return margin(i) >= delta; });
  EXPECT_GT(interior, 1e-3);
  EXPECT_LT(interior, 1e-2);
}

// The weakest moment of a row (kernels/gradient_correction.hpp) and the recorrection's
// weak flag (the release of docs/FRACTURE.md): about 1 for an interior row (the lattice's
// 0.56 % deviation of the kernel sums; bar 2 %), about 1/2 at a straight edge and 1/4 at a
// corner (bars +-0.1); recorrected over half its links (a crack along one side) a row is
// not weak (weakest ~ 0.5); over its outer ring alone (every link within 2.9 dx broken) it
// is (about 5e-5 < kReleaseMoment = 0.01).
TEST(BuildLinks, WeakestMomentAndTheWeakFlagOfARecorrection) {
  const Points p = lattice(30, 30, 1.0);
  const LinkOptions opt = options_for(3.015, true);
  Links l = build(p, opt);
  auto row = [&](double x, double y) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.X[i] == x && p.Y[i] == y) return static_cast<std::uint32_t>(i);
    }
    return std::uint32_t{0};
  };
  auto weakest = [&](std::uint32_t i) {
    return weakest_moment(l.Bxx[i], l.Bxy[i], l.Byx[i], l.Byy[i]);
  };
  const std::uint32_t centre = row(15, 15), edge = row(0, 15), corner = row(0, 0);
  EXPECT_NEAR(weakest(centre), 1.0, 0.02);
  EXPECT_NEAR(weakest(edge), 0.5, 0.1);
  EXPECT_NEAR(weakest(corner), 0.25, 0.1);

  auto recorrect_with = [&](auto keep) {
    for (std::uint32_t k = l.offsets[centre]; k < l.offsets[centre + 1]; ++k) {
      const std::uint32_t j = l.neighbour[k];
      l.intact[k] = keep(p.X[j] - p.X[centre], p.Y[j] - p.Y[centre]) ? 1 : 0;
    }
    const std::uint32_t rows[] = {centre};
    std::uint8_t weak[] = {7};
    recorrect_rows(l, p.X, p.Y, p.area, opt, rows, weak);
    return std::pair{weak[0], weakest(centre)};
  };
  const auto [full_flag, full] = recorrect_with([](double, double) { return true; });
  EXPECT_EQ(full_flag, 0);
  EXPECT_NEAR(full, 1.0, 0.02);
  const auto [half_flag, half] = recorrect_with([](double x, double) { return x <= 0; });
  EXPECT_EQ(half_flag, 0);
  EXPECT_NEAR(half, 0.5, 0.1);
  const auto [ring_flag, ring] =
      recorrect_with([](double x, double y) { return std::hypot(x, y) > 2.9; });
  EXPECT_EQ(ring_flag, 1);
  EXPECT_GT(ring, 1e-5);
  EXPECT_LT(ring, 1e-4);
}

// ---------------------------------------------------------------- flaws

TEST(SegmentsCross, Cases) {
  // proper crossing
  EXPECT_TRUE(segments_cross({0, 0}, {2, 2}, {0, 2}, {2, 0}));
  EXPECT_TRUE(segments_cross({0, 0}, {1, 0}, {0.5, -1e-9}, {0.5, 1e-9}));
  // parallel, apart
  EXPECT_FALSE(segments_cross({0, 0}, {2, 0}, {0, 1}, {2, 1}));
  EXPECT_FALSE(segments_cross({0, 0}, {2, 2}, {1, 0}, {3, 2}));
  // collinear overlapping, collinear contained, collinear apart
  EXPECT_TRUE(segments_cross({0, 0}, {2, 0}, {1, 0}, {3, 0}));
  EXPECT_TRUE(segments_cross({0, 0}, {3, 3}, {1, 1}, {2, 2}));
  EXPECT_FALSE(segments_cross({0, 0}, {1, 1}, {2, 2}, {3, 3}));
  // touching at an end: end to end, and T (an end on the other's interior)
  EXPECT_TRUE(segments_cross({0, 0}, {1, 0}, {1, 0}, {1, 5}));
  EXPECT_TRUE(segments_cross({0, 0}, {2, 0}, {1, 0}, {1, 3}));
  EXPECT_TRUE(segments_cross({1, 3}, {1, 0}, {0, 0}, {2, 0}));
  // disjoint: the lines cross outside the segments; boxes overlap but segments do not
  EXPECT_FALSE(segments_cross({0, 0}, {1, 0}, {2, -1}, {2, 1}));
  EXPECT_FALSE(segments_cross({0, 0}, {2, 2}, {2, 0}, {1.1, 0.9}));
  EXPECT_FALSE(segments_cross({0, 0}, {1, 1}, {5, 5}, {6, 7}));
  // symmetric in the two segments and in their direction
  EXPECT_TRUE(segments_cross({2, 0}, {0, 2}, {2, 2}, {0, 0}));
  EXPECT_FALSE(segments_cross({2, 1}, {2, -1}, {1, 0}, {0, 0}));
}

TEST(BuildLinks, LinksAcrossAFlawAreAbsent) {
  const Points p = lattice(24, 24, 1.0);
  const double delta = 3.015;
  // A slanted flaw with no lattice point on it.
  const std::vector<Flaw> flaws{Flaw{{4.3, 8.6}, {17.7, 14.2}, {}}};
  LinkOptions o = options_for(delta);
  o.flaws = flaws;
  const Links l = build(p, o);
  expect_csr_invariants(l, p.size());
  PairSet crossing;
  const PairSet kept = brute_force(p, delta, flaws, &crossing);
  EXPECT_GT(crossing.size(), 100u);
  const PairSet got = link_pairs(l);
  EXPECT_EQ(got, kept);
  const PairSet all = brute_force(p, delta);
  for (const auto& pair : all) EXPECT_NE(got.count(pair), crossing.count(pair));  // exactly one
  for (const auto& [i, j] : got)
    EXPECT_FALSE(segments_cross({p.X[i], p.Y[i]}, {p.X[j], p.Y[j]}, flaws[0].start, flaws[0].end));
  // The correction still holds next to the flaw (each side sees a one-sided stencil).
  EXPECT_EQ(l.singular_corrections, 0u);
  EXPECT_LT(linear_gradient_error(p, l, [](std::size_t) { return true; }), 1e-12);
}

TEST(BuildLinks, AFlawThroughParticlesIsolatesThem) {
  // A flaw along a lattice row touches every link of the particles on it.
  const Points p = lattice(16, 12, 1.0);
  const std::vector<Flaw> flaws{Flaw{{3, 5}, {10, 5}, {}}, Flaw{{12.5, 0.5}, {12.5, 11.5}, {}}};
  LinkOptions o = options_for(2.1);
  o.flaws = flaws;
  const Links l = build(p, o);
  expect_csr_invariants(l, p.size());
  PairSet crossing;
  EXPECT_EQ(link_pairs(l), brute_force(p, 2.1, flaws, &crossing));
  for (int a = 3; a <= 10; ++a) {
    const std::size_t i = 5 * 16 + a;
    EXPECT_EQ(l.offsets[i + 1], l.offsets[i]) << a;
  }
  EXPECT_EQ(l.singular_corrections, 8u);
  // across the second flaw (x = 12.5) no link survives
  for (const auto& [i, j] : link_pairs(l))
    EXPECT_FALSE((p.X[i] < 12.5) != (p.X[j] < 12.5) && p.Y[i] > 0.5 && p.Y[i] < 11.5 &&
                 p.Y[j] > 0.5 && p.Y[j] < 11.5);
}

// ---------------------------------------------------------------- determinism, memory

TEST(BuildLinks, SameResultForOneAndTwoThreads) {
  const Points p = irregular(110, 100, 0.01, 5);  // several blocks of particles
  const std::vector<Flaw> flaws{Flaw{{0.2, 0.3}, {0.7, 0.65}, {}}};
  LinkOptions o = options_for(3.015 * p.dx);
  o.flaws = flaws;
  auto with_threads = [&](int threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    return build(p, o);
  };
  const Links a = with_threads(1), b = with_threads(2);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.neighbour, b.neighbour);
  EXPECT_EQ(a.twin, b.twin);
  EXPECT_EQ(a.W, b.W);
  EXPECT_EQ(a.dWx, b.dWx);
  EXPECT_EQ(a.dWy, b.dWy);
  EXPECT_EQ(a.intact, b.intact);
  EXPECT_EQ(a.Bxx, b.Bxx);
  EXPECT_EQ(a.Bxy, b.Bxy);
  EXPECT_EQ(a.Byx, b.Byx);
  EXPECT_EQ(a.Byy, b.Byy);
  EXPECT_EQ(a.singular_corrections, b.singular_corrections);
}

// The float copies of W, dWx, dWy (discretisation.link_precision = "float") are the doubles
// rounded to nearest, after the build and after a recorrection of some rows (which changes
// their gradients), and count in bytes().
TEST(BuildLinks, FloatCopiesFollowTheDoublesThroughARecorrection) {
  const Points p = lattice(20, 20, 1.0);
  const LinkOptions opt = options_for(3.015, true);
  Links l = build(p, opt);
  const std::size_t bytes = l.bytes();
  set_float_copies(l, true);
  EXPECT_EQ(l.bytes(), bytes + 3 * 4 * l.size());
  const auto expect_rounded = [&] {
    ASSERT_EQ(l.dWxf.size(), l.size());
    for (std::size_t k = 0; k < l.size(); ++k) {
      ASSERT_EQ(l.Wf[k], static_cast<float>(l.W[k])) << k;
      ASSERT_EQ(l.dWxf[k], static_cast<float>(l.dWx[k])) << k;
      ASSERT_EQ(l.dWyf[k], static_cast<float>(l.dWy[k])) << k;
    }
  };
  expect_rounded();
  // break the links of row 210 to its right: its corrected gradients change
  const std::uint32_t i = 210;
  const std::vector<double> before(l.dWx.begin() + l.offsets[i], l.dWx.begin() + l.offsets[i + 1]);
  for (std::uint32_t k = l.offsets[i]; k < l.offsets[i + 1]; ++k) {
    if (p.X[l.neighbour[k]] > p.X[i]) l.intact[k] = 0;
  }
  const std::uint32_t rows[] = {i};
  recorrect_rows(l, p.X, p.Y, p.area, opt, rows);
  EXPECT_NE(std::vector<double>(l.dWx.begin() + l.offsets[i], l.dWx.begin() + l.offsets[i + 1]),
            before);
  expect_rounded();
  set_float_copies(l, false);
  EXPECT_TRUE(l.Wf.empty() && l.dWxf.empty() && l.dWyf.empty());
  EXPECT_EQ(l.bytes(), bytes);
}

TEST(BuildLinks, BytesCountEveryArray) {
  const Points p = lattice(10, 10, 1.0);
  const Links l = build(p, options_for(3.015));
  const std::size_t m = l.size(), n = p.size();
  EXPECT_GE(l.bytes(), (n + 1) * 4 + m * (4 + 4 + 8 + 8 + 8 + 1) + n * 4 * 8);
  EXPECT_LE(l.bytes(), 2 * ((n + 1) * 4 + m * (4 + 4 + 8 + 8 + 8 + 1) + n * 4 * 8));
}

}  // namespace
}  // namespace htmsph
