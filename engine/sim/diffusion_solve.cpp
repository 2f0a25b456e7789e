#include "engine/sim/diffusion_solve.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "engine/geometry/domain.hpp"
#include "engine/io/checkpoint_file.hpp"

#include "engine/scene/load.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/spans.hpp"

namespace htmsph {

namespace {

double dot(std::span<const double> a, std::span<const double> b) {
  return sum_rows<double>(a.size(), [&](std::size_t lo, std::size_t hi) {
    double s = 0;
    for (std::size_t i = lo; i < hi; ++i) s += a[i] * b[i];
    return s;
  });
}


}  // namespace

std::vector<double> link_radial_factors(const SimState& state, const Discretisation& d,
                                        bool correction) {
  const Particles& P = state.particles;
  const Links& L = state.links;
  std::vector<double> radial(L.size());
  const SphKernel kernel = sph_kernel_of(d);
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    radial_factors(cspan(L.offsets), cspan(L.neighbour), cspan(P.X), cspan(P.Y), kernel,
                   mspan(radial), b, e,
                   correction
                       ? CorrectionView{cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy)}
                       : CorrectionView{});
  });
  return radial;
}

/// The lower triangle of M over the free rows (compressed column, free rows renumbered in
/// particle order) and its LDL^T factor. `column`, `row` and `value` are the matrix last
/// factorised: a solve whose matrix is equal bitwise reuses the factor.
struct DirectFactor {
  std::vector<std::int64_t> unknown;    // particle -> free index, -1 for fixed rows
  std::vector<std::int64_t> particle;   // free index -> particle
  std::vector<Eigen::Index> column;     // size free + 1
  std::vector<Eigen::Index> row;
  std::vector<double> value;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
  bool analysed = false, factorised = false;
};

/// The coarse level: A_c = P^T M_ff P over the aggregates (M_ff the free rows and columns),
/// kept in a fixed pattern (every pair of aggregates joined by a link, built once) so that a
/// solve adds the entries of M into it link by link, then an LL^T factor. An aggregate with
/// no free row gets the identity.
struct CoarseLevel {
  std::size_t links = 0;                 // the pattern's link count (rebuilt when it changes)
  Eigen::SparseMatrix<double> matrix;    // symmetric, both triangles stored
  std::vector<std::int32_t> link_slot;   // per link: its entry in matrix.valuePtr()
  std::vector<std::int32_t> diag_slot;   // per aggregate
  std::vector<std::uint8_t> has_free;    // per aggregate, this solve
  // the rows of each aggregate in row order (CSR): restriction and assembly run per
  // aggregate, in parallel, adding in the row order a serial pass over the rows would
  std::vector<std::uint32_t> member_offsets, members;
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt;
  bool analysed = false, ready = false;
  Eigen::VectorXd rc, ec;
};

void configure_scratch(DiffusionScratch& scratch, DiffusionSolver solver, DiffusionMethod method,
                       const Discretisation& d, std::span<const double> X,
                       std::span<const double> Y) {
  scratch.direct = solver == DiffusionSolver::direct;
  scratch.single_matrix = d.precision == Precision::float32;
  if (solver == DiffusionSolver::cg && method != DiffusionMethod::explicit_euler) {
    set_coarse_grid(scratch, X, Y, d.spacing);
  }
}

void set_coarse_grid(DiffusionScratch& scratch, std::span<const double> X,
                     std::span<const double> Y, double spacing, int cells_per_side) {
  const std::size_t n = X.size();
  scratch.aggregate.assign(n, 0);
  scratch.aggregates = 0;
  scratch.coarse.reset();
  scratch.prepared = false;
  if (n == 0 || !(spacing > 0) || cells_per_side < 1) return;
  double x0 = X[0], y0 = Y[0], x1 = x0, y1 = y0;
  for (std::size_t i = 0; i < n; ++i) {
    x0 = std::min(x0, X[i]), x1 = std::max(x1, X[i]);
    y0 = std::min(y0, Y[i]), y1 = std::max(y1, Y[i]);
  }
  const double h = cells_per_side * spacing;
  const auto nx = static_cast<std::int64_t>(std::floor((x1 - x0) / h)) + 1;
  const auto ny = static_cast<std::int64_t>(std::floor((y1 - y0) / h)) + 1;
  // numbered in the order of first appearance, so that empty cells get no aggregate
  std::vector<std::int32_t> number(static_cast<std::size_t>(nx * ny), -1);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = std::min<std::int64_t>(nx - 1, static_cast<std::int64_t>((X[i] - x0) / h));
    const auto cy = std::min<std::int64_t>(ny - 1, static_cast<std::int64_t>((Y[i] - y0) / h));
    std::int32_t& a = number[static_cast<std::size_t>(cy * nx + cx)];
    if (a < 0) a = scratch.aggregates++;
    scratch.aggregate[i] = a;
  }
}

