#include "engine/sim/fracture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/sim/active_coupling.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/link_failure.hpp"
#include "kernels/weibull.hpp"

namespace htmsph {

namespace {


// Weibull streams: independent fields for the two strengths from one seed.
constexpr std::uint64_t kCohesionStream = 1;
constexpr std::uint64_t kTensileStream = 2;

}  // namespace

FractureModel::FractureModel(const Scene& scene, SimState& state) : scene_(scene), state_(state) {
  const Particles& P = state_.particles;
  const Heterogeneity& het = scene.heterogeneity;
  tensile_.resize(P.n);
  cohesion_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    const Material& m = scene.materials[P.material[i]];
    double c = m[Prop::cohesion].value_or(0), t = m[Prop::tensile_strength].value_or(0);
    if (het.enabled) {
      const double mod = het.modulus;
      auto draw = [&](double value, std::uint64_t stream) {
        const double x0 = het.given == WeibullParameter::mean ? weibull_scale_for_mean(value, mod) : value;
        return weibull_sample(het.seed, i, stream, mod, x0);
      };
      c = draw(c, kCohesionStream);
      if (het.tensile_strength) t = draw(t, kTensileStream);
    }
    cohesion_[i] = c;
    tensile_[i] = t;
  }
  for (const Material& m : scene.materials) {
    const double phi = m[Prop::friction_angle].value_or(0);
    sin_phi_.push_back(std::sin(phi));
    cos_phi_.push_back(std::cos(phi));
  }
  area_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) area_[i] = P.volume[i] / scene.discretisation.thickness;
  changed_.assign(P.n, 0);
  if (scene.fracture.effective_stress && active_coupling(scene).biot_stress) {
    biot_.resize(P.n);
    for (std::size_t i = 0; i < P.n; ++i) {
      biot_[i] = scene.materials[P.material[i]][Prop::biot_coefficient].value_or(1.0);
    }
    eff_xx_.assign(P.n, 0.0);
    eff_yy_.assign(P.n, 0.0);
    if (scene.fracture.out_of_plane_stress && scene.fracture.plane == FailurePlane::principal) {
      eff_zz_.assign(P.n, 0.0);
    }
  }
  bounds_.assign(2 * P.n, 0.0);

  // Pairs crossed per unit length of a straight line, averaged over directions:
  // sum over a row's links of |r| (2 / pi) / (2 A_i) (each pair is in two rows). The
  // fullest row stands for the interior.
  const Links& L = state_.links;
  double best = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    double s = 0;
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      const std::uint32_t j = L.neighbour[k];
      s += std::hypot(P.X[j] - P.X[i], P.Y[j] - P.Y[i]);
    }
    best = std::max(best, s / (std::numbers::pi * area_[i]));
  }
  face_length_ = best > 0 ? 1 / best : 0.0;
}

