#include "engine/sim/output.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "kernels/principal.hpp"

namespace htmsph {

namespace {

std::span<const double> span_of(const std::vector<double>& v) { return {v.data(), v.size()}; }
std::span<const double> span_of(const Column& v) { return {v.data(), v.size()}; }

/// The value of a derived quantity (principal stresses) at particle i, or NaN.
double derived_value(const Particles& p, const std::string& q, std::size_t i) {
  if (p.sxx.size() != p.n) return std::numeric_limits<double>::quiet_NaN();
  const Principal s = principal_stresses(p.sxx[i], p.syy[i], p.sxy[i]);
  if (q == "sigma_1") return s.s1;
  if (q == "sigma_2") return s.s2;
  if (q == "tau_max") return s.tau_max;
  return std::numeric_limits<double>::quiet_NaN();
}

/// The array behind a monitor quantity, or an empty span when absent.
std::span<const double> quantity_array(const Particles& p, const std::string& q) {
  std::span<const double> a;
  if (q == "u_x") a = span_of(p.ux);
  else if (q == "u_y") a = span_of(p.uy);
  else if (q == "v_x") a = span_of(p.vx);
  else if (q == "v_y") a = span_of(p.vy);
  else if (q == "sigma_xx") a = span_of(p.sxx);
  else if (q == "sigma_yy") a = span_of(p.syy);
  else if (q == "sigma_xy") a = span_of(p.sxy);
  else if (q == "sigma_zz") a = span_of(p.szz);
  else if (q == "p") a = span_of(p.p);
  else if (q == "T") a = span_of(p.T);
  else if (q == "D") a = span_of(p.D);
  return a.size() == p.n ? a : std::span<const double>{};
}

}  // namespace

std::vector<FrameColumns> frame_columns(const Particles& particles,
                                        const std::vector<std::string>& names,
                                        std::vector<double>* scratch) {
  std::vector<FrameColumns> out;
  auto add = [&](const std::string& name, std::initializer_list<std::span<const double>> cols) {
    FrameColumns fc{name, {}};
    for (const auto c : cols) {
      if (c.size() != particles.n) return;  // not allocated for this scene
      fc.columns.push_back(c);
    }
    out.push_back(std::move(fc));
  };
  const Particles& p = particles;
  const std::size_t n = p.n;
  auto wanted = [&](const char* name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  // The converted fields' room, sized before any span into it is taken: `active` as doubles
  // (n), the current positions x = X + u (2 n).
  const bool active = wanted("active") && p.active.size() == n && scratch != nullptr;
  const bool positions = wanted("x") && p.ux.size() == n && scratch != nullptr;
  if (scratch != nullptr) scratch->resize(n * ((active ? 1 : 0) + (positions ? 2 : 0)));
  std::size_t at = 0;
  auto take = [&]() {
    std::span<double> s(scratch->data() + at, n);
    at += n;
    return s;
  };
  for (const std::string& name : names) {
    if (name == "u") add(name, {span_of(p.ux), span_of(p.uy)});
    else if (name == "v") add(name, {span_of(p.vx), span_of(p.vy)});
    else if (name == "sigma") add(name, {span_of(p.sxx), span_of(p.syy), span_of(p.sxy), span_of(p.szz)});
    else if (name == "p") add(name, {span_of(p.p)});
    else if (name == "T") add(name, {span_of(p.T)});
    else if (name == "D") add(name, {span_of(p.D)});
    else if (name == "vw") add(name, {span_of(p.vwx), span_of(p.vwy)});
    else if (name == "kappa") add(name, {span_of(p.kappa)});
    else if (name == "active" && active) {
      std::span<double> a = take();
      std::copy(p.active.begin(), p.active.end(), a.begin());
      out.push_back(FrameColumns{name, {a}});
    } else if (name == "x" && positions) {
      std::span<double> x = take(), y = take();
      for (std::size_t i = 0; i < n; ++i) {
        x[i] = p.X[i] + p.ux[i];
        y[i] = p.Y[i] + p.uy[i];
      }
      out.push_back(FrameColumns{name, {x, y}});
    }
  }
  return out;
}

MonitorProbe resolve_monitor(const Monitor& monitor, const Particles& particles,
                             const SphKernel* kernel) {
  MonitorProbe probe;
  probe.name = monitor.name;
  for (const std::string& q : monitor.quantities) probe.quantities.push_back(canonical_quantity(q));
  probe.every = monitor.every;
  std::vector<Vec2> points;
  if (monitor.kind == MonitorKind::point) {
    points.push_back(monitor.point);
  } else {
    const int m = std::max(monitor.points, 2);
    for (int k = 0; k < m; ++k) {
      const double s = static_cast<double>(k) / (m - 1);
      points.push_back({monitor.start[0] + s * (monitor.end[0] - monitor.start[0]),
                        monitor.start[1] + s * (monitor.end[1] - monitor.start[1])});
    }
  }
  for (const Vec2& pt : points) {
    std::size_t best = 0, best_any = 0;  // nearest in the rock, nearest of all
    double best_d2 = std::numeric_limits<double>::infinity(), any_d2 = best_d2;
    const bool has_active = particles.active.size() == particles.n;
    for (std::size_t i = 0; i < particles.n; ++i) {
      const double dx = particles.X[i] - pt[0], dy = particles.Y[i] - pt[1];
      const double d2 = dx * dx + dy * dy;
      if (d2 < any_d2) {  // first nearest by index: deterministic
        any_d2 = d2;
        best_any = i;
      }
      if (has_active && particles.active[i] == 0) continue;
      if (d2 < best_d2) {
        best_d2 = d2;
        best = i;
      }
    }
    probe.particle.push_back(best);
    probe.opened.push_back(has_active && particles.active[best_any] == 0 ? 1 : 0);
    if (kernel != nullptr && monitor.sampling == MonitorSampling::kernel) {
      std::vector<std::size_t> nb;
      std::vector<double> w;
      double total = 0;
      for (std::size_t i = 0; i < particles.n; ++i) {
        if (has_active && particles.active[i] == 0) continue;
        const double r = std::hypot(particles.X[i] - pt[0], particles.Y[i] - pt[1]);
        if (r >= kernel->support) continue;
        const double wi = kernel->value(r) * particles.volume[i];
        nb.push_back(i);
        w.push_back(wi);
        total += wi;
      }
      if (total > 0) {
        for (double& x : w) x /= total;
      } else {  // no particle within reach: the nearest
        nb.assign(1, best);
        w.assign(1, 1.0);
      }
      probe.neighbours.push_back(std::move(nb));
      probe.weights.push_back(std::move(w));
    }
  }
  for (std::size_t k = 0; k < probe.particle.size(); ++k) {
    for (const std::string& q : probe.quantities) {
      probe.columns.push_back(monitor.kind == MonitorKind::point ? q
                                                                 : q + "[" + std::to_string(k) + "]");
      probe.units.push_back(quantity_units(q));
    }
  }
  return probe;
}

std::vector<double> sample(const MonitorProbe& probe, const Particles& particles) {
  std::vector<double> values;
  values.reserve(probe.columns.size());
  const bool kernel = !probe.weights.empty();
  for (std::size_t s = 0; s < probe.particle.size(); ++s) {
    for (const std::string& q : probe.quantities) {
      const std::span<const double> a = quantity_array(particles, q);
      auto at = [&](std::size_t i) {
        return !a.empty() ? a[i] : derived_value(particles, q, i);
      };
      const bool has_active = particles.active.size() == particles.n;
      if (probe.opened[s] != 0) {  // the point is in an opening: no rock to sample
        values.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      if (!kernel) {
        // A particle excavated since the probe was resolved is no longer rock: NaN until the
        // probe is resolved again, never the removed particle's frozen values.
        const std::size_t i = probe.particle[s];
        values.push_back(has_active && particles.active[i] == 0
                             ? std::numeric_limits<double>::quiet_NaN()
                             : at(i));
        continue;
      }
      // In index order (deterministic); particles excavated since the probe was resolved
      // are left out and the weights renormalised (NaN once all are gone).
      double v = 0, w = 0;
      for (std::size_t k = 0; k < probe.neighbours[s].size(); ++k) {
        const std::size_t i = probe.neighbours[s][k];
        if (has_active && particles.active[i] == 0) continue;
        v += probe.weights[s][k] * at(i);
        w += probe.weights[s][k];
      }
      values.push_back(w > 0 ? v / w : std::numeric_limits<double>::quiet_NaN());
    }
  }
  return values;
}

}  // namespace htmsph
