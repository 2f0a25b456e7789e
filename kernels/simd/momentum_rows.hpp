#pragma once
// momentum's rows without the surface correction over pack_momentum's records, one template
// for every register width (kernels/simd/lanes.hpp), the gradients and W in double or from
// the links' float copies (widened): each lane's force on i is complete (V_i, m_i and
// gamma V_i / 2 applied per link), summed in quads. The arithmetic of a lane is the scalar
// reference's (momentum.cpp, momentum_row_quads) operation for operation; the viscous term
// from one division, mu / rho_ij = h v.x / ((r^2 + eps h^2) rho_ij). Masked lanes (broken
// links; the lanes past the row's end read the row's own record) are selected away.
// Included by kernels/simd/path_*.cpp only.
#include <algorithm>

#include "kernels/momentum.hpp"
#include "kernels/simd/lanes.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph::simd {

template <class A, bool Viscous, bool Hourglass, bool Single>
inline void momentum_row_lanes(const MomentumInput& in, const MomentumOptions& o,
                               std::span<double> fx, std::span<double> fy, std::size_t i) {
  using namespace momentum_pack;
  using L = Lanes<A>;
  using B = typename L::B;
  using M = typename L::M;
  constexpr std::uint32_t W = L::W;
  constexpr std::uint32_t N = 4 / W;
  const LinkView& lv = in.links;
  const std::size_t S = in.packed_stride;
  const double* base = in.packed.data();
  const double* ri = base + i * S;
  const double bdet = in.Bxx[i] * in.Byy[i] - in.Bxy[i] * in.Byx[i];
  const B mxx(in.Byy[i] / bdet), mxy(-in.Bxy[i] / bdet);
  const B myx(-in.Byx[i] / bdet), myy(in.Bxx[i] / bdet);
  const B pxx(in.Pxx[i]), pxy(in.Pxy[i]), pyx(in.Pyx[i]), pyy(in.Pyy[i]);
  const B Vi(in.volume[i]), xi(ri[kx]), yi(ri[ky]), vxi(ri[kvx]), vyi(ri[kvy]);
  const B rho_i(ri[krho]), ci(ri[kc]), Ei(ri[kE]);
  const B half_mi(0.5 * in.mass[i]), hg(0.5 * o.hourglass * in.volume[i]);
  const B h(o.h), eps_h2(0.01 * o.h * o.h), alpha(o.viscosity_alpha), beta(o.viscosity_beta);
  const B zero(0.0), half(0.5), two(2.0), one(1.0);
  B Xi(0.0), Yi(0.0), Fxxi(0.0), Fxyi(0.0), Fyxi(0.0), Fyyi(0.0);
  if constexpr (Hourglass) {
    Xi = B(ri[kX]), Yi = B(ri[kY]);
    Fxxi = B(ri[kFxx]), Fxyi = B(ri[kFxy]), Fyxi = B(ri[kFyx]), Fyyi = B(ri[kFyy]);
  }
  const auto* gxs = [&] { if constexpr (Single) return lv.dWxf.data(); else return lv.dWx.data(); }();
  const auto* gys = [&] { if constexpr (Single) return lv.dWyf.data(); else return lv.dWy.data(); }();
  const auto* Ws = [&] { if constexpr (Single) return lv.Wf.data(); else return lv.W.data(); }();
  B sx[N], sy[N];
  for (std::uint32_t q = 0; q < N; ++q) sx[q] = sy[q] = zero;
  // The force on i of W links: records rec, intact `live`, gradients (gx, gy), W.
  const auto forces = [&](const double* const rec[W], const M& live, const B& gx, const B& gy,
                          const B& Wk, B& f_x, B& f_y) HTMSPH_LANES_INLINE {
    const auto group = [&](std::size_t g, B out[4]) HTMSPH_LANES_INLINE {
      const double* rg[W];
      for (std::uint32_t l = 0; l < W; ++l) rg[l] = rec[l] + g;
      L::records(rg, out);
    };
    B g0[4], g1[4];
    group(0, g0);  // A, Qxx, Qxy, Qyx
    group(4, g1);  // Qyy, x, y, vx
    const B Aj = g0[0];
    const B VA = xsimd::select(live, Vi * Aj, zero);
    const B rx = mxx * gx + mxy * gy, ry = myx * gx + myy * gy;
    f_x = VA * ((pxx * gx + pxy * gy) + (g0[1] * rx + g0[2] * ry));
    f_y = VA * ((pyx * gx + pyy * gy) + (g0[3] * rx + g1[0] * ry));
    if constexpr (Viscous || Hourglass) {
      const B dx = g1[1] - xi, dy = g1[2] - yi;
      const B r2 = dx * dx + dy * dy;
      B g2[4], g3[4];
      group(8, g2);   // vy, rho, Bxx, Bxy
      group(12, g3);  // Byx, Byy, c, E
      if constexpr (Viscous) {
        const B rho_ij = half * (rho_i + g2[1]);
        const B inv_v = one / ((r2 + eps_h2) * rho_ij);
        const B vr = (g1[3] - vxi) * dx + (g2[0] - vyi) * dy;
        const auto approach = live && (vr < zero);
        const B c = half * (ci + g3[2]);
        const B mu_rho = h * vr * inv_v;  // mu / rho_ij
        const B Pi = (beta * (mu_rho * rho_ij) - alpha * c) * mu_rho;
        const B s = xsimd::select(approach, half_mi * g2[1] * Aj * Pi, zero);
        f_x = f_x - s * (gx + g2[2] * rx + g2[3] * ry);
        f_y = f_y - s * (gy + g3[0] * rx + g3[1] * ry);
      }
      if constexpr (Hourglass) {
        B g4[4], g5[2];
        group(16, g4);  // X, Y, Fxx, Fxy
        {
          const double* rg[W];
          for (std::uint32_t l = 0; l < W; ++l) rg[l] = rec[l] + 20;
          L::pairs(rg, g5);  // Fyx, Fyy
        }
        const B Xx = g4[0] - Xi, Xy = g4[1] - Yi;
        const B inv_h = one / ((Xx * Xx + Xy * Xy) * r2);
        const B ex = (Fxxi + g4[2]) * Xx + (Fxyi + g4[3]) * Xy - two * dx;
        const B ey = (Fyxi + g5[0]) * Xx + (Fyyi + g5[1]) * Xy - two * dy;
        const B E = half * (Ei + g3[3]);
        const B s = xsimd::select(live, hg * E * Aj * Wk * (ex * dx + ey * dy) * inv_h, zero);
        f_x = f_x - s * dx;
        f_y = f_y - s * dy;
      }
    }
  };
  const std::uint32_t k0 = lv.offsets[i], k1 = lv.offsets[i + 1];
  std::uint32_t q = k0;
  for (; q + 4 <= k1; q += 4) {  // whole quads
    for (std::uint32_t p = 0; p < N; ++p) {
      const std::uint32_t k = q + p * W;
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) rec[l] = base + std::size_t{lv.neighbour[k + l]} * S;
      B f_x, f_y;
      forces(rec, L::flags(lv.intact.data() + k, W), L::load(gxs + k, W), L::load(gys + k, W),
             Hourglass ? L::load(Ws + k, W) : zero, f_x, f_y);
      sx[p] = sx[p] + f_x;
      sy[p] = sy[p] + f_y;
    }
  }
  if (q < k1) {  // the last quad: lanes past the row's end add +0
    for (std::uint32_t p = 0; p < N; ++p) {
      const std::uint32_t k = q + p * W;
      const std::uint32_t count = k >= k1 ? 0 : std::min(W, k1 - k);
      const double* rec[W];
      for (std::uint32_t l = 0; l < W; ++l) {
        rec[l] = base + (l < count ? std::size_t{lv.neighbour[k + l]} : i) * S;
      }
      const auto* none = static_cast<decltype(gxs)>(nullptr);
      B f_x, f_y;
      forces(rec, L::flags(count > 0 ? lv.intact.data() + k : nullptr, count),
             L::load(count > 0 ? gxs + k : none, count), L::load(count > 0 ? gys + k : none, count),
             Hourglass ? L::load(count > 0 ? Ws + k : none, count) : zero, f_x, f_y);
      const M in_row = L::below(count);
      sx[p] = sx[p] + xsimd::select(in_row, f_x, zero);
      sy[p] = sy[p] + xsimd::select(in_row, f_y, zero);
    }
  }
  fx[i] = quad_sum<A, N>(sx);
  fy[i] = quad_sum<A, N>(sy);
}

