#pragma once
// A stage's kinematic constraints and external loads on the rock ([[boundary]] conditions
// of the mechanics: displacement, velocity, normal displacement, normal pressure and
// traction), and the outward normal of a region that they and the surface terms use.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"

namespace htmsph {

class StateRecord;

/// A kinematic constraint on one particle: the component of u (or v) along n is held.
struct Constraint {
  std::uint32_t particle = 0;
  double nx = 0, ny = 0;   // unit direction
  double value = 0;        // m (displacement) or m/s (velocity)
  bool velocity = false;   // prescribed velocity (u advances with it) instead of displacement
};

/// The outward unit normal of the rock at particle (x, y) of `region`: an outer side's
/// normal (radial on a disc's quarter-arcs), or for a hole wall (`hole` non-null) minus the
/// gradient of the distance to the outline. {0, 0} for a region without a normal.
std::array<double, 2> region_normal(const Scene& scene, const std::string& region,
                                    const Hole* hole, double x, double y);

class StageConditions {
 public:
  /// The constraints and loads of stage `s` replace the current ones. `opened`: the holes
  /// excavated so far; with `opened_walls_only` loads on the walls of holes not yet open are
  /// left out (for the balance). Throws SceneError for a normal or traction condition on a
  /// region without a normal or length.
  void set(const Scene& scene, const SimState& state, std::size_t s,
           std::span<const std::string> opened, bool opened_walls_only);

  /// The held velocity components: prescribed ones to their value, held displacements to 0.
  void apply_velocities(Particles& P) const;
  /// The held displacement components to their value (velocity constraints are left: u
  /// advances with the prescribed velocity).
  void apply_displacements(Particles& P) const;
  /// f += the stage's loads (N).
  void add_loads(std::span<double> fx, std::span<double> fy) const;
  /// `power` plus f . v of each load in turn, minus (f . n)(v . n) of each prescribed
  /// velocity's reaction (W): the external power of the conditions, added in the order the
  /// energy balance has always summed it.
  [[nodiscard]] double add_power(const Particles& P, double power) const;
  /// `unbalanced` minus (f . n)^2 of each constraint in turn (N^2): the constraints carry
  /// that part of the force, which the residual leaves out.
  [[nodiscard]] double remove_constrained(const Particles& P, double unbalanced) const;

  [[nodiscard]] const std::vector<Constraint>& constraints() const { return constraints_; }

  /// Checkpoints (keys of the mechanics section, docs/CHECKPOINT.md).
  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  std::vector<Constraint> constraints_;
  std::vector<std::uint32_t> load_particle_;  // external loads of the stage
  std::vector<double> load_x_, load_y_;       // N
};

}  // namespace htmsph
