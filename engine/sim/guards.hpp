#pragma once
// Stability guards (docs/CHECKPOINT.md, "Stability guards"): checks after a step that stop a
// diverging run with a RunError naming the step, particle (id and reference position), field,
// value and the likely cause, before it writes a frame of it.
//   every step         finite u, v, p and T of the particles in the rock (det F > 0 and a
//                      finite stress are checked inside the stress node, where F is made)
//   every [guards]     T above absolute zero and within [guards] temperature, p within
//   every steps        [guards] pore_pressure; in stages that move the rock, the mechanical
//                      energy (kinetic + strain) against its growth: more than
//                      energy_factor times the stage's largest earlier value
#include <cstdint>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

class StabilityGuard {
 public:
  /// `constants` per material (empty without mechanics) scale the energy's noise floor.
  StabilityGuard(const Scene& scene, const SimState& state,
                 std::vector<ElasticConstants> constants);

  /// A new stage: the energy history starts again.
  void begin_stage(std::size_t stage);
  /// After every step. Throws RunError.
  void check_step(std::int64_t step) const;
  /// Whether the interval checks are due after this step.
  [[nodiscard]] bool interval_due(std::int64_t step) const {
    return step % scene_.guards.every == 0;
  }
  /// The interval checks; `kinetic_energy` is the mechanics' (J), `moves` whether the stage
  /// moves the rock. Throws RunError.
  void check_interval(std::int64_t step, bool moves, double kinetic_energy);

  /// Strain energy sum 1/2 V (sigma - sigma0) : eps, eps = sym(F) - I (J).
  [[nodiscard]] double strain_energy() const;

  /// For checkpoints.
  [[nodiscard]] std::vector<double> save() const;
  void load(const std::vector<double>& v);

 private:
  [[noreturn]] void fail(std::int64_t step, std::size_t i, const char* field, double value,
                         const std::string& cause) const;

  const Scene& scene_;
  const SimState& state_;
  std::vector<ElasticConstants> constants_;
  std::size_t stage_ = 0;
  double energy_max_ = 0;     // the stage's largest energy at an earlier check (J)
  double energy_floor_ = 0;   // below this the energy is noise (J)
  double checks_ = 0;         // interval checks in the stage
};

}  // namespace htmsph
