#include "engine/sim/diffusion_solve.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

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

DiffusionSolveResult solve_diffusion_system(const DiffusionSystem& sys_in, std::span<double> x,
                                            std::span<const double> source, double tolerance,
                                            DiffusionScratch& w) {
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