namespace {

/// Assemble and factorise the coarse matrix of this solve from M's entries (w.diag, w.off
/// over the free rows of w.fixed). False when there is no coarse level or its factor fails
/// (then the solve runs with Jacobi alone).
bool prepare_coarse(const DiffusionSystem& sys, DiffusionScratch& w) {
  const std::size_t n = w.diag.size();
  if (w.aggregates <= 1 || w.aggregate.size() != n) return false;
  if (!w.coarse) w.coarse = std::make_shared<CoarseLevel>();
  CoarseLevel& c = *w.coarse;
  const auto m = static_cast<std::size_t>(w.aggregates);
  const auto& rows = sys.op.offsets;
  const auto& nb = sys.op.neighbour;
  if (c.links != nb.size() || c.link_slot.size() != nb.size()) {
    // the pattern: every aggregate pair a link joins, and the diagonal
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(m + nb.size() / 8);
    for (std::size_t a = 0; a < m; ++a) t.emplace_back(static_cast<int>(a), static_cast<int>(a), 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = rows[i]; k < rows[i + 1]; ++k) {
        const std::int32_t a = w.aggregate[i], b = w.aggregate[nb[k]];
        if (a != b) t.emplace_back(a, b, 0.0);  // the diagonal is in already
      }
    }
    c.matrix.resize(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
    c.matrix.setFromTriplets(t.begin(), t.end());
    c.matrix.makeCompressed();
    auto slot = [&c](std::int32_t a, std::int32_t b) -> std::int32_t {
      using Index = Eigen::SparseMatrix<double>::StorageIndex;
      const Index* inner = c.matrix.innerIndexPtr();
      const Index* outer = c.matrix.outerIndexPtr();
      const Index* it = std::lower_bound(inner + outer[b], inner + outer[b + 1], static_cast<Index>(a));
      return static_cast<std::int32_t>(it - inner);
    };
    c.diag_slot.resize(m);
    for (std::size_t a = 0; a < m; ++a) {
      c.diag_slot[a] = slot(static_cast<std::int32_t>(a), static_cast<std::int32_t>(a));
    }
    c.link_slot.resize(nb.size());
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = rows[i]; k < rows[i + 1]; ++k) {
        c.link_slot[k] = slot(w.aggregate[i], w.aggregate[nb[k]]);
      }
    }
    c.member_offsets.assign(m + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++c.member_offsets[static_cast<std::size_t>(w.aggregate[i]) + 1];
    for (std::size_t a = 0; a < m; ++a) c.member_offsets[a + 1] += c.member_offsets[a];
    c.members.resize(n);
    std::vector<std::uint32_t> fill(c.member_offsets.begin(), c.member_offsets.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      c.members[fill[static_cast<std::size_t>(w.aggregate[i])]++] = static_cast<std::uint32_t>(i);
    }
    c.links = nb.size();
    c.analysed = false;
  }
  double* v = c.matrix.valuePtr();
  std::fill(v, v + c.matrix.nonZeros(), 0.0);
  c.has_free.assign(m, 0);
  // Entry (A, B) takes the links from rows of aggregate A only (and (A, A) their diagonal),
  // so aggregates are summed concurrently, each over its rows in row order.
  for_rows(m, [&](std::size_t a0, std::size_t a1) {
    for (std::size_t a = a0; a < a1; ++a) {
      for (std::uint32_t q = c.member_offsets[a]; q < c.member_offsets[a + 1]; ++q) {
        const std::uint32_t i = c.members[q];
        if (w.fixed[i]) continue;  // off is 0 on fixed rows and towards fixed columns
        c.has_free[a] = 1;
        v[c.diag_slot[a]] += w.diag[i];
        for (std::uint32_t k = rows[i]; k < rows[i + 1]; ++k) v[c.link_slot[k]] += w.off[k];
      }
      if (!c.has_free[a]) v[c.diag_slot[a]] = 1.0;
    }
  });
  if (!c.analysed) {
    c.llt.analyzePattern(c.matrix);
    c.analysed = true;
  }
  c.llt.factorize(c.matrix);
  c.ready = c.llt.info() == Eigen::Success;
  c.rc.resize(static_cast<Eigen::Index>(m));
  return c.ready;
}

