#include "kernels/momentum.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <xsimd/xsimd.hpp>

#include "kernels/avx2_lanes.hpp"
#include "kernels/simd.hpp"

namespace htmsph {

namespace {

/// What a viscous or hourglass-controlled row keeps of itself across its links.
struct RowPoint {
  double xi, yi;   // current position (m)
  double rho_i;    // density (kg/m^3)
  double eps_h2;   // 0.01 h^2 (m^2)
};

/// Link k (i -> j) of a row: the artificial viscosity (Eq. 27) into (vix, viy) and the
/// hourglass control into (hgx, hgy), from the raw gradient (rx, ry).
template <bool Viscous, bool Hourglass>
inline void dissipative_link(const MomentumInput& in, const MomentumOptions& o, std::size_t i,
                             std::uint32_t k, double rx, double ry, const RowPoint& p,
                             const ElasticConstants& ci, double& vix, double& viy, double& hgx,
                             double& hgy) {
  const LinkView& L = in.links;
  const std::uint32_t j = L.neighbour[k];
  const double Aj = in.area[j];
  [[maybe_unused]] const double gx = L.dWx[k], gy = L.dWy[k];
  const double xi = p.xi, yi = p.yi;
  const double xjx = in.X[j] + in.ux[j], xjy = in.Y[j] + in.uy[j];
  const double dx = xjx - xi, dy = xjy - yi;  // x_j - x_i
  const ElasticConstants& cj = in.constants[in.material[j]];
  if constexpr (Viscous) {
    // v_ij . x_ij with x_ij = x_i - x_j, v_ij = v_i - v_j: same as (v_j - v_i).(x_j - x_i)
    const double vr = (in.vx[j] - in.vx[i]) * dx + (in.vy[j] - in.vy[i]) * dy;
    if (vr < 0) {
      const double mu = o.h * vr / (dx * dx + dy * dy + p.eps_h2);
      const double rho_j = in.density[j];
      const double rho_ij = 0.5 * (p.rho_i + rho_j);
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

/// Row i. Surface: the row or a neighbour has the quadratic correction, so a link's
/// gradients are g_ij = A_i r + w C_i q and -g_ji = A_j r - w C_j q (gradient_correction.hpp);
/// otherwise g_ij = B_i r and -g_ji = B_j r, read as the stored gradient and Q_j r.
template <bool Viscous, bool Hourglass, bool Surface>
inline void momentum_row(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                         std::span<double> fy, std::size_t i) {
  const LinkView& L = in.links;
  [[maybe_unused]] const double eps_h2 = 0.01 * o.h * o.h;
  {
    const double pxx = in.Pxx[i], pxy = in.Pxy[i], pyx = in.Pyx[i], pyy = in.Pyy[i];
    // M = B_i^-1 turns a corrected gradient back into the raw one
    const double bdet = in.Bxx[i] * in.Byy[i] - in.Bxy[i] * in.Byx[i];
    const double mxx = in.Byy[i] / bdet, mxy = -in.Bxy[i] / bdet;
    const double myx = -in.Byx[i] / bdet, myy = in.Bxx[i] / bdet;
    double ax = 0, ay = 0;  // sum_k A_j (P_i g_ij - P_j g_ji)
    double vix = 0, viy = 0;  // viscous force
    double hgx = 0, hgy = 0;  // hourglass force / (V_i gamma / 2)
    [[maybe_unused]] const ElasticConstants& ci = in.constants[in.material[i]];
    [[maybe_unused]] const double xi = in.X[i] + in.ux[i], yi = in.Y[i] + in.uy[i];
    [[maybe_unused]] const double rho_i = in.density[i];
    [[maybe_unused]] const bool quad_i = Surface && in.quad.on[i];
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (!L.intact[k]) continue;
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
        dissipative_link<Viscous, Hourglass>(in, o, i, k, rx, ry, {xi, yi, rho_i, eps_h2}, ci,
                                             vix, viy, hgx, hgy);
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
    fx[i] = f_x;
    fy[i] = f_y;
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
// The rows without the surface correction, four links at a time (xsimd batches of 4
// doubles, AVX2). A neighbour's values are not gathered from a dozen arrays (one gather
// instruction per value and batch, the old path's cost) but read from
// its record of pack_momentum: 16 (24 with hourglass control) doubles in one or two cache
// lines, four contiguous loads per lane and batch, turned into one batch per value by a 4 x 4
// transpose. A row's last batch masks its lanes past the row end (they read the row's own
// record; the link arrays by masked loads, not through a stack copy, whose 32-byte reload of
// four 8-byte stores would wait for them) and broken links. Each lane's force on i is
// complete (V_i, m_i and gamma V_i / 2 applied per link, link_forces): one pair of
// accumulators per row. The arithmetic is the reference's, but for the viscous term:
// mu / rho_ij and mu^2 / rho_ij from one division, h v.x / ((r^2 + eps h^2) rho_ij), instead
// of two. Sums run in another order, so results agree with the reference to round-off, and
// depend on the row and the link arrays only: the same for any split of rows among threads.

#if defined(__AVX2__)
constexpr bool kPackedPath = true;
using Batch = xsimd::batch<double, xsimd::avx2>;
using Lanes = Batch::batch_bool_type;
static_assert(Batch::size == 4, "AVX2: 4 doubles a batch");

/// The four doubles at offset g of the lanes' records, one batch per value: out[c] holds
/// record[l][g + c] in lane l.
inline void load_group(const double* const rec[4], std::size_t g, Batch out[4]) {
  __m256d v[4];
  avx2::load_transposed(rec, g, v);
  for (int c = 0; c < 4; ++c) out[c] = Batch(v[c]);
}

/// The two doubles at offset g of the lanes' records, one batch per value (load_group for a
/// group of two: four 16-byte loads, two inserts and two unpacks).
inline void load_pair(const double* const rec[4], std::size_t g, Batch out[2]) {
  const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(rec[0] + g)),
                                         _mm_loadu_pd(rec[2] + g), 1);  // r0 | r2
  const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(rec[1] + g)),
                                         _mm_loadu_pd(rec[3] + g), 1);  // r1 | r3
  out[0] = Batch(_mm256_unpacklo_pd(a, b));
  out[1] = Batch(_mm256_unpackhi_pd(a, b));
}


/// Row i's values that every link of its row reads, one batch each.
struct RowBatch {
  Batch mxx, mxy, myx, myy;  // B_i^-1: a corrected gradient back to the raw one
  Batch pxx, pxy, pyx, pyy;  // P_i
  Batch Vi, xi, yi, vxi, vyi, rho_i, ci, Ei;
  Batch half_mi, hg;         // m_i / 2 (viscosity), gamma V_i / 2 (hourglass)
  Batch h, eps_h2, alpha, beta;
  Batch Xi, Yi, Fxxi, Fxyi, Fyxi, Fyyi;  // hourglass control only
  const double* rec;                     // the row's own record
};

template <bool Hourglass>
inline RowBatch row_batch(const MomentumInput& in, const MomentumOptions& o, std::size_t i) {
  using namespace momentum_pack;
  const double* ri = in.packed.data() + i * in.packed_stride;
  const double bdet = in.Bxx[i] * in.Byy[i] - in.Bxy[i] * in.Byx[i];
  RowBatch r;
  r.mxx = Batch(in.Byy[i] / bdet), r.mxy = Batch(-in.Bxy[i] / bdet);
  r.myx = Batch(-in.Byx[i] / bdet), r.myy = Batch(in.Bxx[i] / bdet);
  r.pxx = Batch(in.Pxx[i]), r.pxy = Batch(in.Pxy[i]), r.pyx = Batch(in.Pyx[i]);
  r.pyy = Batch(in.Pyy[i]);
  r.Vi = Batch(in.volume[i]);
  r.xi = Batch(ri[kx]), r.yi = Batch(ri[ky]), r.vxi = Batch(ri[kvx]), r.vyi = Batch(ri[kvy]);
  r.rho_i = Batch(ri[krho]), r.ci = Batch(ri[kc]), r.Ei = Batch(ri[kE]);
  r.half_mi = Batch(0.5 * in.mass[i]), r.hg = Batch(0.5 * o.hourglass * in.volume[i]);
  r.h = Batch(o.h), r.eps_h2 = Batch(0.01 * o.h * o.h);
  r.alpha = Batch(o.viscosity_alpha), r.beta = Batch(o.viscosity_beta);
  if constexpr (Hourglass) {
    r.Xi = Batch(ri[kX]), r.Yi = Batch(ri[kY]);
    r.Fxxi = Batch(ri[kFxx]), r.Fxyi = Batch(ri[kFxy]), r.Fyxi = Batch(ri[kFyx]);
    r.Fyyi = Batch(ri[kFyy]);
  }
  r.rec = ri;
  return r;
}

/// Links [k, k + count) of a row, count <= 4: the lanes' records, which are intact, the
/// corrected gradient and (hourglass control) W. A whole batch reads the link arrays as they
/// are; lanes past the row's end read the row's own record, masked.
struct LinkBatch {
  const double* rec[4];
  Lanes live;
  Batch gx, gy, W;
};

/// Single: the gradients and W from the links' float copies, else the doubles.
template <bool Hourglass, bool Single>
inline LinkBatch link_batch(const MomentumInput& in, const RowBatch& r, std::uint32_t k,
                            std::uint32_t count) {
  const LinkView& L = in.links;
  const auto& gx = [&] { if constexpr (Single) return L.dWxf; else return L.dWx; }();
  const auto& gy = [&] { if constexpr (Single) return L.dWyf; else return L.dWy; }();
  const auto& W = [&] { if constexpr (Single) return L.Wf; else return L.W; }();
  const std::size_t S = in.packed_stride;
  const double* base = in.packed.data();
  LinkBatch b;
  if (count == 4) {
    for (std::uint32_t l = 0; l < 4; ++l) b.rec[l] = base + std::size_t{L.neighbour[k + l]} * S;
    std::uint32_t bytes;
    std::memcpy(&bytes, &L.intact[k], 4);
    b.live = Lanes(avx2::lanes_intact(bytes));
    b.gx = Batch(avx2::load4(&gx[k]));
    b.gy = Batch(avx2::load4(&gy[k]));
    if constexpr (Hourglass) b.W = Batch(avx2::load4(&W[k]));
  } else {
    // lanes l < count: masked loads (no lane past the link arrays' end is read; the loads of
    // a vector assembled from scalar stores would wait for the stores to retire)
    std::uint32_t bytes = 0;
    for (std::uint32_t l = 0; l < count; ++l) {
      b.rec[l] = base + std::size_t{L.neighbour[k + l]} * S;
      bytes |= std::uint32_t{L.intact[k + l]} << (8 * l);
    }
    for (std::uint32_t l = count; l < 4; ++l) b.rec[l] = r.rec;
    b.live = Lanes(avx2::lanes_intact(bytes));
    b.gx = Batch(avx2::masked_load(gx, k, count));
    b.gy = Batch(avx2::masked_load(gy, k, count));
    if constexpr (Hourglass) b.W = Batch(avx2::masked_load(W, k, count));
  }
  return b;
}

/// The force on i (N) of each lane's link, 0 on a masked lane: the reference's terms, each
/// scaled as the reference scales its sums (V_i, m_i, gamma V_i / 2).
template <bool Viscous, bool Hourglass>
inline void link_forces(const RowBatch& r, const LinkBatch& b, Batch& fx, Batch& fy) {
  const Batch zero(0.0);
  Batch g0[4], g1[4];
  load_group(b.rec, 0, g0);  // A, Qxx, Qxy, Qyx
  load_group(b.rec, 4, g1);  // Qyy, x, y, vx
  const Batch Aj = g0[0];
  const Batch VA = xsimd::select(b.live, r.Vi * Aj, zero);
  const Batch rx = r.mxx * b.gx + r.mxy * b.gy, ry = r.myx * b.gx + r.myy * b.gy;
  fx = VA * ((r.pxx * b.gx + r.pxy * b.gy) + (g0[1] * rx + g0[2] * ry));
  fy = VA * ((r.pyx * b.gx + r.pyy * b.gy) + (g0[3] * rx + g1[0] * ry));
  if constexpr (Viscous || Hourglass) {
    const Batch dx = g1[1] - r.xi, dy = g1[2] - r.yi;
    const Batch r2 = dx * dx + dy * dy;
    Batch g2[4], g3[4];
    load_group(b.rec, 8, g2);   // vy, rho, Bxx, Bxy
    load_group(b.rec, 12, g3);  // Byx, Byy, c, E
    [[maybe_unused]] Batch rho_ij, dv, inv_v;  // viscous: (r^2 + eps h^2) rho_ij, its inverse
    [[maybe_unused]] Batch Xx, Xy, dh, inv_h;  // hourglass: |X_ij|^2 r^2, its inverse
    [[maybe_unused]] Batch g4[4], g5[2];
    if constexpr (Viscous) {
      rho_ij = 0.5 * (r.rho_i + g2[1]);
      dv = (r2 + r.eps_h2) * rho_ij;
    }
    if constexpr (Hourglass) {
      load_group(b.rec, 16, g4);  // X, Y, Fxx, Fxy
      load_pair(b.rec, 20, g5);   // Fyx, Fyy
      Xx = g4[0] - r.Xi, Xy = g4[1] - r.Yi;
      dh = (Xx * Xx + Xy * Xy) * r2;
    }
    // a division each, both issued before either term's arithmetic (one shared division,
    // 1 / dv = dh / (dv dh), lengthened the chain and was slower); masked lanes have j = i,
    // so dh = 0 and inf or NaN there: every use is selected away
    if constexpr (Viscous) inv_v = 1.0 / dv;
    if constexpr (Hourglass) inv_h = 1.0 / dh;
    if constexpr (Viscous) {
      const Batch vr = (g1[3] - r.vxi) * dx + (g2[0] - r.vyi) * dy;
      // every batch, without a branch on whether a lane approaches: the branch waited on the
      // batch's longest chain and, mispredicted, flushed the two batches in flight
      // (docs/PERFORMANCE.md)
      const auto approach = b.live && (vr < zero);
      const Batch rho_j = g2[1];
      const Batch c = 0.5 * (r.ci + g3[2]);
      const Batch mu_rho = r.h * vr * inv_v;  // mu / rho_ij
      const Batch Pi = (r.beta * (mu_rho * rho_ij) - r.alpha * c) * mu_rho;
      const Batch s = xsimd::select(approach, r.half_mi * rho_j * Aj * Pi, zero);
      fx -= s * (b.gx + g2[2] * rx + g2[3] * ry);
      fy -= s * (b.gy + g3[0] * rx + g3[1] * ry);
    }
    if constexpr (Hourglass) {
      const Batch ex = (r.Fxxi + g4[2]) * Xx + (r.Fxyi + g4[3]) * Xy - 2.0 * dx;
      const Batch ey = (r.Fyxi + g5[0]) * Xx + (r.Fyyi + g5[1]) * Xy - 2.0 * dy;
      const Batch E = 0.5 * (r.Ei + g3[3]);
      const Batch s =
          xsimd::select(b.live, r.hg * E * Aj * b.W * (ex * dx + ey * dy) * inv_h, zero);
      fx -= s * dx;
      fy -= s * dy;
    }
  }
}

/// Row i on the SIMD path (see above).
template <bool Viscous, bool Hourglass, bool Single>
void momentum_row_simd(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                       std::span<double> fy, std::size_t i) {
  const LinkView& L = in.links;
  const RowBatch r = row_batch<Hourglass>(in, o, i);
  const std::uint32_t k0 = L.offsets[i], k1 = L.offsets[i + 1];
  Batch sx(0.0), sy(0.0);
  for (std::uint32_t k = k0; k < k1; k += 4) {
    const LinkBatch b = link_batch<Hourglass, Single>(in, r, k, std::min<std::uint32_t>(4, k1 - k));
    Batch f_x, f_y;
    link_forces<Viscous, Hourglass>(r, b, f_x, f_y);
    sx += f_x;
    sy += f_y;
  }
  fx[i] = avx2::lane_sum(sx);
  fy[i] = avx2::lane_sum(sy);
}
#else
constexpr bool kPackedPath = false;
#endif

/// Whether in carries records for the SIMD path with these options.
template <bool Hourglass>
bool has_records(const MomentumInput& in) {
  const std::size_t n = in.links.offsets.size() - 1;
  return kPackedPath && in.packed_stride >= momentum_pack_stride(Hourglass) &&
         in.packed.size() >= n * in.packed_stride;
}

template <bool Viscous, bool Hourglass>
void momentum_rows_simd(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                        std::span<double> fy, std::size_t begin, std::size_t end) {
  if (!has_records<Hourglass>(in)) {
    momentum_rows<Viscous, Hourglass>(in, o, fx, fy, begin, end);  // no records: the reference
    return;
  }
#if defined(__AVX2__)
  if (!simd_allows(SimdPath::avx2)) {  // a narrower path forced (kernels/simd.hpp)
    momentum_rows<Viscous, Hourglass>(in, o, fx, fy, begin, end);
    return;
  }
  const auto rows = [&]<bool Single>() {
    for (std::size_t i = begin; i < end; ++i) {
      if (!in.surface.empty() && in.surface[i]) {
        momentum_row<Viscous, Hourglass, true>(in, o, fx, fy, i);
      } else {
        momentum_row_simd<Viscous, Hourglass, Single>(in, o, fx, fy, i);
      }
    }
  };
  if (in.links.float_gradients()) rows.template operator()<true>();
  else rows.template operator()<false>();
#endif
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

bool momentum_has_simd_path() { return kPackedPath && simd_allows(SimdPath::avx2); }

std::size_t momentum_pack_stride(bool hourglass) {
  return hourglass ? momentum_pack::kStrideHourglass : momentum_pack::kStride;
}

void pack_momentum(const MomentumInput& in, bool hourglass, std::span<double> packed,
                   std::size_t begin, std::size_t end) {
  using namespace momentum_pack;
  const std::size_t S = momentum_pack_stride(hourglass);
  for (std::size_t i = begin; i < end; ++i) {
    double* r = packed.data() + i * S;
    const ElasticConstants& c = in.constants[in.material[i]];
    r[kA] = in.area[i];
    r[kQxx] = in.Qxx[i], r[kQxy] = in.Qxy[i], r[kQyx] = in.Qyx[i], r[kQyy] = in.Qyy[i];
    r[kx] = in.X[i] + in.ux[i], r[ky] = in.Y[i] + in.uy[i];
    r[kvx] = in.vx[i], r[kvy] = in.vy[i];
    r[krho] = in.density[i];
    r[kBxx] = in.Bxx[i], r[kBxy] = in.Bxy[i], r[kByx] = in.Byx[i], r[kByy] = in.Byy[i];
    r[kc] = c.wave_speed, r[kE] = c.youngs;
    if (hourglass) {
      r[kX] = in.X[i], r[kY] = in.Y[i];
      r[kFxx] = in.Fxx[i], r[kFxy] = in.Fxy[i], r[kFyx] = in.Fyx[i], r[kFyy] = in.Fyy[i];
      r[22] = r[23] = 0.0;
    }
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
