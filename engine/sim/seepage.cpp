#include "engine/sim/seepage.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>

#include "engine/io/checkpoint_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/spans.hpp"
#include "engine/sim/active_coupling.hpp"
#include "kernels/coupling_sources.hpp"
#include "kernels/deformation_gradient.hpp"
#include "kernels/link_mean.hpp"
#include "kernels/rock_laws.hpp"

namespace htmsph {

namespace {

constexpr double g_standard = 9.80665;  // m/s^2


double gravity_magnitude(const Physics& p) { return std::hypot(p.gravity[0], p.gravity[1]); }

DiffusionField seepage_field() {
  return {"seepage", {BcField::pore_pressure, BcField::head}, BcField::water_flux, "water_flux",
          "pore_pressure or head",
          "every connected part of the rock needs a fixed pore pressure or head, or the water "
          "fluxes must balance"};
}

// The checkpoint keys of the shared state (docs/CHECKPOINT.md).
constexpr DiffusionKeys kKeys{"fixed_head", "kappa", "kappa_d"};

}  // namespace

double damage_fraction(double D, double c1, double c2) { return rock::damage_weight(D, c1, c2); }

double SeepageMaterial::conductivity(double D) const {
  const double chi = damage_fraction(D, c1, c2);
  return (1 - chi) * kappa_s + chi * kappa_d;
}

double storage_coefficient(const Material& m) {
  const double n = m[Prop::porosity].value_or(0.0);
  const double aw = m[Prop::water_compressibility].value_or(4.4e-10);
  double s = n * aw;
  if (m[Prop::grain_bulk_modulus]) {
    s += (m[Prop::biot_coefficient].value_or(1.0) - n) / *m[Prop::grain_bulk_modulus];
  }
  return s;
}

SeepageMaterial seepage_material(const Material& m, const Physics& physics) {
  SeepageMaterial s;
  const double gm = gravity_magnitude(physics);
  s.g = gm > 0 ? gm : g_standard;
  s.rho_w = m[Prop::water_density].value_or(1000.0);
  s.storage = storage_coefficient(m) * s.rho_w * s.g;
  if (m[Prop::hydraulic_conductivity]) {
    s.kappa_s = *m[Prop::hydraulic_conductivity];
  } else if (m[Prop::permeability]) {
    s.kappa_s = *m[Prop::permeability] * s.rho_w * s.g / m[Prop::water_viscosity].value_or(1.0e-3);
  }
  // Eq. 4's aperture form at reference_temperature (docs/SEEPAGE.md, "Conductivity and
  // damage"): the fracture network of density lambda gives the storage domain (when no
  // conductivity is given), the cubic law of one open fracture the damage domain.
  const auto b0 = m[Prop::fracture_aperture];
  const double u0 = rock::water_kinematic_viscosity(m[Prop::reference_temperature].value_or(0.0));
  if (b0 && m[Prop::fracture_density]) {
    s.kappa_s = rock::storage_conductivity(s.g, *m[Prop::fracture_density], *b0, u0);
  }
  if (b0) {
    s.kappa_d = rock::damage_conductivity(s.g, *b0, u0);
  } else {
    s.kappa_d = m[Prop::damaged_hydraulic_conductivity].value_or(s.kappa_s);
  }
  s.c1 = m[Prop::damage_lower].value_or(0.5);
  s.c2 = m[Prop::damage_upper].value_or(std::max(0.5, s.c1));
  return s;
}

SeepageMaterial seepage_material(const Material& m, const Physics& physics,
                                 const SeepageOptions& options) {
  SeepageMaterial s = seepage_material(m, physics);
  if (options.permeability_law != PermeabilityLawKind::stress_temperature) return s;
  // Eqs. 4, 6, 7 (docs/SEEPAGE.md, "Permeability laws"): the two domains at Theta0 and zero
  // effective stress as above, scaled per particle by the law.
  rock::PermeabilityLaw& law = s.law;
  law.theta0 = m[Prop::reference_temperature].value_or(0.0);
  law.kappa_s0 = s.kappa_s;
  law.kappa_d0 = s.kappa_d;
  law.a = m[Prop::permeability_stress_coupling].value_or(0.0);
  if (law.a > 0) {
    law.H_prime = rock::bulk_modulus(*m[Prop::youngs_modulus], *m[Prop::poisson_ratio]);
  }
  law.alpha = 1.0;  // Eq. 4: alpha = E / [3 (1 - 2 nu) H'] = 1
  law.c1 = s.c1;
  law.c2 = s.c2;
  s.stress_temperature = true;
  return s;
}

SeepageModel::SeepageModel(const Scene& scene, SimState& state)
    : scene_(scene),
      state_(state),
      diffusion_(scene, scene.seepage, state, seepage_field(), true) {
  const Particles& P = state_.particles;
  mat_.reserve(scene.materials.size());
  for (const Material& m : scene.materials) {
    mat_.push_back(seepage_material(m, scene.physics, scene.seepage));
  }
  const double gm = gravity_magnitude(scene.physics);
  std::vector<double>& capacity = diffusion_.capacity();
  std::vector<double>& kappa_d = diffusion_.broken_conductivity();
  elevation_.assign(P.n, 0.0);
  for (std::size_t i = 0; i < P.n; ++i) {
    const SeepageMaterial& m = mat_[P.material[i]];
    capacity[i] = m.storage * P.volume[i];
    kappa_d[i] = m.kappa_d;
    if (gm > 0) {
      elevation_[i] = -(scene.physics.gravity[0] * P.X[i] + scene.physics.gravity[1] * P.Y[i]) / gm;
    }
  }
  H_.assign(P.n, 0.0);
  // Validate every stage's conditions up front, so that a bad one fails at load.
  diffusion_.check_stages(fixed_head_of());
  refresh_conductivity();
  darcy_velocity();
  init_coupling();
}

bool SeepageModel::runs_in(std::size_t s) const { return diffusion_.runs_in(s); }

double SeepageModel::head(std::size_t i) const {
  const Particles& P = state_.particles;
  const SeepageMaterial& m = mat_[P.material[i]];
  return P.p[i] / (m.rho_w * m.g) + elevation_[i];
}

std::function<double(std::size_t, const Boundary&)> SeepageModel::fixed_head_of() const {
  return [this](std::size_t i, const Boundary& b) {
    const SeepageMaterial& m = mat_[state_.particles.material[i]];
    return b.field == BcField::head ? b.value : b.value / (m.rho_w * m.g) + elevation_[i];
  };
}

void SeepageModel::scale_capacity(double factor) { diffusion_.scale_capacity(factor); }

void SeepageModel::begin_stage(std::size_t s) {
  diffusion_.set_stage_conditions(s, fixed_head_of());
  solved_this_stage_ = false;
  if (!runs_in(s)) return;
  hold_fixed(s);
  refresh_conductivity();
  darcy_velocity();
  // The coupling increments run on across the stage boundary: the strain and temperature a
  // stage without seepage (geostatic) produced enter the next update (Simulation re-records
  // them after a zero_displacement, which resets F without a strain rate).
}

void SeepageModel::hold_fixed(std::size_t s) {
  if (!runs_in(s)) return;
  Particles& P = state_.particles;
  const auto& fixed = diffusion_.fixed();
  const auto& fixed_head = diffusion_.fixed_value();
  for (std::size_t i = 0; i < P.n; ++i) {
    if (fixed[i]) {
      const SeepageMaterial& m = mat_[P.material[i]];
      P.p[i] = m.rho_w * m.g * (fixed_head[i] - elevation_[i]);
    }
  }
}

void SeepageModel::refresh_conductivity() {
  Particles& P = state_.particles;
  const bool damaged = scene_.physics.fracture && !P.D.empty();
  const bool stressed = P.sxx.size() == P.n && P.syy.size() == P.n && P.szz.size() == P.n;
  // The temperature of Eq. 6: the heat's field with the thermal_permeability term; the
  // scene's initial temperature of the isothermal rock without heat; with heat and the term
  // off the seepage does not see the temperature: the reference temperature (factor 1),
  // whether or not the heat runs (running_physics leaves out a heat nothing reads).
  const bool heated = P.T.size() == P.n;
  const bool thermal = heated && active_coupling(scene_).thermal_permeability;
  const double T0 = scene_.initial.temperature;  // degC, without heat
  std::vector<double>& kappa = diffusion_.conductivity();
  std::vector<double>& kappa_d = diffusion_.broken_conductivity();
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const SeepageMaterial& m = mat_[P.material[i]];
      const double D = damaged ? P.D[i] : 0.0;
      if (!m.stress_temperature) {
        kappa[i] = damaged ? m.conductivity(D) : m.kappa_s;
        continue;
      }
      // Eqs. 2, 7 from the current stress, p and T (the previous updates' values).
      const double sxx = stressed ? P.sxx[i] : 0.0, syy = stressed ? P.syy[i] : 0.0;
      const double szz = stressed ? P.szz[i] : 0.0;
      const double T = thermal ? P.T[i] : scene_.physics.heat ? m.law.theta0 : T0;
      kappa[i] = m.law.conductivity(D, sxx, syy, szz, P.p[i], T);
      kappa_d[i] = m.law.damage_domain(sxx, syy, szz, P.p[i], T);
    }
  });
  if (P.kappa.size() == P.n) P.kappa = kappa;
}

