#pragma once
// contact_forces' rows on a run-time SIMD path: a row's links in a contact mode gathered in
// link order (eight intact links skipped per 8-byte load, as the reference), then W of them
// a register, so that a sparse crack fills the registers too, and those short of a register
// by the reference's per-link code (contact_link, outside this unit): the pair's geometry and
// whether it is closed for all W at once; where one is closed, the whole contact (normal
// spring, tangential spring or dashpot, the caps) per lane with the reference's operations
// (kernels/contact.hpp; its std::min(a, b) as the select b where b < a); the lanes' forces
// then added to the row's sum in link order, normal term first, as the reference adds them,
// and the springs written per lane. Included by kernels/simd/path_*.cpp only.
#include <algorithm>
#include <bit>
#include <cstring>

#include "kernels/contact.hpp"
#include "kernels/simd/lanes.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph::simd {

/// Row i's values, broadcast.
template <class B>
struct ContactRow {
  std::size_t i;
  B X, Y, ux, uy, vx, vy, mass, volume, E, tan_phi;
};

/// The contact of row i's links ks[0 .. count) (count <= W, in a contact mode, in link
/// order), added to (cx, cy).
template <class A>
inline void contact_lanes(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                          const ContactRow<typename Lanes<A>::B>& row, const std::uint32_t* ks,
                          std::uint32_t count, double& cx, double& cy) {
  using L = Lanes<A>;
  using B = typename L::B;
  constexpr std::uint32_t W = L::W;
  const bool springs = o.shear_stiffness > 0;
  const B zero(0.0), half(0.5), two(2.0);
  alignas(16) std::uint32_t idx[W];
  std::uint32_t k[W];
  for (std::uint32_t l = 0; l < W; ++l) {
    k[l] = ks[l < count ? l : 0];  // a lane past the count reads link ks[0] and row i
    idx[l] = l < count ? in.links.neighbour[k[l]] : static_cast<std::uint32_t>(row.i);
  }
  const B Xx = L::gather(in.X.data(), idx, W) - row.X, Xy = L::gather(in.Y.data(), idx, W) - row.Y;
  const B R = xsimd::sqrt(Xx * Xx + Xy * Xy);
  B nx = Xx + L::gather(in.ux.data(), idx, W) - row.ux;
  B ny = Xy + L::gather(in.uy.data(), idx, W) - row.uy;
  const B r = xsimd::sqrt(nx * nx + ny * ny);
  const B overlap = R - r;
  const unsigned lanes = (1u << count) - 1u;
  const unsigned closed = lanes & L::bits(overlap > zero);
  if (springs) {  // open: forgets its spring
    for (unsigned open = lanes & ~closed; open != 0; open &= open - 1) {
      const std::size_t q = k[std::countr_zero(open)];
      slip[2 * q] = slip[2 * q + 1] = 0;
    }
  }
  if (closed == 0) return;
  alignas(64) double Ej[W], tanj[W], Wk[W];
  for (std::uint32_t l = 0; l < W; ++l) {
    const std::uint16_t mj = in.material[idx[l]];
    Ej[l] = in.constants[mj].youngs;
    tanj[l] = in.tan_phi[mj];
    Wk[l] = in.links.W[k[l]];
  }
  const B E = half * (row.E + B::load_aligned(Ej));
  nx = nx / r;
  ny = ny / r;
  const B kn = B(kContactStiffness) * E * row.volume * L::gather(in.area.data(), idx, W) *
               B::load_aligned(Wk) / (R * R);
  const B fn = kn * overlap;
  const B mu = half * (row.tan_phi + B::load_aligned(tanj));
  const B vx = L::gather(in.vx.data(), idx, W) - row.vx, vy = L::gather(in.vy.data(), idx, W) - row.vy;
  const B vn = vx * nx + vy * ny;
  const B tx = vx - vn * nx, ty = vy - vn * ny;  // sliding velocity of j past i
  const B massj = L::gather(in.mass.data(), idx, W);
  const B mr = row.mass * massj / (row.mass + massj);
  const B cap = mu * fn;
  B gx, gy;
  unsigned tangential = closed;
  if (!springs) {
    const B eta = two * xsimd::sqrt(kn * mr);
    const B vt = xsimd::sqrt(tx * tx + ty * ty);
    const B drag = eta * vt;
    const B ft = xsimd::select(drag < cap, drag, cap);
    gx = ft * tx / vt;
    gy = ft * ty / vt;
    tangential &= L::bits(vt > zero);
  } else {
    const double* rec[W];
    for (std::uint32_t l = 0; l < W; ++l) rec[l] = slip.data() + 2 * std::size_t{k[l]};
    B s[2];
    L::pairs(rec, s);
    const B kt = B(o.shear_stiffness) * kn;
    if (o.dt > 0) {
      const B sn = s[0] * nx + s[1] * ny;
      B px = s[0] - sn * nx + tx * B(o.dt), py = s[1] - sn * ny + ty * B(o.dt);
      const B ft = kt * xsimd::sqrt(px * px + py * py);
      const auto over = ft > cap;
      px = xsimd::select(over, px * (cap / ft), px);
      py = xsimd::select(over, py * (cap / ft), py);
      s[0] = px;
      s[1] = py;
      alignas(64) double sx[W], sy[W];
      px.store_aligned(sx);
      py.store_aligned(sy);
      for (unsigned c = closed; c != 0; c &= c - 1) {
        const auto l = static_cast<std::uint32_t>(std::countr_zero(c));
        slip[2 * std::size_t{k[l]}] = sx[l];
        slip[2 * std::size_t{k[l]} + 1] = sy[l];
      }
    }
    const B eta_t = two * xsimd::sqrt(kt * mr);
    gx = kt * s[0] + eta_t * tx;
    gy = kt * s[1] + eta_t * ty;
    const B g = xsimd::sqrt(gx * gx + gy * gy);
    const auto over = g > cap;
    gx = xsimd::select(over, gx * (cap / g), gx);
    gy = xsimd::select(over, gy * (cap / g), gy);
  }
  alignas(64) double ax[W], ay[W], bx[W], by[W];
  (fn * nx).store_aligned(ax);
  (fn * ny).store_aligned(ay);
  gx.store_aligned(bx);
  gy.store_aligned(by);
  for (unsigned c = closed; c != 0; c &= c - 1) {
    const auto l = static_cast<std::uint32_t>(std::countr_zero(c));
    cx -= ax[l];  // pushes i away from j
    cy -= ay[l];
    if ((tangential >> l & 1u) != 0) {
      cx += bx[l];
      cy += by[l];
    }
  }
}

