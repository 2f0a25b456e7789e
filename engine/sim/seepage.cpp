#include "engine/sim/seepage.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>

#include "engine/scene/load.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/diffusion.hpp"

namespace htmsph {

namespace {

constexpr double g_standard = 9.80665;  // m/s^2


double gravity_magnitude(const Physics& p) { return std::hypot(p.gravity[0], p.gravity[1]); }

}  // namespace

double damage_fraction(double D, double c1, double c2) {
  if (D < c1) return 0.0;
  if (D >= c2 || c2 <= c1) return 1.0;
  return (D - c1) / (c2 - c1);
}

double SeepageMaterial::conductivity(double D) const {
  const double chi = damage_fraction(D, c1, c2);
  return (1 - chi) * kappa_s + chi * kappa_d;
}

SeepageMaterial seepage_material(const Material& m, const Physics& physics) {
  SeepageMaterial s;
  const double gm = gravity_magnitude(physics);
  s.g = gm > 0 ? gm : g_standard;
  s.rho_w = m[Prop::water_density].value_or(1000.0);
  const double n = m[Prop::porosity].value_or(0.0);
  const double aw = m[Prop::water_compressibility].value_or(4.4e-10);
  s.storage = n * aw * s.rho_w * s.g;
  if (m[Prop::hydraulic_conductivity]) {
    s.kappa_s = *m[Prop::hydraulic_conductivity];
  } else if (m[Prop::permeability]) {
    s.kappa_s = *m[Prop::permeability] * s.rho_w * s.g / m[Prop::water_viscosity].value_or(1.0e-3);
  }
  s.kappa_d = m[Prop::damaged_hydraulic_conductivity].value_or(s.kappa_s);
  s.c1 = m[Prop::damage_lower].value_or(0.5);
  s.c2 = m[Prop::damage_upper].value_or(std::max(0.5, s.c1));
  return s;
}

SeepageModel::SeepageModel(const Scene& scene, SimState& state) : scene_(scene), state_(state) {
  const Particles& P = state_.particles;
  const Links& L = state_.links;
  const double t = scene.discretisation.thickness;
  mat_.reserve(scene.materials.size());
  for (const Material& m : scene.materials) mat_.push_back(seepage_material(m, scene.physics));
  const double gm = gravity_magnitude(scene.physics);
  area_.resize(P.n);
  capacity_.resize(P.n);
  elevation_.assign(P.n, 0.0);
  kappa_.resize(P.n);
  kappa_d_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    const SeepageMaterial& m = mat_[P.material[i]];
    area_[i] = P.volume[i] / t;
    capacity_[i] = m.storage * P.volume[i];
    kappa_d_[i] = m.kappa_d;
    if (gm > 0) {
      elevation_[i] = -(scene.physics.gravity[0] * P.X[i] + scene.physics.gravity[1] * P.Y[i]) / gm;
    }
  }
  radial_.resize(L.size());
  const Discretisation& d = scene.discretisation;
  const SphKernel kernel = sph_kernel_of(d);
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    radial_factors(cspan(L.offsets), cspan(L.neighbour), cspan(P.X), cspan(P.Y), kernel,
                   mspan(radial_), b, e,
                   scene.seepage.correction
                       ? CorrectionView{cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy)}
                       : CorrectionView{});
  });
  for (auto* v : {&H_, &next_, &diag_}) v->assign(P.n, 0.0);
  for (std::size_t s = 0; s < scene.stages.size(); ++s) set_stage_conditions(s);
  fixed_.assign(P.n, 0);
  source_.assign(P.n, 0.0);
  refresh_conductivity();
  darcy_velocity();
}

bool SeepageModel::runs_in(std::size_t s) const {
  return scene_.stages[s].kind != StageKind::geostatic;
}

double SeepageModel::head(std::size_t i) const {
  const Particles& P = state_.particles;
  const SeepageMaterial& m = mat_[P.material[i]];
  return P.p[i] / (m.rho_w * m.g) + elevation_[i];
}

void SeepageModel::set_stage_conditions(std::size_t s) {
  const Stage& stage = scene_.stages[s];
  const Particles& P = state_.particles;
  fixed_.assign(P.n, 0);
  fixed_head_.assign(P.n, 0.0);
  source_.assign(P.n, 0.0);
  for (const Boundary& b : scene_.boundaries) {
    if (!applies_in(b, stage.name)) continue;
    if (b.field != BcField::pore_pressure && b.field != BcField::head &&
        b.field != BcField::water_flux) {
      continue;
    }
    const int bit = state_.groups.bit(b.region);
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.in_group(i, bit) && (P.active.empty() || P.active[i] != 0)) {
        members.push_back(static_cast<std::uint32_t>(i));
      }
    }
    if (b.field != BcField::water_flux) {
      for (const std::uint32_t i : members) {
        const SeepageMaterial& m = mat_[P.material[i]];
        fixed_[i] = 1;
        fixed_head_[i] = b.field == BcField::head ? b.value
                                                  : b.value / (m.rho_w * m.g) + elevation_[i];
      }
      continue;
    }
    // A flux over the region's length, shared equally (outward positive: a loss).
    add_boundary_flux(scene_, b, members, "water_flux", "pore_pressure or head", source_);
  }
}