bool SeepageModel::conductivity_changed() const {
  const Links& L = state_.links;
  return diffusion_.conductivity() != solved_kappa_ ||
         diffusion_.broken_conductivity() != solved_kappa_d_ || L.intact != solved_intact_;
}

void SeepageModel::remember_solved_conductivity() {
  solved_kappa_ = diffusion_.conductivity();
  solved_kappa_d_ = diffusion_.broken_conductivity();
  solved_intact_ = state_.links.intact;
}

void SeepageModel::darcy_velocity() {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  if (P.vwx.size() != P.n || P.vwy.size() != P.n) return;
  for (std::size_t i = 0; i < P.n; ++i) H_[i] = head(i);
  // grad H into v_w, and grad T (thermal osmosis) where a particle has the term
  const bool soret = !soret_.empty();
  if (soret) {
    grad_tx_.resize(P.n);
    grad_ty_.resize(P.n);
  }
  ScalarGradientInput in{link_view(L), cspan(diffusion_.area()), cspan(H_),
                         soret ? cspan(P.T) : std::span<const double>{}, cspan(P.active)};
  const ScalarGradientOutput out{mspan(P.vwx), mspan(P.vwy),
                                 soret ? mspan(grad_tx_) : std::span<double>{},
                                 soret ? mspan(grad_ty_) : std::span<double>{}};
  // the neighbours' records (H, area, T) first, then the link sums read them
  const std::span<double> records = diffusion_.records();
  for_rows(P.n, [&](std::size_t b, std::size_t e) { pack_scalar_gradient(in, records, b, e); });
  in.packed = records;
  const std::vector<double>& kappa = diffusion_.conductivity();
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    scalar_gradient(in, out, b, e);
    for (std::size_t i = b; i < e; ++i) {
      // v_w = -kappa grad H - D_Theta grad T (Eq. 11 with the head, PAPER-NOTES).
      const bool osmosis = soret && soret_[i] > 0;
      const double d = osmosis ? soret_[i] : 0.0;
      P.vwx[i] = -kappa[i] * P.vwx[i] - d * (osmosis ? grad_tx_[i] : 0.0);
      P.vwy[i] = -kappa[i] * P.vwy[i] - d * (osmosis ? grad_ty_[i] : 0.0);
    }
    channel_velocity(b, e);
  });
}

