#include "engine/sim/thermal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <sstream>

#include "engine/geometry/domain.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/diffusion_solve.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/diffusion.hpp"

namespace htmsph {


HeatMixture heat_mixture(const Material& m) {
  const double n = m[Prop::porosity].value_or(0.0);
  HeatMixture h;
  const bool have_rc = m[Prop::density] && m[Prop::specific_heat];
  if (have_rc) {
    const double rho_w = m[Prop::water_density].value_or(1000.0);
    const double c_w = m[Prop::water_specific_heat].value_or(4186.0);
    const double rho_f = n * rho_w + (1 - n) * *m[Prop::density];
    const double c_f = n * c_w + (1 - n) * *m[Prop::specific_heat];
    h.rho_c = rho_f * c_f;
  }
  if (m[Prop::thermal_diffusivity]) {
    if (!have_rc) h.rho_c = 1.0;
    h.conductivity = *m[Prop::thermal_diffusivity] * h.rho_c;
  } else if (m[Prop::thermal_conductivity]) {
    const double l_w = m[Prop::water_thermal_conductivity].value_or(0.6);
    h.conductivity = n * l_w + (1 - n) * *m[Prop::thermal_conductivity];
  }
  return h;
}

ThermalModel::ThermalModel(const Scene& scene, SimState& state) : scene_(scene), state_(state) {
  const Particles& P = state_.particles;
  const Links& L = state_.links;
  const double t = scene.discretisation.thickness;
  area_.resize(P.n);
  capacity_.resize(P.n);
  conductivity_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    area_[i] = P.volume[i] / t;
    const HeatMixture h = heat_mixture(scene.materials[P.material[i]]);
    capacity_[i] = h.rho_c * P.volume[i];
    conductivity_[i] = h.conductivity;
  }
  // The raw radial factor of every link, once (reference configuration).
  radial_.resize(L.size());
  const Discretisation& d = scene.discretisation;
  const SphKernel kernel = sph_kernel_of(d);
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    radial_factors(cspan(L.offsets), cspan(L.neighbour), cspan(P.X), cspan(P.Y), kernel,
                   mspan(radial_), b, e,
                   scene.heat.correction
                       ? CorrectionView{cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy)}
                       : CorrectionView{});
  });
  for (auto* v : {&next_, &diag_}) v->assign(P.n, 0.0);
  // Validate every stage's conditions up front, so that a bad one fails at load.
  for (std::size_t s = 0; s < scene.stages.size(); ++s) set_stage_conditions(s);
  fixed_.assign(P.n, 0);
  source_.assign(P.n, 0.0);
}

bool ThermalModel::runs_in(std::size_t s) const {
  return scene_.stages[s].kind != StageKind::geostatic;
}

void ThermalModel::set_stage_conditions(std::size_t s) {
  const Stage& stage = scene_.stages[s];
  const Particles& P = state_.particles;
  fixed_.assign(P.n, 0);
  fixed_value_.assign(P.n, 0.0);
  source_.assign(P.n, 0.0);
  for (const Boundary& b : scene_.boundaries) {
    if (!applies_in(b, stage.name)) continue;
    if (b.field != BcField::temperature && b.field != BcField::heat_flux) continue;
    const int bit = state_.groups.bit(b.region);
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.in_group(i, bit) && (P.active.empty() || P.active[i] != 0)) {
        members.push_back(static_cast<std::uint32_t>(i));
      }
    }
    if (b.field == BcField::temperature) {
      for (const std::uint32_t i : members) {
        fixed_[i] = 1;
        fixed_value_[i] = b.value;
      }
      continue;
    }
    // A flux over the region's length, shared equally (outward positive: a loss).
    add_boundary_flux(scene_, b, members, "heat_flux", "temperature", source_);
  }
}

void ThermalModel::begin_stage(std::size_t s) {
  set_stage_conditions(s);
  if (!runs_in(s)) return;
  Particles& P = state_.particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed_[i]) P.T[i] = fixed_value_[i];
  }
}

void ThermalModel::update(double step_dt) {
  const HeatOptions& h = scene_.heat;
  advance(h.dt ? *h.dt : static_cast<double>(h.every) * step_dt);
}

void ThermalModel::advance(double dt) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  ++stats_.updates;
  if (scene_.heat.method == HeatMethod::explicit_euler) {
    const DiffusionOperator op{cspan(L.offsets), cspan(L.neighbour), cspan(L.intact),
                               cspan(radial_), cspan(area_), cspan(conductivity_),
                               cspan(P.active),
                               scene_.heat.link_mean == HeatLinkMean::harmonic
                                   ? LinkMean::harmonic
                                   : LinkMean::arithmetic};
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      diffusion_explicit(op, cspan(P.T), cspan(P.volume), cspan(capacity_), cspan(source_),
                         cspan(fixed_), dt, mspan(next_), b, e);
    });
    P.T.swap(next_);
    stats_.iterations = 0;
    stats_.residual = 0;
    return;
  }
  solve(dt, scene_.heat.method == HeatMethod::steady);
}

void ThermalModel::solve(double dt, bool steady) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  const std::size_t n = P.n;
  for (std::size_t i = 0; i < n; ++i) diag_[i] = steady ? 0.0 : capacity_[i] / dt;
  const DiffusionOperator op{cspan(L.offsets), cspan(L.neighbour), cspan(L.intact),
                             cspan(radial_), cspan(area_), cspan(conductivity_),
                             cspan(P.active),
                             scene_.heat.link_mean == HeatLinkMean::harmonic
                                 ? LinkMean::harmonic
                                 : LinkMean::arithmetic};
  const DiffusionSystem sys{op, cspan(P.volume), cspan(diag_), cspan(fixed_)};
  const DiffusionSolveResult res =
      solve_diffusion_system(sys, mspan(P.T), cspan(source_), scene_.heat.tolerance, scratch_);
  stats_.iterations = res.iterations;
  stats_.residual = res.residual;
  if (!res.converged) {
    std::ostringstream m;
    m << "step " << state_.step << ": the " << (steady ? "steady" : "implicit")
      << " heat solve did not converge in " << res.iterations << " CG iterations (|r|/|b| = "
      << stats_.residual << ", tolerance " << scene_.heat.tolerance
      << ")" << (steady ? ": every connected part of the rock needs a fixed temperature, "
                          "or the heat fluxes must balance"
                        : "");
    throw RunError(m.str());
  }
}

double ThermalModel::heat_content() const {
  const Particles& P = state_.particles;
  return sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (P.active.empty() || P.active[i] != 0) s += capacity_[i] * P.T[i];
    }
    return s;
  });
}

}  // namespace htmsph
