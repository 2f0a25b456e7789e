#include "engine/sim/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "engine/scene/load.hpp"
#include "engine/sim/active_coupling.hpp"
#include "engine/sim/assemble.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"

namespace htmsph {

namespace {

constexpr double g_standard = 9.80665;  // m/s^2

std::string seconds(double s) {
  std::ostringstream o;
  o.precision(4);
  o << s << " s";
  return o.str();
}

/// What plan_stage checks of an explicit heat or seepage update.
struct ExplicitUpdate {
  std::string name;        // "heat", "seepage": the section, and the field in messages
  std::string limit_text;  // the stable limit's formula, "dx^2/(4a)"
  bool runs = false;       // the physics is on, with method = "explicit"
  std::optional<double> dt, limit;
  std::int64_t every = 1;
  int line = 0;
  std::string dt_key;  // where `dt` comes from: "heat.dt", or "stage[i].heat_dt"
  int dt_line = 0;
};

/// `options` ([heat] or [seepage]) of a physics that is on or off, in stage `st` (whose
/// `stage_dt`, its heat_dt / seepage_dt, replaces the section's dt).
template <class Options>
ExplicitUpdate explicit_update(std::string name, std::string limit_text, bool on,
                               const Options& options, std::optional<double> limit,
                               const Scene& scene, const Stage& st,
                               const std::optional<double>& stage_dt) {
  const bool sub = subcycles(st.kind);
  ExplicitUpdate u{name, std::move(limit_text),
                   on && options.method == DiffusionMethod::explicit_euler,
                   sub ? (stage_dt ? stage_dt : options.dt) : std::nullopt, limit,
                   sub ? options.every : 1, options.where.line, name + ".dt",
                   options.where.line};
  if (sub && stage_dt) {
    const auto index = static_cast<std::size_t>(&st - scene.stages.data());
    u.dt_key = "stage[" + std::to_string(index) + "]." + name + "_dt";
    u.dt_line = st.where.line;
  }
  return u;
}

/// A [NAME] dt above the stable limit, in a stage that updates the field.
void refuse_explicit_dt(const Scene& scene, const Stage& st, const ExplicitUpdate& u) {
  if (!u.runs || !u.dt || !u.limit || !(*u.dt > *u.limit) || st.kind == StageKind::geostatic) return;
  throw SceneError(scene.source_path, u.dt_line, u.dt_key,
                   "dt = " + seconds(*u.dt) + " with method = \"explicit\", above the stable " +
                       u.name + " limit " + u.limit_text + " = " + seconds(*u.limit),
                   "dt <= " + seconds(*u.limit) + ", or method = \"implicit\" or \"steady\"");
}

/// Without a [NAME] dt: `every` steps of the stage's `dt` above the stable limit.
void refuse_explicit_every(const Scene& scene, const Stage& st, double dt, const ExplicitUpdate& u) {
  const double update_dt = static_cast<double>(u.every) * dt;
  if (!u.runs || u.dt || !u.limit || st.kind == StageKind::geostatic ||
      !(update_dt > *u.limit * (1 + 1e-12))) {
    return;
  }
  throw SceneError(scene.source_path, u.line, u.name + ".every",
                   "every = " + std::to_string(u.every) + " steps of " + seconds(dt) +
                       " (stage '" + st.name + "'): a " + u.name + " dt of " + seconds(update_dt) +
                       " with method = \"explicit\", above the stable " + u.name + " limit " +
                       u.limit_text + " = " + seconds(*u.limit),
                   "every x the stage's step <= " + seconds(*u.limit) + ", a [" + u.name +
                       "] dt within it, or method = \"implicit\" or \"steady\"");
}

struct Diffusive {
  double conductivity;  // seepage: k (m^2/(Pa s)); heat: lambda (W/(m K))
  double capacity;      // seepage: S (1/Pa); heat: rho c (J/(m^3 K))
};

/// The P-wave modulus the explicit mechanics step sees in material `m` (Pa).
double wave_modulus(const Scene& scene, const Material& m) {
  const double E = *m[Prop::youngs_modulus], nu = *m[Prop::poisson_ratio];
  // The zero-energy-mode control stiffens the links: it raises the effective modulus by
  // about gamma E / 4 (its pair spring is 3/16 of the contact calibration in
  // kernels/momentum.hpp; 1/4 matches where runs went unstable: Kirsch at gamma = 15,
  // cfl 0.5 inverted, gamma = 10 did not).
  double M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) +
             0.25 * scene.mechanics.hourglass * E;
  // With both Biot terms on and a transient seepage update every step, the pore
  // pressure answers the strain at once: the undrained modulus M + alpha^2 M_B
  // (1/M_B = n alpha_w + (alpha - n) / K_s, docs/SEEPAGE.md) governs the waves. Updated
  // every few steps, the pressure holds between updates and the waves see the drained
  // modulus (the coupling's stability is then the split's: docs/SEEPAGE.md).
  const ActiveCoupling cp = active_coupling(scene);
  const double storage = storage_coefficient(m);
  if (cp.biot_stress && cp.strain_storage && scene.seepage.method != DiffusionMethod::steady &&
      scene.seepage.every == 1 && storage > 0) {
    const double alpha = m[Prop::biot_coefficient].value_or(1.0);
    M += alpha * alpha / storage;
  }
  return M;
}

/// Seepage of material `m`: k = kappa / (rho_w g) or permeability / mu (m^2/(Pa s)) over
/// the storage S (1/Pa), D_h = k / S.
Diffusive seepage_diffusive(const Scene& scene, const Material& m) {
  const double storage = storage_coefficient(m);  // 1/Pa
  double k = 0;
  if (m[Prop::hydraulic_conductivity]) {
    k = *m[Prop::hydraulic_conductivity] / (m[Prop::water_density].value_or(1000.0) * g_standard);
  } else if (m[Prop::permeability]) {
    k = *m[Prop::permeability] / m[Prop::water_viscosity].value_or(1.0e-3);
  }
  // With fracture on, damaged particles and broken links take the damage-domain
  // conductivity (engine/sim/seepage.hpp): the larger of the two governs.
  if (scene.physics.fracture && m[Prop::damaged_hydraulic_conductivity]) {
    k = std::max(k, *m[Prop::damaged_hydraulic_conductivity] /
                        (m[Prop::water_density].value_or(1000.0) * g_standard));
  }
  return {k, storage};
}

/// Heat of material `m`: the mixture properties (engine/sim/thermal.hpp), as the heat
/// kernel uses them.
Diffusive heat_diffusive(const Scene& scene, const Material& m) {
  const HeatMixture h = heat_mixture(m);
  double lambda = h.conductivity;
  // With fracture on, damaged particles conduct damaged_thermal_conductivity (Eq. 8).
  if (scene.physics.fracture && m[Prop::damaged_thermal_conductivity]) {
    lambda = std::max(lambda, *m[Prop::damaged_thermal_conductivity]);
  }
  return {lambda, h.rho_c};
}

/// The explicit diffusion limit dx^2 / (4 D). A link between materials a and b carries
/// the link mean of their conductivities into a's capacity, so D is the largest
/// mean(k_a, k_b) / c_a over every ordered pair, not only each material's own k_a / c_a:
/// a permeable, porous layer next to tight rock of the same D_h puts about half the
/// layer's kappa on the tight rock's small storage (validate --stability,
/// storage_contrast_*: unstable at 0.21 of the single-material limit before this).
/// Pairs of materials that never meet make the bound conservative, never unsafe.
std::optional<double> diffusion_limit(const std::vector<Diffusive>& v, LinkMean mean,
                                      double dx) {
  std::optional<double> out;
  double D = 0;
  for (const Diffusive& a : v) {
    if (!(a.capacity > 0)) continue;
    for (const Diffusive& b : v) {
      const double sum = a.conductivity + b.conductivity;
      const double k = mean == LinkMean::harmonic
                           ? (sum > 0 ? 2 * a.conductivity * b.conductivity / sum : 0.0)
                           : 0.5 * sum;
      D = std::max(D, k / a.capacity);
    }
  }
  if (std::isfinite(D) && D > 0) out = dx * dx / (4 * D);
  return out;
}

/// The field whose explicit step governs a stage, its limit, and whether the limit refuses a
/// larger stage dt (a limit that does not bind only picks the step).
struct Governing {
  std::optional<double> limit;
  std::string governed;
  bool binds = true;
};

Governing governing_limit(const Scene& scene, const Stage& st, const TimeStepLimits& lim) {
  // Heat limits the stage's step only where its explicit update runs every `every` steps
  // with the time those steps advance ([heat] dt absent); then the step is at most
  // limit / every. Otherwise (implicit, steady, a [heat] dt) heat sets the step only when
  // no other physics does. A [heat] dt above the explicit limit is refused below.
  const ExplicitUpdate heat =
      explicit_update("heat", "", scene.physics.heat, scene.heat, lim.heat, scene, st, st.heat_dt);
  const bool heat_binds = scene.heat.method == DiffusionMethod::explicit_euler && !heat.dt;
  std::optional<double> heat_step;
  if (lim.heat) heat_step = *lim.heat / static_cast<double>(heat_binds ? heat.every : 1);
  const std::optional<double> heat_binding = heat_binds ? heat_step : std::nullopt;
  // Seepage likewise ([seepage] method, dt, every; the stage's seepage_dt).
  const ExplicitUpdate seep = explicit_update("seepage", "", scene.physics.seepage, scene.seepage,
                                              lim.seepage, scene, st, st.seepage_dt);
  const bool seep_binds = scene.seepage.method == DiffusionMethod::explicit_euler && !seep.dt;
  std::optional<double> seep_step;
  if (lim.seepage) seep_step = *lim.seepage / static_cast<double>(seep_binds ? seep.every : 1);
  const std::optional<double> seep_binding = seep_binds ? seep_step : std::nullopt;
  // The field whose explicit step governs this stage.
  Governing out;
  std::optional<double>& limit = out.limit;
  std::string& governed = out.governed;
  auto consider = [&](const std::optional<double>& l, const char* name) {
    if (l && (!limit || *l < *limit)) {
      limit = l;
      governed = name;
    }
  };
  switch (st.kind) {
    case StageKind::geostatic:
    case StageKind::excavation:
    case StageKind::loading:
      consider(lim.mechanics, "mechanics");
      if (!limit) {
        consider(seep_step, "seepage");
        consider(heat_step, "heat");
      }
      break;
    case StageKind::steady_flow:
      consider(seep_binding, "seepage");
      if (!limit) consider(heat_step, "heat");
      break;
    case StageKind::transient:
      consider(lim.mechanics, "mechanics");
      consider(seep_binding, "seepage");
      consider(heat_binding, "heat");
      break;
  }
  if (!limit && seep_step && !seep_binding &&
      (st.kind == StageKind::transient || st.kind == StageKind::steady_flow)) {
    limit = seep_step;
    governed = "seepage";
  }
  // A heat limit that does not bind (implicit, steady, a [heat] dt) only picks the step of
  // a stage no other physics sets; it never refuses the stage's dt.
  if (!limit && heat_step && !heat_binding && st.kind == StageKind::transient) {
    limit = heat_step;
    governed = "heat";
  }
  if (!heat_binds && governed == "heat") out.binds = false;
  if (!seep_binds && governed == "seepage") out.binds = false;
  return out;
}

/// The stage's steps and its last step's dt: from its duration (at most `steps` of them when
/// both are given), else its steps of plan.dt.
void set_steps(const Stage& st, StagePlan& plan) {
  plan.last_dt = plan.dt;
  if (st.duration) {
    const double n = std::ceil(*st.duration / plan.dt * (1 - 1e-12));
    plan.steps = std::max<std::int64_t>(1, static_cast<std::int64_t>(n));
    plan.last_dt = *st.duration - static_cast<double>(plan.steps - 1) * plan.dt;
    if (st.steps > 0 && st.steps < plan.steps) {
      plan.steps = st.steps;
      plan.last_dt = plan.dt;
    }
  } else {
    plan.steps = st.steps;
  }
}

}  // namespace

