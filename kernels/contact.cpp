#include "kernels/contact.hpp"

#include <algorithm>
#include <cstring>

#include "kernels/simd.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph {

/// The contact force on i of link k, added to (cx, cy); advances its spring by o.dt.
void contact_link(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                         std::size_t i, std::uint32_t k, double& cx, double& cy) {
  const bool springs = o.shear_stiffness > 0;
  ClosedPair c;
  if (!closed_pair(in, i, k, c)) {
    if (springs) slip[2 * std::size_t{k}] = slip[2 * std::size_t{k} + 1] = 0;  // open: forgets
    return;
  }
  cx -= c.fn * c.nx;  // pushes i away from j
  cy -= c.fn * c.ny;
  const double vx = in.vx[c.j] - in.vx[i], vy = in.vy[c.j] - in.vy[i];
  const double vn = vx * c.nx + vy * c.ny;
  const double tx = vx - vn * c.nx, ty = vy - vn * c.ny;  // sliding velocity of j past i
  const double mr = in.mass[i] * in.mass[c.j] / (in.mass[i] + in.mass[c.j]);
  const double cap = c.mu * c.fn;
  if (!springs) {
    // the dashpot alone (critical damping of the normal spring), capped at tan(phi) fn,
    // along the velocity of j relative to i
    const double eta = 2 * std::sqrt(c.kn * mr);
    const double vt = std::sqrt(tx * tx + ty * ty);
    if (vt > 0) {
      const double ft = std::min(cap, eta * vt);
      cx += ft * tx / vt;
      cy += ft * ty / vt;
    }
    return;
  }
  double& sx = slip[2 * std::size_t{k}];
  double& sy = slip[2 * std::size_t{k} + 1];
  const double kt = o.shear_stiffness * c.kn;
  if (o.dt > 0) {
    // the spring turned into the current tangent plane, the step's tangential relative
    // displacement added, cut back to tan(phi) fn when the pair slides
    const double sn = sx * c.nx + sy * c.ny;
    double px = sx - sn * c.nx + tx * o.dt, py = sy - sn * c.ny + ty * o.dt;
    const double ft = kt * std::sqrt(px * px + py * py);
    if (ft > cap) {
      px *= cap / ft;
      py *= cap / ft;
    }
    sx = px;
    sy = py;
  }
  // spring and dashpot (critical damping of the tangential spring: with the normal spring's
  // the explicit step made energy at the roadway's wall, docs/FRACTURE.md) drag i with j, at
  // most tan(phi) fn in all
  const double eta_t = 2 * std::sqrt(kt * mr);
  double gx = kt * sx + eta_t * tx, gy = kt * sy + eta_t * ty;
  const double g = std::sqrt(gx * gx + gy * gy);
  if (g > cap) {
    gx *= cap / g;
    gy *= cap / g;
  }
  cx += gx;
  cy += gy;
}

void contact_forces(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                    std::span<double> fx, std::span<double> fy, std::size_t begin, std::size_t end) {
  if (const simd::Kernels* k = simd::kernels())
      return k->contact_forces(in, o, slip, fx, fy, begin, end);
  contact_forces_reference(in, o, slip, fx, fy, begin, end);
}

void contact_forces_reference(const ContactInput& in, const ContactOptions& o,
                              std::span<double> slip, std::span<double> fx, std::span<double> fy,
                              std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  for (std::size_t i = begin; i < end; ++i) {
    if (!in.active.empty() && !in.active[i]) continue;
    const std::uint32_t k1 = L.offsets[i + 1];
    std::uint32_t k = L.offsets[i];
    double cx = 0, cy = 0;
    for (; k + 8 <= k1; k += 8) {  // eight intact links (mode 0) at a time
      std::uint64_t word;
      std::memcpy(&word, &in.mode[k], sizeof word);
      if (word == 0) continue;
      for (std::uint32_t q = k; q < k + 8; ++q) {
        if (contact_mode(in.mode[q])) contact_link(in, o, slip, i, q, cx, cy);
      }
    }
    for (; k < k1; ++k) {
      if (contact_mode(in.mode[k])) contact_link(in, o, slip, i, k, cx, cy);
    }
    fx[i] += cx;
    fy[i] += cy;
  }
}

}  // namespace htmsph