template <class A, bool Viscous, bool Hourglass>
inline void momentum_rows_lanes(const MomentumInput& in, const MomentumOptions& o,
                                std::span<double> fx, std::span<double> fy, std::size_t begin,
                                std::size_t end) {
  const bool single = in.links.float_gradients();
  for (std::size_t i = begin; i < end; ++i) {
    if (!in.surface.empty() && in.surface[i]) {
      momentum_surface_row(in, o, fx, fy, i);
    } else if (single) {
      momentum_row_lanes<A, Viscous, Hourglass, true>(in, o, fx, fy, i);
    } else {
      momentum_row_lanes<A, Viscous, Hourglass, false>(in, o, fx, fy, i);
    }
  }
}

template <class A>
inline void momentum_rows(const MomentumInput& in, const MomentumOptions& o,
                          std::span<double> fx, std::span<double> fy, std::size_t begin,
                          std::size_t end) {
  const bool visc = o.viscosity_alpha > 0 || o.viscosity_beta > 0;
  const bool hg = o.hourglass > 0;
  if (visc && hg) momentum_rows_lanes<A, true, true>(in, o, fx, fy, begin, end);
  else if (visc) momentum_rows_lanes<A, true, false>(in, o, fx, fy, begin, end);
  else if (hg) momentum_rows_lanes<A, false, true>(in, o, fx, fy, begin, end);
  else momentum_rows_lanes<A, false, false>(in, o, fx, fy, begin, end);
}

}  // namespace htmsph::simd