void SeepageModel::channel_velocity(std::size_t begin, std::size_t end) {
  // The water that broken and flaw links carry (they conduct the damage domain's kappa_d,
  // Eqs. 1-3), as the link fluxes of the Laplacian give it: -sum over the broken links of
  // kappa_d,ij A_j (H_j - H_i) grad_i W_ij. Intact rock has none; a crack or a flaw is a
  // fast path (Sect. 3.2.1, Fig. 11).
  Particles& P = state_.particles;
  const Links& L = state_.links;
  const std::vector<double>& kd = diffusion_.broken_conductivity();
  if (kd.size() != P.n) return;
  const std::vector<double>& area = diffusion_.area();
  const LinkMean mean = scene_.seepage.link_mean;
  for (std::size_t i = begin; i < end; ++i) {
    if (!P.active.empty() && P.active[i] == 0) continue;
    double gx = 0, gy = 0;
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      const std::uint32_t j = L.neighbour[k];
      if (L.intact[k] != 0 || (!P.active.empty() && P.active[j] == 0)) continue;
      const double w = link_conductivity(mean, kd[i], kd[j]) * area[j] * (H_[j] - H_[i]);
      gx += w * L.dWx[k];
      gy += w * L.dWy[k];
    }
    P.vwx[i] -= gx;
    P.vwy[i] -= gy;
  }
}

