#include "engine/sim/mechanics/mechanics_model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include "engine/io/checkpoint_file.hpp"
#include "engine/sim/mechanics/excavation.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/deformation_gradient.hpp"
#include "kernels/integrate.hpp"
#include "kernels/momentum.hpp"

namespace htmsph {

namespace {

/// Prestress: a given tensor, or vertical stress with K0 (plus the overburden below the top
/// when gravity points down); sigma_zz = K0 sigma_v, or nu (sxx + syy) for a tensor.
void set_prestress(const Scene& scene, std::span<const ElasticConstants> constants, Particles& P) {
  const Initial& ini = scene.initial;
  const double top = scene.domain.origin[1] + scene.domain.height;
  const double g_down = std::max(0.0, -scene.physics.gravity[1]);
  for (std::size_t i = 0; i < P.n; ++i) {
    double sx = 0, sy = 0, sxy = 0, sz = 0;
    if (ini.stress) {
      const Material& m = scene.materials[P.material[i]];
      sx = (*ini.stress)[0];
      sy = (*ini.stress)[1];
      sxy = (*ini.stress)[2];
      sz = m[Prop::poisson_ratio].value_or(0) * (sx + sy);
    } else if (ini.vertical_stress) {
      const double rho = constants[P.material[i]].density;
      const double sv = *ini.vertical_stress + rho * g_down * (top - P.Y[i]);
      sy = -sv;
      sx = -ini.lateral_coefficient * sv;
      sz = sx;
    }
    P.s0xx[i] = P.sxx[i] = P.Pxx[i] = sx;
    P.s0yy[i] = P.syy[i] = P.Pyy[i] = sy;
    P.s0xy[i] = P.sxy[i] = P.Pxy[i] = P.Pyx[i] = sxy;
    P.s0zz[i] = P.szz[i] = sz;
  }
}

bool any_damping(const Scene& scene) {
  for (const Stage& s : scene.stages) {
    if (s.viscous_damping > 0 || s.local_damping > 0) return true;
  }
  return false;
}

/// The message of a particle the stress kernel refused.
std::string bad_particle(const Particles& P, std::size_t i, std::int64_t step) {
  const double J = P.Fxx[i] * P.Fyy[i] - P.Fxy[i] * P.Fyx[i];
  std::ostringstream m;
  m << "step " << step << ": particle " << i << " at (" << P.X[i] << ", " << P.Y[i] << ") m: ";
  if (!std::isfinite(J)) {
    m << "deformation gradient is not finite (det F = " << J
      << "): the run diverged; likely a time step above the stable limit (lower the stage's "
         "cfl or dt)";
  } else if (J <= 0) {
    m << "inverted particle, det F = " << J
      << " <= 0: likely a time step above the stable limit (lower the stage's cfl), "
         "zero-energy modes ([mechanics] hourglass between 1 and 10 controls them), or a load "
         "beyond what the rock carries (contact off: closed cracks interpenetrate)";
  } else {
    m << "stress is not finite (sigma_xx = " << P.sxx[i] << ", det F = " << J
      << "): check the material constants, pore pressure and temperature of this particle";
  }
  return m.str();
}

}  // namespace

MechanicsModel::MechanicsModel(const Scene& scene, SimState& state)
    : scene_(scene), state_(state), contact_(scene, state.links.size()) {
  Particles& P = state_.particles;
  for (const Material& m : scene.materials) {
    constants_.push_back(ElasticConstants::from(
        m[Prop::youngs_modulus].value_or(0), m[Prop::poisson_ratio].value_or(0),
        m[Prop::density].value_or(0), m[Prop::biot_coefficient].value_or(1.0),
        m[Prop::thermal_expansion].value_or(0.0)));
  }
  area_.resize(P.n);
  density_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    area_[i] = P.volume[i] / scene.discretisation.thickness;
    density_[i] = P.mass[i] / P.volume[i];
  }
  for (auto* q : {&qxx_, &qxy_, &qyx_, &qyy_}) q->assign(P.n, 0.0);
  strain_ = scene.mechanics.strain == StrainMeasure::green_lagrange ? StrainKind::green_lagrange
                                                                    : StrainKind::euler_almansi;
  h_ = 0.5 * scene.discretisation.support_radius;
  coupling_work_ = CouplingWork(P, constants_, scene.initial.pore_pressure, scene.initial.temperature);
  ramp_ = CouplingRamp(scene, P);
  set_prestress(scene, constants_, P);
  // Holes excavated by a stage are still rock now; holes open from the start have no
  // particles. Validate every stage's conditions up front, so that a bad one fails at load.
  for (std::size_t s = 0; s < scene.stages.size(); ++s) set_conditions(s);
  balance_.pending = scene.initial.balance && (scene.initial.vertical_stress || scene.initial.stress);
  surface_ = SurfaceCorrection(scene, P.n);
  if (surface_.on()) {
    surface_.correct(scene_, state_, area_, {});
    surface_.build_consistency(scene_, state_, opened_, {area_, density_, constants_, h_});
  }
  conditions_ = StageConditions{};
  ghosts_ = WallGhosts{};
  passes_ = force_passes(scene);
}