/// z += P A_c^-1 P^T r (the coarse correction; fixed rows: r = 0 and no correction).
/// Returns r . z after it, summed in the same pass over dot()'s fixed chunks.
double coarse_correct(DiffusionScratch& w) {
  CoarseLevel& c = *w.coarse;
  const std::size_t n = w.r.size();
  // P^T r per aggregate, its rows in row order
  for_rows(c.member_offsets.size() - 1, [&](std::size_t a0, std::size_t a1) {
    for (std::size_t a = a0; a < a1; ++a) {
      double s = 0;
      for (std::uint32_t q = c.member_offsets[a]; q < c.member_offsets[a + 1]; ++q) s += w.r[c.members[q]];
      c.rc[static_cast<Eigen::Index>(a)] = s;
    }
  });
  c.ec = c.llt.solve(c.rc);
  return sum_rows<double>(n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (!w.fixed[i]) w.z[i] += c.ec[w.aggregate[i]];
      s += w.r[i] * w.z[i];
    }
    return s;
  });
}

/// The lower triangle of M over the unknowns, column by column (compressed column).
struct LowerTriangle {
  std::vector<std::int64_t> unknown;   // particle -> free index, -1 for the others
  std::vector<std::int64_t> particle;  // free index -> particle
  std::vector<Eigen::Index> column{0}, row;
  std::vector<double> value;
};

/// The entries of M (diagonal in w.inv, off-diagonals per link in w.q) and its lower
/// triangle over the unknowns: the free rows that have a diagonal (an isolated particle of
/// a steady solve keeps its value, as with CG).
LowerTriangle lower_triangle(const DiffusionSystem& sys, std::size_t n, DiffusionScratch& w) {
  const std::size_t links = sys.op.neighbour.size();
  w.inv.assign(n, 0.0);                 // the diagonal
  w.q.assign(links, 0.0);               // the off-diagonals, per link
  for_rows(n, [&](std::size_t b, std::size_t e) {
    diffusion_system_entries(sys, mspan(w.inv), mspan(w.q), b, e);
  });
  LowerTriangle t;
  t.unknown.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const bool free_row = sys.fixed[i] == 0 && (sys.op.active.empty() || sys.op.active[i] != 0);
    if (free_row && w.inv[i] > 0) {
      t.unknown[i] = static_cast<std::int64_t>(t.particle.size());
      t.particle.push_back(static_cast<std::int64_t>(i));
    }
  }
  // Column c holds the diagonal and the free neighbours with a larger free index, in
  // increasing row order.
  std::vector<std::pair<Eigen::Index, double>> entries;
  t.column.reserve(t.particle.size() + 1);
  for (std::size_t c = 0; c < t.particle.size(); ++c) {
    const auto i = static_cast<std::size_t>(t.particle[c]);
    entries.clear();
    entries.emplace_back(static_cast<Eigen::Index>(c), w.inv[i]);
    for (std::uint32_t k = sys.op.offsets[i]; k < sys.op.offsets[i + 1]; ++k) {
      const std::int64_t r = t.unknown[sys.op.neighbour[k]];
      if (r > static_cast<std::int64_t>(c) && w.q[k] != 0) entries.emplace_back(r, w.q[k]);
    }
    std::sort(entries.begin(), entries.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [r, v] : entries) {
      if (!t.row.empty() && static_cast<Eigen::Index>(t.row.size()) > t.column.back() &&
          t.row.back() == r) {
        t.value.back() += v;  // two links to the same neighbour (not made by the link builder)
      } else {
        t.row.push_back(r);
        t.value.push_back(v);
      }
    }
    t.column.push_back(static_cast<Eigen::Index>(t.row.size()));
  }
  return t;
}

