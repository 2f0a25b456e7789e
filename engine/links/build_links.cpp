// Reference links: cell-list neighbour search, CSR by count / exclusive scan / fill,
// twins, reference kernel values and gradients, gradient correction (see links.hpp).
//
// Passes over particles in parallel; each array element is written by exactly one
// particle's work, with no atomics, so the result does not depend on the thread count:
//   1. count: neighbours j with 0 < |X_j - X_i| < delta whose link crosses no flaw
//   2. (serial) exclusive scan of the counts into offsets
//   3. fill: the row's neighbours, sorted ascending; W, raw grad_i W_ij; B_i and the
//      corrected gradients (only the row itself is read, so it runs in the same pass)
//   4. twin: for each pair i < j, the position of i in row j (both entries set from row i)
#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "engine/links/links.hpp"
#include "kernels/gradient_correction.hpp"

namespace htmsph {
namespace {

constexpr std::size_t kGrain = 2048;  // particles per task

/// Uniform cell list over the bounding box; cell size >= delta, so the neighbours of a
/// particle lie in its own and the 8 surrounding cells. Particles are stored by cell
/// (counting sort, so ascending index within a cell) with a copy of their positions,
/// so that scanning a cell reads contiguous memory.
struct CellGrid {
  double x0 = 0, y0 = 0, inv_size = 0;
  std::uint32_t nx = 1, ny = 1;
  std::vector<std::uint32_t> start;  // cells + 1
  std::vector<std::uint32_t> index;  // particle ids, by cell
  std::vector<double> xs, ys;        // their positions, same order
  std::vector<std::uint32_t> cx, cy; // per particle: its cell

