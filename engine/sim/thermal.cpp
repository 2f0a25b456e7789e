#include "engine/sim/thermal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <sstream>

#include "engine/geometry/domain.hpp"
#include "engine/io/checkpoint_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/diffusion_solve.hpp"
#include "engine/sim/spans.hpp"
#include "engine/sim/active_coupling.hpp"
#include "kernels/advection.hpp"
#include "kernels/coupling_sources.hpp"
#include "kernels/diffusion.hpp"
#include "kernels/rock_laws.hpp"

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
  configure_scratch(scratch_, scene.heat.solver, scene.heat.method, scene.discretisation,
                    cspan(state.particles.X), cspan(state.particles.Y));
  const Particles& P = state_.particles;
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
  intact_conductivity_ = conductivity_;
  for (const Material& m : scene.materials) {
    damaged_conductivity_.push_back(m[Prop::damaged_thermal_conductivity].value_or(0.0));
    damage_c1_.push_back(m[Prop::damage_lower].value_or(0.5));
    damage_c2_.push_back(m[Prop::damage_upper].value_or(std::max(0.5, damage_c1_.back())));
  }
  refresh_conductivity();
  // The raw radial factor of every link, once (reference configuration).
  radial_ = link_radial_factors(state_, scene.discretisation, scene.heat.correction);
  for (auto* v : {&next_, &diag_}) v->assign(P.n, 0.0);
  // Validate every stage's conditions up front, so that a bad one fails at load.
  for (std::size_t s = 0; s < scene.stages.size(); ++s) set_stage_conditions(s);
  fixed_.assign(P.n, 0);
  source_.assign(P.n, 0.0);
  init_coupling();
}

void ThermalModel::scale_capacity(double factor) {
  for (double& c : capacity_) c /= factor;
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
  // The thermoelastic increment runs on across the stage boundary (Simulation re-records
  // the strain after a zero_displacement, which resets F without a strain rate).
}

void ThermalModel::update(double step_dt) {
  const HeatOptions& h = scene_.heat;
  advance(h.dt ? *h.dt : static_cast<double>(h.every) * step_dt);
}

void ThermalModel::refresh_conductivity() {
  const Particles& P = state_.particles;
  if (!scene_.physics.fracture || P.D.size() != P.n) return;
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::uint16_t m = P.material[i];
      conductivity_[i] = rock::damaged_thermal_conductivity(
          intact_conductivity_[i], damaged_conductivity_[m], P.D[i], damage_c1_[m], damage_c2_[m]);
    }
  });
}

void ThermalModel::advance(double dt) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  ++stats_.updates;
  refresh_conductivity();
  // Staggered coupling (Sect. 2.4): advection by the latest Darcy velocity, then the
  // conduction with the thermoelastic source of the strain increment since the last update.
  advect(dt);
  rhs_ = &update_source(dt);
  remember_coupling_state();
  if (scene_.heat.method == DiffusionMethod::explicit_euler) {
    const DiffusionOperator op{cspan(L.offsets), cspan(L.neighbour), cspan(L.intact),
                               cspan(radial_), cspan(area_), cspan(conductivity_),
                               cspan(P.active),
                               scene_.heat.link_mean};
    // the neighbours' records first (T, area, conductivity), then the link sums read them
    const std::span<double> records = aligned_records(records_, 4 * P.n);
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      pack_diffusion(op, cspan(P.T), records, b, e);
    });
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      diffusion_explicit(op, cspan(P.T), cspan(P.volume), cspan(capacity_), cspan(*rhs_),
                         cspan(fixed_), dt, mspan(next_), b, e, records);
    });
    P.T.swap(next_);
    stats_.iterations = 0;
    stats_.residual = 0;
    return;
  }
  solve(dt, scene_.heat.method == DiffusionMethod::steady);
}

void ThermalModel::solve(double dt, bool steady) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  const std::size_t n = P.n;
  for (std::size_t i = 0; i < n; ++i) diag_[i] = steady ? 0.0 : capacity_[i] / dt;
  const DiffusionOperator op{cspan(L.offsets), cspan(L.neighbour), cspan(L.intact),
                             cspan(radial_), cspan(area_), cspan(conductivity_),
                             cspan(P.active),
                             scene_.heat.link_mean};
  const DiffusionSystem sys{op, cspan(P.volume), cspan(diag_), cspan(fixed_)};
  const DiffusionSolveResult res =
      solve_diffusion_system(sys, mspan(P.T), cspan(*rhs_), scene_.heat.tolerance, scratch_,
                             steady ? 0.0 : dt);
  stats_.iterations = res.iterations;
  stats_.total_iterations += res.iterations;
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

