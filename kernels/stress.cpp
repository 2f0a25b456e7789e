#include "kernels/stress.hpp"

#include <cmath>

namespace htmsph {

ElasticConstants ElasticConstants::from(double E, double nu, double rho, double biot, double beta) {
  ElasticConstants c;
  c.lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
  c.shear = E / (2 * (1 + nu));
  c.biot = biot;
  c.thermal = E / (1 - 2 * nu) * beta;
  c.density = rho;
  c.wave_speed = rho > 0 ? std::sqrt((c.lambda + 2 * c.shear) / rho) : 0.0;
  c.youngs = E;
  return c;
}

namespace {

template <StrainKind Kind>
StressStatus stress_rows(const StressInput& in, const StressOutput& out, std::size_t begin,
                         std::size_t end) {
  StressStatus status;
  const bool has_p = !in.p.empty(), has_T = !in.T.empty(), has_active = !in.active.empty();
  for (std::size_t i = begin; i < end; ++i) {
    if (has_active && in.active[i] == 0) {
      out.sxx[i] = out.syy[i] = out.sxy[i] = out.szz[i] = 0;
      out.Pxx[i] = out.Pxy[i] = out.Pyx[i] = out.Pyy[i] = 0;
      continue;
    }
    const ElasticConstants& c = in.constants[in.material[i]];
    const double fxx = in.Fxx[i], fxy = in.Fxy[i], fyx = in.Fyx[i], fyy = in.Fyy[i];
    const double J = fxx * fyy - fxy * fyx;
    const double dp = has_p ? in.p[i] - in.p0 : 0.0;
    const double dT = has_T ? in.T[i] - in.T0 : 0.0;
    const double coupling = c.biot * dp + c.thermal * dT;  // isotropic, compressive when > 0
    double sxx, syy, sxy, szz, pxx, pxy, pyx, pyy;
    if constexpr (Kind == StrainKind::euler_almansi) {
      const double inv = 1.0 / J;
      // F^-1
      const double ixx = fyy * inv, ixy = -fxy * inv, iyx = -fyx * inv, iyy = fxx * inv;
      // e = (I - F^-T F^-1) / 2
      const double exx = 0.5 * (1 - (ixx * ixx + iyx * iyx));
      const double eyy = 0.5 * (1 - (ixy * ixy + iyy * iyy));
      const double exy = -0.5 * (ixx * ixy + iyx * iyy);
      const double iso = c.lambda * (exx + eyy) - coupling;
      sxx = in.s0xx[i] + iso + 2 * c.shear * exx;
      syy = in.s0yy[i] + iso + 2 * c.shear * eyy;
      sxy = in.s0xy[i] + 2 * c.shear * exy;
      szz = in.s0zz[i] + iso;
      // P = J sigma F^-T: P_ab = J sigma_ac (F^-1)_bc
      pxx = J * (sxx * ixx + sxy * ixy);
      pxy = J * (sxx * iyx + sxy * iyy);
      pyx = J * (sxy * ixx + syy * ixy);
      pyy = J * (sxy * iyx + syy * iyy);
    } else {
      // E = (F^T F - I) / 2
      const double Exx = 0.5 * (fxx * fxx + fyx * fyx - 1);
      const double Eyy = 0.5 * (fxy * fxy + fyy * fyy - 1);
      const double Exy = 0.5 * (fxx * fxy + fyx * fyy);
      const double iso = c.lambda * (Exx + Eyy) - coupling;
      const double Sxx = in.s0xx[i] + iso + 2 * c.shear * Exx;
      const double Syy = in.s0yy[i] + iso + 2 * c.shear * Eyy;
      const double Sxy = in.s0xy[i] + 2 * c.shear * Exy;
      const double Szz = in.s0zz[i] + iso;
      // P = F S
      pxx = fxx * Sxx + fxy * Sxy;
      pxy = fxx * Sxy + fxy * Syy;
      pyx = fyx * Sxx + fyy * Sxy;
      pyy = fyx * Sxy + fyy * Syy;
      // sigma = P F^T / J
      const double inv = 1.0 / J;
      sxx = (pxx * fxx + pxy * fxy) * inv;
      syy = (pyx * fyx + pyy * fyy) * inv;
      sxy = (pxx * fyx + pxy * fyy) * inv;
      szz = Szz * inv;
    }
    out.sxx[i] = sxx;
    out.syy[i] = syy;
    out.sxy[i] = sxy;
    out.szz[i] = szz;
    out.Pxx[i] = pxx;
    out.Pxy[i] = pxy;
    out.Pyx[i] = pyx;
    out.Pyy[i] = pyy;
    if (status.ok() && !(J > 0 && std::isfinite(pxx + pxy + pyx + pyy + szz))) {
      status.particle = i;
      status.det_F = J;
    }
  }
  return status;
}

}  // namespace

StressStatus stress(const StressInput& in, const StressOutput& out, StrainKind strain,
                    std::size_t begin, std::size_t end) {
  return strain == StrainKind::euler_almansi
             ? stress_rows<StrainKind::euler_almansi>(in, out, begin, end)
             : stress_rows<StrainKind::green_lagrange>(in, out, begin, end);
}

}  // namespace htmsph
