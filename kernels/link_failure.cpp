#include "kernels/link_failure.hpp"

#include <algorithm>
#include <cmath>

#include "kernels/simd.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph {

namespace {

/// The largest Mohr circle of the in-plane one (centre, radius) and the out-of-plane
/// principal stress z: left as it is where z lies on the in-plane circle (bit for bit the
/// in-plane reading: the shifts are 0), else grown by z's distance e outside it, half to
/// the radius and half to the centre, towards z. Returns the largest principal stress of
/// the three. No branch (whether z is inside varies from particle to particle, and a
/// conditional here was compiled to one): e / 2 = (out + |out|) / 4, exactly out / 2 or 0.
double largest_circle(double& centre, double& radius, double z) {
  const double top = centre + radius;
  const double w = z - centre, out = std::abs(w) - radius;
  const double half = 0.25 * (out + std::abs(out));
  centre += std::copysign(half, w);
  radius += half;
  return std::max(top, z);
}

/// failure_bounds' rows for one strength rule, with or without sigma_zz: the arrays read
/// through local pointers (the stores to bounds could otherwise alias `in`'s spans, whose
/// pointers the loop would then load again for every row).
template <bool OutOfPlane, bool Minimum>
void bounds_rows(const LinkFailureInput& in, double* bounds, std::size_t begin,
                 std::size_t end) {
  const double *sxx = in.sxx.data(), *syy = in.syy.data(), *sxy = in.sxy.data();
  const double* szz = in.szz.data();
  const double *tensile = in.tensile.data(), *cohesion = in.cohesion.data();
  const std::uint16_t* material = in.material.data();
  const double *sin_phi = in.sin_phi.data(), *cos_phi = in.cos_phi.data();
  for (std::size_t i = begin; i < end; ++i) {
    const double centre = 0.5 * (sxx[i] + syy[i]);
    const double hd = 0.5 * (sxx[i] - syy[i]);
    const double radius = std::sqrt(hd * hd + sxy[i] * sxy[i]);
    const double sp = sin_phi[material[i]];
    double s1 = centre + radius;
    double g = radius + sp * centre;
    if constexpr (OutOfPlane) {
      // largest_circle's g = radius + sin(phi) centre from the in-plane g: + e/2 to the
      // radius, +-e/2 to the centre (towards z), e / 2 = (out + |out|) / 4; the factor of it
      // does not wait for the square root
      const double z = szz[i], w = z - centre, out = std::abs(w) - radius;
      const double q = 0.25 + std::copysign(0.25 * sp, w);
      g += (out + std::abs(out)) * q;
      s1 = std::max(s1, z);
    }
    if constexpr (Minimum) {
      bounds[2 * i] = s1;
      bounds[2 * i + 1] = g;
    } else {
      const double ft = tensile[i], c = cohesion[i];
      const double m = 0.5e-10 * (std::abs(s1) + std::abs(g) + std::abs(ft) + std::abs(c));
      bounds[2 * i] = 0.5 * (s1 - ft) + m;
      bounds[2 * i + 1] = 0.5 * (g - c * cos_phi[material[i]]) + m;
    }
  }
}

}  // namespace

void failure_bounds(const LinkFailureInput& in, std::span<double> bounds, std::size_t begin,
                    std::size_t end) {
  if (const simd::Kernels* k = simd::kernels()) return k->failure_bounds(in, bounds, begin, end);
  failure_bounds_reference(in, bounds, begin, end);
}

void failure_bounds_reference(const LinkFailureInput& in, std::span<double> bounds,
                              std::size_t begin, std::size_t end) {
  const bool out_of_plane = !in.szz.empty() && !in.link_plane;
  double* b = bounds.data();
  if (out_of_plane) {
    in.minimum ? bounds_rows<true, true>(in, b, begin, end)
               : bounds_rows<true, false>(in, b, begin, end);
  } else {
    in.minimum ? bounds_rows<false, true>(in, b, begin, end)
               : bounds_rows<false, false>(in, b, begin, end);
  }
}

namespace {

/// Breaks link k and its twin in mode m at `step`.
void break_pair(const LinkFailureInput& in, const LinkFailureOutput& out, std::int32_t step,
                std::uint32_t k, LinkFailureMode m) {
  const std::uint32_t t = in.twin[k];
  out.intact[k] = out.intact[t] = 0;
  out.mode[k] = out.mode[t] = static_cast<std::uint8_t>(m);
  out.broken_step[k] = out.broken_step[t] = step;
}

/// The mode in which pair (i, j) fails under the mean of its particles' stresses (Eqs.
/// 28-31), with strengths ft, c and cos(phi) cp: tension, shear or intact. zi: row i's
/// out-of-plane stress, read once per row (with in.szz).
LinkFailureMode pair_mode(const LinkFailureInput& in, std::size_t i, std::uint32_t j, double ft,
                          double c, double cp, double zi) {
  const double sxx = 0.5 * (in.sxx[i] + in.sxx[j]);
  const double syy = 0.5 * (in.syy[i] + in.syy[j]);
  const double sxy = 0.5 * (in.sxy[i] + in.sxy[j]);
  const double sp = 0.5 * (in.sin_phi[in.material[i]] + in.sin_phi[in.material[j]]);
  if (!in.link_plane) {
    double centre = 0.5 * (sxx + syy);
    const double hd = 0.5 * (sxx - syy);
    double radius = std::sqrt(hd * hd + sxy * sxy);
    double s1 = centre + radius;
    if (!in.szz.empty()) s1 = largest_circle(centre, radius, 0.5 * (zi + in.szz[j]));
    if (s1 >= ft) return LinkFailureMode::tension;
    if (radius >= c * cp - centre * sp) return LinkFailureMode::shear;
  } else {
    const double dx = in.X[j] + in.ux[j] - in.X[i] - in.ux[i];
    const double dy = in.Y[j] + in.uy[j] - in.Y[i] - in.uy[i];
    const double r = std::sqrt(dx * dx + dy * dy);
    const double nx = dx / r, ny = dy / r;
    const double tx = sxx * nx + sxy * ny, ty = sxy * nx + syy * ny;  // traction
    const double sn = tx * nx + ty * ny;
    const double tau = std::abs(-tx * ny + ty * nx);
    if (sn >= ft) return LinkFailureMode::tension;
    if (tau >= c - sn * sp / cp) return LinkFailureMode::shear;
  }
  return LinkFailureMode::intact;
}

}  // namespace

