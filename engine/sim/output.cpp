#include "engine/sim/output.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace htmsph {

namespace {

std::span<const double> span_of(const std::vector<double>& v) { return {v.data(), v.size()}; }

/// The array behind a monitor quantity, or nullptr when absent.
const std::vector<double>* quantity_array(const Particles& p, const std::string& q) {
  const std::vector<double>* a = nullptr;
  if (q == "ux") a = &p.ux;
  else if (q == "uy") a = &p.uy;
  else if (q == "vx") a = &p.vx;
  else if (q == "vy") a = &p.vy;
  else if (q == "sxx") a = &p.sxx;
  else if (q == "syy") a = &p.syy;
  else if (q == "sxy") a = &p.sxy;
  else if (q == "szz") a = &p.szz;
  else if (q == "p") a = &p.p;
  else if (q == "T") a = &p.T;
  else if (q == "D") a = &p.D;
  return (a != nullptr && a->size() == p.n) ? a : nullptr;
}

}  // namespace

std::vector<FrameColumns> frame_columns(const Particles& particles,
                                        const std::vector<std::string>& names) {
  std::vector<FrameColumns> out;
  auto add = [&](const std::string& name, std::initializer_list<const std::vector<double>*> cols) {
    FrameColumns fc{name, {}};
    for (const auto* c : cols) {
      if (c->size() != particles.n) return;  // not allocated for this scene
      fc.columns.push_back(span_of(*c));
    }
    out.push_back(std::move(fc));
  };
  const Particles& p = particles;
  for (const std::string& name : names) {
    if (name == "u") add(name, {&p.ux, &p.uy});
    else if (name == "v") add(name, {&p.vx, &p.vy});
    else if (name == "sigma") add(name, {&p.sxx, &p.syy, &p.sxy, &p.szz});
    else if (name == "p") add(name, {&p.p});
    else if (name == "T") add(name, {&p.T});
    else if (name == "D") add(name, {&p.D});
    else if (name == "vw") add(name, {&p.vwx, &p.vwy});
    else if (name == "kappa") add(name, {&p.kappa});
  }
  return out;
}

MonitorProbe resolve_monitor(const Monitor& monitor, const Particles& particles) {
  MonitorProbe probe;
  probe.name = monitor.name;
  probe.quantities = monitor.quantities;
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
    std::size_t best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < particles.n; ++i) {
      const double dx = particles.X[i] - pt[0], dy = particles.Y[i] - pt[1];
      const double d2 = dx * dx + dy * dy;
      if (d2 < best_d2) {  // first nearest by index: deterministic
        best_d2 = d2;
        best = i;
      }
    }
    probe.particle.push_back(best);
  }
  for (std::size_t k = 0; k < probe.particle.size(); ++k) {
    for (const std::string& q : probe.quantities) {
      probe.columns.push_back(monitor.kind == MonitorKind::point ? q
                                                                 : q + "[" + std::to_string(k) + "]");
    }
  }
  return probe;
}

std::vector<double> sample(const MonitorProbe& probe, const Particles& particles) {
  std::vector<double> values;
  values.reserve(probe.columns.size());
  for (const std::size_t i : probe.particle) {
    for (const std::string& q : probe.quantities) {
      const auto* a = quantity_array(particles, q);
      values.push_back(a ? (*a)[i] : std::numeric_limits<double>::quiet_NaN());
    }
  }
  return values;
}

}  // namespace htmsph
