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

bool applies_in(const Boundary& b, const std::string& stage) {
  return b.stages.empty() || std::find(b.stages.begin(), b.stages.end(), stage) != b.stages.end();
}

double boundary_length(const Scene& scene, const std::string& region) {
  double length = 0;
  if (region == "left" || region == "right") length = scene.domain.height;
  else if (region == "bottom" || region == "top") length = scene.domain.width;
  if (scene.domain.shape == DomainShape::disc && length > 0) {
    length = 0.5 * std::numbers::pi * disc_radius(scene.domain);
  } else if (region.rfind("wall:", 0) == 0) {
    for (const Hole& h : scene.domain.holes) {
      if ("wall:" + h.name != region) continue;
      if (h.shape == HoleShape::circle) {
        length = 2 * std::numbers::pi * h.radius;
      } else {
        const double a = 0.5 * h.width;
        length = h.width + 2 * h.wall_height +
                 2 * h.arch_radius * std::asin(std::min(1.0, a / h.arch_radius));
      }
    }
  }
  return length;
}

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

void add_boundary_flux(const Scene& scene, const Boundary& b,
                       const std::vector<std::uint32_t>& members, const std::string& field,
                       const std::string& fixed, std::vector<double>& source) {
  const double length = boundary_length(scene, b.region);
  if (length == 0) {
    throw SceneError(b.where.file.empty() ? scene.source_path : b.where.file, b.where.line,
                     "boundary.field",
                     "a " + field + " condition on region '" + b.region +
                         "', which has no outward normal or length",
                     field + " on left, right, bottom, top or wall:HOLE; " + fixed +
                         " on any region");
  }
  if (members.empty()) return;
  const double tributary = length * scene.discretisation.thickness /
                           static_cast<double>(members.size());  // m^2 each
  for (const std::uint32_t i : members) source[i] -= b.value * tributary;
}

}  // namespace htmsph
