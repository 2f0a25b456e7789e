#pragma once
// The work the pore water and the heat do on the rock through the coupling stress
// b = alpha (p - p0) + 3 K beta (T - T0) (kernels/stress.hpp), for the energy balance of the
// stability guard (engine/sim/guards.hpp): the stored energy's coupling part is -b tr E, so
// a change of b at fixed F changes it by -tr E db, work done on the rock from outside.
#include <span>
#include <vector>

#include "engine/sim/sim_state.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

class StateRecord;

class CouplingWork {
 public:
  CouplingWork() = default;
  /// Follows b when a material couples to a field the state holds; b from the state's
  /// pore pressure and temperature as they start, tr E = 0 (F = I).
  CouplingWork(const Particles& P, std::span<const ElasticConstants> constants, double p0,
               double T0);
  [[nodiscard]] bool on() const { return !b_.empty(); }
  /// After a stress evaluation: the work of the change of b since the one before, at the
  /// mean of the two evaluations' tr E (the leapfrog's internal work over a step is the
  /// trapezoid of the forces of its two ends); b and tr E become this evaluation's.
  /// p and T: the fields the stress read (the state's, or a coupling ramp's).
  [[nodiscard]] double account(const Particles& P, std::span<const ElasticConstants> constants,
                               std::span<const double> p, std::span<const double> T);
  /// b per particle (Pa) of the latest stress evaluation; empty when off.
  [[nodiscard]] const std::vector<double>& coupling_stress() const { return b_; }

  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  double p0_ = 0, T0_ = 0;   // the reference pore pressure (Pa) and temperature (degC)
  std::vector<double> b_;    // Pa: b of the latest stress evaluation
  std::vector<double> trE_;  // tr E (Green-Lagrange) of it
};

}  // namespace htmsph