std::size_t fail_link_read(const LinkFailureInput& in, const LinkFailureOutput& out,
                           std::int32_t step, std::size_t i, std::uint32_t k, double zi) {
  const std::uint32_t j = in.neighbour[k];
  const bool bounded = !in.bounds.empty();
  const double ft = in.minimum ? std::min(in.tensile[i], in.tensile[j])
                               : 0.5 * (in.tensile[i] + in.tensile[j]);
  const double c = in.minimum ? std::min(in.cohesion[i], in.cohesion[j])
                              : 0.5 * (in.cohesion[i] + in.cohesion[j]);
  const double cp = 0.5 * (in.cos_phi[in.material[i]] + in.cos_phi[in.material[j]]);
  if (bounded && in.minimum && in.material[i] == in.material[j]) {
    // minimum strengths: far from both criteria (see the header); the margin covers the
    // rounding of the full reading, ~1e-16 of the stresses
    const double s1 = 0.5 * (in.bounds[2 * i] + in.bounds[2 * j]);
    const double g = 0.5 * (in.bounds[2 * i + 1] + in.bounds[2 * j + 1]);
    const double margin = 1e-10 * (std::abs(s1) + std::abs(g) + std::abs(ft) + std::abs(c));
    if (s1 < ft - margin && g < c * cp - margin) return 0;
  }
  const LinkFailureMode m = pair_mode(in, i, j, ft, c, cp, zi);
  if (m == LinkFailureMode::intact) return 0;
  break_pair(in, out, step, k, m);
  return 1;
}

std::size_t fail_links_reference(const LinkFailureInput& in, const LinkFailureOutput& out,
                                 std::int32_t step, std::size_t begin, std::size_t end) {
  std::size_t broken = 0;
  const bool all_active = in.active.empty();
  const bool one_material = in.sin_phi.size() == 1;  // then every pair is of one material
  const bool slacks = !in.bounds.empty() && !in.minimum;
  const bool stretch = in.critical_stretch > 0;
  const bool out_of_plane = !in.szz.empty() && !in.link_plane;
  const double limit2 = (1 + in.critical_stretch) * (1 + in.critical_stretch);
  for (std::size_t i = begin; i < end; ++i) {
    if (!all_active && in.active[i] == 0) continue;
    const std::uint16_t mi = in.material[i];
    const double ti = slacks ? in.bounds[2 * i] : 0.0, si = slacks ? in.bounds[2 * i + 1] : 0.0;
    const double zi = out_of_plane ? in.szz[i] : 0.0;
    // the lower end decides
    for (std::uint32_t k = first_upper_link(in.offsets, in.neighbour, i); k < in.offsets[i + 1];
         ++k) {
      const std::uint32_t j = in.neighbour[k];
      if (out.intact[k] == 0) continue;  // never heals
      if (stretch) {
        const double Xx = in.X[j] - in.X[i], Xy = in.Y[j] - in.Y[i];
        const double dx = Xx + in.ux[j] - in.ux[i], dy = Xy + in.uy[j] - in.uy[i];
        if (dx * dx + dy * dy > limit2 * (Xx * Xx + Xy * Xy)) {
          break_pair(in, out, step, k, LinkFailureMode::tension);
          ++broken;
          continue;
        }
      }
      // mean strengths: far from both criteria by the slacks (see the header)
      if (slacks && ti + in.bounds[2 * j] < 0 && si + in.bounds[2 * j + 1] < 0 &&
          (one_material || in.material[j] == mi)) {
        continue;
      }
      broken += fail_link_read(in, out, step, i, k, zi);
    }
  }
  return broken;
}

std::size_t fail_links(const LinkFailureInput& in, const LinkFailureOutput& out,
                       std::int32_t step, std::size_t begin, std::size_t end) {
  if (!in.bounds.empty() && !in.minimum && !(in.critical_stretch > 0)) {
    if (const simd::Kernels* k = simd::kernels()) return k->fail_links(in, out, step, begin, end);
  }
  return fail_links_reference(in, out, step, begin, end);
}

void damage(std::span<const std::uint32_t> offsets, std::span<const std::uint32_t> neighbour,
            std::span<const std::uint8_t> mode, std::span<const double> volume,
            std::span<double> D, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    double all = 0, broken = 0;
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const auto m = static_cast<LinkFailureMode>(mode[k]);
      if (m == LinkFailureMode::flaw) continue;
      const double v = volume[neighbour[k]];
      all += v;
      if (m == LinkFailureMode::tension || m == LinkFailureMode::shear ||
          m == LinkFailureMode::released) {
        broken += v;
      }
    }
    D[i] = all > 0 ? broken / all : 0.0;
  }
}

}  // namespace htmsph
