#include "kernels/momentum.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <xsimd/xsimd.hpp>

namespace htmsph {

namespace {

/// The contact force on i of a broken link k (a crack or a flaw; see the header), added to
/// (fx, fy) in N.
inline void contact_force(const MomentumInput& in, std::size_t i, std::uint32_t k, double& fx,
                          double& fy) {
  const std::uint8_t m = in.mode[k];
  if (m != 1 && m != 2 && m != 4) return;  // cracks and flaws; excavated carries nothing
  const std::uint32_t j = in.links.neighbour[k];
  const double Xx = in.X[j] - in.X[i], Xy = in.Y[j] - in.Y[i];
  const double R = std::sqrt(Xx * Xx + Xy * Xy);
  double nx = Xx + in.ux[j] - in.ux[i], ny = Xy + in.uy[j] - in.uy[i];  // x_j - x_i
  const double r = std::sqrt(nx * nx + ny * ny);
  const double overlap = R - r;
  if (overlap <= 0) return;  // open
  nx /= r;
  ny /= r;
  const ElasticConstants& ci = in.constants[in.material[i]];
  const ElasticConstants& cj = in.constants[in.material[j]];
  const double E = 0.5 * (ci.youngs + cj.youngs);
  const double kn = kContactStiffness * E * in.volume[i] * in.area[j] * in.links.W[k] / (R * R);
  const double fn = kn * overlap;  // pushes i away from j
  fx -= fn * nx;
  fy -= fn * ny;
  // Coulomb friction, regularised: the tangential force opposes the relative sliding
  // velocity, at most critical damping of the contact spring, capped at tan(phi) fn.
  const double vx = in.vx[j] - in.vx[i], vy = in.vy[j] - in.vy[i];
  const double vn = vx * nx + vy * ny;
  const double tx = vx - vn * nx, ty = vy - vn * ny;
  const double vt = std::sqrt(tx * tx + ty * ty);
  if (vt > 0) {
    const double mr = in.mass[i] * in.mass[j] / (in.mass[i] + in.mass[j]);
    const double mu = 0.5 * (in.tan_phi[in.material[i]] + in.tan_phi[in.material[j]]);
    const double ft = std::min(mu * fn, 2 * std::sqrt(kn * mr) * vt);
    fx += ft * tx / vt;  // along the velocity of j relative to i: drags i with j
    fy += ft * ty / vt;
  }
}

/// Row i. Surface: the row or a neighbour has the quadratic correction, so a link's
/// gradients are g_ij = A_i r + w C_i q and -g_ji = A_j r - w C_j q (gradient_correction.hpp);
/// otherwise g_ij = B_i r and -g_ji = B_j r, read as the stored gradient and Q_j r.
template <bool Viscous, bool Hourglass, bool Surface>
inline void momentum_row(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                         std::span<double> fy, std::size_t i) {
  const LinkView& L = in.links;
  const double h = o.h, eps_h2 = 0.01 * o.h * o.h;
  {
    const double pxx = in.Pxx[i], pxy = in.Pxy[i], pyx = in.Pyx[i], pyy = in.Pyy[i];
    // M = B_i^-1 turns a corrected gradient back into the raw one
    const double bdet = in.Bxx[i] * in.Byy[i] - in.Bxy[i] * in.Byx[i];
    const double mxx = in.Byy[i] / bdet, mxy = -in.Bxy[i] / bdet;
    const double myx = -in.Byx[i] / bdet, myy = in.Bxx[i] / bdet;
    double ax = 0, ay = 0;  // sum_k A_j (P_i g_ij - P_j g_ji)
    double vix = 0, viy = 0;  // viscous force
    double hgx = 0, hgy = 0;  // hourglass force / (V_i gamma / 2)
    double cx = 0, cy = 0;    // contact force (N)
    [[maybe_unused]] const ElasticConstants& ci = in.constants[in.material[i]];
    [[maybe_unused]] const double xi = in.X[i] + in.ux[i], yi = in.Y[i] + in.uy[i];
    [[maybe_unused]] const double rho_i = in.density[i];
    [[maybe_unused]] const bool quad_i = Surface && in.quad.on[i];
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (!L.intact[k]) {
        if (o.contact) contact_force(in, i, k, cx, cy);
        continue;
      }
      const std::uint32_t j = L.neighbour[k];
      const double Aj = in.area[j];
      const double gx = L.dWx[k], gy = L.dWy[k];
      const double rx = mxx * gx + mxy * gy, ry = myx * gx + myy * gy;  // raw gradient
      if constexpr (Surface) {
        const QuadraticView& q = in.quad;
        const double dX = in.X[j] - in.X[i], dY = in.Y[j] - in.Y[i];
        const RawLink r = raw_link(mxx, mxy, myx, myy, gx, gy, dX, dY, q.inv_length);
        double sx = gx, sy = gy;  // g_ij
        if (quad_i) {
          sx = q.Axx[i] * rx + q.Axy[i] * ry +
               r.w * (q.Cx0[i] * r.q0 + q.Cx1[i] * r.q1 + q.Cx2[i] * r.q2);
          sy = q.Ayx[i] * rx + q.Ayy[i] * ry +
               r.w * (q.Cy0[i] * r.q0 + q.Cy1[i] * r.q1 + q.Cy2[i] * r.q2);
        }
        // -P_j g_ji = Q_j r - w R_j q, R_j = P_j C_j (0 where j has no quadratic correction)
        const double tx = in.Rx0[j] * r.q0 + in.Rx1[j] * r.q1 + in.Rx2[j] * r.q2;
        const double ty = in.Ry0[j] * r.q0 + in.Ry1[j] * r.q1 + in.Ry2[j] * r.q2;
        ax += Aj * ((pxx * sx + pxy * sy) + (in.Qxx[j] * rx + in.Qxy[j] * ry) - r.w * tx);
        ay += Aj * ((pyx * sx + pyy * sy) + (in.Qyx[j] * rx + in.Qyy[j] * ry) - r.w * ty);
      } else {
        ax += Aj * ((pxx * gx + pxy * gy) + (in.Qxx[j] * rx + in.Qxy[j] * ry));
        ay += Aj * ((pyx * gx + pyy * gy) + (in.Qyx[j] * rx + in.Qyy[j] * ry));
      }
      if constexpr (Viscous || Hourglass) {
        const double xjx = in.X[j] + in.ux[j], xjy = in.Y[j] + in.uy[j];
        const double dx = xjx - xi, dy = xjy - yi;  // x_j - x_i
        const ElasticConstants& cj = in.constants[in.material[j]];
        if constexpr (Viscous) {
          // v_ij . x_ij with x_ij = x_i - x_j, v_ij = v_i - v_j: same as (v_j - v_i).(x_j - x_i)
          const double vr = (in.vx[j] - in.vx[i]) * dx + (in.vy[j] - in.vy[i]) * dy;
          if (vr < 0) {
            const double mu = h * vr / (dx * dx + dy * dy + eps_h2);
            const double rho_j = in.density[j];
            const double rho_ij = 0.5 * (rho_i + rho_j);
            const double c = 0.5 * (ci.wave_speed + cj.wave_speed);
            const double Pi = (-o.viscosity_alpha * c * mu + o.viscosity_beta * mu * mu) / rho_ij;
            // (g_ij - g_ji) / 2 = (g_ij + B_j r) / 2
            const double s = 0.5 * rho_j * Aj * Pi;
            vix -= s * (gx + in.Bxx[j] * rx + in.Bxy[j] * ry);
            viy -= s * (gy + in.Byx[j] * rx + in.Byy[j] * ry);
          }
        }
        if constexpr (Hourglass) {
          const double Xx = in.X[j] - in.X[i], Xy = in.Y[j] - in.Y[i];
          const double R2 = Xx * Xx + Xy * Xy;
          const double r2 = dx * dx + dy * dy;
          // (F_i + F_j) X_ij - 2 x_ij; delta / r = e . x_ij / r^2 (no square root needed)
          const double ex = (in.Fxx[i] + in.Fxx[j]) * Xx + (in.Fxy[i] + in.Fxy[j]) * Xy - 2 * dx;
          const double ey = (in.Fyx[i] + in.Fyx[j]) * Xx + (in.Fyy[i] + in.Fyy[j]) * Xy - 2 * dy;
          const double E = 0.5 * (ci.youngs + cj.youngs);
          const double s = E * Aj * L.W[k] * (ex * dx + ey * dy) / (R2 * r2);
          hgx -= s * dx;
          hgy -= s * dy;
        }
      }
    }
    const double Vi = in.volume[i];
    double f_x = Vi * ax, f_y = Vi * ay;
    if constexpr (Viscous) {
      f_x += in.mass[i] * vix;
      f_y += in.mass[i] * viy;
    }
    if constexpr (Hourglass) {
      const double g = 0.5 * o.hourglass * Vi;
      f_x += g * hgx;
      f_y += g * hgy;
    }
    fx[i] = f_x + cx;
    fy[i] = f_y + cy;
  }
}

template <bool Viscous, bool Hourglass>
void momentum_rows(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                   std::span<double> fy, std::size_t begin, std::size_t end) {
  if (in.surface.empty()) {
    for (std::size_t i = begin; i < end; ++i) momentum_row<Viscous, Hourglass, false>(in, o, fx, fy, i);
    return;
  }
  for (std::size_t i = begin; i < end; ++i) {
    if (in.surface[i]) momentum_row<Viscous, Hourglass, true>(in, o, fx, fy, i);
    else momentum_row<Viscous, Hourglass, false>(in, o, fx, fy, i);
  }
}

// ---------------------------------------------------------------- the SIMD path
// The rows without the surface correction, a batch of links at a time (xsimd, the widest
// instruction set the build targets). A batch may run past the end of its row into the next
// one (the link arrays are contiguous): those lanes, and broken links, are masked out, so a
// row of 28 links takes 4 batches of 8 and no scalar tail. Only where a batch would run past
// the end of the link arrays (the last rows) the remaining links go through the scalar
// loop. The arithmetic is the reference's, but for the viscous term: mu / rho_ij and
// mu^2 / rho_ij from one division, h v.x / ((r^2 + eps h^2) rho_ij), instead of two. Sums
// run in another order, so results agree with the reference to round-off, and depend on the
// row and the link arrays only: the same for any split of rows among threads.

using Batch = xsimd::batch<double>;
constexpr std::size_t kLanes = Batch::size;

// Gathers by particle index. With AVX-512 straight from the 32-bit indices (xsimd 8 gathers
// only with 64-bit ones, and GCC 12 warns on its unmasked gather); otherwise xsimd's.
// With a lane mask, masked-out lanes read nothing and hold 0.
using Lanes = Batch::batch_bool_type;
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__)
static_assert(kLanes == 8, "AVX-512: 8 doubles a batch");
using Index = __m256i;
inline Index load_index(const std::uint32_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
inline Batch gather(const double* a, const Index& j) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, j, a, 8);
}
inline Batch gather(const double* a, const Index& j, const Lanes& m) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), static_cast<__mmask8>(m), j, a, 8);
}
/// The lanes l < count whose link is intact (one 8-byte load and a byte test).
inline Lanes live_lanes(const std::uint8_t* intact, std::size_t count) {
  const __m128i b = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(intact));
  const auto on = static_cast<unsigned>(_mm_test_epi8_mask(b, b)) & ((1u << count) - 1u);
  return Lanes(static_cast<__mmask8>(on));
}
#else
using Index = xsimd::batch<std::int64_t>;
static_assert(Index::size == kLanes, "as many 64-bit indices as doubles");
inline Index load_index(const std::uint32_t* p) {
  alignas(64) std::int64_t v[kLanes];
  for (std::size_t l = 0; l < kLanes; ++l) v[l] = p[l];
  return Index::load_aligned(v);
}
inline Batch gather(const double* a, const Index& j) { return Batch::gather(a, j); }
inline Batch gather(const double* a, const Index& j, const Lanes& m) {
  return xsimd::select(m, Batch::gather(a, j), Batch(0.0));
}
inline Lanes live_lanes(const std::uint8_t* intact, std::size_t count) {
  alignas(64) double on[kLanes];
  for (std::size_t l = 0; l < kLanes; ++l) on[l] = (l < count && intact[l]) ? 1.0 : 0.0;
  return Batch::load_aligned(on) != Batch(0.0);
}
#endif
inline Batch gather(std::span<const double> a, const Index& j, const Lanes& m) {
  return gather(a.data(), j, m);
}
inline Batch gather(std::span<const double> a, const Index& j) { return gather(a.data(), j); }

