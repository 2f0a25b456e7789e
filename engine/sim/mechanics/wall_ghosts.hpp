#pragma once
// A clamp held at the wall ([[boundary]] displacement_x and displacement_y with at = "wall" on
// a [[region]] box of held particles): the held particles linked to the rock stand beyond
// the wall as ghosts, each the mirror image of a rock particle across the box side nearest
// it, carrying the odd image of its displacement and velocity, u_g = 2 u0 - u_m, so that u
// takes the held value u0 on the wall itself rather than over the held particles' rows. A
// rock row next to the wall then sees a displacement field that continues smoothly (linear
// fields exactly) instead of one that stops at the held rows.
//
// The scheme stays variational: the energy is the rock's, sum of V W(F) over the rock
// particles alone, whose F read the ghosts' images. So a ghost has no stress of its own in
// the pair force (P_g = 0, F_g = I: the clamp is rigid) and the force the pair force puts on
// a ghost, the derivative of the rock's energy by the ghost's displacement, goes to its
// mirror with the image's sign (f_m -= f_g); velocity Verlet then keeps the rock's energy.
// The ghosts' own u, v stay held (the state shows the clamp at rest).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"

namespace htmsph {

class WallGhosts {
 public:
  /// The ghosts of stage `s` replace the current ones. Throws SceneError naming the boundary
  /// for a clamp at the wall the scene cannot carry: one component only, fracture or the
  /// consistent surface in the scene, or a held particle linked to the rock with no rock
  /// particle at its image (the box's sides must lie midway between particle rows).
  void set(const Scene& scene, const SimState& state, std::size_t s);
  [[nodiscard]] bool on() const { return !clamped_.empty(); }
  [[nodiscard]] std::size_t size() const { return ghost_.size(); }
  [[nodiscard]] std::span<const std::uint32_t> ghosts() const { return ghost_; }
  [[nodiscard]] std::span<const std::uint32_t> mirrors() const { return mirror_; }

  /// u (and v) with each ghost's entries replaced by its mirror's image; the spans of P
  /// themselves when there are no ghosts. Valid until the next call.
  struct Kinematics {
    std::span<const double> ux, uy, vx, vy;
  };
  Kinematics images(const Particles& P);
  /// F = I at every particle of the clamps (after the deformation kernel): a clamp does not
  /// deform (those beyond the rock's reach read the ghosts' images otherwise).
  void rigid(Particles& P) const;
  /// P = 0 at every particle of the clamps (after the stress kernel): no energy of their own.
  void unload(Particles& P) const;
  /// f_m -= f_g for each ghost and its mirror, then f_g = 0 (after the pair force).
  void fold(std::span<double> fx, std::span<double> fy) const;

 private:
  std::vector<std::uint32_t> ghost_, mirror_;
  std::vector<std::uint32_t> clamped_;     // every particle of the clamps, the ghosts among them
  std::vector<double> value_x_, value_y_;  // u0 (m)
  std::vector<double> ux_, uy_, vx_, vy_;  // the images' copies
};

}  // namespace htmsph
