#include "engine/sim/diffusion_solve.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "engine/geometry/domain.hpp"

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

namespace {

DiffusionSolveResult solve_direct(const DiffusionSystem& sys, std::span<double> x,
                                  std::span<const double> source, double tolerance,
                                  DiffusionScratch& w) {
  const std::size_t n = x.size();
  if (!w.factor) w.factor = std::make_shared<DirectFactor>();
  DirectFactor& f = *w.factor;
  const std::size_t links = sys.op.neighbour.size();
  w.inv.assign(n, 0.0);                 // the diagonal
  w.q.assign(links, 0.0);               // the off-diagonals, per link
  for_rows(n, [&](std::size_t b, std::size_t e) {
    diffusion_system_entries(sys, mspan(w.inv), mspan(w.q), b, e);
  });
  // Unknowns: the free rows that have a diagonal (an isolated particle of a steady solve
  // keeps its value, as with CG).
  std::vector<std::int64_t> unknown(n, -1), particle;
  for (std::size_t i = 0; i < n; ++i) {
    const bool free_row = sys.fixed[i] == 0 && (sys.op.active.empty() || sys.op.active[i] != 0);
    if (free_row && w.inv[i] > 0) {
      unknown[i] = static_cast<std::int64_t>(particle.size());
      particle.push_back(static_cast<std::int64_t>(i));
    }
  }
  // Lower triangle, column by column: column c holds the diagonal and the free neighbours
  // with a larger free index, in increasing row order.
  std::vector<Eigen::Index> column{0}, row;
  std::vector<double> value;
  std::vector<std::pair<Eigen::Index, double>> entries;
  column.reserve(particle.size() + 1);
  for (std::size_t c = 0; c < particle.size(); ++c) {
    const auto i = static_cast<std::size_t>(particle[c]);
    entries.clear();
    entries.emplace_back(static_cast<Eigen::Index>(c), w.inv[i]);
    for (std::uint32_t k = sys.op.offsets[i]; k < sys.op.offsets[i + 1]; ++k) {
      const std::int64_t r = unknown[sys.op.neighbour[k]];
      if (r > static_cast<std::int64_t>(c) && w.q[k] != 0) entries.emplace_back(r, w.q[k]);
    }
    std::sort(entries.begin(), entries.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [r, v] : entries) {
      if (!row.empty() && static_cast<Eigen::Index>(row.size()) > column.back() && row.back() == r) {
        value.back() += v;  // two links to the same neighbour (not made by the link builder)
      } else {
        row.push_back(r);
        value.push_back(v);
      }
    }
    column.push_back(static_cast<Eigen::Index>(row.size()));
  }
  DiffusionSolveResult res;
  const bool same_pattern = f.analysed && unknown == f.unknown && column == f.column && row == f.row;
  const bool same_matrix = same_pattern && f.factorised && value == f.value;
  if (!same_matrix) {
    // The matrix changed (or there is no factor yet): factorise it, on the kept ordering
    // when only values changed. A factor is a function of its matrix alone, so a run that
    // resumes from a checkpoint solves with the same numbers as one that did not stop.
    const auto m_size = static_cast<Eigen::Index>(particle.size());
    Eigen::SparseMatrix<double> m(m_size, m_size);
    m.reserve(static_cast<Eigen::Index>(row.size()));
    for (std::size_t c = 0; c < particle.size(); ++c) {
      m.startVec(static_cast<Eigen::Index>(c));
      for (Eigen::Index k = column[c]; k < column[c + 1]; ++k) {
        m.insertBack(row[static_cast<std::size_t>(k)], static_cast<Eigen::Index>(c)) =
            value[static_cast<std::size_t>(k)];
      }
    }
    m.finalize();
    if (!same_pattern) {
      f.ldlt.analyzePattern(m);
      f.analysed = true;
    }
    f.ldlt.factorize(m);
    f.factorised = f.ldlt.info() == Eigen::Success;
    res.factorised = true;
    f.unknown = std::move(unknown);
    f.particle = std::move(particle);
    f.column = std::move(column);
    f.row = std::move(row);
    f.value = std::move(value);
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

}  // namespace

DiffusionSolveResult solve_diffusion_system(const DiffusionSystem& sys_in, std::span<double> x,
                                            std::span<const double> source, double tolerance,
                                            DiffusionScratch& w) {
  if (w.direct) return solve_direct(sys_in, x, source, tolerance, w);
  const std::size_t n = x.size();
  for (auto* v : {&w.b, &w.r, &w.z, &w.p, &w.q, &w.inv}) v->assign(n, 0.0);
  // Rows that cannot be solved for (a steady solve's isolated particles) keep their value.
  w.fixed.assign(sys_in.fixed.begin(), sys_in.fixed.end());
  DiffusionSystem sys = sys_in;
  sys.fixed = cspan(w.fixed);
  for_rows(n, [&](std::size_t b, std::size_t e) {
    diffusion_system_inverse_diagonal(sys, mspan(w.inv), b, e);
  });
  for (std::size_t i = 0; i < n; ++i) {
    if (w.inv[i] == 0) w.fixed[i] = 1, w.inv[i] = 1;
  }
  const std::vector<std::uint8_t>& fixed = w.fixed;
  for_rows(n, [&](std::size_t b, std::size_t e) {
    diffusion_system_rhs(sys, x, source, mspan(w.b), b, e);
    diffusion_system_apply(sys, x, mspan(w.q), b, e);
    for (std::size_t i = b; i < e; ++i) {
      w.r[i] = fixed[i] ? 0.0 : w.b[i] - w.q[i];
      if (fixed[i]) w.b[i] = 0;  // |b| over the unknowns only
      w.z[i] = w.inv[i] * w.r[i];
      w.p[i] = w.z[i];
    }
  });
  const double r0 = std::sqrt(dot(cspan(w.r), cspan(w.r)));
  double ref = std::sqrt(dot(cspan(w.b), cspan(w.b)));
  if (!(ref > 0)) ref = r0;
  const double goal = tolerance * ref;
  double rz = dot(cspan(w.r), cspan(w.z));
  double rn = r0;
  std::int64_t it = 0;
  const std::int64_t max_it = std::max<std::int64_t>(1000, 4 * static_cast<std::int64_t>(n));
  while (rn > goal && it < max_it) {
    for_rows(n, [&](std::size_t b, std::size_t e) {
      diffusion_system_apply(sys, cspan(w.p), mspan(w.q), b, e);
      for (std::size_t i = b; i < e; ++i) {
        if (fixed[i]) w.q[i] = 0;  // p_i = 0 there: the identity row adds nothing
      }
    });
    const double pq = dot(cspan(w.p), cspan(w.q));
    if (!(pq > 0)) break;
    const double alpha = rz / pq;
    for_rows(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        x[i] += alpha * w.p[i];
        w.r[i] -= alpha * w.q[i];
        w.z[i] = w.inv[i] * w.r[i];
      }
    });
    ++it;
    rn = std::sqrt(dot(cspan(w.r), cspan(w.r)));
    const double rz_new = dot(cspan(w.r), cspan(w.z));
    const double beta = rz_new / rz;
    rz = rz_new;
    for_rows(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) w.p[i] = w.z[i] + beta * w.p[i];
    });
  }
  DiffusionSolveResult res;
  res.iterations = it;
  res.residual = ref > 0 ? rn / ref : 0.0;
  res.converged = !(rn > goal);
  return res;
}

}  // namespace htmsph
