#include "engine/sim/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/scene/load.hpp"
#include "engine/sim/active_coupling.hpp"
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

/// A material's diffusion coefficient and capacity, for the explicit limit.
struct Diffusive {
  double conductivity;  // seepage: k (m^2/(Pa s)); heat: lambda (W/(m K))
  double capacity;      // seepage: S (1/Pa); heat: rho c (J/(m^3 K))
};

Diffusive seepage_diffusive(const Material& m, bool fracture) {
  const double storage = storage_coefficient(m);  // 1/Pa
  double k = 0;  // kappa / (rho_w g) or permeability / mu (m^2/(Pa s)): D_h = k / S
  if (m[Prop::hydraulic_conductivity]) {
    k = *m[Prop::hydraulic_conductivity] / (m[Prop::water_density].value_or(1000.0) * g_standard);
  } else if (m[Prop::permeability]) {
    k = *m[Prop::permeability] / m[Prop::water_viscosity].value_or(1.0e-3);
  }
  // With fracture on, damaged particles and broken links take the damage-domain
  // conductivity (engine/sim/seepage.hpp): the larger of the two governs.
  if (fracture && m[Prop::damaged_hydraulic_conductivity]) {
    k = std::max(k, *m[Prop::damaged_hydraulic_conductivity] /
                        (m[Prop::water_density].value_or(1000.0) * g_standard));
  }
  return {k, storage};
}

Diffusive heat_diffusive(const Material& m, bool fracture) {
  // The mixture properties (engine/sim/thermal.hpp), as the heat kernel uses them.
  const HeatMixture h = heat_mixture(m);
  double lambda = h.conductivity;
  // With fracture on, damaged particles conduct damaged_thermal_conductivity (Eq. 8).
  if (fracture && m[Prop::damaged_thermal_conductivity]) {
    lambda = std::max(lambda, *m[Prop::damaged_thermal_conductivity]);
  }
  return {lambda, h.rho_c};
}

/// A diffusing field (heat, seepage) as the stage's step sees it. Its explicit update binds
/// the stage's step only where it runs every `every` steps with the time those steps advance
/// (no [table] dt); then the step is at most limit / every. Otherwise (implicit, steady, a
/// [table] dt) the field sets the step only when no other physics does.
struct DiffusionLimit {
  const DiffusionOptions& options;
  bool on;                       // the physics runs
  std::optional<double> limit;   // its explicit limit dx^2 / (4 D) (s)
  const char* name;              // "heat", "seepage": its table and the messages
  const char* formula;           // the limit as the messages write it
  bool binds = false;            // explicit without a dt
  std::optional<double> step;    // the stage's step it allows
  std::optional<double> binding; // step, where it binds

  DiffusionLimit(const DiffusionOptions& o, bool physics_on, std::optional<double> l,
                 const char* field, const char* text)
      : options(o), on(physics_on), limit(l), name(field), formula(text) {
    binds = o.method == DiffusionMethod::explicit_euler && !o.dt;
    if (limit) step = *limit / static_cast<double>(binds ? o.every : 1);
    if (binds) binding = step;
  }
  [[nodiscard]] bool explicit_in(const Stage& st) const {
    return on && options.method == DiffusionMethod::explicit_euler && limit &&
           st.kind != StageKind::geostatic;
  }
};

/// A [heat] / [seepage] dt above the explicit limit is refused (key heat.dt, seepage.dt).
void refuse_explicit_dt(const Scene& scene, const Stage& st, const DiffusionLimit& f) {
  const DiffusionOptions& o = f.options;
  if (!f.explicit_in(st) || !o.dt || !(*o.dt > *f.limit)) return;
  throw SceneError(scene.source_path, o.where.line, std::string(f.name) + ".dt",
                   "dt = " + seconds(*o.dt) + " with method = \"explicit\", above the stable " +
                       f.name + " limit " + f.formula + " = " + seconds(*f.limit),
                   "dt <= " + seconds(*f.limit) + ", or method = \"implicit\" or \"steady\"");
}

/// Without a dt, every x the stage's step above the explicit limit is refused (key
/// heat.every, seepage.every).
void refuse_explicit_every(const Scene& scene, const Stage& st, double dt,
                           const DiffusionLimit& f) {
  const DiffusionOptions& o = f.options;
  const double field_dt = static_cast<double>(o.every) * dt;
  if (!f.explicit_in(st) || o.dt || !(field_dt > *f.limit * (1 + 1e-12))) return;
  throw SceneError(scene.source_path, o.where.line, std::string(f.name) + ".every",
                   "every = " + std::to_string(o.every) + " steps of " + seconds(dt) +
                       " (stage '" + st.name + "'): a " + f.name + " dt of " +
                       seconds(field_dt) + " with method = \"explicit\", above the stable " +
                       f.name + " limit " + f.formula + " = " + seconds(*f.limit),
                   "every x the stage's step <= " + seconds(*f.limit) + ", a [" + f.name +
                       "] dt within it, or method = \"implicit\" or \"steady\"");
}

/// The field whose explicit step governs a stage, its limit, and whether the limit binds
/// the stage's own dt (a diffusion limit that does not bind only picks a step).
struct Governing {
  std::optional<double> limit;
  std::string governed;
  bool binds = true;
};

