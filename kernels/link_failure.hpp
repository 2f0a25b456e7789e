#pragma once
// Virtual-link failure (the paper's Sect. 2.3, Eqs. 28-31).
//   link stress (Eq. 30):  sigma_ij = (sigma_i + sigma_j) / 2
//   strengths:             sigma_t, c of the link from its two particles (mean or minimum);
//                          phi from the mean of the two materials' sin/cos
//   principal reading:     tension when s1 >= sigma_t; else shear when the Mohr circle
//                          reaches the Mohr-Coulomb line: (s1 - s2)/2 >= c cos(phi) -
//                          (s1 + s2)/2 sin(phi)          (tension positive)
//                          with szz given (plane strain, the default): s1, s2 the largest
//                          and least of the in-plane principal stresses and szz, so the
//                          largest Mohr circle of the three
//   link reading:          n the link's current direction, sigma_n = n.sigma.n,
//                          tau = |t.sigma.n|: tension when sigma_n >= sigma_t; else shear when
//                          tau >= c - sigma_n tan(phi); szz does not enter (the traction
//                          on a plane whose normal lies in the x-y plane has no z part, and
//                          a crack normal to z crosses no in-plane link)
// A pair is decided once, by the row of its lower-index particle, which writes both the
// link and its twin (a slot no other row writes): a link and its twin break together and a
// broken link never heals. Pure functions over spans and a particle range.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "kernels/link_view.hpp"