TimeStepLimits stable_limits(const Scene& scene) {
  TimeStepLimits lim;
  if (scene.materials.empty()) return lim;
  const double dx = scene.discretisation.spacing;
  const Physics run = running_physics(scene);  // a field that does not run limits nothing
  std::vector<Diffusive> seep, heat;  // per material
  // The most restrictive material governs.
  for (const Material& m : scene.materials) {
    auto take = [](std::optional<double>& slot, double v) {
      if (std::isfinite(v) && v > 0) slot = slot ? std::min(*slot, v) : v;
    };
    if (run.mechanics && m[Prop::youngs_modulus] && m[Prop::poisson_ratio] &&
        m[Prop::density]) {
      const double c = std::sqrt(wave_modulus(scene, m) / *m[Prop::density]);
      lim.wave_speed = std::max(lim.wave_speed, c);
      take(lim.mechanics, dx / c);
    }
    if (run.seepage) seep.push_back(seepage_diffusive(scene, m));
    if (run.heat) heat.push_back(heat_diffusive(scene, m));
  }
  lim.seepage = diffusion_limit(seep, scene.seepage.link_mean, dx);
  lim.heat = diffusion_limit(heat, scene.heat.link_mean, dx);
  return lim;
}

StagePlan plan_stage(const Scene& scene, std::size_t index) {
  const Stage& st = scene.stages.at(index);
  const TimeStepLimits lim = stable_limits(scene);
  const std::string key = "stage[" + std::to_string(index) + "].dt";

  const Governing g = governing_limit(scene, st, lim);
  const std::optional<double>& limit = g.limit;
  const std::string& governed = g.governed;
  const Physics run = running_physics(scene);
  const ExplicitUpdate heat_update = explicit_update(
      "heat", "dx^2/(4a)", run.heat, scene.heat, lim.heat, scene, st, st.heat_dt);
  const ExplicitUpdate seep_update =
      explicit_update("seepage", "dx^2/(4 D_h)", run.seepage, scene.seepage, lim.seepage,
                      scene, st, st.seepage_dt);
  refuse_explicit_dt(scene, st, seep_update);
  refuse_explicit_dt(scene, st, heat_update);

  StagePlan plan;
  if (st.dt) {
    plan.dt = *st.dt;
    plan.governed_by = "scene dt";
    if (limit && g.binds && *st.dt > *limit) {
      if (!st.reduce_dt) {
        throw SceneError(scene.source_path, st.where.line, key,
                         "dt = " + seconds(*st.dt) + ", above the stable " + governed +
                             " limit " + seconds(*limit),
                         "dt <= " + seconds(*limit) + ", or reduce_dt = true to use the limit");
      }
      plan.dt = st.cfl * *limit;
      plan.governed_by = governed + " (reduced)";
    }
  } else if (limit) {
    plan.dt = st.cfl * *limit;
    plan.governed_by = governed;
  } else if (stage_physics(scene, index) == 0 && stage_physics(scene.physics, st.kind) != 0) {
    // Nothing of this stage runs though [physics] turns its fields on (a steady_flow stage
    // whose seepage and heat nothing reads, running_physics): its duration passes in one
    // step, which runs only the clock.
    plan.dt = st.duration.value_or(0.0);
    plan.governed_by = "nothing of the stage runs";
    plan.steps = st.duration ? 1 : 0;
    plan.last_dt = plan.dt;
    return plan;
  } else {
    throw SceneError(scene.source_path, st.where.line, key, "no dt, and no physics of this stage sets a stable step",
                     "a time step dt > 0 (s)");
  }

  refuse_explicit_every(scene, st, plan.dt, heat_update);
  refuse_explicit_every(scene, st, plan.dt, seep_update);
  set_steps(st, plan);
  return plan;
}

}  // namespace htmsph