  CellGrid(std::span<const double> X, std::span<const double> Y, double delta) {
    const std::size_t n = X.size();
    double x1 = 0, y1 = 0;
    if (n > 0) {
      const auto [xmin, xmax] = std::minmax_element(X.begin(), X.end());
      const auto [ymin, ymax] = std::minmax_element(Y.begin(), Y.end());
      x0 = *xmin, x1 = *xmax, y0 = *ymin, y1 = *ymax;
    }
    // A hair above delta, so that rounding in the cell coordinates cannot put two
    // particles closer than delta two cells apart. Grown until there are at most ~4 cells
    // per particle, so that a sparse or far-flung point set cannot make the grid huge.
    double size = delta * (1.0 + 1e-6);
    const double max_cells = 4.0 * static_cast<double>(n) + 64.0;
    auto cells_along = [&](double extent) { return std::floor(extent / size) + 1.0; };
    while (cells_along(x1 - x0) * cells_along(y1 - y0) > max_cells) size *= 2.0;
    inv_size = 1.0 / size;
    nx = static_cast<std::uint32_t>(cells_along(x1 - x0));
    ny = static_cast<std::uint32_t>(cells_along(y1 - y0));

    const std::size_t cells = std::size_t{nx} * ny;
    cx.resize(n);
    cy.resize(n);
    start.assign(cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      cx[i] = clamp_cell((X[i] - x0) * inv_size, nx);
      cy[i] = clamp_cell((Y[i] - y0) * inv_size, ny);
      ++start[cell(cx[i], cy[i]) + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    index.resize(n);
    xs.resize(n);
    ys.resize(n);
    std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t p = next[cell(cx[i], cy[i])]++;
      index[p] = static_cast<std::uint32_t>(i);
      xs[p] = X[i];
      ys[p] = Y[i];
    }
  }

  [[nodiscard]] std::size_t cell(std::uint32_t ix, std::uint32_t iy) const {
    return std::size_t{iy} * nx + ix;
  }

  static std::uint32_t clamp_cell(double t, std::uint32_t count) {
    const double c = std::floor(t);
    if (!(c > 0)) return 0;
    return c >= static_cast<double>(count - 1) ? count - 1 : static_cast<std::uint32_t>(c);
  }

  /// The 3 x 3 cells around particle i, as up to 3 ranges [p0, p1) of the by-cell arrays
  /// (the cells of one cell row are contiguous there).
  struct Block {
    std::uint32_t rows = 0;
    std::uint32_t p0[3] = {}, p1[3] = {};
  };
  [[nodiscard]] Block block(std::size_t i) const {
    const std::uint32_t ix = cx[i], iy = cy[i];
    const std::uint32_t xa = ix > 0 ? ix - 1 : 0, xb = ix + 1 < nx ? ix + 1 : ix;
    const std::uint32_t ya = iy > 0 ? iy - 1 : 0, yb = iy + 1 < ny ? iy + 1 : iy;
    Block b;
    for (std::uint32_t y = ya; y <= yb; ++y, ++b.rows) {
      b.p0[b.rows] = start[cell(xa, y)];
      b.p1[b.rows] = start[cell(xb, y) + 1];
    }
    return b;
  }
  [[nodiscard]] static std::size_t candidates(const Block& b) {
    std::size_t c = 0;
    for (std::uint32_t r = 0; r < b.rows; ++r) c += b.p1[r] - b.p0[r];
    return c;
  }

  /// Writes to out (room for candidates(b)) every j with 0 < r2 < delta2, where
  /// r2 = dx^2 + dy^2, dx = X_j - X_i, dy = Y_j - Y_i: the same subtraction in both
  /// directions, so the pair set is symmetric. Branch-free: about a third of the
  /// candidates pass, which a branch would mispredict. Returns the count.
  std::uint32_t gather(const Block& b, double xi, double yi, double delta2,
                       std::uint32_t* out) const {
    std::uint32_t c = 0;
    for (std::uint32_t r = 0; r < b.rows; ++r)
      for (std::uint32_t p = b.p0[r]; p < b.p1[r]; ++p) {
        const double dx = xs[p] - xi;
        const double dy = ys[p] - yi;
        const double r2 = dx * dx + dy * dy;
        out[c] = index[p];
        c += static_cast<std::uint32_t>((r2 < delta2) & (r2 > 0));
      }
    return c;
  }
};

/// True when the link i-j crosses a flaw. Decided with the endpoints in a fixed order
/// (lower index first), so that both directions of a pair get the same answer even in
/// the rounding of a touching case.
bool crosses_flaw(std::span<const Flaw> flaws, std::span<const double> X,
                  std::span<const double> Y, std::size_t i, std::size_t j) {
  const std::size_t lo = std::min(i, j), hi = std::max(i, j);
  const Vec2 a{X[lo], Y[lo]}, b{X[hi], Y[hi]};
  for (const Flaw& f : flaws)
    if (segments_cross(a, b, f.start, f.end)) return true;
  return false;
}

/// v = count copies of value, with the storage first advised for transparent huge pages
/// (Linux, where THP is in "madvise" mode): the link arrays of a large model are hundreds
/// of MB, and with 4 KiB pages the page faults of their first touch dominate the build,
/// and TLB misses the later per-link gathers.
template <class T>
void assign_large(std::vector<T>& v, std::size_t count, T value) {
  v.clear();
  v.reserve(count);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t bytes = count * sizeof(T);
  if (bytes >= 4 * kHuge) {
    // the whole pages inside the reserved block, which nothing has touched yet
    const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
    const auto first = reinterpret_cast<std::uintptr_t>(v.data());
    const std::uintptr_t lo = (first + page - 1) / page * page;
    const std::uintptr_t hi = (first + bytes) / page * page;
    if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advice only
  }
#endif
  v.assign(count, value);
}

/// Position of v in the sorted row[0, len) that holds it: the count of smaller entries
/// (a branch-free, vectorisable count; a binary search's comparisons mispredict, and
/// its loads form a dependent chain).
std::uint32_t rank_in_row(const std::uint32_t* row, std::uint32_t len, std::uint32_t v) {
  std::uint32_t rank = 0;
  for (std::uint32_t t = 0; t < len; ++t) rank += static_cast<std::uint32_t>(row[t] < v);
  return rank;
}

void check_input(std::span<const double> X, std::span<const double> Y,
                 std::span<const double> area, const LinkOptions& options) {
  if (Y.size() != X.size() || area.size() != X.size())
    throw std::invalid_argument("build_links: X, Y and area differ in length (" +
                                std::to_string(X.size()) + ", " + std::to_string(Y.size()) +
                                ", " + std::to_string(area.size()) + ")");
  if (X.size() >= std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("build_links: too many particles for 32-bit indices");
  if (!(options.kernel.support > 0) || !std::isfinite(options.kernel.support))
    throw std::invalid_argument("build_links: support radius must be > 0, got " +
                                std::to_string(options.kernel.support));
  for (std::size_t i = 0; i < X.size(); ++i)
    if (!std::isfinite(X[i]) || !std::isfinite(Y[i]))
      throw std::invalid_argument("build_links: particle " + std::to_string(i) +
                                  " has a non-finite position");
}

}  // namespace

std::size_t Links::bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return b(offsets) + b(neighbour) + b(twin) + b(W) + b(dWx) + b(dWy) + b(Wf) + b(dWxf) +
         b(dWyf) + b(intact) + b(mode) + b(broken_step) + b(Bxx) + b(Bxy) + b(Byx) + b(Byy);
}

void set_float_copies(Links& links, bool on) {
  if (!on) {
    for (std::vector<float>* v : {&links.Wf, &links.dWxf, &links.dWyf}) {
      v->clear();
      v->shrink_to_fit();
    }
    return;
  }
  const auto copy = [](const std::vector<double>& from, std::vector<float>& to) {
    to.resize(from.size());
    for (std::size_t k = 0; k < from.size(); ++k) to[k] = static_cast<float>(from[k]);
  };
  copy(links.W, links.Wf);
  copy(links.dWx, links.dWxf);
  copy(links.dWy, links.dWyf);
}

void refresh_float_copies(Links& links, std::span<const std::uint32_t> rows) {
  if (links.dWxf.empty()) return;
  for (const std::uint32_t i : rows) {
    for (std::uint32_t k = links.offsets[i]; k < links.offsets[i + 1]; ++k) {
      links.Wf[k] = static_cast<float>(links.W[k]);
      links.dWxf[k] = static_cast<float>(links.dWx[k]);
      links.dWyf[k] = static_cast<float>(links.dWy[k]);
    }
  }
}

namespace {

/// The exclusive scan of the row counts in offsets[1..n]: offsets[i] is row i's first link.
/// The number of links; more than 2^32 - 1 is refused.
std::size_t scan_offsets(std::vector<std::uint32_t>& offsets, std::size_t n) {
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    total += offsets[i + 1];
    if (total > std::numeric_limits<std::uint32_t>::max())
      throw std::length_error("build_links: more than 2^32 - 1 links");
    offsets[i + 1] = static_cast<std::uint32_t>(total);
  }
  return static_cast<std::size_t>(total);
}

/// The m links' arrays and the n particles' correction matrices at their initial values.
void allocate_arrays(Links& links, std::size_t n, std::size_t m) {
  assign_large<std::uint32_t>(links.neighbour, m, 0);
  assign_large<std::uint32_t>(links.twin, m, 0);
  assign_large(links.W, m, 0.0);
  assign_large(links.dWx, m, 0.0);
  assign_large(links.dWy, m, 0.0);
  assign_large<std::uint8_t>(links.intact, m, 1);
  assign_large<std::uint8_t>(links.mode, m, 0);
  assign_large<std::int32_t>(links.broken_step, m, -1);
  assign_large(links.Bxx, n, 1.0);
  assign_large(links.Bxy, n, 0.0);
  assign_large(links.Byx, n, 0.0);
  assign_large(links.Byy, n, 1.0);
}

/// Row i's reference kernel values and gradients, its neighbours set and sorted; a link that
/// crosses a flaw (kept with keep_flaw_links) is broken from the start.
void fill_row(Links& links, std::size_t i, std::span<const double> X, std::span<const double> Y,
              const LinkOptions& options) {
  const std::span<const Flaw> flaws = options.flaws;
  const std::uint32_t k0 = links.offsets[i], k1 = links.offsets[i + 1];
  for (std::uint32_t k = k0; k < k1; ++k) {
    const std::uint32_t j = links.neighbour[k];
    const double dx = X[j] - X[i];
    const double dy = Y[j] - Y[i];
    const double r = std::sqrt(dx * dx + dy * dy);
    links.W[k] = options.kernel.value(r);
    // grad_i W_ij = W'(r) (X_i - X_j) / r
    const double g = -options.kernel.derivative(r) / r;
    links.dWx[k] = g * dx;
    links.dWy[k] = g * dy;
    if (options.keep_flaw_links && !flaws.empty() && crosses_flaw(flaws, X, Y, i, j)) {
      links.intact[k] = 0;  // a flaw: broken from the start
      links.mode[k] = kFlawMode;
    }
  }
}

/// Twins, decided once per pair from its lower-index end: row i sets twin[k] for j > i and
/// the twin's own entry in row j (a slot that no other row writes).
void set_twins(Links& links, std::size_t n) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const auto& range) {
    for (std::size_t i = range.begin(); i < range.end(); ++i) {
      const auto ii = static_cast<std::uint32_t>(i);
      for (std::uint32_t k = links.offsets[i]; k < links.offsets[i + 1]; ++k) {
        const std::uint32_t j = links.neighbour[k];
        if (j < ii) continue;
        const std::uint32_t row = links.offsets[j];
        // The pair set is symmetric by construction: i is in row j.
        const std::uint32_t t = row + rank_in_row(links.neighbour.data() + row,
                                                  links.offsets[j + 1] - row, ii);
        links.twin[k] = t;
        links.twin[t] = k;
      }
    }
  });
}

}  // namespace