/// The sum of the lanes, in lane order (xsimd::hadd trips GCC 12's uninitialised warning).
inline double lane_sum(const Batch& b) {
  alignas(64) double v[kLanes];
  b.store_aligned(v);
  double s = 0;
  for (const double x : v) s += x;
  return s;
}

/// Per-material constants that the link terms gather by j, and what a row needs of them.
struct MaterialTables {
  std::vector<double> wave_speed, youngs;
  bool uniform = true;  // one material: no gather by material
};

MaterialTables material_tables(const MomentumInput& in) {
  MaterialTables t;
  for (const ElasticConstants& c : in.constants) {
    t.wave_speed.push_back(c.wave_speed);
    t.youngs.push_back(c.youngs);
  }
  t.uniform = in.constants.size() <= 1;
  return t;
}

/// One link of row i, scalar, accumulating as momentum_row's plain (not surface) loop does;
/// the SIMD row's tail at the end of the link arrays.
template <bool Viscous, bool Hourglass>
inline void link_scalar(const MomentumInput& in, const MomentumOptions& o, std::size_t i,
                        std::uint32_t k, const double m[4], double acc[6]) {
  const LinkView& L = in.links;
  if (!L.intact[k]) return;
  const std::uint32_t j = L.neighbour[k];
  const double Aj = in.area[j];
  const double gx = L.dWx[k], gy = L.dWy[k];
  const double rx = m[0] * gx + m[1] * gy, ry = m[2] * gx + m[3] * gy;
  acc[0] += Aj * ((in.Pxx[i] * gx + in.Pxy[i] * gy) + (in.Qxx[j] * rx + in.Qxy[j] * ry));
  acc[1] += Aj * ((in.Pyx[i] * gx + in.Pyy[i] * gy) + (in.Qyx[j] * rx + in.Qyy[j] * ry));
  if constexpr (Viscous || Hourglass) {
    const double dx = in.X[j] + in.ux[j] - (in.X[i] + in.ux[i]);
    const double dy = in.Y[j] + in.uy[j] - (in.Y[i] + in.uy[i]);
    const ElasticConstants& ci = in.constants[in.material[i]];
    const ElasticConstants& cj = in.constants[in.material[j]];
    if constexpr (Viscous) {
      const double vr = (in.vx[j] - in.vx[i]) * dx + (in.vy[j] - in.vy[i]) * dy;
      if (vr < 0) {
        const double mu = o.h * vr / (dx * dx + dy * dy + 0.01 * o.h * o.h);
        const double rho_j = in.density[j];
        const double rho_ij = 0.5 * (in.density[i] + rho_j);
        const double c = 0.5 * (ci.wave_speed + cj.wave_speed);
        const double Pi = (-o.viscosity_alpha * c * mu + o.viscosity_beta * mu * mu) / rho_ij;
        const double s = 0.5 * rho_j * Aj * Pi;
        acc[2] -= s * (gx + in.Bxx[j] * rx + in.Bxy[j] * ry);
        acc[3] -= s * (gy + in.Byx[j] * rx + in.Byy[j] * ry);
      }
    }
    if constexpr (Hourglass) {
      const double Xx = in.X[j] - in.X[i], Xy = in.Y[j] - in.Y[i];
      const double R2 = Xx * Xx + Xy * Xy;
      const double r2 = dx * dx + dy * dy;
      const double ex = (in.Fxx[i] + in.Fxx[j]) * Xx + (in.Fxy[i] + in.Fxy[j]) * Xy - 2 * dx;
      const double ey = (in.Fyx[i] + in.Fyx[j]) * Xx + (in.Fyy[i] + in.Fyy[j]) * Xy - 2 * dy;
      const double E = 0.5 * (ci.youngs + cj.youngs);
      const double s = E * Aj * L.W[k] * (ex * dx + ey * dy) / (R2 * r2);
      acc[4] -= s * dx;
      acc[5] -= s * dy;
    }
  }
}