void ThermalModel::init_coupling() {
  const Particles& P = state_.particles;
  const ActiveCoupling c = active_coupling(scene_);
  const bool thermoelastic = c.thermoelastic && P.Fxx.size() == P.n && P.heat_ekk.size() == P.n;
  const bool advection = c.advection && P.vwx.size() == P.n && P.vwy.size() == P.n;
  coupling_e_.assign(thermoelastic ? P.n : 0, 0.0);
  water_capacity_.assign(advection ? P.n : 0, 0.0);
  const double theta0 = kelvin(scene_.initial.temperature);  // K (PAPER-NOTES, "Heat")
  for (std::size_t i = 0; i < P.n; ++i) {
    const Material& m = scene_.materials[P.material[i]];
    const double n = m[Prop::porosity].value_or(0.0);
    if (thermoelastic) {
      // 3 K beta_s = (3 lambda + 2 G) beta_s = E beta_s / (1 - 2 nu)
      const double E = m[Prop::youngs_modulus].value_or(0.0);
      const double nu = m[Prop::poisson_ratio].value_or(0.0);
      const double three_k_beta = E * m[Prop::thermal_expansion].value_or(0.0) / (1 - 2 * nu);
      coupling_e_[i] = -(1 - n) * theta0 * three_k_beta * P.volume[i];
    }
    if (advection) {
      water_capacity_[i] = m[Prop::water_density].value_or(1000.0) *
                           m[Prop::water_specific_heat].value_or(4186.0) * P.volume[i];
    }
  }
  strain_.assign(thermoelastic ? P.n : 0, 0.0);
  coupling_rate_.assign(P.n, 0.0);
  update_source_.assign(P.n, 0.0);
  adv_rate_.assign(advection ? P.n : 0, 0.0);
  adv_diag_.assign(advection ? P.n : 0, 0.0);
  adv_offdiag_.assign(advection ? state_.links.neighbour.size() : 0, 0.0);
  remember_coupling_state();
}

void ThermalModel::remember_coupling_state() {
  Particles& P = state_.particles;
  if (coupling_e_.empty()) return;
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    volumetric_strain(cspan(P.Fxx), cspan(P.Fxy), cspan(P.Fyx), cspan(P.Fyy), mspan(P.heat_ekk),
                      b, e);
  });
}

const std::vector<double>& ThermalModel::update_source(double dt) {
  const Particles& P = state_.particles;
  if (scene_.heat.method == DiffusionMethod::steady || coupling_e_.empty()) return source_;
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    volumetric_strain(cspan(P.Fxx), cspan(P.Fxy), cspan(P.Fyx), cspan(P.Fyy), mspan(strain_), b,
                      e);
    const IncrementSource in{{}, {}, {}, cspan(coupling_e_), cspan(strain_), cspan(P.heat_ekk)};
    increment_source(in, dt, mspan(coupling_rate_), b, e);
    for (std::size_t i = b; i < e; ++i) {
      const bool free = fixed_[i] == 0 && (P.active.empty() || P.active[i] != 0);
      if (!free) coupling_rate_[i] = 0;
      update_source_[i] = source_[i] + coupling_rate_[i];
    }
  });
  stats_.thermoelastic_heat += dt * sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) s += coupling_rate_[i];
    return s;
  });
  return update_source_;
}