Governing governing_limit(const Stage& st, const TimeStepLimits& lim, const DiffusionLimit& heat,
                          const DiffusionLimit& seep) {
  const std::optional<double>& heat_step = heat.step;
  const std::optional<double>& heat_binding = heat.binding;
  const std::optional<double>& seep_step = seep.step;
  const std::optional<double>& seep_binding = seep.binding;
  Governing g;
  std::optional<double>& limit = g.limit;
  std::string& governed = g.governed;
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
  if (!heat.binds && governed == "heat") g.binds = false;
  if (!seep.binds && governed == "seepage") g.binds = false;
  return g;
}

}  // namespace

TimeStepLimits stable_limits(const Scene& scene) {
  TimeStepLimits lim;
  if (scene.materials.empty()) return lim;
  const double dx = scene.discretisation.spacing;
  std::vector<Diffusive> seep, heat;  // per material
  // The most restrictive material governs.
  for (const Material& m : scene.materials) {
    auto take = [](std::optional<double>& slot, double v) {
      if (std::isfinite(v) && v > 0) slot = slot ? std::min(*slot, v) : v;
    };
    if (scene.physics.mechanics && m[Prop::youngs_modulus] && m[Prop::poisson_ratio] &&
        m[Prop::density]) {
      const double E = *m[Prop::youngs_modulus], nu = *m[Prop::poisson_ratio];
      // The zero-energy-mode control stiffens the links: it raises the effective modulus by
      // about gamma E / 4 (its pair spring is 3/16 of the contact calibration in
      // kernels/momentum.hpp; 1/4 matches where runs went unstable: Kirsch at gamma = 15,
      // cfl 0.5 inverted, gamma = 10 did not).
      double M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) +
                 0.25 * scene.mechanics.hourglass * E;
      // With both Biot terms on and a transient seepage update every step, the pore
      // pressure answers the strain at once: the undrained modulus M + alpha^2 M_B
      // (1/M_B = n alpha_w + (alpha - n) / K_s, docs/SEEPAGE.md) governs the waves.
      const ActiveCoupling cp = active_coupling(scene);
      const double storage = storage_coefficient(m);
      if (cp.biot_stress && cp.strain_storage && scene.seepage.method != DiffusionMethod::steady &&
          storage > 0) {
        const double alpha = m[Prop::biot_coefficient].value_or(1.0);
        M += alpha * alpha / storage;
      }
      const double c = std::sqrt(M / *m[Prop::density]);
      lim.wave_speed = std::max(lim.wave_speed, c);
      take(lim.mechanics, dx / c);
    }
    if (scene.physics.seepage) seep.push_back(seepage_diffusive(m, scene.physics.fracture));
    if (scene.physics.heat) heat.push_back(heat_diffusive(m, scene.physics.fracture));
  }
  // The explicit diffusion limit dx^2 / (4 D). A link between materials a and b carries
  // the link mean of their conductivities into a's capacity, so D is the largest
  // mean(k_a, k_b) / c_a over every ordered pair, not only each material's own k_a / c_a:
  // a permeable, porous layer next to tight rock of the same D_h puts about half the
  // layer's kappa on the tight rock's small storage (validate --stability,
  // storage_contrast_*: unstable at 0.21 of the single-material limit before this).
  // Pairs of materials that never meet make the bound conservative, never unsafe.
  auto diffusion_limit = [&](const std::vector<Diffusive>& v, LinkMean mean) {
    std::optional<double> out;
    double D = 0;
    for (const Diffusive& a : v) {
      if (!(a.capacity > 0)) continue;
      for (const Diffusive& b : v) {
        const double k = link_conductivity(mean, a.conductivity, b.conductivity);
        D = std::max(D, k / a.capacity);
      }
    }
    if (std::isfinite(D) && D > 0) out = dx * dx / (4 * D);
    return out;
  };
  lim.seepage = diffusion_limit(seep, scene.seepage.link_mean);
  lim.heat = diffusion_limit(heat, scene.heat.link_mean);
  return lim;
}

StagePlan plan_stage(const Scene& scene, std::size_t index) {
  const Stage& st = scene.stages.at(index);
  const TimeStepLimits lim = stable_limits(scene);
  const std::string key = "stage[" + std::to_string(index) + "].dt";

  // A [heat] / [seepage] dt above the explicit limit is refused below.
  const DiffusionLimit heat(scene.heat, scene.physics.heat, lim.heat, "heat", "dx^2/(4a)");
  const DiffusionLimit seep(scene.seepage, scene.physics.seepage, lim.seepage, "seepage",
                            "dx^2/(4 D_h)");
  const Governing g = governing_limit(st, lim, heat, seep);
  const std::optional<double>& limit = g.limit;
  const std::string& governed = g.governed;
  const bool binds = g.binds;
  refuse_explicit_dt(scene, st, seep);
  refuse_explicit_dt(scene, st, heat);

  StagePlan plan;
  if (st.dt) {
    plan.dt = *st.dt;
    plan.governed_by = "scene dt";
    if (limit && binds && *st.dt > *limit) {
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
  } else {
    throw SceneError(scene.source_path, st.where.line, key, "no dt, and no physics of this stage sets a stable step",
                     "a time step dt > 0 (s)");
  }

  refuse_explicit_every(scene, st, plan.dt, heat);
  refuse_explicit_every(scene, st, plan.dt, seep);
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
  return plan;
}

}  // namespace htmsph