/// Row i on the SIMD path (see above).
template <bool Viscous, bool Hourglass>
void momentum_row_simd(const MomentumInput& in, const MomentumOptions& o,
                       const MaterialTables& mt, std::span<double> fx, std::span<double> fy,
                       std::size_t i) {
  const LinkView& L = in.links;
  const std::uint32_t k0 = L.offsets[i], k1 = L.offsets[i + 1];
  const std::size_t total = L.neighbour.size();
  const double bdet = in.Bxx[i] * in.Byy[i] - in.Bxy[i] * in.Byx[i];
  const double m[4] = {in.Byy[i] / bdet, -in.Bxy[i] / bdet, -in.Byx[i] / bdet,
                       in.Bxx[i] / bdet};
  const Batch mxx(m[0]), mxy(m[1]), myx(m[2]), myy(m[3]);
  const Batch pxx(in.Pxx[i]), pxy(in.Pxy[i]), pyx(in.Pyx[i]), pyy(in.Pyy[i]);
  const Batch zero(0.0);
  Batch ax = zero, ay = zero, vix = zero, viy = zero, hgx = zero, hgy = zero;
  [[maybe_unused]] const std::size_t mi = in.material[i];
  [[maybe_unused]] const Batch Xi(in.X[i]), Yi(in.Y[i]);
  [[maybe_unused]] const Batch xi(in.X[i] + in.ux[i]), yi(in.Y[i] + in.uy[i]);
  [[maybe_unused]] const Batch vxi(in.vx[i]), vyi(in.vy[i]);
  [[maybe_unused]] const Batch rho_i(in.density[i]);
  [[maybe_unused]] const Batch eps_h2(0.01 * o.h * o.h), h(o.h);
  [[maybe_unused]] const Batch alpha(o.viscosity_alpha), beta(o.viscosity_beta);
  [[maybe_unused]] const Batch c_uniform(mt.wave_speed.empty() ? 0.0 : mt.wave_speed[0]);
  [[maybe_unused]] const Batch E_uniform(mt.youngs.empty() ? 0.0 : mt.youngs[0]);
  [[maybe_unused]] const Batch ci(mt.wave_speed.empty() ? 0.0 : mt.wave_speed[mi]);
  [[maybe_unused]] const Batch Ei(mt.youngs.empty() ? 0.0 : mt.youngs[mi]);
  [[maybe_unused]] const Batch Fxxi(Hourglass ? in.Fxx[i] : 0.0), Fxyi(Hourglass ? in.Fxy[i] : 0.0);
  [[maybe_unused]] const Batch Fyxi(Hourglass ? in.Fyx[i] : 0.0), Fyyi(Hourglass ? in.Fyy[i] : 0.0);
  std::uint32_t k = k0;
  for (; k < k1 && k + kLanes <= total; k += kLanes) {
    const std::size_t count = std::min<std::size_t>(kLanes, k1 - k);
    const Index j = load_index(&L.neighbour[k]);
    const Lanes live = live_lanes(&L.intact[k], count);
    const Batch Aj = gather(in.area, j, live);
    const Batch gx = Batch::load_unaligned(&L.dWx[k]), gy = Batch::load_unaligned(&L.dWy[k]);
    const Batch rx = mxx * gx + mxy * gy, ry = myx * gx + myy * gy;
    ax += Aj * ((pxx * gx + pxy * gy) + (gather(in.Qxx, j, live) * rx + gather(in.Qxy, j, live) * ry));
    ay += Aj * ((pyx * gx + pyy * gy) + (gather(in.Qyx, j, live) * rx + gather(in.Qyy, j, live) * ry));
    if constexpr (Viscous || Hourglass) {
      const Batch dx = gather(in.X, j, live) + gather(in.ux, j, live) - xi;
      const Batch dy = gather(in.Y, j, live) + gather(in.uy, j, live) - yi;
      alignas(64) std::uint32_t mj[kLanes] = {};
      if (!mt.uniform) {
        for (std::size_t l = 0; l < kLanes; ++l) mj[l] = in.material[L.neighbour[k + l]];
      }
      if constexpr (Viscous) {
        const Batch vr = (gather(in.vx, j, live) - vxi) * dx + (gather(in.vy, j, live) - vyi) * dy;
        const auto approach = live && (vr < zero);
        if (xsimd::any(approach)) {
          const Batch rho_j = gather(in.density, j, approach);
          const Batch rho_ij = 0.5 * (rho_i + rho_j);
          const Batch c = mt.uniform ? c_uniform
                                     : 0.5 * (ci + gather(mt.wave_speed.data(), load_index(mj)));
          const Batch mu_rho = h * vr / ((dx * dx + dy * dy + eps_h2) * rho_ij);  // mu / rho_ij
          const Batch Pi = (beta * (mu_rho * rho_ij) - alpha * c) * mu_rho;
          const Batch s = xsimd::select(approach, 0.5 * rho_j * Aj * Pi, zero);
          vix -= s * (gx + gather(in.Bxx, j, approach) * rx + gather(in.Bxy, j, approach) * ry);
          viy -= s * (gy + gather(in.Byx, j, approach) * rx + gather(in.Byy, j, approach) * ry);
        }
      }
      if constexpr (Hourglass) {
        const Batch Xx = gather(in.X, j, live) - Xi, Xy = gather(in.Y, j, live) - Yi;
        const Batch R2 = Xx * Xx + Xy * Xy;
        const Batch r2 = dx * dx + dy * dy;
        const Batch ex = (Fxxi + gather(in.Fxx, j, live)) * Xx + (Fxyi + gather(in.Fxy, j, live)) * Xy - 2.0 * dx;
        const Batch ey = (Fyxi + gather(in.Fyx, j, live)) * Xx + (Fyyi + gather(in.Fyy, j, live)) * Xy - 2.0 * dy;
        const Batch E = mt.uniform ? E_uniform
                                   : 0.5 * (Ei + gather(mt.youngs.data(), load_index(mj)));
        const Batch W = Batch::load_unaligned(&L.W[k]);
        // masked lanes may have j = i (R2 = 0): select, not a product with 0
        const Batch s = xsimd::select(live, E * Aj * W * (ex * dx + ey * dy) / (R2 * r2), zero);
        hgx -= s * dx;
        hgy -= s * dy;
      }
    }
  }
  double acc[6] = {0, 0, 0, 0, 0, 0};
  for (; k < k1; ++k) link_scalar<Viscous, Hourglass>(in, o, i, k, m, acc);
  double cx = 0, cy = 0;
  if (o.contact) {
    for (std::uint32_t q = k0; q < k1; ++q) {
      if (!L.intact[q]) contact_force(in, i, q, cx, cy);
    }
  }
  const double Vi = in.volume[i];
  double f_x = Vi * (lane_sum(ax) + acc[0]);
  double f_y = Vi * (lane_sum(ay) + acc[1]);
  if constexpr (Viscous) {
    f_x += in.mass[i] * (lane_sum(vix) + acc[2]);
    f_y += in.mass[i] * (lane_sum(viy) + acc[3]);
  }
  if constexpr (Hourglass) {
    const double g = 0.5 * o.hourglass * Vi;
    f_x += g * (lane_sum(hgx) + acc[4]);
    f_y += g * (lane_sum(hgy) + acc[5]);
  }
  fx[i] = f_x + cx;
  fy[i] = f_y + cy;
}