void SeepageModel::end_moving_stage() {
  // The mechanics stepped after this model's latest update unless that update came in the
  // stage's last step (the seepage node runs after the mechanics of its step).
  if (last_update_step_ != state_.step - 1) moved_ = true;
}

void SeepageModel::restart_coupling_history() {
  remember_coupling_state();
  std::fill(pending_.begin(), pending_.end(), 0.0);
  moved_ = false;
}

void SeepageModel::update(double dt, bool mechanics_runs) {
  moved_ = moved_ || mechanics_runs;
  last_update_step_ = state_.step;
  stats_.time += dt;  // a steady field that needs no new solve still spends the time
  const SeepageOptions& o = scene_.seepage;
  if (o.method == DiffusionMethod::steady && solved_this_stage_) {
    if (o.resolve != SteadyResolve::on_damage) return;
    refresh_conductivity();
    if (!conductivity_changed()) return;  // the field the latest solve had
  }
  advance(dt);
}

void SeepageModel::advance(double dt) {
  Particles& P = state_.particles;
  const SeepageOptions& o = scene_.seepage;
  ++stats_.updates;
  refresh_conductivity();
  const auto& fixed = diffusion_.fixed();
  const auto& fixed_head = diffusion_.fixed_value();
  for (std::size_t i = 0; i < P.n; ++i) H_[i] = fixed[i] ? fixed_head[i] : head(i);
  const bool steady = o.method == DiffusionMethod::steady;
  if (!pending_.empty() && !steady) begin_split_update();
  diffusion_.advance(H_, cspan(update_source(dt)), dt, stats_);
  if (steady) {
    solved_this_stage_ = true;
    remember_solved_conductivity();
  }
  if (!pending_.empty()) p_before_ = P.p;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.active.empty() && P.active[i] == 0) continue;
    const SeepageMaterial& m = mat_[P.material[i]];
    P.p[i] = m.rho_w * m.g * (H_[i] - elevation_[i]);
  }
  darcy_velocity();
  remember_coupling_state();
  if (!pending_.empty() && !steady) add_predicted_strain();
}

double SeepageModel::water_content() const {
  return diffusion_.content([this](std::size_t i) { return head(i); });
}