std::vector<ForcePass> MechanicsModel::force_passes(const Scene& scene) {
  using F = Field;
  std::vector<ForcePass> passes;
  passes.push_back({"momentum",
                     {F::position, F::displacement, F::velocity, F::deformation, F::piola,
                      F::volume, F::mass, F::material, F::link_geometry, F::link_state},
                     {F::force},
                     &MechanicsModel::link_forces});
  if (scene.physics.fracture && scene.fracture.contact) {
    passes.push_back({"contact",
                       {F::force, F::position, F::displacement, F::velocity, F::volume, F::mass,
                        F::material, F::active, F::link_geometry, F::link_state,
                        F::contact_slip},
                       {F::force, F::contact_slip},
                       &MechanicsModel::contact});
  }
  if (scene.mechanics.surface == SurfaceTreatment::consistent) {
    passes.push_back({"surface_consistency",
                       {F::force, F::piola, F::volume, F::link_geometry, F::link_state},
                       {F::force},
                       &MechanicsModel::surface_force});
  }
  std::vector<Field> external{F::force, F::mass, F::active};
  if (scene.physics.fracture) external.push_back(F::damage);  // the balance's release
  passes.push_back({"external_forces", external, {F::force}, &MechanicsModel::external_forces});
  passes.push_back({"residual", {F::force, F::stress, F::volume}, {}, &MechanicsModel::residual});
  if (any_damping(scene)) {
    passes.push_back({"damping",
                       {F::force, F::velocity, F::mass},
                       {F::force},
                       &MechanicsModel::damping,
                       true});
  }
  return passes;
}

bool MechanicsModel::runs_in(std::size_t s) const {
  return scene_.stages[s].kind != StageKind::steady_flow;
}

void MechanicsModel::set_conditions(std::size_t s, bool opened_walls_only) {
  conditions_.set(scene_, state_, s, opened_, opened_walls_only);
  ghosts_.set(scene_, state_, s);
}

void MechanicsModel::excavate(const std::string& hole) {
  opened_.push_back(hole);
  const std::vector<std::uint32_t> rows = excavate_hole(scene_, state_, hole, area_);
  if (surface_.on()) {
    surface_.correct(scene_, state_, area_, rows);
    surface_.build_consistency(scene_, state_, opened_, {area_, density_, constants_, h_});
  }
}

QuadraticView MechanicsModel::quadratic_view() const {
  return surface_.view(state_.particles, scene_.discretisation.spacing);
}

void MechanicsModel::evaluate(bool damped) {
  deformation();
  stress(state_.step);
  forces(0.0, damped);
}

void MechanicsModel::begin_stage(std::size_t s) {
  stage_ = s;
  stats_ = MechanicsStats{};
  previous_kinetic_ = 0;
  rising_ = false;
  if (balance_.pending && runs_in(s)) {  // before this stage's excavation
    compute_balance(s);
    balance_.pending = false;
  }
  relief_.clear();
  // A ramp longer than the stage is cut to its steps: the rock ends it under the whole change.
  const Stage& stage = scene_.stages[s];
  const std::int64_t ramp = stage.steps > 0 ? std::min(stage.coupling_ramp_steps, stage.steps)
                                            : stage.coupling_ramp_steps;
  ramp_.start(runs_in(s) ? ramp : 0);
  excavate_with_relief(s);
  set_conditions(s);
  free_.assign(state_.particles.active.begin(), state_.particles.active.end());
  if (!runs_in(s)) return;
  conditions_.apply_displacements(state_.particles);
  evaluate(true);
}