template <bool Viscous, bool Hourglass>
void momentum_rows_simd(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                        std::span<double> fy, std::size_t begin, std::size_t end) {
  const MaterialTables mt = material_tables(in);
  for (std::size_t i = begin; i < end; ++i) {
    if (!in.surface.empty() && in.surface[i]) {
      momentum_row<Viscous, Hourglass, true>(in, o, fx, fy, i);
    } else {
      momentum_row_simd<Viscous, Hourglass>(in, o, mt, fx, fy, i);
    }
  }
}

}  // namespace

void momentum_reference(const MomentumInput& in, const MomentumOptions& options,
                        std::span<double> fx, std::span<double> fy, std::size_t begin,
                        std::size_t end) {
  const bool visc = options.viscosity_alpha > 0 || options.viscosity_beta > 0;
  const bool hg = options.hourglass > 0;
  if (visc && hg) momentum_rows<true, true>(in, options, fx, fy, begin, end);
  else if (visc) momentum_rows<true, false>(in, options, fx, fy, begin, end);
  else if (hg) momentum_rows<false, true>(in, options, fx, fy, begin, end);
  else momentum_rows<false, false>(in, options, fx, fy, begin, end);
}

void momentum(const MomentumInput& in, const MomentumOptions& options, std::span<double> fx,
              std::span<double> fy, std::size_t begin, std::size_t end) {
  const bool visc = options.viscosity_alpha > 0 || options.viscosity_beta > 0;
  const bool hg = options.hourglass > 0;
  if (visc && hg) momentum_rows_simd<true, true>(in, options, fx, fy, begin, end);
  else if (visc) momentum_rows_simd<true, false>(in, options, fx, fy, begin, end);
  else if (hg) momentum_rows_simd<false, true>(in, options, fx, fy, begin, end);
  else momentum_rows_simd<false, false>(in, options, fx, fy, begin, end);
}

