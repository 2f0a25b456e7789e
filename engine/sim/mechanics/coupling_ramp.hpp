#pragma once
// The coupling ramp of a stage ([[stage]] coupling_ramp_steps, docs/MECHANICS.md): the
// temperature and pore pressure the stress reads move linearly, over the stage's first
// steps, from those the rock was last in equilibrium with (the end of the latest stage that
// moved it, or the start) to the current fields. A cooling or a drawdown computed by a
// steady_flow stage then loads the rock quasi-statically, as relief_steps does for an
// excavation, and the failure criteria never see the constrained stress of a load change
// applied in one step (about 3 K beta |dT| at a cooled wall, where the relaxed hoop stress
// is E beta |dT| / (1 - nu)).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/sim/sim_state.hpp"

namespace htmsph {

class StateRecord;

class CouplingRamp {
 public:
  CouplingRamp() = default;
  /// On when a stage of the scene ramps and the state holds T or p; remembers them now.
  CouplingRamp(const Scene& scene, const Particles& P);
  /// The rock is in equilibrium with the fields now (the end of a stage that moved it).
  void remember(const Particles& P);
  /// A stage begins that ramps over `steps` steps (0: the fields act at once).
  void start(std::int64_t steps);
  [[nodiscard]] std::int64_t steps() const { return steps_; }
  /// Whether the stress at stage step `taken` (steps taken so far) reads ramped fields.
  [[nodiscard]] bool acting(std::int64_t taken) const { return on_ && taken < steps_; }
  /// The ramped fields of rows [b, e) at stage step `taken` (< steps()): from + w (now -
  /// from) with w = taken / steps.
  void blend(const Particles& P, std::int64_t taken, std::size_t b, std::size_t e);
  /// The fields the stress reads at stage step `taken`: the ramped ones while acting (after
  /// blend), the state's otherwise.
  [[nodiscard]] std::span<const double> T(const Particles& P, std::int64_t taken) const;
  [[nodiscard]] std::span<const double> p(const Particles& P, std::int64_t taken) const;

  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  bool on_ = false;
  std::int64_t steps_ = 0;
  std::vector<double> T_from_, p_from_;  // the fields of the latest equilibrium
  std::vector<double> T_, p_;            // the ramped fields of the current step
};

}  // namespace htmsph