void SeepageModel::init_coupling() {
  const Particles& P = state_.particles;
  const ActiveCoupling c = active_coupling(scene_);
  coupling_T_.clear();
  coupling_e_.clear();
  const bool heated = P.T.size() == P.n && P.seep_T.size() == P.n;
  const bool thermal = c.thermal_pressure && heated;
  const bool strain = c.strain_storage && P.Fxx.size() == P.n && P.seep_ekk.size() == P.n;
  const bool split = strain && scene_.seepage.fixed_stress;
  const bool split_T = split && c.thermal_stress && heated;
  if (thermal || split_T) coupling_T_.assign(P.n, 0.0);
  if (strain) coupling_e_.resize(P.n);
  predict_p_.assign(split ? P.n : 0, 0.0);
  predict_T_.assign(split_T ? P.n : 0, 0.0);
  pending_.assign(split ? P.n : 0, 0.0);
  dT_.assign(split ? P.n : 0, 0.0);
  for (std::size_t i = 0; i < P.n; ++i) {
    const Material& m = scene_.materials[P.material[i]];
    const double n = m[Prop::porosity].value_or(0.0);
    const double alpha = m[Prop::biot_coefficient].value_or(1.0);
    // beta_z = n beta_w + (alpha - n) beta_s, beta_s = 3 x thermal_expansion: the water's
    // and the grains' expansion (grains expanding as the skeleton; docs/SEEPAGE.md).
    const double beta_s = 3 * m[Prop::thermal_expansion].value_or(0.0);
    if (thermal) {
      coupling_T_[i] =
          (n * m[Prop::water_thermal_expansion].value_or(0.0) + (alpha - n) * beta_s) * P.volume[i];
    }
    if (strain) coupling_e_[i] = -alpha * P.volume[i];
    if (!split) continue;
    // Fixed mean total stress in plane strain with the irrotational part of the
    // displacement: (lambda + 2G) d eps = alpha_B dp + 3 K beta dT (alpha_B, beta as the
    // mechanics sees them: zero with the Biot or the thermal stress term off).
    const double E = m[Prop::youngs_modulus].value_or(0.0), nu = m[Prop::poisson_ratio].value_or(0.0);
    const double constrained = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
    if (!(constrained > 0)) continue;
    const double alpha_b = c.biot_stress ? alpha : 0.0;
    predict_p_[i] = alpha_b / constrained;
    diffusion_.capacity()[i] += alpha * predict_p_[i] * mat_[P.material[i]].rho_w * mat_[P.material[i]].g *
                    P.volume[i];
    if (split_T) {
      predict_T_[i] = E * beta_s / 3 / (1 - 2 * nu) / constrained;
      coupling_T_[i] -= alpha * predict_T_[i] * P.volume[i];
    }
  }
  strain_.assign(strain ? P.n : 0, 0.0);
  coupling_rate_.assign(P.n, 0.0);
  update_source_.assign(P.n, 0.0);
  // Thermo-osmosis needs a temperature field (heat on) and a non-zero D_Theta somewhere.
  soret_.clear();
  soret_flux_.clear();
  bool any_soret = false;
  for (const Material& m : scene_.materials) {
    any_soret = any_soret || m[Prop::soret_coefficient].value_or(0.0) > 0;
  }
  if (any_soret && P.T.size() == P.n) {
    soret_.resize(P.n);
    soret_flux_.assign(P.n, 0.0);
    for (std::size_t i = 0; i < P.n; ++i) {
      soret_[i] = scene_.materials[P.material[i]][Prop::soret_coefficient].value_or(0.0);
    }
  }
  remember_coupling_state();
}

void SeepageModel::remember_coupling_state() {
  Particles& P = state_.particles;
  if (!coupling_e_.empty()) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      volumetric_strain(cspan(P.Fxx), cspan(P.Fxy), cspan(P.Fyx), cspan(P.Fyy),
                        mspan(P.seep_ekk), b, e);
    });
  }
  if (!coupling_T_.empty()) P.seep_T = P.T;
}

void SeepageModel::begin_split_update() {
  // The mechanics' strain since the previous update counts only as its difference from the
  // strain predicted for the updates it answered (all those since it last moved); while it
  // is paused the predictions wait.
  Particles& P = state_.particles;
  if (moved_) {
    for (std::size_t i = 0; i < P.n; ++i) P.seep_ekk[i] += pending_[i];
    std::fill(pending_.begin(), pending_.end(), 0.0);
  }
  moved_ = false;
  for (std::size_t i = 0; i < P.n; ++i) dT_[i] = predict_T_.empty() ? 0.0 : P.T[i] - P.seep_T[i];
}

void SeepageModel::add_predicted_strain() {
  Particles& P = state_.particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.active.empty() && P.active[i] == 0) continue;
    pending_[i] += predict_p_[i] * (P.p[i] - p_before_[i]) +
                   (predict_T_.empty() ? 0.0 : predict_T_[i]) * dT_[i];
  }
}