void correct_piola(std::span<const double> Pxx, std::span<const double> Pxy,
                   std::span<const double> Pyx, std::span<const double> Pyy,
                   std::span<const double> Bxx, std::span<const double> Bxy,
                   std::span<const double> Byx, std::span<const double> Byy,
                   std::span<double> Qxx, std::span<double> Qxy, std::span<double> Qyx,
                   std::span<double> Qyy, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    Qxx[i] = Pxx[i] * Bxx[i] + Pxy[i] * Byx[i];
    Qxy[i] = Pxx[i] * Bxy[i] + Pxy[i] * Byy[i];
    Qyx[i] = Pyx[i] * Bxx[i] + Pyy[i] * Byx[i];
    Qyy[i] = Pyx[i] * Bxy[i] + Pyy[i] * Byy[i];
  }
}

void consistency_force(const ConsistencyInput& in, std::span<double> fx, std::span<double> fy,
                       std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  for (std::size_t r = begin; r < end; ++r) {
    const std::uint32_t i = in.rows[r];
    double v = in.volume[i];
    double pxx = v * in.Pxx[i], pxy = v * in.Pxy[i], pyx = v * in.Pyx[i], pyy = v * in.Pyy[i];
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (!L.intact[k]) continue;
      const std::uint32_t j = L.neighbour[k];
      const double vj = in.volume[j];
      v += vj;
      pxx += vj * in.Pxx[j];
      pxy += vj * in.Pxy[j];
      pyx += vj * in.Pyx[j];
      pyy += vj * in.Pyy[j];
    }
    const double cx = in.cx[r] / v, cy = in.cy[r] / v;
    fx[i] -= pxx * cx + pxy * cy;
    fy[i] -= pyx * cx + pyy * cy;
  }
}