Links build_links(std::span<const double> X, std::span<const double> Y,
                  std::span<const double> area, const LinkOptions& options) {
  check_input(X, Y, area, options);
  const std::size_t n = X.size();
  const double delta = options.kernel.support;
  const double delta2 = delta * delta;
  const std::span<const Flaw> flaws = options.flaws;
  const CellGrid grid(X, Y, delta);

  Links links;
  assign_large<std::uint32_t>(links.offsets, n + 1, 0);

  // The neighbours of particle i that keep a link, unsorted, in scratch[0, count).
  auto neighbours_of = [&](std::size_t i, std::vector<std::uint32_t>& scratch) {
    const CellGrid::Block block = grid.block(i);
    const std::size_t bound = CellGrid::candidates(block);
    if (scratch.size() < bound) scratch.resize(bound);
    std::uint32_t count = grid.gather(block, X[i], Y[i], delta2, scratch.data());
    if (!flaws.empty() && !options.keep_flaw_links) {
      std::uint32_t kept = 0;
      for (std::uint32_t c = 0; c < count; ++c)
        if (!crosses_flaw(flaws, X, Y, i, scratch[c])) scratch[kept++] = scratch[c];
      count = kept;
    }
    return count;
  };

  // 1. count
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const auto& range) {
    std::vector<std::uint32_t> scratch(64);  // per task, reused by its particles
    for (std::size_t i = range.begin(); i < range.end(); ++i)
      links.offsets[i + 1] = neighbours_of(i, scratch);
  });

  // 2. exclusive scan
  const std::size_t m = scan_offsets(links.offsets, n);
  allocate_arrays(links, n, m);
  const GradientCorrectionInput correction_in{links.offsets, links.neighbour, X, Y, area,
                                              links.dWx,     links.dWy,
                                              options.keep_flaw_links
                                                  ? std::span<const std::uint8_t>(links.intact)
                                                  : std::span<const std::uint8_t>{},
                                              kSingularRelDet};
  const GradientCorrectionOutput correction_out{links.dWx, links.dWy, links.Bxx,
                                                links.Bxy, links.Byx, links.Byy};
  std::atomic<std::size_t> singular{0};

  // 3. fill
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const auto& range) {
    std::vector<std::uint32_t> scratch(64);
    for (std::size_t i = range.begin(); i < range.end(); ++i) {
      const std::uint32_t k0 = links.offsets[i];
      const std::uint32_t count = neighbours_of(i, scratch);
      assert(count == links.offsets[i + 1] - k0);
      std::sort(scratch.begin(), scratch.begin() + count);
      std::copy_n(scratch.begin(), count, links.neighbour.begin() + k0);
      fill_row(links, i, X, Y, options);
    }
    if (options.gradient_correction) {
      const std::size_t s = correct_gradients(correction_in, correction_out, range.begin(),
                                              range.end());
      if (s > 0) singular.fetch_add(s, std::memory_order_relaxed);
    }
  });
  links.singular_corrections = singular.load();

  // 4. twins
  set_twins(links, n);
  return links;
}

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  // bounding-box reject (also decides the collinear cases below)
  if (std::max(a[0], b[0]) < std::min(c[0], d[0]) || std::max(c[0], d[0]) < std::min(a[0], b[0]) ||
      std::max(a[1], b[1]) < std::min(c[1], d[1]) || std::max(c[1], d[1]) < std::min(a[1], b[1]))
    return false;
  // orientation of r relative to the directed line p -> q: > 0 left, < 0 right, 0 on it
  auto orient = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
  };
  // r, known to lie on the line p q, lies within the segment's box
  auto within = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return std::min(p[0], q[0]) <= r[0] && r[0] <= std::max(p[0], q[0]) &&
           std::min(p[1], q[1]) <= r[1] && r[1] <= std::max(p[1], q[1]);
  };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d);
  const double o3 = orient(c, d, a), o4 = orient(c, d, b);
  const bool proper = ((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) &&
                      ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0));
  if (proper) return true;
  // touching: an endpoint of one segment on the other (includes collinear overlap)
  return (o1 == 0 && within(a, b, c)) || (o2 == 0 && within(a, b, d)) ||
         (o3 == 0 && within(c, d, a)) || (o4 == 0 && within(c, d, b));
}