void FractureModel::fail(std::int64_t step, std::span<const double> p) {
  Particles& P = state_.particles;
  Links& L = state_.links;
  const auto step32 = static_cast<std::int32_t>(std::min<std::int64_t>(step, INT32_MAX));
  rows_.clear();
  if (p.empty()) p = P.p;
  const bool effective = !biot_.empty() && p.size() == P.n;
  if (effective) {  // sigma' = sigma + alpha p I: the pore pressure carries part of the load
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        eff_xx_[i] = P.sxx[i] + biot_[i] * p[i];
        eff_yy_[i] = P.syy[i] + biot_[i] * p[i];
      }
      if (!eff_zz_.empty()) {  // the same shift (docs/FRACTURE.md, "The out-of-plane stress")
        for (std::size_t i = b; i < e; ++i) eff_zz_[i] = P.szz[i] + biot_[i] * p[i];
      }
    });
  }
  LinkFailureInput in{cspan(L.offsets), cspan(L.neighbour), cspan(L.twin),
                            effective ? cspan(eff_xx_) : cspan(P.sxx),
                            effective ? cspan(eff_yy_) : cspan(P.syy), cspan(P.sxy),
                            cspan(P.X),       cspan(P.Y),         cspan(P.ux),
                            cspan(P.uy),      cspan(tensile_),    cspan(cohesion_),
                            cspan(P.material), cspan(sin_phi_),   cspan(cos_phi_),
                            cspan(P.active),
                            scene_.fracture.plane == FailurePlane::link,
                            scene_.heterogeneity.link_rule == LinkStrengthRule::minimum,
                            scene_.fracture.critical_stretch};
  // Plane strain: sigma_zz is a principal stress the principal reading takes among s1, s2
  // ([fracture] out_of_plane_stress; docs/FRACTURE.md).
  if (scene_.fracture.out_of_plane_stress && scene_.fracture.plane == FailurePlane::principal) {
    in.szz = effective ? cspan(eff_zz_) : cspan(P.szz);
  }
  const LinkFailureOutput out{mspan(L.intact), mspan(L.mode), mspan(L.broken_step)};
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    failure_bounds(in, mspan(bounds_), b, e);
  });
  in.bounds = cspan(bounds_);
  const std::size_t broken = sum_rows<std::size_t>(P.n, [&](std::size_t b, std::size_t e) {
    return fail_links(in, out, step32, b, e);
  });
  stats_.last_step_broken = static_cast<std::int64_t>(broken);
  if (broken == 0) return;

  // The rows that lost a link this step (a gather: each row looks at its own links).
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::uint8_t c = 0;
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
        c |= static_cast<std::uint8_t>(L.broken_step[k] == step32);
      }
      changed_[i] = c;
    }
  });
  std::int64_t tension = 0, shear = 0;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!changed_[i]) continue;
    rows_.push_back(static_cast<std::uint32_t>(i));
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (L.broken_step[k] != step32 || L.neighbour[k] < i) continue;
      if (L.mode[k] == static_cast<std::uint8_t>(LinkFailureMode::tension)) ++tension;
      else if (L.mode[k] == static_cast<std::uint8_t>(LinkFailureMode::shear)) ++shear;
    }
  }
  stats_.tension += tension;
  stats_.shear += shear;
  stats_.broken += tension + shear;
}

void FractureModel::recorrect(std::int64_t step) {
  if (rows_.empty()) return;
  Particles& P = state_.particles;
  Links& L = state_.links;
  const auto step32 = static_cast<std::int32_t>(std::min<std::int64_t>(step, INT32_MAX));
  std::vector<std::uint32_t>& rows = rows_;
  if (scene_.fracture.recorrect) {
    const LinkOptions opt = link_options(scene_.discretisation);
    std::vector<std::uint8_t> weak(rows.size(), 0);
    recorrect_rows(L, cspan(P.X), cspan(P.Y), cspan(area_), opt, rows, weak);
    if (scene_.fracture.release) release(rows, weak, step32, opt);
  }
  for_rows(rows.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t r = b; r < e; ++r) {
      const std::size_t i = rows[r];
      damage(cspan(L.offsets), cspan(L.neighbour), cspan(L.mode), cspan(P.volume), mspan(P.D), i,
             i + 1);
    }
  });
}