void surface_piola(std::span<const double> Pxx, std::span<const double> Pxy,
                   std::span<const double> Pyx, std::span<const double> Pyy,
                   const QuadraticView& q, const SurfacePiola& out, std::size_t begin,
                   std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    if (!q.on[i]) continue;
    out.Qxx[i] = Pxx[i] * q.Axx[i] + Pxy[i] * q.Ayx[i];
    out.Qxy[i] = Pxx[i] * q.Axy[i] + Pxy[i] * q.Ayy[i];
    out.Qyx[i] = Pyx[i] * q.Axx[i] + Pyy[i] * q.Ayx[i];
    out.Qyy[i] = Pyx[i] * q.Axy[i] + Pyy[i] * q.Ayy[i];
    out.Rx0[i] = Pxx[i] * q.Cx0[i] + Pxy[i] * q.Cy0[i];
    out.Rx1[i] = Pxx[i] * q.Cx1[i] + Pxy[i] * q.Cy1[i];
    out.Rx2[i] = Pxx[i] * q.Cx2[i] + Pxy[i] * q.Cy2[i];
    out.Ry0[i] = Pyx[i] * q.Cx0[i] + Pyy[i] * q.Cy0[i];
    out.Ry1[i] = Pyx[i] * q.Cx1[i] + Pyy[i] * q.Cy1[i];
    out.Ry2[i] = Pyx[i] * q.Cx2[i] + Pyy[i] * q.Cy2[i];
  }
}

}  // namespace htmsph