/// Factorise the matrix `t` into f (on the kept ordering when `same_pattern`), and keep it
/// as the matrix last factorised. A factor is a function of its matrix alone, so a run that
/// resumes from a checkpoint solves with the same numbers as one that did not stop.
void factorise(DirectFactor& f, LowerTriangle&& t, bool same_pattern) {
  const auto m_size = static_cast<Eigen::Index>(t.particle.size());
  Eigen::SparseMatrix<double> m(m_size, m_size);
  m.reserve(static_cast<Eigen::Index>(t.row.size()));
  for (std::size_t c = 0; c < t.particle.size(); ++c) {
    m.startVec(static_cast<Eigen::Index>(c));
    for (Eigen::Index k = t.column[c]; k < t.column[c + 1]; ++k) {
      m.insertBack(t.row[static_cast<std::size_t>(k)], static_cast<Eigen::Index>(c)) =
          t.value[static_cast<std::size_t>(k)];
    }
  }
  m.finalize();
  if (!same_pattern) {
    f.ldlt.analyzePattern(m);
    f.analysed = true;
  }
  f.ldlt.factorize(m);
  f.factorised = f.ldlt.info() == Eigen::Success;
  f.unknown = std::move(t.unknown);
  f.particle = std::move(t.particle);
  f.column = std::move(t.column);
  f.row = std::move(t.row);
  f.value = std::move(t.value);
}

DiffusionSolveResult solve_direct(const DiffusionSystem& sys, std::span<double> x,
                                  std::span<const double> source, double tolerance,
                                  DiffusionScratch& w) {
  const std::size_t n = x.size();
  if (!w.factor) w.factor = std::make_shared<DirectFactor>();
  DirectFactor& f = *w.factor;
  LowerTriangle t = lower_triangle(sys, n, w);
  DiffusionSolveResult res;
  const bool same_pattern =
      f.analysed && t.unknown == f.unknown && t.column == f.column && t.row == f.row;
  const bool same_matrix = same_pattern && f.factorised && t.value == f.value;
  if (!same_matrix) {
    // The matrix changed (or there is no factor yet): factorise it.
    factorise(f, std::move(t), same_pattern);
    res.factorised = true;
    if (!f.factorised) {
      res.converged = false;
      res.residual = 1;
      return res;
    }
  }
  // b over every row (fixed rows: their values), then the free rows' solution.
  w.b.assign(n, 0.0);
  for_rows(n, [&](std::size_t b, std::size_t e) {
    diffusion_system_rhs(sys, x, source, mspan(w.b), b, e);
  });
  const std::vector<std::int64_t>& unknowns = f.particle;
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(unknowns.size()));
  for (std::size_t c = 0; c < unknowns.size(); ++c) {
    rhs[static_cast<Eigen::Index>(c)] = w.b[static_cast<std::size_t>(unknowns[c])];
  }
  const Eigen::VectorXd sol = f.ldlt.solve(rhs);
  for (std::size_t c = 0; c < unknowns.size(); ++c) {
    x[static_cast<std::size_t>(unknowns[c])] = sol[static_cast<Eigen::Index>(c)];
  }
  // The residual over the unknowns, as CG reports it.
  w.r.assign(n, 0.0);
  for_rows(n, [&](std::size_t b, std::size_t e) {
    diffusion_system_apply(sys, x, mspan(w.r), b, e);
  });
  double rr = 0, bb = 0;
  for (const std::int64_t i : unknowns) {
    const auto q = static_cast<std::size_t>(i);
    const double d = w.b[q] - w.r[q];
    rr += d * d;
    bb += w.b[q] * w.b[q];
  }
  res.residual = bb > 0 ? std::sqrt(rr / bb) : std::sqrt(rr);
  res.converged = std::isfinite(res.residual) && res.residual <= std::max(tolerance, 1e-8);
  return res;
}

/// y = M v over the rows of [b, e) of CG's assembled matrix; returns v . y there (fixed
/// rows: diag 1, no entries).
double matrix_apply(const DiffusionScratch& w, const DiffusionSystem& sys,
                    std::span<const double> v, std::span<double> y, std::size_t b,
                    std::size_t e) {
  const auto offsets = sys.op.offsets, neighbour = sys.op.neighbour;
  if (w.single_matrix) {
    return csr_apply(offsets, neighbour, cspan(w.diag), cspan(w.off_single), v, y, b, e);
  }
  return csr_apply(offsets, neighbour, cspan(w.diag), cspan(w.off), v, y, b, e);
}