void MechanicsModel::excavate_with_relief(std::size_t s) {
  const Stage& stage = scene_.stages[s];
  if (stage.excavate.empty() || stage.relief_steps <= 0 || !runs_in(s)) {
    for (const std::string& h : stage.excavate) excavate(h);
    return;
  }
  // Stress relief: the force the removed rock exerted on the rest is kept as a load and
  // relaxed linearly over relief_steps, so that the excavation is quasi-static.
  Particles& P = state_.particles;
  set_conditions(s, /*opened_walls_only=*/true);
  conditions_.apply_displacements(P);
  evaluate(false);
  const std::vector<double> bx(P.fx), by(P.fy);
  for (const std::string& h : stage.excavate) excavate(h);
  evaluate(false);
  relief_.set(P, bx, by, stage.relief_steps);
}

void MechanicsModel::compute_balance(std::size_t s) {
  Particles& P = state_.particles;
  set_conditions(s, /*opened_walls_only=*/true);
  free_.assign(P.active.begin(), P.active.end());
  balance_.clear();
  conditions_.apply_displacements(P);
  evaluate(false);
  balance_.set(P);
}

void MechanicsModel::end_stage(std::size_t s) {
  if (runs_in(s)) ramp_.remember(state_.particles);
  if (!scene_.stages[s].zero_displacement) return;
  balance_.pending = scene_.initial.balance;
  Particles& P = state_.particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    // sigma = s0 + C:e - [alpha (p - p0) + 3 K beta (T - T0)] I: keep the coupling part out
    // of the new prestress so that it is not counted twice later.
    const ElasticConstants& c = constants_[P.material[i]];
    double coupling = 0;
    if (!P.p.empty()) coupling += c.biot * (P.p[i] - scene_.initial.pore_pressure);
    if (!P.T.empty()) coupling += c.thermal * (P.T[i] - scene_.initial.temperature);
    P.s0xx[i] = P.sxx[i] + coupling;
    P.s0yy[i] = P.syy[i] + coupling;
    P.s0xy[i] = P.sxy[i];
    P.s0zz[i] = P.szz[i] + coupling;
    P.ux[i] = P.uy[i] = P.vx[i] = P.vy[i] = 0;
    P.Fxx[i] = P.Fyy[i] = 1;
    P.Fxy[i] = P.Fyx[i] = 0;
  }
}

bool MechanicsModel::converged() const {
  const StopRule& rule = scene_.stages[stage_].stop;
  if (!rule.residual && !rule.kinetic_energy) return false;
  if (stats_.steps < 2 || stats_.steps < relief_.steps() || stats_.steps < ramp_.steps()) {
    return false;
  }
  bool ok = true;
  if (rule.residual) ok = ok && stats_.residual < *rule.residual;
  if (rule.kinetic_energy) {
    const bool kinetic = scene_.stages[stage_].kinetic_damping;
    const double e = kinetic ? stats_.last_peak : stats_.kinetic_energy;
    ok = ok && stats_.peak_kinetic > 0 && (!kinetic || stats_.peaks >= 2) &&
         e < *rule.kinetic_energy * stats_.peak_kinetic;
  }
  return ok;
}

// ---------------------------------------------------------------- the step's nodes

void MechanicsModel::half_kick(double dt) {
  Particles& P = state_.particles;
  const KickInput kin{cspan(P.fx), cspan(P.fy), cspan(P.mass), cspan(P.active)};
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    htmsph::kick(kin, 0.5 * dt, mspan(P.vx), mspan(P.vy), b, e);
  });
  conditions_.apply_velocities(P);
}

