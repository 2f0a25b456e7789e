#pragma once
// Stable explicit time steps per field and the step each stage runs with.
//   mechanics: dt <= dx / c_p,  c_p = sqrt(M / rho),  M = E (1 - nu) / ((1 + nu)(1 - 2 nu))
//              (the P-wave modulus, PAPER-NOTES on Eq. 27) + gamma E / 4 with the
//              zero-energy-mode control gamma ([mechanics] hourglass)
//   seepage:   dt <= dx^2 / (4 D_h),  D_h = kappa / (rho_w g n alpha_w)  (head form, Eqs. 38-40)
//              or k / (mu n alpha_w) from an intrinsic permeability
//   heat:      dt <= dx^2 / (4 a),    a = lambda / (rho c) or the thermal diffusivity
// The diffusion limits are the 2D five-point estimate; the SPH link Laplacian's measured
// limit is charted by the accuracy work (htmsph validate).
#include <cstdint>
#include <optional>
#include <string>

#include "engine/scene/scene.hpp"

namespace htmsph {

struct TimeStepLimits {
  std::optional<double> mechanics;  // s
  std::optional<double> seepage;    // s
  std::optional<double> heat;       // s
  double wave_speed = 0;            // c_p (m/s), 0 without mechanics
};

TimeStepLimits stable_limits(const Scene& scene);

struct StagePlan {
  double dt = 0;              // s
  std::int64_t steps = 0;     // steps the stage takes (an upper bound when a stop rule ends it)
  double last_dt = 0;         // the final step, trimmed so that the stage ends at `duration`
  std::string governed_by;    // "mechanics", "seepage", "heat" or "scene dt"
};

/// The step and step count of stage `index`. Throws SceneError (naming the stage's file and
/// line) when the scene's dt is above the stable limit and reduce_dt is off, or when no
/// physics sets a step and the stage gives no dt.
StagePlan plan_stage(const Scene& scene, std::size_t index);

}  // namespace htmsph