/// CG's matrix, assembled once per solve (diag in w.inv until it is inverted): each CG
/// product is then a sparse matrix-vector product over the stored entries (w.diag, w.off,
/// or w.off_single). Rows that cannot be solved for are fixed; w.inv ends as the Jacobi
/// preconditioner. Returns the system with its fixed rows in w.fixed.
DiffusionSystem assemble_cg(const DiffusionSystem& sys_in, std::size_t n, DiffusionScratch& w) {
  for (auto* v : {&w.b, &w.r, &w.z, &w.p, &w.q, &w.inv}) v->assign(n, 0.0);
  w.off_new.resize(sys_in.op.neighbour.size());  // every entry written below
  w.fixed.assign(sys_in.fixed.begin(), sys_in.fixed.end());
  DiffusionSystem sys = sys_in;
  sys.fixed = cspan(w.fixed);
  for_rows(n, [&](std::size_t b, std::size_t e) {
    diffusion_system_entries(sys, mspan(w.inv), mspan(w.off_new), b, e);
  });
  // Rows that cannot be solved for (a steady solve's free rows without a diagonal, isolated
  // particles: every link weight 0, so no entry refers to them) keep their value.
  for (std::size_t i = 0; i < n; ++i) {
    if (!(w.inv[i] > 0)) w.fixed[i] = 1, w.inv[i] = 1;
  }
  return sys;
}

/// Whether two arrays hold the same bits.
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// After assemble_cg: whether the matrix (w.inv holding the diagonal, w.off_new, w.fixed) is
/// the one the coarse level was prepared for (w.prepared_diag, w.off, w.prepared_fixed).
bool same_matrix(const DiffusionScratch& w) {
  if (!w.prepared || w.prepared_single != w.single_matrix) return false;
  if (w.prepared_two_level && !(w.coarse && w.coarse->ready)) return false;  // reset since
  return same_bits(w.inv, w.prepared_diag) && same_bits(w.off_new, w.off) &&
         same_bits(w.fixed, w.prepared_fixed);
}

/// What assemble_cg leaves for the solve of a new matrix: the float entries ([discretisation]
/// precision = "float"), the diagonal in w.diag and w.inv inverted (the Jacobi
/// preconditioner). A solve of the matrix prepared last keeps w.diag, w.off_single and reads
/// only w.inv's inverse again.
void finish_cg(const DiffusionSystem& sys, std::size_t n, DiffusionScratch& w, bool same) {
  if (w.single_matrix && !same) {
    // the entries rounded to float; the diagonal takes their rounding (row sums kept)
    w.off_single.resize(w.off.size());
    for_rows(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        double moved = 0;
        for (std::uint32_t k = sys.op.offsets[i]; k < sys.op.offsets[i + 1]; ++k) {
          w.off_single[k] = static_cast<float>(w.off[k]);
          moved += static_cast<double>(w.off_single[k]) - w.off[k];
        }
        w.inv[i] -= moved;
      }
    });
  }
  if (!same) w.diag.assign(w.inv.begin(), w.inv.end());
  for_rows(n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) w.inv[i] = 1.0 / w.diag[i];
  });
}

/// CG's start: b from the old values, then x moved along the latest transient change (a
/// transient solve, dt > 0, kept in w.start), r = b - M x and z = D^-1 r.
void cg_start(const DiffusionSystem& sys, std::span<double> x, std::span<const double> source,
              double dt, DiffusionScratch& w) {
  const std::size_t n = x.size();
  const std::vector<std::uint8_t>& fixed = w.fixed;
  const bool extrapolate = dt > 0 && w.last_dt > 0 && w.last_change.size() == n;
  if (dt > 0) w.start.assign(x.begin(), x.end());
  if (extrapolate) {
    const double ratio = dt / w.last_dt;
    for_rows(n, [&](std::size_t b, std::size_t e) {
      diffusion_system_rhs(sys, x, source, mspan(w.b), b, e);
      for (std::size_t i = b; i < e; ++i) {
        if (!fixed[i]) x[i] += ratio * w.last_change[i];
      }
    });
  }
  for_rows(n, [&](std::size_t b, std::size_t e) {
    if (!extrapolate) diffusion_system_rhs(sys, x, source, mspan(w.b), b, e);
    // the fixed rows' x is their value: M x there is x (b = x too), the residual 0
    (void)matrix_apply(w, sys, std::span<const double>(x.data(), x.size()), mspan(w.q), b, e);
    for (std::size_t i = b; i < e; ++i) {
      w.r[i] = fixed[i] ? 0.0 : w.b[i] - w.q[i];
      if (fixed[i]) w.b[i] = 0;  // |b| over the unknowns only
      w.z[i] = w.inv[i] * w.r[i];
    }
  });
}

}  // namespace