const std::vector<double>& SeepageModel::update_source(double dt) {
  const Particles& P = state_.particles;
  const bool rates = scene_.seepage.method != DiffusionMethod::steady &&
                     !(coupling_T_.empty() && coupling_e_.empty());  // a steady state has none
  if (!rates && soret_.empty()) return diffusion_.source();
  if (!soret_.empty()) soret_source();
  const IncrementSource in{cspan(coupling_T_), cspan(P.T),     cspan(P.seep_T),
                           cspan(coupling_e_), cspan(strain_), cspan(P.seep_ekk)};
  const double added = diffusion_.update_source(
      in, coupling_e_.empty() ? std::span<double>{} : mspan(strain_), rates, cspan(soret_flux_),
      dt, coupling_rate_, update_source_);
  if (rates) stats_.coupling_volume += added;
  return update_source_;
}

void SeepageModel::soret_source() {
  // s_Theta,i = V_i sum_k f_k A_j D_ij c_k (T_j - T_i): the link Laplacian of the heat and
  // seepage operators with D_Theta as the conductivity (its link mean as [seepage]
  // link_mean), over intact links only (a crack carries water by its head, not by
  // thermo-osmosis). Conservative: the s_Theta sum to zero over the rock.
  Particles& P = state_.particles;
  const DiffusionOperator op = diffusion_.op(cspan(soret_));
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    diffusion_apply(op, cspan(P.T), mspan(soret_flux_), b, e);
    for (std::size_t i = b; i < e; ++i) soret_flux_[i] *= P.volume[i];
  });
}

void SeepageModel::save(StateRecord& out) const {
  diffusion_.save(out, kKeys);
  for (const auto& [key, v] :
       {std::pair{"H", &H_}, {"solved_kappa", &solved_kappa_},
        {"solved_kappa_d", &solved_kappa_d_}, {"strain", &strain_},
        {"coupling_rate", &coupling_rate_}, {"update_source", &update_source_}}) {
    out.put(key, *v);
  }
  out.put("split_pending", pending_);
  out.put("split_moved", moved_);
  out.put("last_update_step", last_update_step_);
  out.put("solved_intact", solved_intact_);
  out.put("solved_this_stage", solved_this_stage_);
  out.put("stats_totals", std::vector<std::int64_t>{stats_.total_iterations});
  out.put("stats_counts", std::vector<std::int64_t>{stats_.updates, stats_.iterations});
  out.put("stats", std::vector<double>{stats_.residual, stats_.coupling_volume});
  out.put("clock", std::vector<double>{stats_.time});
}

void SeepageModel::load(const StateRecord& in) {
  diffusion_.load(in, kKeys);
  for (const auto& [key, v] :
       {std::pair{"H", &H_}, {"solved_kappa", &solved_kappa_},
        {"solved_kappa_d", &solved_kappa_d_}, {"strain", &strain_},
        {"coupling_rate", &coupling_rate_}, {"update_source", &update_source_}}) {
    *v = in.get<double>(key);
  }
  solved_intact_ = in.get<std::uint8_t>("solved_intact");
  solved_this_stage_ = in.get_bool("solved_this_stage");
  if (in.has("split_pending")) {  // a checkpoint of an older revision: none pending
    pending_ = in.get<double>("split_pending");
    moved_ = in.get_bool("split_moved");
    last_update_step_ = in.get<std::int64_t>("last_update_step").at(0);
  }
  if (in.has("stats_totals")) {
    stats_.total_iterations = in.get_sized<std::int64_t>("stats_totals", 1)[0];
  }
  const auto& c = in.get_sized<std::int64_t>("stats_counts", 2);
  const auto& d = in.get_sized<double>("stats", 2);
  stats_.updates = c[0];
  stats_.iterations = c[1];
  stats_.residual = d[0];
  stats_.coupling_volume = d[1];
  // A checkpoint of an older revision has no clock: the field's time restarts at 0.
  stats_.time = in.has("clock") ? in.get_sized<double>("clock", 1)[0] : 0.0;
}

}  // namespace htmsph
