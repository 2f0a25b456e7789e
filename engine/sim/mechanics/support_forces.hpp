#pragma once
// Two constant forces that hold the rock where the scene starts it (docs/MECHANICS.md):
//   - the balance of the initial state: minus the residual of the prestress under the
//     stage's loads, so that the discrete prestress is an equilibrium; dropped for good on
//     a particle whose damage changes (it no longer has the neighbourhood it balanced);
//   - the relief of an excavation: the force the removed rock exerted on the rest, kept as
//     a load and relaxed linearly over the stage's first relief_steps steps.
#include <cstdint>
#include <span>
#include <vector>

#include "engine/sim/sim_state.hpp"

namespace htmsph {

class StateRecord;

class BalanceForce {
 public:
  /// The balance becomes minus the force of the active particles now (zero elsewhere); the
  /// damage now is what a later release compares with (empty: no release).
  void set(const Particles& P);
  void clear();
  [[nodiscard]] bool empty() const { return x_.empty(); }
  /// f += the balance, row range [b, e); a particle whose damage differs from that at set()
  /// loses its balance for good.
  void add(Particles& P, std::size_t b, std::size_t e);
  [[nodiscard]] double x(std::size_t i) const { return x_[i]; }
  [[nodiscard]] double y(std::size_t i) const { return y_[i]; }

  bool pending = false;  // to be computed when the next moving stage begins

  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  std::vector<double> x_, y_;  // N, constant (empty: no balance)
  std::vector<double> damage_;  // D when set (empty without fracture)
};

class ExcavationRelief {
 public:
  /// The relief of an excavation: before - after, the forces of the active particles
  /// before and after the holes opened, relaxed over `steps` steps.
  void set(const Particles& P, std::span<const double> before_x,
           std::span<const double> before_y, std::int64_t steps);
  void clear();
  /// The weight at stage step `taken`: 1 - taken / steps while taken < steps, else 0; also
  /// kept as the weight of the latest forces (for the external power).
  double weigh(std::int64_t taken);
  /// f += w relief over the row range [b, e).
  void add(Particles& P, double w, std::size_t b, std::size_t e) const;
  [[nodiscard]] bool acting() const { return !x_.empty() && weight_ != 0; }
  [[nodiscard]] double weight() const { return weight_; }
  [[nodiscard]] std::int64_t steps() const { return steps_; }
  [[nodiscard]] double x(std::size_t i) const { return x_[i]; }
  [[nodiscard]] double y(std::size_t i) const { return y_[i]; }

  void save(StateRecord& out) const;
  /// The weight is part of the mechanics stats record; `weight` restores it.
  void load(const StateRecord& in, double weight);

 private:
  std::vector<double> x_, y_;  // N
  std::int64_t steps_ = 0;
  double weight_ = 0;
};

}  // namespace htmsph