void MechanicsModel::kick_drift(double dt) {
  Particles& P = state_.particles;
  half_kick(dt);
  stats_.work += dt * external_power();
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    drift(cspan(P.vx), cspan(P.vy), dt, cspan(P.active), mspan(P.ux), mspan(P.uy), b, e);
  });
  conditions_.apply_displacements(P);
}

double MechanicsModel::external_power() const {
  // The drift moves every particle by v dt with the forces of the latest force evaluation
  // (f_n): the constant loads (gravity, pressure and traction loads, the balance) do exactly
  // f . du over it, the relief its weight at f_n times du. A prescribed velocity's reaction
  // is what cancels the rest of the force along the constraint: -(f_n . n) (v . n).
  const Particles& P = state_.particles;
  const double gx = scene_.physics.gravity[0], gy = scene_.physics.gravity[1];
  const bool balance = !balance_.empty(), relief = relief_.acting();
  const double w = relief_.weight();
  const double power = sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (!P.active[i]) continue;
      double fx = P.mass[i] * gx, fy = P.mass[i] * gy;
      if (balance) fx += balance_.x(i), fy += balance_.y(i);
      if (relief) fx += w * relief_.x(i), fy += w * relief_.y(i);
      s += fx * P.vx[i] + fy * P.vy[i];
    }
    return s;
  });
  return conditions_.add_power(P, power);
}

void MechanicsModel::deformation() {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  const WallGhosts::Kinematics k = ghosts_.images(P);
  VectorGradientInput in{link_view(L),      cspan(area_), k.ux,  k.uy,
                         quadratic_view(),  cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx),
                         cspan(L.Byy)};
  const TensorOutput out{mspan(P.Fxx), mspan(P.Fxy), mspan(P.Fyx), mspan(P.Fyy)};
  // every particle's record (area, u) first, then the link sums read them
  const std::span<double> records = aligned_records(gradient_packed_, 4 * P.n);
  for_rows(P.n, [&](std::size_t b, std::size_t e) { pack_vector_gradient(in, records, b, e); });
  in.packed = records;
  for_rows(P.n, [&](std::size_t b, std::size_t e) { vector_gradient(in, out, true, b, e); });
  ghosts_.rigid(P);
}

void MechanicsModel::stress(std::int64_t step) {
  Particles& P = state_.particles;
  const std::int64_t taken = stats_.steps;
  if (ramp_.acting(taken)) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) { ramp_.blend(P, taken, b, e); });
  }
  const std::span<const double> p = ramp_.p(P, taken), T = ramp_.T(P, taken);
  const StressInput in{cspan(P.Fxx),  cspan(P.Fxy),  cspan(P.Fyx),  cspan(P.Fyy),
                       cspan(P.s0xx), cspan(P.s0yy), cspan(P.s0xy), cspan(P.s0zz),
                       cspan(P.material), cspan(constants_), p, T,
                       scene_.initial.pore_pressure, scene_.initial.temperature, cspan(P.active)};
  const StressOutput out{mspan(P.sxx), mspan(P.syy), mspan(P.sxy), mspan(P.szz),
                         mspan(P.Pxx), mspan(P.Pxy), mspan(P.Pyx), mspan(P.Pyy)};
  std::atomic<std::size_t> bad{StressStatus::none};
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    const StressStatus st = htmsph::stress(in, out, strain_, b, e);
    if (st.ok()) return;
    std::size_t cur = bad.load();
    while (st.particle < cur && !bad.compare_exchange_weak(cur, st.particle)) {
    }
  });
  const std::size_t i = bad.load();
  if (i != StressStatus::none) throw RunError(bad_particle(P, i, step));
  ghosts_.unload(P);
  if (coupling_work_.on()) stats_.coupling_work += coupling_work_.account(P, constants_, p, T);
}

void MechanicsModel::forces(double contact_dt, bool damped) {
  for (const ForcePass& pass : passes_) {
    if (pass.damping && !damped) continue;
    (this->*pass.run)(contact_dt);
  }
}

