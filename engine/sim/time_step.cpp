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

}  // namespace

TimeStepLimits stable_limits(const Scene& scene) {
  TimeStepLimits lim;
  if (scene.materials.empty()) return lim;
  const double dx = scene.discretisation.spacing;
  struct Diffusive {
    double conductivity;  // seepage: k (m^2/(Pa s)); heat: lambda (W/(m K))
    double capacity;      // seepage: S (1/Pa); heat: rho c (J/(m^3 K))
  };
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
    if (scene.physics.seepage) {
      const double storage = storage_coefficient(m);  // 1/Pa
      double k = 0;  // kappa / (rho_w g) or permeability / mu (m^2/(Pa s)): D_h = k / S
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
      seep.push_back({k, storage});
    }
    if (scene.physics.heat) {
      // The mixture properties (engine/sim/thermal.hpp), as the heat kernel uses them.
      const HeatMixture h = heat_mixture(m);
      double lambda = h.conductivity;
      // With fracture on, damaged particles conduct damaged_thermal_conductivity (Eq. 8).
      if (scene.physics.fracture && m[Prop::damaged_thermal_conductivity]) {
        lambda = std::max(lambda, *m[Prop::damaged_thermal_conductivity]);
      }
      heat.push_back({lambda, h.rho_c});
    }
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

  // Heat limits the stage's step only where its explicit update runs every `every` steps
  // with the time those steps advance ([heat] dt absent); then the step is at most
  // limit / every. Otherwise (implicit, steady, a [heat] dt) heat sets the step only when
  // no other physics does. A [heat] dt above the explicit limit is refused below.
  const HeatOptions& heat = scene.heat;
  const bool heat_binds = heat.method == DiffusionMethod::explicit_euler && !heat.dt;
  std::optional<double> heat_step;
  if (lim.heat) heat_step = *lim.heat / static_cast<double>(heat_binds ? heat.every : 1);
  const std::optional<double> heat_binding = heat_binds ? heat_step : std::nullopt;
  // Seepage likewise ([seepage] method, dt, every).
  const SeepageOptions& seep = scene.seepage;
  const bool seep_binds = seep.method == DiffusionMethod::explicit_euler && !seep.dt;
  std::optional<double> seep_step;
  if (lim.seepage) seep_step = *lim.seepage / static_cast<double>(seep_binds ? seep.every : 1);
  const std::optional<double> seep_binding = seep_binds ? seep_step : std::nullopt;
  // The field whose explicit step governs this stage.
  std::optional<double> limit;
  std::string governed;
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
  bool binds = true;
  if (!limit && heat_step && !heat_binding && st.kind == StageKind::transient) {
    limit = heat_step;
    governed = "heat";
  }
  if (!heat_binds && governed == "heat") binds = false;
  if (!seep_binds && governed == "seepage") binds = false;
  if (scene.physics.seepage && seep.method == DiffusionMethod::explicit_euler && seep.dt &&
      lim.seepage && *seep.dt > *lim.seepage && st.kind != StageKind::geostatic) {
    throw SceneError(scene.source_path, seep.where.line, "seepage.dt",
                     "dt = " + seconds(*seep.dt) + " with method = \"explicit\", above the "
                     "stable seepage limit dx^2/(4 D_h) = " + seconds(*lim.seepage),
                     "dt <= " + seconds(*lim.seepage) +
                         ", or method = \"implicit\" or \"steady\"");
  }
  if (scene.physics.heat && heat.method == DiffusionMethod::explicit_euler && heat.dt && lim.heat &&
      *heat.dt > *lim.heat && st.kind != StageKind::geostatic) {
    throw SceneError(scene.source_path, heat.where.line, "heat.dt",
                     "dt = " + seconds(*heat.dt) + " with method = \"explicit\", above the "
                     "stable heat limit dx^2/(4a) = " + seconds(*lim.heat),
                     "dt <= " + seconds(*lim.heat) + ", or method = \"implicit\" or \"steady\"");
  }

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

  if (scene.physics.heat && heat.method == DiffusionMethod::explicit_euler && !heat.dt && lim.heat &&
      st.kind != StageKind::geostatic &&
      static_cast<double>(heat.every) * plan.dt > *lim.heat * (1 + 1e-12)) {
    throw SceneError(scene.source_path, heat.where.line, "heat.every",
                     "every = " + std::to_string(heat.every) + " steps of " + seconds(plan.dt) +
                         " (stage '" + st.name + "'): a heat dt of " +
                         seconds(static_cast<double>(heat.every) * plan.dt) +
                         " with method = \"explicit\", above the stable heat limit "
                         "dx^2/(4a) = " + seconds(*lim.heat),
                     "every x the stage's step <= " + seconds(*lim.heat) +
                         ", a [heat] dt within it, or method = \"implicit\" or \"steady\"");
  }
  if (scene.physics.seepage && seep.method == DiffusionMethod::explicit_euler && !seep.dt &&
      lim.seepage && st.kind != StageKind::geostatic &&
      static_cast<double>(seep.every) * plan.dt > *lim.seepage * (1 + 1e-12)) {
    throw SceneError(scene.source_path, seep.where.line, "seepage.every",
                     "every = " + std::to_string(seep.every) + " steps of " + seconds(plan.dt) +
                         " (stage '" + st.name + "'): a seepage dt of " +
                         seconds(static_cast<double>(seep.every) * plan.dt) +
                         " with method = \"explicit\", above the stable seepage limit "
                         "dx^2/(4 D_h) = " + seconds(*lim.seepage),
                     "every x the stage's step <= " + seconds(*lim.seepage) +
                         ", a [seepage] dt within it, or method = \"implicit\" or \"steady\"");
  }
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
