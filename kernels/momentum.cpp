#include "kernels/momentum.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "kernels/simd.hpp"
#include "kernels/simd/paths.hpp"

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

/// Row i where the row or a neighbour has the quadratic surface correction, so a link's
/// gradients are g_ij = A_i r + w C_i q and -g_ji = A_j r - w C_j q (gradient_correction.hpp),
/// one link at a time on every path (the other rows: momentum_row_quads).
template <bool Viscous, bool Hourglass>
inline void momentum_surface_row_of(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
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
    const bool quad_i = in.quad.on[i];
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (!L.intact[k]) continue;
      const std::uint32_t j = L.neighbour[k];
      const double Aj = in.area[j];
      const double gx = L.dWx[k], gy = L.dWy[k];
      const double rx = mxx * gx + mxy * gy, ry = myx * gx + myy * gy;  // raw gradient
      {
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

/// Row i without the surface correction in the SIMD paths' order and arithmetic
/// (kernels/simd/momentum_rows.hpp): lane l of the row takes the links k0 + 4 b + l, each
/// link's force on i complete (V_i A_j, m_i, gamma V_i / 2 applied per link; a broken link's
/// terms computed and multiplied by 0), the lanes past the row's end add +0, the lane sums
/// are added in lane order. G: the gradients and W in double, or the links' float copies.
template <bool Viscous, bool Hourglass, typename G>
void momentum_row_quads(const MomentumInput& in, const MomentumOptions& o, const G* gxs,
                        const G* gys, const G* Ws, std::span<double> fx, std::span<double> fy,
                        std::size_t i) {
  const LinkView& L = in.links;
  const double bdet = in.Bxx[i] * in.Byy[i] - in.Bxy[i] * in.Byx[i];
  const double mxx = in.Byy[i] / bdet, mxy = -in.Bxy[i] / bdet;
  const double myx = -in.Byx[i] / bdet, myy = in.Bxx[i] / bdet;
  const double pxx = in.Pxx[i], pxy = in.Pxy[i], pyx = in.Pyx[i], pyy = in.Pyy[i];
  const double Vi = in.volume[i], xi = in.X[i] + in.ux[i], yi = in.Y[i] + in.uy[i];
  const double vxi = in.vx[i], vyi = in.vy[i], rho_i = in.density[i];
  const ElasticConstants& mi = in.constants[in.material[i]];
  const double ci = mi.wave_speed, Ei = mi.youngs;
  const double half_mi = 0.5 * in.mass[i], hg = 0.5 * o.hourglass * in.volume[i];
  const double h = o.h, eps_h2 = 0.01 * o.h * o.h;
  const double alpha = o.viscosity_alpha, beta = o.viscosity_beta;
  double sx[4] = {0, 0, 0, 0}, sy[4] = {0, 0, 0, 0};
  const std::uint32_t k0 = L.offsets[i], k1 = L.offsets[i + 1];
  for (std::uint32_t k = k0; k < k1; ++k) {
    const std::uint32_t j = L.neighbour[k];
    const bool live = L.intact[k] != 0;
    const double gx = gxs[k], gy = gys[k];
    const double Aj = in.area[j];
    const double VA = live ? Vi * Aj : 0.0;
    const double rx = mxx * gx + mxy * gy, ry = myx * gx + myy * gy;
    double f_x = VA * ((pxx * gx + pxy * gy) + (in.Qxx[j] * rx + in.Qxy[j] * ry));
    double f_y = VA * ((pyx * gx + pyy * gy) + (in.Qyx[j] * rx + in.Qyy[j] * ry));
    if constexpr (Viscous || Hourglass) {
      const double dx = (in.X[j] + in.ux[j]) - xi, dy = (in.Y[j] + in.uy[j]) - yi;
      const double r2 = dx * dx + dy * dy;
      const ElasticConstants& mj = in.constants[in.material[j]];
      if constexpr (Viscous) {
        const double rho_j = in.density[j];
        const double rho_ij = 0.5 * (rho_i + rho_j);
        const double inv_v = 1.0 / ((r2 + eps_h2) * rho_ij);
        const double vr = (in.vx[j] - vxi) * dx + (in.vy[j] - vyi) * dy;
        const bool approach = live && vr < 0.0;
        const double c = 0.5 * (ci + mj.wave_speed);
        const double mu_rho = h * vr * inv_v;  // mu / rho_ij
        const double Pi = (beta * (mu_rho * rho_ij) - alpha * c) * mu_rho;
        const double s = approach ? half_mi * rho_j * Aj * Pi : 0.0;
        f_x = f_x - s * (gx + in.Bxx[j] * rx + in.Bxy[j] * ry);
        f_y = f_y - s * (gy + in.Byx[j] * rx + in.Byy[j] * ry);
      }
      if constexpr (Hourglass) {
        const double Xx = in.X[j] - in.X[i], Xy = in.Y[j] - in.Y[i];
        const double inv_h = 1.0 / ((Xx * Xx + Xy * Xy) * r2);
        const double ex =
            (in.Fxx[i] + in.Fxx[j]) * Xx + (in.Fxy[i] + in.Fxy[j]) * Xy - 2.0 * dx;
        const double ey =
            (in.Fyx[i] + in.Fyx[j]) * Xx + (in.Fyy[i] + in.Fyy[j]) * Xy - 2.0 * dy;
        const double E = 0.5 * (Ei + mj.youngs);
        const double Wk = Ws[k];
        const double s = live ? hg * E * Aj * Wk * (ex * dx + ey * dy) * inv_h : 0.0;
        f_x = f_x - s * dx;
        f_y = f_y - s * dy;
      }
    }
    sx[(k - k0) % 4] += f_x;
    sy[(k - k0) % 4] += f_y;
  }
  for (std::uint32_t l = (k1 - k0) % 4; l != 0 && l < 4; ++l) {
    sx[l] += 0.0;
    sy[l] += 0.0;
  }
  fx[i] = ((sx[0] + sx[1]) + sx[2]) + sx[3];
  fy[i] = ((sy[0] + sy[1]) + sy[2]) + sy[3];
}

template <bool Viscous, bool Hourglass>
void momentum_rows(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                   std::span<double> fy, std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  const bool single = L.float_gradients();
  for (std::size_t i = begin; i < end; ++i) {
    if (!in.surface.empty() && in.surface[i]) {
      momentum_surface_row_of<Viscous, Hourglass>(in, o, fx, fy, i);
    } else if (single) {
      momentum_row_quads<Viscous, Hourglass>(in, o, L.dWxf.data(), L.dWyf.data(), L.Wf.data(),
                                             fx, fy, i);
    } else {
      momentum_row_quads<Viscous, Hourglass>(in, o, L.dWx.data(), L.dWy.data(), L.W.data(), fx,
                                             fy, i);
    }
  }
}

/// Whether in carries records for the SIMD paths with these options.
bool has_records(const MomentumInput& in, bool hourglass) {
  const std::size_t n = in.links.offsets.size() - 1;
  return in.packed_stride >= momentum_pack_stride(hourglass) &&
         in.packed.size() >= n * in.packed_stride;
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
  if (has_records(in, options.hourglass > 0)) {
    if (const simd::Kernels* k = simd::kernels())
      return k->momentum(in, options, fx, fy, begin, end);
  }
  momentum_reference(in, options, fx, fy, begin, end);
}

void momentum_surface_row(const MomentumInput& in, const MomentumOptions& options,
                          std::span<double> fx, std::span<double> fy, std::size_t i) {
  const bool visc = options.viscosity_alpha > 0 || options.viscosity_beta > 0;
  const bool hg = options.hourglass > 0;
  if (visc && hg) momentum_surface_row_of<true, true>(in, options, fx, fy, i);
  else if (visc) momentum_surface_row_of<true, false>(in, options, fx, fy, i);
  else if (hg) momentum_surface_row_of<false, true>(in, options, fx, fy, i);
  else momentum_surface_row_of<false, false>(in, options, fx, fy, i);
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

bool momentum_has_simd_path() { return simd_path() != SimdPath::scalar; }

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
