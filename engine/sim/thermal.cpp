#include "engine/sim/thermal.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>

#include "engine/io/checkpoint_file.hpp"
#include "engine/sim/active_coupling.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/advection.hpp"
#include "kernels/coupling_sources.hpp"
#include "kernels/rock_laws.hpp"

namespace htmsph {

namespace {

DiffusionField heat_field() {
  return {"heat", {BcField::temperature}, BcField::heat_flux, "heat_flux", "temperature",
          "every connected part of the rock needs a fixed temperature, or the heat fluxes "
          "must balance"};
}

// The checkpoint keys of the shared state (docs/CHECKPOINT.md).
constexpr DiffusionKeys kKeys{"fixed_value", "conductivity"};

// A fixed temperature is T itself.
double fixed_temperature(std::size_t /*i*/, const Boundary& b) { return b.value; }

}  // namespace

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

ThermalModel::ThermalModel(const Scene& scene, SimState& state)
    : scene_(scene), state_(state), diffusion_(scene, scene.heat, state, heat_field()) {
  const Particles& P = state_.particles;
  std::vector<double>& capacity = diffusion_.capacity();
  std::vector<double>& conductivity = diffusion_.conductivity();
  for (std::size_t i = 0; i < P.n; ++i) {
    const HeatMixture h = heat_mixture(scene.materials[P.material[i]]);
    capacity[i] = h.rho_c * P.volume[i];
    conductivity[i] = h.conductivity;
  }
  intact_conductivity_ = conductivity;
  for (const Material& m : scene.materials) {
    damaged_conductivity_.push_back(m[Prop::damaged_thermal_conductivity].value_or(0.0));
    damage_c1_.push_back(m[Prop::damage_lower].value_or(0.5));
    damage_c2_.push_back(m[Prop::damage_upper].value_or(std::max(0.5, damage_c1_.back())));
  }
  refresh_conductivity();
  // Validate every stage's conditions up front, so that a bad one fails at load.
  diffusion_.check_stages(fixed_temperature);
  init_coupling();
}

void ThermalModel::scale_capacity(double factor) { diffusion_.scale_capacity(factor); }

bool ThermalModel::runs_in(std::size_t s) const { return diffusion_.runs_in(s); }

void ThermalModel::begin_stage(std::size_t s) {
  diffusion_.set_stage_conditions(s, fixed_temperature);
  hold_fixed(s);
  // The thermoelastic increment runs on across the stage boundary (Simulation re-records
  // the strain after a zero_displacement, which resets F without a strain rate).
}

void ThermalModel::hold_fixed(std::size_t s) {
  if (!runs_in(s)) return;
  Particles& P = state_.particles;
  const auto& fixed = diffusion_.fixed();
  const auto& value = diffusion_.fixed_value();
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed[i]) P.T[i] = value[i];
  }
}

void ThermalModel::update(double dt, double water_dt) {
  stats_.time += dt;
  advance(dt, water_dt);
}

void ThermalModel::refresh_conductivity() {
  const Particles& P = state_.particles;
  if (!scene_.physics.fracture || P.D.size() != P.n) return;
  std::vector<double>& conductivity = diffusion_.conductivity();
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::uint16_t m = P.material[i];
      conductivity[i] = rock::damaged_thermal_conductivity(
          intact_conductivity_[i], damaged_conductivity_[m], P.D[i], damage_c1_[m], damage_c2_[m]);
    }
  });
}

void ThermalModel::advance(double dt) { advance(dt, dt); }

void ThermalModel::advance(double dt, double water_dt) {
  ++stats_.updates;
  refresh_conductivity();
  // Staggered coupling (Sect. 2.4): advection by the latest Darcy velocity over the time the
  // water moved, then the conduction with the thermoelastic source of the strain increment
  // since the last update.
  advect(water_dt);
  const std::vector<double>& rhs = update_source(dt);
  remember_coupling_state();
  diffusion_.advance(state_.particles.T, cspan(rhs), dt, stats_);
}