void MechanicsModel::link_forces(double /*dt*/) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  const QuadraticView quad = quadratic_view();
  const SurfacePiola sp = surface_.piola(mspan(qxx_), mspan(qxy_), mspan(qyx_), mspan(qyy_));
  const WallGhosts::Kinematics k = ghosts_.images(P);
  MomentumInput in{link_view(L),
                   cspan(P.X), cspan(P.Y), k.ux, k.uy, k.vx, k.vy,
                   cspan(P.Fxx), cspan(P.Fxy), cspan(P.Fyx), cspan(P.Fyy),
                   cspan(P.Pxx), cspan(P.Pxy), cspan(P.Pyx), cspan(P.Pyy),
                   cspan(P.volume), cspan(area_), cspan(P.mass), cspan(P.material),
                   cspan(constants_),
                   cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy),
                   cspan(qxx_), cspan(qxy_), cspan(qyx_), cspan(qyy_), cspan(density_),
                   quad, surface_.surface_rows(),
                   surface_.R(0), surface_.R(1), surface_.R(2), surface_.R(3), surface_.R(4),
                   surface_.R(5)};
  const MomentumOptions opt{scene_.mechanics.viscosity_alpha, scene_.mechanics.viscosity_beta, h_,
                            scene_.mechanics.hourglass};
  // Q = P B (and P A, P C on the quadratic rows) of a row range, then in the same pass the
  // records of that range (a record reads only its own row's Q); then the link sums.
  const bool hourglass = opt.hourglass > 0;
  const std::size_t stride = momentum_pack_stride(hourglass);
  const std::span<double> packed = aligned_records(packed_, P.n * stride);
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    correct_piola(cspan(P.Pxx), cspan(P.Pxy), cspan(P.Pyx), cspan(P.Pyy), cspan(L.Bxx),
                  cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy), mspan(qxx_), mspan(qxy_),
                  mspan(qyx_), mspan(qyy_), b, e);
    if (surface_.on()) {
      surface_piola(cspan(P.Pxx), cspan(P.Pxy), cspan(P.Pyx), cspan(P.Pyy), quad, sp, b, e);
    }
    pack_momentum(in, hourglass, packed, b, e);
  });
  in.packed = packed;
  in.packed_stride = stride;
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    momentum(in, opt, mspan(P.fx), mspan(P.fy), b, e);
  });
  ghosts_.fold(mspan(P.fx), mspan(P.fy));
}

void MechanicsModel::contact(double dt) {
  Particles& P = state_.particles;
  contact_.add_forces(state_, area_, constants_, dt, mspan(P.fx), mspan(P.fy));
}

void MechanicsModel::surface_force(double /*dt*/) {
  Particles& P = state_.particles;
  surface_.add_consistency_force(P, state_.links, mspan(P.fx), mspan(P.fy));
}

void MechanicsModel::external_forces(double /*dt*/) {
  Particles& P = state_.particles;
  conditions_.add_loads(mspan(P.fx), mspan(P.fy));
  const double gx = scene_.physics.gravity[0], gy = scene_.physics.gravity[1];
  if (gx != 0 || gy != 0) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        if (!P.active[i]) continue;
        P.fx[i] += P.mass[i] * gx;
        P.fy[i] += P.mass[i] * gy;
      }
    });
  }
  if (const double w = relief_.weigh(stats_.steps); w != 0) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) { relief_.add(P, w, b, e); });
  }
  if (!balance_.empty()) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) { balance_.add(P, b, e); });
  }
}

void MechanicsModel::residual(double /*dt*/) {
  // The unbalanced force over the free components, before damping.
  const Particles& P = state_.particles;
  const ResidualSums r = sum_rows<ResidualSums>(P.n, [&](std::size_t b, std::size_t e) {
    return residual_sums(cspan(P.fx), cspan(P.fy), cspan(P.sxx), cspan(P.syy), cspan(P.sxy),
                         cspan(P.volume), scene_.discretisation.spacing, cspan(free_), b, e);
  });
  const double unbalanced = conditions_.remove_constrained(P, r.unbalanced);
  stats_.residual = r.scale > 0 ? std::sqrt(std::max(0.0, unbalanced) / r.scale)
                                : (unbalanced > 0 ? INFINITY : 0.0);
}