std::size_t recorrect_rows(Links& links, std::span<const double> X, std::span<const double> Y,
                           std::span<const double> area, const LinkOptions& options,
                           std::span<const std::uint32_t> rows,
                           std::span<std::uint8_t> weak) {
  const GradientCorrectionInput in{links.offsets, links.neighbour, X, Y, area,
                                   links.dWx,     links.dWy,       links.intact, kDamagedRelDet};
  const GradientCorrectionOutput out{links.dWx, links.dWy, links.Bxx,
                                     links.Bxy, links.Byx, links.Byy};
  std::atomic<std::size_t> singular{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows.size(), 256), [&](const auto& range) {
    for (std::size_t r = range.begin(); r < range.end(); ++r) {
      const std::uint32_t i = rows[r];
      for (std::uint32_t k = links.offsets[i]; k < links.offsets[i + 1]; ++k) {
        const std::uint32_t j = links.neighbour[k];
        const double dx = X[j] - X[i];
        const double dy = Y[j] - Y[i];
        const double rr = std::sqrt(dx * dx + dy * dy);
        const double g = -options.kernel.derivative(rr) / rr;
        links.dWx[k] = g * dx;
        links.dWy[k] = g * dy;
      }
      if (!options.gradient_correction) continue;
      const std::size_t s = correct_gradients(in, out, i, i + 1);
      if (s > 0) singular.fetch_add(s, std::memory_order_relaxed);
      if (!weak.empty()) {
        const double m = weakest_moment(links.Bxx[i], links.Bxy[i], links.Byx[i], links.Byy[i]);
        weak[r] = (s > 0 || !(m >= kReleaseMoment)) ? 1 : 0;
      }
    }
  });
  refresh_float_copies(links, rows);
  return singular.load();
}

SphKernel sph_kernel_of(const Discretisation& d) {
  return SphKernel{d.kernel == KernelKind::wendland_c2 ? KernelShape::wendland_c2
                                                       : KernelShape::cubic_spline,
                   d.support_radius};
}

LinkOptions link_options(const Discretisation& d, std::span<const Flaw> flaws,
                         bool keep_flaw_links) {
  return LinkOptions{sph_kernel_of(d), d.gradient_correction, flaws, keep_flaw_links};
}

}  // namespace htmsph