void FractureModel::release(std::vector<std::uint32_t>& rows,
                            const std::vector<std::uint8_t>& weak, std::int32_t step,
                            const LinkOptions& options) {
  const Particles& P = state_.particles;
  Links& L = state_.links;
  auto has_intact = [&](std::uint32_t i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (L.intact[k]) return true;
    }
    return false;
  };
  // Each round: the flagged candidates with intact links lose them, and their neighbours
  // (recorrected over what is left) are the next round's candidates. Breaking every intact
  // link of a set of particles does not depend on their order.
  std::vector<std::uint32_t> candidates = rows, pending, touched;
  std::vector<std::uint8_t> flags = weak;
  std::int64_t pairs = 0, particles = 0;
  for (;;) {
    pending.clear();
    for (std::size_t r = 0; r < candidates.size(); ++r) {
      if (flags[r] && has_intact(candidates[r])) pending.push_back(candidates[r]);
    }
    if (pending.empty()) break;
    touched.clear();
    for (const std::uint32_t i : pending) {
      ++particles;
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
        if (!L.intact[k]) continue;
        for (const std::uint32_t e : {k, L.twin[k]}) {
          L.intact[e] = 0;
          L.mode[e] = static_cast<std::uint8_t>(LinkFailureMode::released);
          L.broken_step[e] = step;
        }
        ++pairs;
        touched.push_back(L.neighbour[k]);
      }
      rows.push_back(i);
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    flags.assign(touched.size(), 0);
    recorrect_rows(L, cspan(P.X), cspan(P.Y), cspan(area_), options, touched, flags);
    rows.insert(rows.end(), touched.begin(), touched.end());
    candidates.swap(touched);
  }
  if (particles == 0) return;
  std::sort(rows.begin(), rows.end());
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  stats_.released += pairs;
  stats_.released_particles += particles;
  stats_.last_step_broken += pairs;
}

LinkTable FractureModel::link_table() const {
  const Particles& P = state_.particles;
  const Links& L = state_.links;
  LinkTable t;
  t.face_length = face_length_;
  t.orientation.assign(kOrientationBins, 0);
  const bool moves = P.ux.size() == P.n;
  for (std::size_t i = 0; i < P.n; ++i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      const std::uint32_t j = L.neighbour[k];
      if (j < i) continue;
      t.i.push_back(static_cast<std::uint32_t>(i));
      t.j.push_back(j);
      t.broken_step.push_back(L.broken_step[k]);
      t.mode.push_back(L.mode[k]);
      const auto m = static_cast<LinkFailureMode>(L.mode[k]);
      if (m != LinkFailureMode::tension && m != LinkFailureMode::shear) continue;
      (m == LinkFailureMode::tension ? t.tension : t.shear) += 1;
      const double xi = P.X[i] + (moves ? P.ux[i] : 0), yi = P.Y[i] + (moves ? P.uy[i] : 0);
      const double xj = P.X[j] + (moves ? P.ux[j] : 0), yj = P.Y[j] + (moves ? P.uy[j] : 0);
      const double mx = 0.5 * (xi + xj), my = 0.5 * (yi + yj);
      const double r = std::hypot(xj - xi, yj - yi);
      const double fx = -(yj - yi) / r, fy = (xj - xi) / r;  // the face: normal to the pair
      const double h = 0.5 * face_length_;
      t.segments.insert(t.segments.end(), {mx - h * fx, my - h * fy, mx + h * fx, my + h * fy});
      double a = std::atan2(fy, fx) * 180 / std::numbers::pi;
      if (a < 0) a += 180;
      if (a >= 180) a -= 180;
      const int bin = std::min(kOrientationBins - 1, static_cast<int>(a / (180.0 / kOrientationBins)));
      ++t.orientation[static_cast<std::size_t>(bin)];
    }
  }
  t.crack_length = static_cast<double>(t.tension + t.shear) * face_length_;
  return t;
}

void FractureModel::save(StateRecord& out) const {
  out.put("tensile", tensile_);
  out.put("cohesion", cohesion_);
  out.put("stats", std::vector<std::int64_t>{stats_.broken, stats_.tension, stats_.shear,
                                             stats_.last_step_broken, stats_.released,
                                             stats_.released_particles});
}

void FractureModel::load(const StateRecord& in) {
  in.get_into("tensile", tensile_);
  in.get_into("cohesion", cohesion_);
  const auto& st = in.get<std::int64_t>("stats");
  // 4 values: a checkpoint from before the release counts (they count from the resume).
  if (st.size() != 4 && st.size() != 6) {
    throw CheckpointError("checkpoint section fracture: stats of another length", true);
  }
  stats_ = FractureStats{st[0], st[1], st[2], st[3]};
  if (st.size() == 6) {
    stats_.released = st[4];
    stats_.released_particles = st[5];
  }
}

}  // namespace htmsph