namespace htmsph {

/// released: a remaining link of a particle whose intact links stopped spanning the plane
/// (its deformation gradient undefined: the particle leaves the rock's links; FRACTURE.md).
enum class LinkFailureMode : std::uint8_t {
  intact = 0,
  tension = 1,
  shear = 2,
  excavated = 3,
  flaw = 4,
  released = 5
};

/// The modes' names, indexed by the mode: the result file's /links `mode_names`
/// (RESULT_FORMAT.md) and `htmsph info`'s counts.
inline constexpr std::array<std::string_view, 6> kLinkFailureModeNames{
    "intact", "tension", "shear", "excavated", "flaw", "released"};
static_assert(static_cast<std::size_t>(LinkFailureMode::released) + 1 ==
                  kLinkFailureModeNames.size(),
              "a name for every link failure mode");

struct LinkFailureInput {
  std::span<const std::uint32_t> offsets, neighbour, twin;
  std::span<const double> sxx, syy, sxy;      // Cauchy stress (Pa)
  std::span<const double> X, Y, ux, uy;       // for the link's current direction (m)
  std::span<const double> tensile, cohesion;  // per particle (Pa)
  std::span<const std::uint16_t> material;
  std::span<const double> sin_phi, cos_phi;   // per material
  std::span<const std::uint8_t> active;       // empty: all in the rock
  bool link_plane = false;                    // the link reading instead of the principal
  bool minimum = false;                       // link strength: minimum instead of mean
  /// > 0: a pair whose current length exceeds (1 + critical_stretch) times its reference
  /// length breaks in tension whatever its stress (docs/FRACTURE.md, "Critical stretch");
  /// read before the bounds' skip. 0: off (the paper's criteria alone).
  double critical_stretch = 0;
  // Per particle, from failure_bounds. With s1 =
  // centre + radius, the largest principal stress, and g = radius + sin(phi) centre of the
  // particle's own stress: both are convex in the stress and the link stress is the mean of
  // its ends', so a pair of one material with mean s1 < sigma_t and mean g < c cos(phi), less
  // a margin for rounding, cannot fail by either reading (the link reading's largest normal
  // stress is s1, its largest cos(phi) tau + sin(phi) sigma_n is g): it is skipped, with
  // exactly the result of reading it.
  //   mean strengths (minimum = false): the per-particle slacks
  //     bound_t = (s1 - sigma_t) / 2 + m,   bound_s = (g - c cos(phi)) / 2 + m,
  //     m = 1e-10 (|s1| + |g| + |sigma_t| + |c|) / 2,
  //   so the pair test is bound_t_i + bound_t_j < 0 and bound_s_i + bound_s_j < 0: two
  //   values read per link (the pair's margin 1e-10 (|s1| + |g| + |sigma_t| + |c|) of the
  //   means is at most m_i + m_j);
  //   minimum strengths: bound_t = s1, bound_s = g, the pair test against the minima.
  // Interleaved, bounds[2 i] = bound_t_i, bounds[2 i + 1] = bound_s_i: a pair reads its
  // neighbour's two values from one 16-byte place. Empty: every pair is read in full.
  std::span<const double> bounds{};
  /// The out-of-plane Cauchy stress sigma_zz of plane strain (Pa; the same effective-stress
  /// shift as sxx, syy), one of the three principal stresses of the principal reading: the
  /// link's is the mean of its ends', and the reading takes s1 = max(in-plane s1, szz),
  /// s2 = min(in-plane s2, szz); where szz lies between the in-plane two the reading is
  /// exactly the in-plane one. The bounds above are then those of the three (s1 and g stay
  /// convex in the stress). Empty: the in-plane principal stresses alone. The link reading
  /// does not read it.
  std::span<const double> szz{};
};

/// The bounds of LinkFailureInput (for its strength rule) for rows [begin, end), into
/// bounds[2 i], bounds[2 i + 1]; on the run-time SIMD path, bitwise equal to
/// failure_bounds_reference.
void failure_bounds(const LinkFailureInput& in, std::span<double> bounds, std::size_t begin,
                    std::size_t end);

/// The scalar reference of failure_bounds.
void failure_bounds_reference(const LinkFailureInput& in, std::span<double> bounds,
                              std::size_t begin, std::size_t end);

struct LinkFailureOutput {
  std::span<std::uint8_t> intact;        // f_k, written for both directions of a pair
  std::span<std::uint8_t> mode;          // LinkFailureMode per link
  std::span<std::int32_t> broken_step;   // step of failure per link (-1: intact)
};

/// Decide the pairs whose lower-index end is in rows [begin, end) at `step`. Returns the
/// number of pairs broken. Each row lists its neighbours in ascending index order (as
/// build_links makes them).
/// With the slacks of mean strengths and no critical stretch, on the run-time SIMD path
/// (kernels/simd.hpp): the screen by the slacks W links at a time, the pairs it leaves read
/// in full in link order, so the same links break in the same order as in
/// fail_links_reference.
std::size_t fail_links(const LinkFailureInput& in, const LinkFailureOutput& out,
                       std::int32_t step, std::size_t begin, std::size_t end);

/// The scalar reference of fail_links.
std::size_t fail_links_reference(const LinkFailureInput& in, const LinkFailureOutput& out,
                                 std::int32_t step, std::size_t begin, std::size_t end);

/// The full reading of intact link k of row i (its neighbour above i) after the slacks'
/// screen, zi row i's sigma_zz where it enters (else 0): breaks the pair (both links) when it
/// fails. Returns 1 if it broke, else 0.
std::size_t fail_link_read(const LinkFailureInput& in, const LinkFailureOutput& out,
                           std::int32_t step, std::size_t i, std::uint32_t k, double zi);

/// The first link of row i to a neighbour above i (rows list their neighbours in ascending
/// order): the count of those below i, without branches (a test of every link for j < i was
/// mispredicted at the middle of every row). Static: each unit has its own copy, so that the
/// SIMD paths' units (each built for one instruction set) share none with the others.
static inline std::uint32_t first_upper_link(std::span<const std::uint32_t> offsets,
                                      std::span<const std::uint32_t> neighbour, std::size_t i) {
  const auto ii = static_cast<std::uint32_t>(i);
  std::uint32_t below = 0;
  for (std::uint32_t q = offsets[i]; q < offsets[i + 1]; ++q) below += neighbour[q] < ii ? 1u : 0u;
  return offsets[i] + below;
}

/// Damage (Eq. 31): D_i = sum over links broken by tension, shear or release of V_j / sum over all
/// reference links of V_j (links across flaws are not reference links). Rows [begin, end).
void damage(std::span<const std::uint32_t> offsets, std::span<const std::uint32_t> neighbour,
            std::span<const std::uint8_t> mode, std::span<const double> volume,
            std::span<double> D, std::size_t begin, std::size_t end);

}  // namespace htmsph
