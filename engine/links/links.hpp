#pragma once
// Virtual links in CSR form, built once in the reference configuration.
// Link k runs from particle i (the row, offsets[i] <= k < offsets[i+1]) to neighbour[k];
// both directions are stored, twin[k] is the link j -> i, so every kernel is a gather.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/scene/scene_basics.hpp"
#include "kernels/link_failure.hpp"
#include "kernels/link_view.hpp"
#include "kernels/sph_kernel.hpp"

namespace htmsph {

struct Links {
  std::vector<std::uint32_t> offsets;    // n + 1
  std::vector<std::uint32_t> neighbour;  // per link: j
  std::vector<std::uint32_t> twin;       // per link: the link j -> i
  std::vector<double> W;                 // W(|X_j - X_i|, h), reference (1/m^2)
  std::vector<double> dWx, dWy;          // grad_i W_ij in the reference configuration,
                                         // corrected where the correction is on (1/m^3)
  // float copies of W, dWx, dWy that the F and momentum loops stream instead
  // (discretisation.link_precision = "float"; empty otherwise). Derived: the doubles stay the
  // master that recorrections, checkpoints and the seepage and heat sums read.
  std::vector<float> Wf, dWxf, dWyf;
  std::vector<std::uint8_t> intact;      // f_k (Eq. 29): 1 intact, 0 broken
  std::vector<std::uint8_t> mode;        // LinkFailureMode (kernels/link_failure.hpp): 0 intact
  std::vector<std::int32_t> broken_step; // the step a link broke at, -1 while intact
  // per particle: the gradient-correction matrix B_i (identity when off)
  std::vector<double> Bxx, Bxy, Byx, Byy;
  // particles whose correction matrix was singular (isolated, collinear neighbours):
  // they keep B_i = I and their raw gradients
  std::size_t singular_corrections = 0;

  [[nodiscard]] std::size_t particles() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  [[nodiscard]] std::size_t size() const { return neighbour.size(); }
  [[nodiscard]] std::size_t bytes() const;
};

struct LinkOptions {
  SphKernel kernel;                  // kind and support radius
  bool gradient_correction = true;
  std::span<const Flaw> flaws;       // no link crosses one of these segments
  /// Keep the links that cross a flaw, broken from the start (intact 0, mode kFlawMode),
  /// so that closed flaws can carry contact; off, they are not created.
  bool keep_flaw_links = false;
};

/// The spans a kernel reads of the links (the float copies too, empty when off).
inline LinkView link_view(const Links& l) {
  return {l.offsets, l.neighbour, l.twin, l.intact, l.W, l.dWx, l.dWy, l.Wf, l.dWxf, l.dWyf};
}

/// Keep float copies of W, dWx, dWy beside the doubles (on) or free them (off); on, the
/// copies are the doubles rounded to nearest.
void set_float_copies(Links& links, bool on);

/// Round the doubles of rows' links into their float copies again (nothing when the copies
/// are off); recorrect_rows does it for the rows it recorrects.
void refresh_float_copies(Links& links, std::span<const std::uint32_t> rows);

/// LinkFailureMode of a link across a pre-existing flaw.
inline constexpr std::uint8_t kFlawMode = static_cast<std::uint8_t>(LinkFailureMode::flaw);

/// The SPH kernel a scene's discretisation asks for (shape and support radius).
SphKernel sph_kernel_of(const Discretisation& d);

/// The link options of a scene's discretisation: its kernel and gradient correction, the
/// flaws no link may cross and whether their links are kept (broken) for contact. A
/// recorrection (recorrect_rows) reads the kernel and the correction only, so it passes no
/// flaws.
LinkOptions link_options(const Discretisation& d, std::span<const Flaw> flaws = {},
                         bool keep_flaw_links = false);

/// Cell-list neighbour search (O(n)), CSR by count, exclusive scan and fill, neighbours of
/// each particle in ascending index order; twins; reference kernel values and gradients;
/// the correction matrices. Links join the pairs with 0 < |X_j - X_i| < delta (strict;
/// coincident particles are not linked) whose segment crosses or touches no flaw.
/// `area` is the particle volume per unit thickness V (m^2). The result is the same for
/// any thread count. Throws std::invalid_argument on mismatched lengths, a support
/// radius <= 0 or a non-finite position; std::length_error beyond 32-bit indices.
Links build_links(std::span<const double> X, std::span<const double> Y,
                  std::span<const double> area, const LinkOptions& options);

/// Recompute the reference gradients of `rows` over their intact links only: the raw
/// gradient of every link of the row from the kernel, then (with the correction on) B_i and
/// the corrected gradients from the links with f_k = 1 (PAPER-NOTES on Eqs. 29, 32: a
/// particle that lost links keeps first-order consistency). Rows are independent; the
/// result does not depend on their order. Returns the number of rows whose correction was
/// singular (they keep B_i = I and their raw gradients). `weak`, when not empty (one entry
/// per row of `rows`), gets 1 for each row whose remaining links do not span the plane (a
/// singular correction, or a weakest moment below kReleaseMoment; with the correction on)
/// and 0 for the others.
std::size_t recorrect_rows(Links& links, std::span<const double> X, std::span<const double> Y,
                           std::span<const double> area, const LinkOptions& options,
                           std::span<const std::uint32_t> rows,
                           std::span<std::uint8_t> weak = {});

/// True when the closed segments [a,b] and [c,d] share a point: a proper crossing, an
/// endpoint of one on the other, or a collinear overlap. Exact orientation signs, so a
/// touching case is decided the same way for the same argument order.
bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

}  // namespace htmsph