void SeepageModel::begin_stage(std::size_t s) {
  set_stage_conditions(s);
  solved_this_stage_ = false;
  if (!runs_in(s)) return;
  Particles& P = state_.particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed_[i]) {
      const SeepageMaterial& m = mat_[P.material[i]];
      P.p[i] = m.rho_w * m.g * (fixed_head_[i] - elevation_[i]);
    }
  }
  refresh_conductivity();
  darcy_velocity();
}

void SeepageModel::refresh_conductivity() {
  Particles& P = state_.particles;
  const bool damaged = scene_.physics.fracture && !P.D.empty();
  for (std::size_t i = 0; i < P.n; ++i) {
    const SeepageMaterial& m = mat_[P.material[i]];
    kappa_[i] = damaged ? m.conductivity(P.D[i]) : m.kappa_s;
  }
  if (P.kappa.size() == P.n) P.kappa = kappa_;
}

void SeepageModel::darcy_velocity() {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  if (P.vwx.size() != P.n || P.vwy.size() != P.n) return;
  for (std::size_t i = 0; i < P.n; ++i) H_[i] = head(i);
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      double gx = 0, gy = 0;
      if (P.active.empty() || P.active[i] != 0) {
        const double hi = H_[i];
        for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
          const std::uint32_t j = L.neighbour[k];
          if (L.intact[k] == 0 || (!P.active.empty() && P.active[j] == 0)) continue;
          const double w = area_[j] * (H_[j] - hi);
          gx += w * L.dWx[k];
          gy += w * L.dWy[k];
        }
      }
      P.vwx[i] = -kappa_[i] * gx;
      P.vwy[i] = -kappa_[i] * gy;
    }
  });
}

void SeepageModel::update(double step_dt) {
  const SeepageOptions& o = scene_.seepage;
  if (o.method == HeatMethod::steady && solved_this_stage_) return;
  advance(o.dt ? *o.dt : static_cast<double>(o.every) * step_dt);
}

void SeepageModel::advance(double dt) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  const SeepageOptions& o = scene_.seepage;
  ++stats_.updates;
  refresh_conductivity();
  for (std::size_t i = 0; i < P.n; ++i) H_[i] = fixed_[i] ? fixed_head_[i] : head(i);
  const DiffusionOperator op{cspan(L.offsets), cspan(L.neighbour), cspan(L.intact),
                             cspan(radial_),   cspan(area_),      cspan(kappa_),
                             cspan(P.active),
                             o.link_mean == HeatLinkMean::harmonic ? LinkMean::harmonic
                                                                   : LinkMean::arithmetic,
                             cspan(kappa_d_)};
  if (o.method == HeatMethod::explicit_euler) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      diffusion_explicit(op, cspan(H_), cspan(P.volume), cspan(capacity_), cspan(source_),
                         cspan(fixed_), dt, mspan(next_), b, e);
    });
    H_.swap(next_);
    stats_.iterations = 0;
    stats_.residual = 0;
  } else {
    const bool steady = o.method == HeatMethod::steady;
    for (std::size_t i = 0; i < P.n; ++i) diag_[i] = steady ? 0.0 : capacity_[i] / dt;
    const DiffusionSystem sys{op, cspan(P.volume), cspan(diag_), cspan(fixed_)};
    const DiffusionSolveResult res =
        solve_diffusion_system(sys, mspan(H_), cspan(source_), o.tolerance, scratch_);
    stats_.iterations = res.iterations;
    stats_.residual = res.residual;
    if (!res.converged) {
      std::ostringstream m;
      m << "step " << state_.step << ": the " << (steady ? "steady" : "implicit")
        << " seepage solve did not converge in " << res.iterations
        << " CG iterations (|r|/|b| = " << res.residual << ", tolerance " << o.tolerance << ")"
        << (steady ? ": every connected part of the rock needs a fixed pore pressure or "
                     "head, or the water fluxes must balance"
                   : "");
      throw RunError(m.str());
    }
    if (steady) solved_this_stage_ = true;
  }
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.active.empty() && P.active[i] == 0) continue;
    const SeepageMaterial& m = mat_[P.material[i]];
    P.p[i] = m.rho_w * m.g * (H_[i] - elevation_[i]);
  }
  darcy_velocity();
}

double SeepageModel::water_content() const {
  const Particles& P = state_.particles;
  return sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (P.active.empty() || P.active[i] != 0) s += capacity_[i] * head(i);
    }
    return s;
  });
}

}  // namespace htmsph