template <class A>
inline void contact_rows(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                         std::span<double> fx, std::span<double> fy, std::size_t begin,
                         std::size_t end) {
  using B = typename Lanes<A>::B;
  constexpr std::uint32_t W = Lanes<A>::W;
  constexpr std::uint32_t kBuffer = 64;  // links in a contact mode gathered before a flush
  const LinkView& Lv = in.links;
  for (std::size_t i = begin; i < end; ++i) {
    if (!in.active.empty() && !in.active[i]) continue;
    const std::uint16_t mi = in.material[i];
    const ContactRow<B> row{i,          B(in.X[i]),      B(in.Y[i]),
                            B(in.ux[i]), B(in.uy[i]),    B(in.vx[i]),
                            B(in.vy[i]), B(in.mass[i]),  B(in.volume[i]),
                            B(in.constants[mi].youngs), B(in.tan_phi[mi])};
    const std::uint32_t k0 = Lv.offsets[i], k1 = Lv.offsets[i + 1];
    double cx = 0, cy = 0;
    std::uint32_t cand[kBuffer];
    std::uint32_t m = 0;
    const auto flush = [&] {  // whole registers, then the rest link by link as the reference
      std::uint32_t c = 0;
      for (; c + W <= m; c += W) contact_lanes<A>(in, o, slip, row, cand + c, W, cx, cy);
      for (; c < m; ++c) contact_link(in, o, slip, i, cand[c], cx, cy);
      m = 0;
    };
    for (std::uint32_t k = k0; k < k1; k += 8) {
      const std::uint32_t n8 = std::min(8u, k1 - k);
      if (n8 == 8) {  // eight intact links (mode 0) at a time
        std::uint64_t word;
        std::memcpy(&word, &in.mode[k], sizeof word);
        if (word == 0) continue;
      }
      for (std::uint32_t q = k; q < k + n8; ++q) {  // contact_mode's test, in this unit
        const std::uint8_t c = in.mode[q];
        cand[m] = q;
        m += c == 1 || c == 2 || c == 4 || c == 5 ? 1u : 0u;
      }
      if (m + 8 > kBuffer) flush();
    }
    flush();
    fx[i] += cx;
    fy[i] += cy;
  }
}

}  // namespace htmsph::simd