void ThermalModel::advect(double dt) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  stats_.advection_substeps = 0;
  stats_.advection_courant = 0;
  if (water_capacity_.empty() || scene_.heat.method == DiffusionMethod::steady) return;
  AdvectionOperator op{cspan(L.offsets), cspan(L.neighbour), cspan(L.intact),
                       cspan(radial_),   cspan(area_),      cspan(P.X),
                       cspan(P.Y),       cspan(P.vwx),      cspan(P.vwy),
                       cspan(water_capacity_), cspan(P.active)};
  // the neighbours' records (X, Y, area) for the SIMD path of advection_entries
  const std::span<double> records = aligned_records(records_, 4 * P.n);
  for_rows(P.n, [&](std::size_t b, std::size_t e) { pack_advection(op, records, b, e); });
  op.packed = records;
  auto free_row = [&](std::size_t i) {
    return fixed_[i] == 0 && (P.active.empty() || P.active[i] != 0) && capacity_[i] > 0;
  };
  // The stable step: dt sum_up b_ij rho_w c_w V_i <= rho c V_i on every free row. The
  // velocity is that of the latest seepage update, held over the heat step: the operator's
  // entries are built once and each substep is one CSR product.
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    advection_entries(op, mspan(adv_diag_), mspan(adv_offdiag_), b, e);
  });
  double courant = 0;  // max over the rows of dt diag / capacity, in row order
  for (std::size_t i = 0; i < P.n; ++i) {
    if (free_row(i)) courant = std::max(courant, -dt * adv_diag_[i] / capacity_[i]);
  }
  stats_.advection_courant = courant;
  // A Courant number in the hundreds of thousands (a Darcy velocity through broken links of
  // the damage-domain conductivity over a long heat step) would take as many explicit
  // substeps per heat update, a run that seems to hang: stop it with the figures instead.
  constexpr double kMaxSubsteps = 1e5;
  if (!std::isfinite(courant) || courant > kMaxSubsteps) {
    std::ostringstream m;
    m << "step " << state_.step << ": heat advection needs a Courant number of " << courant
      << " over the heat dt of " << dt << " s (at most " << kMaxSubsteps
      << " explicit substeps are taken): the pore-water velocity is too large for this heat "
         "step; lower [heat] dt or every, or set [coupling] advection = false";
    throw RunError(m.str());
  }
  if (!(courant > 0)) return;
  const auto substeps = static_cast<std::int64_t>(std::ceil(courant));
  const double h = dt / static_cast<double>(substeps);
  const auto offsets = cspan(L.offsets), neighbour = cspan(L.neighbour);
  for (std::int64_t s = 0; s < substeps; ++s) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      (void)csr_apply(offsets, neighbour, cspan(adv_diag_), cspan(adv_offdiag_), cspan(P.T),
                      mspan(adv_rate_), b, e);
    });
    // the heat advected (the free rows' rates) and the update, in one pass
    stats_.advected_heat += h * sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
      double sum = 0;
      for (std::size_t i = b; i < e; ++i) {
        if (!free_row(i)) continue;
        sum += adv_rate_[i];
        P.T[i] += h * adv_rate_[i] / capacity_[i];
      }
      return sum;
    });
  }
  stats_.advection_substeps = substeps;
  stats_.total_substeps += substeps;
}

void ThermalModel::save(StateRecord& out) const {
  for (const auto& [key, v] :
       {std::pair{"fixed_value", &fixed_value_}, {"source", &source_},
        {"conductivity", &conductivity_}, {"strain", &strain_},
        {"coupling_rate", &coupling_rate_}, {"update_source", &update_source_},
        {"adv_rate", &adv_rate_}, {"adv_diag", &adv_diag_}}) {
    out.put(key, *v);
  }
  out.put("fixed", fixed_);
  save_start_guess(out, scratch_);
  out.put("stats_totals", std::vector<std::int64_t>{stats_.total_iterations, stats_.total_substeps});
  out.put("stats_counts", std::vector<std::int64_t>{stats_.updates, stats_.iterations,
                                                    stats_.advection_substeps});
  out.put("stats", std::vector<double>{stats_.residual, stats_.thermoelastic_heat,
                                       stats_.advected_heat, stats_.advection_courant});
}

void ThermalModel::load(const StateRecord& in) {
  for (const auto& [key, v] :
       {std::pair{"fixed_value", &fixed_value_}, {"source", &source_},
        {"conductivity", &conductivity_}, {"strain", &strain_},
        {"coupling_rate", &coupling_rate_}, {"update_source", &update_source_},
        {"adv_rate", &adv_rate_}, {"adv_diag", &adv_diag_}}) {
    *v = in.get<double>(key);
  }
  fixed_ = in.get<std::uint8_t>("fixed");
  load_start_guess(in, scratch_);
  if (in.has("stats_totals")) {
    const auto& t = in.get_sized<std::int64_t>("stats_totals", 2);
    stats_.total_iterations = t[0];
    stats_.total_substeps = t[1];
  }
  const auto& c = in.get_sized<std::int64_t>("stats_counts", 3);
  const auto& d = in.get_sized<double>("stats", 4);
  stats_.updates = c[0];
  stats_.iterations = c[1];
  stats_.advection_substeps = c[2];
  stats_.residual = d[0];
  stats_.thermoelastic_heat = d[1];
  stats_.advected_heat = d[2];
  stats_.advection_courant = d[3];
}

}  // namespace htmsph