void save_start_guess(StateRecord& out, const DiffusionScratch& scratch) {
  out.put("cg_last_change", scratch.last_change);
  out.put("cg_last_dt", scratch.last_dt);
}

void load_start_guess(const StateRecord& in, DiffusionScratch& scratch) {
  scratch.last_change.clear();
  scratch.last_dt = 0;
  if (!in.has("cg_last_change") || !in.has("cg_last_dt")) return;
  const auto& dt = in.get<double>("cg_last_dt");
  if (dt.size() != 1) {
    throw CheckpointError("checkpoint section " + in.name + ": cg_last_dt of another length",
                          true);
  }
  scratch.last_change = in.get<double>("cg_last_change");
  scratch.last_dt = dt[0];
}

DiffusionSolveResult solve_diffusion_system(const DiffusionSystem& sys_in, std::span<double> x,
                                            std::span<const double> source, double tolerance,
                                            DiffusionScratch& w, double dt) {
  if (w.direct) return solve_direct(sys_in, x, source, tolerance, w);
  const std::size_t n = x.size();
  const DiffusionSystem sys = assemble_cg(sys_in, n, w);
  const bool same = same_matrix(w);
  if (!same) {  // kept before finish_cg moves the diagonal by the float rounding
    w.prepared_diag = w.inv;
    w.off.swap(w.off_new);
    w.prepared_fixed = w.fixed;
  }
  finish_cg(sys, n, w, same);
  if (!same) {
    w.prepared_two_level = prepare_coarse(sys, w);
    w.prepared = true;
    w.prepared_single = w.single_matrix;
  }
  const bool two_level = w.prepared_two_level;
  cg_start(sys, x, source, dt, w);
  double rz = two_level ? coarse_correct(w) : dot(cspan(w.r), cspan(w.z));
  std::copy(w.z.begin(), w.z.end(), w.p.begin());
  const double r0 = std::sqrt(dot(cspan(w.r), cspan(w.r)));
  double ref = std::sqrt(dot(cspan(w.b), cspan(w.b)));
  if (!(ref > 0)) ref = r0;
  const double goal = tolerance * ref;
  double rn = r0;
  std::int64_t it = 0;
  const std::int64_t max_it = std::max<std::int64_t>(1000, 4 * static_cast<std::int64_t>(n));
  struct Dots {
    double rr = 0, rz = 0;
    Dots operator+(const Dots& o) const { return {rr + o.rr, rz + o.rz}; }
  };
  while (rn > goal && it < max_it) {
    // q = M p and p . q in one pass (p is 0 on the fixed rows, so is q)
    const double pq = sum_rows<double>(n, [&](std::size_t b, std::size_t e) {
      return matrix_apply(w, sys, cspan(w.p), mspan(w.q), b, e);
    });
    if (!(pq > 0)) break;
    const double alpha = rz / pq;
    Dots d = sum_rows<Dots>(n, [&](std::size_t b, std::size_t e) {
      Dots s;
      for (std::size_t i = b; i < e; ++i) {
        x[i] += alpha * w.p[i];
        w.r[i] -= alpha * w.q[i];
        w.z[i] = w.inv[i] * w.r[i];
        s.rr += w.r[i] * w.r[i];
        if (!two_level) s.rz += w.r[i] * w.z[i];  // two-level: after the coarse correction
      }
      return s;
    });
    if (two_level) d.rz = coarse_correct(w);  // r . z after the correction
    ++it;
    rn = std::sqrt(d.rr);
    const double beta = d.rz / rz;
    rz = d.rz;
    for_rows(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) w.p[i] = w.z[i] + beta * w.p[i];
    });
  }
  if (dt > 0) {
    w.last_change.resize(n);
    for_rows(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) w.last_change[i] = x[i] - w.start[i];
    });
  }
  w.last_dt = dt;
  DiffusionSolveResult res;
  res.factorised = !same;
  res.iterations = it;
  res.residual = ref > 0 ? rn / ref : 0.0;
  res.converged = !(rn > goal);
  return res;
}

}  // namespace htmsph
