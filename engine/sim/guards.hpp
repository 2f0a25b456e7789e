#pragma once
// Stability guards (docs/CHECKPOINT.md, "Stability guards"): checks after a step that stop a
// diverging run with a RunError naming the step, particle (id and reference position), field,
// value and the likely cause, before it writes a frame of it.
//   every step         finite u, v, p and T of the particles in the rock (det F > 0 and a
//                      finite stress are checked inside the stress node, where F is made)
//   every [guards]     T above absolute zero and within [guards] temperature, p within
//   every steps        [guards] pore_pressure; in stages that move the rock, the mechanical
//                      energy (kinetic + strain) against its growth: more than
//                      energy_factor times the stage's largest earlier value and the work
//                      put in since the stage began; and against
//                      the work done on the rock since the stage began (loads, gravity,
//                      balance and relief forces, prescribed velocities, pore pressure and
//                      temperature changes acting on the strain): the energy may not exceed
//                      it by more than energy_balance times the energies' scale
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

class StabilityGuard {
 public:
  /// `constants` per material (empty without mechanics) scale the energy's noise floor;
  /// `coupling_stress` is the mechanics' b per particle as its latest stress used it (empty
  /// when uncoupled; engine/sim/mechanics/mechanics_model.hpp), which the stored energy takes.
  StabilityGuard(const Scene& scene, const SimState& state,
                 std::vector<ElasticConstants> constants,
                 const std::vector<double>* coupling_stress = nullptr);

  /// A new stage (after the mechanics began it: its excavation and constraints are in the
  /// state): the energy history starts again, from the energy now; `work` and
  /// `coupling_work` are the mechanics' counters now (MechanicsStats), the balance's zero.
  void begin_stage(std::size_t stage, double work = 0, double coupling_work = 0);
  /// After every step. Throws RunError.
  void check_step(std::int64_t step) const;
  /// Whether the interval checks are due after this step.
  [[nodiscard]] bool interval_due(std::int64_t step) const {
    return step % scene_.guards.every == 0;
  }
  /// The interval checks; `kinetic` is the mechanics' kinetic energy (J), `work` and
  /// `coupling_work` its counters (MechanicsStats, J), `moves` whether the stage moves the
  /// rock. Throws RunError.
  void check_interval(std::int64_t step, bool moves, double kinetic, double work = 0,
                      double coupling_work = 0);

  /// Strain energy sum 1/2 V (sigma - sigma0) : eps, eps = sym(F) - I (J).
  [[nodiscard]] double strain_energy() const;
  /// The stored energy of the balance, sum V [S0 : E + lambda/2 tr(E)^2 + mu E : E - b tr E]
  /// with E = (F^T F - I) / 2 and b = alpha (p - p0) + 3 K beta (T - T0) (J): the potential
  /// whose F-derivative is the first Piola stress of the Green-Lagrange model (and, to second
  /// order in the strain, of the Euler-Almansi one).
  [[nodiscard]] double stored_energy() const;
  /// The kinetic energy sum m v^2 / 2 over the rock (J).
  [[nodiscard]] double kinetic_energy() const;
  /// The stage's energy at its start (J).
  [[nodiscard]] double stage_energy() const { return energy0_; }
  /// The balance's relative excess (energy growth - work) / scale: the largest of the run
  /// (from its start or resume), the latest; and how many balance checks ran.
  [[nodiscard]] double excess_max() const { return balance_checks_ > 0 ? excess_max_ : 0.0; }
  [[nodiscard]] double excess_last() const { return excess_last_; }
  [[nodiscard]] std::int64_t balance_checks() const { return balance_checks_; }
  /// Whether a balance check ran in this run, before a resume included (excess_last holds).
  [[nodiscard]] bool has_excess() const { return has_last_; }

  /// For checkpoints.
  [[nodiscard]] std::vector<double> save() const;
  /// `work`, `coupling_work`: the resumed mechanics' counters (for a checkpoint without the
  /// balance's zero).
  void load(const std::vector<double>& v, double work = 0, double coupling_work = 0);

 private:
  /// The rock particle of the largest kinetic energy (the one a failed energy check names).
  [[nodiscard]] std::size_t fastest_particle() const;
  [[noreturn]] void fail(std::int64_t step, std::size_t i, const char* field, double value,
                         const std::string& cause) const;

  const Scene& scene_;
  const SimState& state_;
  std::vector<ElasticConstants> constants_;
  std::size_t stage_ = 0;
  double energy_max_ = 0;     // the stage's largest energy at an earlier check (J)
  double energy_floor_ = 0;   // below this the energy is noise (J)
  double checks_ = 0;         // interval checks in the stage
  double energy0_ = 0;        // kinetic + stored energy when the stage began (J)
  double work0_ = 0, coupling_work0_ = 0;  // the mechanics' counters then (J)
  const std::vector<double>* b_ = nullptr;  // the mechanics' coupling stress (Pa)
  // Reported only. The checkpoint keeps the latest excess (the frames' energy_excess) and
  // whether there was one; the largest and the count start again at a resume.
  double excess_max_ = -INFINITY, excess_last_ = 0;
  std::int64_t balance_checks_ = 0;
  bool has_last_ = false;
};

}  // namespace htmsph
