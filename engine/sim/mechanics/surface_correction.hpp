#pragma once
// [mechanics] surface = "quadratic" / "consistent" (docs/MECHANICS.md, "Free surfaces"): the
// quadratic gradient correction of the rows near the open surfaces
// (kernels/gradient_correction.hpp) and, for "consistent", the surface-consistency force that
// makes every uniform stress an exact equilibrium of its tractions (kernels/momentum.hpp,
// consistency_force). Built from the reference links,
// again at each excavation; refused with fracture (broken links would leave it stale).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/gradient_correction.hpp"
#include "kernels/momentum.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

class StateRecord;

/// What the uniform-stress force of the consistency terms reads besides the state.
struct SurfaceMaterial {
  std::span<const double> area;     // V / thickness (m^2)
  std::span<const double> density;  // m / V (kg/m^3)
  std::span<const ElasticConstants> constants;  // per material
  double h = 0;                     // smoothing length (m)
};

class SurfaceCorrection {
 public:
  /// Off unless the scene asks for it; throws SceneError naming [mechanics] surface when the
  /// scene cannot use it (no gradient correction, fracture, two-way Biot coupling).
  SurfaceCorrection(const Scene& scene, std::size_t particles);
  SurfaceCorrection() = default;  // off
  [[nodiscard]] bool on() const { return on_; }

  /// The quadratic correction of `rows` (all when empty) over their intact links, then the
  /// rows the momentum kernel treats as surface rows.
  void correct(const Scene& scene, const SimState& state, std::span<const double> area,
               std::span<const std::uint32_t> rows);
  /// c_i of the rows near the surfaces open now (`opened`: holes excavated so far).
  void build_consistency(const Scene& scene, const SimState& state,
                         std::span<const std::string> opened, const SurfaceMaterial& m);

  /// The correction as the F and momentum kernels read it (empty when off).
  [[nodiscard]] QuadraticView view(const Particles& P, double spacing) const;
  /// Where surface_piola writes: Q (the caller's P B arrays) and R = P C.
  [[nodiscard]] SurfacePiola piola(std::span<double> Qxx, std::span<double> Qxy,
                                   std::span<double> Qyx, std::span<double> Qyy);
  /// Per row: 1 when the row or a neighbour has the correction.
  [[nodiscard]] std::span<const std::uint8_t> surface_rows() const { return surface_rows_; }
  /// R = P C per component (Pa), 0 where off.
  [[nodiscard]] std::span<const double> R(int k) const { return r_[k]; }
  /// f -= Pbar_i c_i over the listed rows.
  void add_consistency_force(const Particles& P, const Links& L, std::span<double> fx,
                             std::span<double> fy) const;

  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  bool on_ = false;
  bool consistency_ = false;                // surface = "consistent": c_i built and applied
  std::vector<std::uint8_t> quad_on_;       // 1: the row has A_i, C_i
  std::vector<std::uint8_t> surface_rows_;  // 1: the row or a neighbour has them
  std::vector<double> a_[4];                // A_i: xx, xy, yx, yy
  std::vector<double> c_[6];                // C_i: x0, x1, x2, y0, y1, y2
  std::vector<double> r_[6];                // P C (Pa): x0, x1, x2, y0, y1, y2
  std::vector<std::uint32_t> cons_rows_;    // rows with c_i != 0
  std::vector<double> cons_cx_, cons_cy_;   // c_i per listed row (m^2)
};

}  // namespace htmsph
