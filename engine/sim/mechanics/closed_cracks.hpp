#pragma once
// The contact of closed cracks ([fracture] contact, docs/FRACTURE.md): a broken link whose
// faces close again carries compression and friction (kernels/contact.hpp), with the
// tangential springs that hold a shear load at rest (Cundall-Strack) kept per link here.
#include <cstdint>
#include <span>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

class StateRecord;

class ClosedCrackContact {
 public:
  /// Off without [physics] fracture or [fracture] contact.
  ClosedCrackContact(const Scene& scene, std::size_t links);
  [[nodiscard]] bool on() const { return on_; }
  /// f += the contact forces of every closed link; `dt` > 0 advances the tangential springs
  /// by that step (once per step), 0 evaluates the current state.
  void add_forces(const SimState& state, std::span<const double> area,
                  std::span<const ElasticConstants> constants, double dt, std::span<double> fx,
                  std::span<double> fy);

  /// The springs, sparse: the links that hold one and their (s_x, s_y).
  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  bool on_ = false;
  double shear_stiffness_ = 0;   // k_t / k_n (0: the dashpot alone, no springs kept)
  std::vector<double> tan_phi_;  // per material, crack friction
  std::vector<double> slip_;     // (s_x, s_y) per link (m); empty without springs
};

}  // namespace htmsph