void MechanicsModel::damping(double /*dt*/) {
  Particles& P = state_.particles;
  const Stage& stage = scene_.stages[stage_];
  if (stage.viscous_damping <= 0 && stage.local_damping <= 0) return;
  const DampingOptions d{stage.viscous_damping, stage.local_damping};
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    damp(d, cspan(P.mass), cspan(P.vx), cspan(P.vy), mspan(P.fx), mspan(P.fy), b, e);
  });
}

void MechanicsModel::kick(double dt) {
  Particles& P = state_.particles;
  half_kick(dt);
  double ke = sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    return kinetic_energy(cspan(P.mass), cspan(P.vx), cspan(P.vy), cspan(P.active), b, e);
  });
  ++stats_.steps;
  stats_.peak_kinetic = std::max(stats_.peak_kinetic, ke);
  if (ke < previous_kinetic_ && rising_) {  // the previous step was a peak
    ++stats_.peaks;
    stats_.last_peak = previous_kinetic_;
    if (scene_.stages[stage_].kinetic_damping) {
      std::fill(P.vx.begin(), P.vx.end(), 0.0);
      std::fill(P.vy.begin(), P.vy.end(), 0.0);
      conditions_.apply_velocities(P);  // prescribed velocities stay
      ke = 0;
    }
  }
  rising_ = ke > previous_kinetic_;
  previous_kinetic_ = ke;
  stats_.kinetic_energy = ke;
}

// ---------------------------------------------------------------- checkpoints

void MechanicsModel::save(StateRecord& out) const {
  for (const auto& [key, v] :
       {std::pair{"qxx", &qxx_}, {"qxy", &qxy_}, {"qyx", &qyx_}, {"qyy", &qyy_}}) {
    out.put(key, *v);
  }
  surface_.save(out);
  conditions_.save(out);
  balance_.save(out);
  relief_.save(out);
  contact_.save(out);
  coupling_work_.save(out);
  ramp_.save(out);
  out.put("free", free_);
  std::string opened;
  for (const std::string& h : opened_) opened += h + "\n";
  out.put_text("opened", opened);
  out.put("stage", static_cast<std::int64_t>(stage_));
  out.put("stats", std::vector<double>{stats_.kinetic_energy, stats_.peak_kinetic,
                                       stats_.last_peak, stats_.residual, stats_.work,
                                       stats_.coupling_work, relief_.weight()});
  out.put("stats_counts", std::vector<std::int64_t>{stats_.peaks, stats_.steps});
  out.put("previous_kinetic", previous_kinetic_);
  out.put("rising", rising_);
}

void MechanicsModel::load(const StateRecord& in) {
  for (const auto& [key, v] :
       {std::pair{"qxx", &qxx_}, {"qxy", &qxy_}, {"qyx", &qyx_}, {"qyy", &qyy_}}) {
    in.get_into(key, *v);  // sized by the constructor: the sizes must agree
  }
  surface_.load(in);
  conditions_.load(in);
  balance_.load(in);
  free_ = in.get<std::uint8_t>("free");
  opened_.clear();
  std::istringstream opened(in.get_text("opened"));
  for (std::string h; std::getline(opened, h);) opened_.push_back(h);
  stage_ = static_cast<std::size_t>(in.get_int("stage"));
  if (stage_ < scene_.stages.size()) ghosts_.set(scene_, state_, stage_);  // from the scene
  const auto& st = in.get<double>("stats");
  const auto& sc = in.get<std::int64_t>("stats_counts");
  // 4 values: a checkpoint written before the work was kept (it counts from the resume).
  if ((st.size() != 4 && st.size() != 7) || sc.size() != 2) {
    throw CheckpointError("checkpoint section mechanics: stats of another length", true);
  }
  stats_ = MechanicsStats{st[0], st[1], st[2], sc[0], st[3], sc[1]};
  if (st.size() == 7) {
    stats_.work = st[4];
    stats_.coupling_work = st[5];
  }
  relief_.load(in, st.size() == 7 ? st[6] : relief_.weight());
  coupling_work_.load(in);
  ramp_.load(in);
  previous_kinetic_ = in.get_double("previous_kinetic");
  rising_ = in.get_bool("rising");
  contact_.load(in);
}

}  // namespace htmsph
