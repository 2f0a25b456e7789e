#pragma once
// Virtual-link failure of a scene (the paper's Sect. 2.3): per-particle strengths (uniform,
// or Weibull-distributed from [heterogeneity]), the link-failure node body (criteria in
// kernels/link_failure.hpp), recorrection of the particles that lost links, damage, and
// the crack summary for the result file.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/io/checkpoint_file.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"

namespace htmsph {

struct FractureStats {
  std::int64_t broken = 0;   // pairs broken by tension or shear, all stages
  std::int64_t tension = 0;
  std::int64_t shear = 0;
  std::int64_t last_step_broken = 0;  // pairs broken in the latest step
  std::int64_t released = 0;  // pairs broken by the release of particles (all stages)
  std::int64_t released_particles = 0;
};

class FractureModel {
 public:
  FractureModel(const Scene& scene, SimState& state);

  /// The step's failure node: decide every intact pair; the rows that lost a link are kept
  /// for recorrect(). `p`: the pore pressure the stress read (its effective stress adds
  /// alpha p back); empty: the state's.
  void fail(std::int64_t step, std::span<const double> p = {});
  /// The node after it, for the rows that lost links this step: recompute their gradient
  /// correction (when [fracture] recorrect), release the particles whose remaining links no
  /// longer span the plane (when [fracture] release), update D.
  void recorrect(std::int64_t step);

  [[nodiscard]] const std::vector<double>& tensile() const { return tensile_; }
  [[nodiscard]] const std::vector<double>& cohesion() const { return cohesion_; }
  [[nodiscard]] const FractureStats& stats() const { return stats_; }
  /// The crack length one broken pair stands for (m): 1 / (pairs crossed per unit length
  /// of a straight line), from the reference rows (docs/FRACTURE.md).
  [[nodiscard]] double face_length() const { return face_length_; }

  /// The /links table: pairs, broken steps, modes, crack segments and summary.
  [[nodiscard]] LinkTable link_table() const;

  /// Checkpoints (docs/CHECKPOINT.md): the strengths (drawn once from the seed, saved so
  /// that a resumed run uses exactly them) and the counts. Link state lives in Links.
  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  const Scene& scene_;
  SimState& state_;
  std::vector<double> tensile_, cohesion_;  // per particle (Pa)
  std::vector<double> sin_phi_, cos_phi_;   // per material
  std::vector<double> area_;                // V / thickness
  std::vector<std::uint8_t> changed_;       // per row, scratch
  std::vector<std::uint32_t> rows_;         // the rows that lost a link this step (fail)
  std::vector<double> bounds_;  // per particle, interleaved t, s (scratch: failure_bounds)
  // [fracture] stress = "effective" with the Biot stress on: alpha per particle, and the
  // effective normal stresses sigma + alpha p (scratch; eff_zz_ with the out-of-plane
  // stress read); empty: the total stress.
  std::vector<double> biot_, eff_xx_, eff_yy_, eff_zz_;
  double face_length_ = 0;
  FractureStats stats_;

  /// The release (docs/FRACTURE.md, "Release"): the particles of `rows` flagged `weak`
  /// (their remaining links do not span the plane: recorrect_rows) that still have intact
  /// links lose them; their neighbours are recorrected, and the same is repeated for those
  /// until no recorrected row with intact links is singular. `rows` gains the rows whose
  /// links changed (sorted, unique at the end).
  void release(std::vector<std::uint32_t>& rows, const std::vector<std::uint8_t>& weak,
               std::int32_t step, const LinkOptions& options);
};

/// The Weibull histogram and crack orientation bins used in the link table.
inline constexpr int kOrientationBins = 18;  // 10 degrees each over [0, 180)

}  // namespace htmsph
