#pragma once
// A held value at a circular wall itself ([[boundary]] at = "wall"; docs/HEAT.md, "Held
// walls"): the field mirrored across the wall r = a. A particle j within a support radius of
// the wall has a ghost at its radial mirror x_g = c + s_j (x_j - c), s_j = (2a - r_j) / r_j,
// with the area s_j A_j (the points' density per area kept) and the value 2 phi_w - phi_j
// (the field continued oddly about the wall value, so that a profile linear through phi_w at
// r = a is continued exactly). A row i sums its ghosts as neighbours,
//   V_i sum_g A_g lambda_ig c(|x_i - x_g|) (2 phi_w - phi_j(g) - phi_i),
// so the ghost of a neighbour j adds w to M_ii and to M_ij and 2 phi_w w to b, i's own ghost
// adds 2 w to M_ii and 2 phi_w w to b. A ghost is farther from i than its original, so a ghost
// is a neighbour only of rows its original is linked with: the terms sit on the links. The
// weights of i -> j and j -> i are averaged (the radial mirror is not an isometry; they
// differ by O(dx / a)), which keeps M symmetric; it stays diagonally dominant (c decreases
// with distance). Ghosts follow the links: none across a broken link (or the broken-link
// conductivity, as the link's own), none of a fixed or excavated particle.
#include <cstdint>
#include <span>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/diffusion.hpp"
#include "kernels/sph_kernel.hpp"

namespace htmsph {

class WallMirror {
 public:
  WallMirror() = default;
  /// The geometry of the circular hole h's wall over the reference positions and links of
  /// `state`, with the kernel's radial factor c(r) = 2 (-W'(r)) / r and the areas A = V / t.
  WallMirror(const SimState& state, const Hole& h, const SphKernel& kernel,
             std::span<const double> area);

  /// The rows within a support radius of the wall, ascending.
  [[nodiscard]] std::span<const std::uint32_t> rows() const { return rows_; }

  /// Zeroes this wall's entries of wall_diag (per row), wall_off (per link) and wall_b.
  void clear(const DiffusionOperator& op, std::span<double> wall_diag,
             std::span<double> wall_off, std::span<double> wall_b) const;

  /// Adds this wall's terms (W/K; wall_b in W) for the operator's conductivities: fixed
  /// neighbours j (value in phi) move their ghost's value to wall_b. wall_value: phi_w per
  /// row (read at rows()).
  void add(const DiffusionOperator& op, std::span<const double> volume,
           std::span<const std::uint8_t> fixed, std::span<const double> phi,
           std::span<const double> wall_value, std::span<double> wall_diag,
           std::span<double> wall_off, std::span<double> wall_b) const;

  /// rate_i += wall_b_i - wall_diag_i phi_i - sum_k wall_off_k phi_j over rows() (the
  /// explicit update's share of the wall).
  void add_rate(const DiffusionOperator& op, std::span<const double> phi,
                std::span<const double> wall_diag, std::span<const double> wall_off,
                std::span<const double> wall_b, std::span<double> rate) const;

 private:
  std::vector<std::uint32_t> rows_;
  std::vector<double> self_;         // per row of rows_: A_g(i) c(|x_i - x_g(i)|) (1/m^2)
  std::vector<std::uint32_t> begin_;  // rows_.size() + 1: the row's entries in link_, geo_
  std::vector<std::uint32_t> link_;  // the link k (i -> j) of an entry
  std::vector<double> geo_;          // its averaged weight / V_i (1/m^2)
};

}  // namespace htmsph