double ThermalModel::heat_content() const {
  const Particles& P = state_.particles;
  return diffusion_.content([&](std::size_t i) { return P.T[i]; });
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
  if (scene_.heat.method == DiffusionMethod::steady || coupling_e_.empty()) {
    return diffusion_.source();
  }
  const IncrementSource in{{}, {}, {}, cspan(coupling_e_), cspan(strain_), cspan(P.heat_ekk)};
  stats_.thermoelastic_heat +=
      diffusion_.update_source(in, mspan(strain_), true, {}, dt, coupling_rate_, update_source_);
  return update_source_;
}

void ThermalModel::advect(double dt) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  stats_.advection_substeps = 0;
  stats_.advection_courant = 0;
  if (water_capacity_.empty() || scene_.heat.method == DiffusionMethod::steady) return;
  AdvectionOperator op{cspan(L.offsets), cspan(L.neighbour), cspan(L.intact),
                       cspan(diffusion_.radial()), cspan(diffusion_.area()), cspan(P.X),
                       cspan(P.Y), cspan(P.vwx), cspan(P.vwy), cspan(water_capacity_),
                       cspan(P.active)};
  // the neighbours' records (X, Y, area) for the SIMD path of advection_entries
  const std::span<double> records = diffusion_.records();
  for_rows(P.n, [&](std::size_t b, std::size_t e) { pack_advection(op, records, b, e); });
  op.packed = records;
  // The stable step: dt sum_up b_ij rho_w c_w V_i <= rho c V_i on every free row. The
  // velocity is that of the latest seepage update, held over the heat step: the operator's
  // entries are built once and each substep is one CSR product.
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    advection_entries(op, mspan(adv_diag_), mspan(adv_offdiag_), b, e);
  });
  const std::int64_t substeps = advection_substeps(dt);
  if (substeps == 0) return;
  const double h = dt / static_cast<double>(substeps);
  const std::vector<double>& capacity = diffusion_.capacity();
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
        if (!advected_row(i)) continue;
        sum += adv_rate_[i];
        P.T[i] += h * adv_rate_[i] / capacity[i];
      }
      return sum;
    });
  }
  stats_.advection_substeps = substeps;
  stats_.total_substeps += substeps;
}

bool ThermalModel::advected_row(std::size_t i) const {
  return diffusion_.free_row(i) && diffusion_.capacity()[i] > 0;
}

std::int64_t ThermalModel::advection_substeps(double dt) {
  const std::vector<double>& capacity = diffusion_.capacity();
  double courant = 0;  // max over the rows of dt diag / capacity, in row order
  for (std::size_t i = 0; i < state_.particles.n; ++i) {
    if (advected_row(i)) courant = std::max(courant, -dt * adv_diag_[i] / capacity[i]);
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
  if (!(courant > 0)) return 0;
  return static_cast<std::int64_t>(std::ceil(courant));
}

void ThermalModel::save(StateRecord& out) const {
  diffusion_.save(out, kKeys);
  for (const auto& [key, v] :
       {std::pair{"strain", &strain_}, {"coupling_rate", &coupling_rate_},
        {"update_source", &update_source_}, {"adv_rate", &adv_rate_}, {"adv_diag", &adv_diag_}}) {
    out.put(key, *v);
  }
  out.put("stats_totals", std::vector<std::int64_t>{stats_.total_iterations, stats_.total_substeps});
  out.put("stats_counts", std::vector<std::int64_t>{stats_.updates, stats_.iterations,
                                                    stats_.advection_substeps});
  out.put("stats", std::vector<double>{stats_.residual, stats_.thermoelastic_heat,
                                       stats_.advected_heat, stats_.advection_courant});
  out.put("clock", std::vector<double>{stats_.time});
}

void ThermalModel::load(const StateRecord& in) {
  diffusion_.load(in, kKeys);
  for (const auto& [key, v] :
       {std::pair{"strain", &strain_}, {"coupling_rate", &coupling_rate_},
        {"update_source", &update_source_}, {"adv_rate", &adv_rate_}, {"adv_diag", &adv_diag_}}) {
    *v = in.get<double>(key);
  }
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
  // A checkpoint of an older revision has no clock: the field's time restarts at 0.
  stats_.time = in.has("clock") ? in.get_sized<double>("clock", 1)[0] : 0.0;
}

}  // namespace htmsph
