#pragma once
// A held value at a hole's wall itself ([[boundary]] at = "wall"; docs/HEAT.md, "Held at the
// wall"): the field mirrored across the outline. A particle j of the rock within a support
// radius of the wall has a ghost at its mirror image x_g = 2 q_j - x_j across the outline
// point q_j nearest it (a circle: along the radius), with the area s_j A_j (s_j the ratio of
// the area elements: (R - delta) / (R + delta) on a circle or arch of radius R, 1 on straight
// parts and at corners; the points' density per area kept) and the value 2 phi_w - phi_j (the
// field continued oddly about the wall value, so that a profile linear through phi_w at the
// wall is continued exactly). A row i sums its ghosts as neighbours,
//   V_i sum_g A_g lambda_ig c(|x_i - x_g|) (2 phi_w - phi_j(g) - phi_i),
// so the ghost of a linked neighbour j adds w to M_ii and to M_ij and 2 phi_w w to b, i's own
// ghost adds 2 w to M_ii and 2 phi_w w to b. The weights of i -> j and j -> i are averaged
// (the mirror is not an isometry; they differ by O(dx / R)), which keeps M symmetric; it
// stays diagonally dominant (c decreases with distance). The ghosts follow the links: a ghost
// nearer to i than its original (sideways along a curved wall, around a corner, where the
// ghosts of three sides of the rock fall into one quadrant of the hole) counts only when its
// original is linked with i; counted with its original's value taken as phi_i, those beyond
// the support put the cells nearest a roadway's corner farther from a finer run (docs/HEAT.md).
// None across a broken link (or the broken-link conductivity, as the link's own), none of a
// fixed or excavated particle.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/domain_shape.hpp"
#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/diffusion.hpp"
#include "kernels/sph_kernel.hpp"

namespace htmsph {

class WallMirror {
 public:
  WallMirror() = default;
  /// The geometry of hole h's wall over the reference positions and links of `state` (the
  /// rows outside the outline: a hole excavated later may still hold particles), with the kernel's radial factor c(r) = 2 (-W'(r)) / r and the areas A = V / t.
  WallMirror(const SimState& state, const Hole& h, const SphKernel& kernel,
             std::span<const double> area);
  /// The same across side `side` ("left", "right", "bottom" or "top") of the domain's
  /// rectangle: the image of x is its reflection across the side's line (area ratio 1); the
  /// rows are the particles within a support radius of the line.
  WallMirror(const SimState& state, const Domain& domain, const std::string& side,
             const SphKernel& kernel, std::span<const double> area);
  /// The corner of the rectangle where the sides `vertical` ("left", "right") and
  /// `horizontal` ("bottom", "top") meet: the image of x is its reflection through the
  /// corner point (across both sides' lines: the ghosts the two sides' mirrors leave out);
  /// the rows are the particles within a support radius of both lines.
  WallMirror(const SimState& state, const Domain& domain, const std::string& vertical,
             const std::string& horizontal, const SphKernel& kernel, std::span<const double> area);

  /// The rows within a support radius of the wall, ascending.
  [[nodiscard]] std::span<const std::uint32_t> rows() const { return rows_; }

  /// Zeroes this wall's entries of wall_diag (per row), wall_off (per link) and wall_b.
  void clear(const DiffusionOperator& op, std::span<double> wall_diag,
             std::span<double> wall_off, std::span<double> wall_b) const;

  /// Adds this wall's terms (W/K; wall_b in W) for the operator's conductivities: fixed
  /// neighbours j (value in phi) move their ghost's value to wall_b. wall_value: phi_w per
  /// row of rows(). norm: the rows' second moments n_i of a normalised Laplacian
  /// (a linked ghost's weight over sqrt(n_i n_j), i's own over n_i); empty: none.
  /// insulated: the even mirror instead, the ghost's value phi_j (no flux through the wall:
  /// each linked ghost w (phi_j - phi_i), i's own nothing; wall_value unused).
  void add(const DiffusionOperator& op, std::span<const double> volume,
           std::span<const std::uint8_t> fixed, std::span<const double> phi,
           std::span<const double> wall_value, std::span<double> wall_diag,
           std::span<double> wall_off, std::span<double> wall_b,
           std::span<const double> norm = {}, bool insulated = false) const;

  /// n_i += sum over the ghosts row i sees (its own, its linked neighbours') of
  /// A_g c(r_ig) r_ig^2 / 4: the ghosts' share of the second moment (1 over a full
  /// neighbourhood in the continuum).
  void add_moments(std::span<double> n) const;


 private:
  /// The rows (particles near the wall, with their images: point and area ratio) and their
  /// ghosts' terms over the links of `state`.
  void build(const SimState& state, const SphKernel& kernel, std::span<const double> area,
             const std::vector<std::uint32_t>& rows, const std::vector<OutlineImage>& images);

  std::vector<std::uint32_t> rows_;
  std::vector<double> self_;         // per row of rows_: A_g(i) c(|x_i - x_g(i)|) (1/m^2)
  std::vector<std::uint32_t> begin_;  // rows_.size() + 1: the row's entries in link_, geo_
  std::vector<std::uint32_t> link_;  // the link k (i -> j) of an entry
  std::vector<double> geo_;          // its averaged weight / V_i (1/m^2)
  std::vector<double> moment_;       // per row of rows_: its ghosts' sum A_g c r^2 / 4
};

/// rate_i += wall_b_i - wall_diag_i phi_i - sum_k wall_off_k phi_j over `rows` (the
/// explicit update's share of the walls; each row once, however many walls it is near).
void add_wall_rate(const DiffusionOperator& op, std::span<const std::uint32_t> rows,
                   std::span<const double> phi, std::span<const double> wall_diag,
                   std::span<const double> wall_off, std::span<const double> wall_b,
                   std::span<double> rate);

}  // namespace htmsph
