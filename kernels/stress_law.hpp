#pragma once
// The constitutive law of kernels/stress.hpp for one particle, written once for a value type
// V: double (the scalar reference, kernels/stress.cpp) or an xsimd batch of particles (the
// run-time paths, kernels/simd/stress_rows.hpp). Only +, -, *, / in a fixed order (no
// contraction in either unit), so every path gives the reference's bits.
#include <cmath>
#include <cstddef>

#include "kernels/stress.hpp"

namespace htmsph {

/// The stress of F (fxx, fxy, fyx, fyy) over the prestress s0 (xx, yy, xy, zz) with Lame's
/// lambda, shear modulus G and the isotropic coupling stress (compressive when > 0): the
/// Cauchy stress sigma (xx, yy, xy, zz) and the first Piola-Kirchhoff P (xx, xy, yx, yy);
/// returns det F.
template <bool EulerAlmansi, class V>
inline V stress_law(const V (&F)[4], const V (&s0)[4], const V& lambda, const V& shear,
                    const V& coupling, V (&sigma)[4], V (&P)[4]) {
  const V fxx = F[0], fxy = F[1], fyx = F[2], fyy = F[3];
  const V J = fxx * fyy - fxy * fyx;
  const V one(1.0), half(0.5), two(2.0);
  if constexpr (EulerAlmansi) {
    const V inv = one / J;
    // F^-1
    const V ixx = fyy * inv, ixy = -fxy * inv, iyx = -fyx * inv, iyy = fxx * inv;
    // e = (I - F^-T F^-1) / 2
    const V exx = half * (one - (ixx * ixx + iyx * iyx));
    const V eyy = half * (one - (ixy * ixy + iyy * iyy));
    const V exy = -half * (ixx * ixy + iyx * iyy);
    const V iso = lambda * (exx + eyy) - coupling;
    const V sxx = s0[0] + iso + two * shear * exx;
    const V syy = s0[1] + iso + two * shear * eyy;
    const V sxy = s0[2] + two * shear * exy;
    sigma[0] = sxx;
    sigma[1] = syy;
    sigma[2] = sxy;
    sigma[3] = s0[3] + iso;
    // P = J sigma F^-T: P_ab = J sigma_ac (F^-1)_bc
    P[0] = J * (sxx * ixx + sxy * ixy);
    P[1] = J * (sxx * iyx + sxy * iyy);
    P[2] = J * (sxy * ixx + syy * ixy);
    P[3] = J * (sxy * iyx + syy * iyy);
  } else {
    // E = (F^T F - I) / 2
    const V Exx = half * (fxx * fxx + fyx * fyx - one);
    const V Eyy = half * (fxy * fxy + fyy * fyy - one);
    const V Exy = half * (fxx * fxy + fyx * fyy);
    const V iso = lambda * (Exx + Eyy) - coupling;
    const V Sxx = s0[0] + iso + two * shear * Exx;
    const V Syy = s0[1] + iso + two * shear * Eyy;
    const V Sxy = s0[2] + two * shear * Exy;
    const V Szz = s0[3] + iso;
    // P = F S
    const V pxx = fxx * Sxx + fxy * Sxy;
    const V pxy = fxx * Sxy + fxy * Syy;
    const V pyx = fyx * Sxx + fyy * Sxy;
    const V pyy = fyx * Sxy + fyy * Syy;
    P[0] = pxx;
    P[1] = pxy;
    P[2] = pyx;
    P[3] = pyy;
    // sigma = P F^T / J
    const V inv = one / J;
    sigma[0] = (pxx * fxx + pxy * fxy) * inv;
    sigma[1] = (pyx * fyx + pyy * fyy) * inv;
    sigma[2] = (pxx * fyx + pxy * fyy) * inv;
    sigma[3] = Szz * inv;
  }
  return J;
}

/// stress() of row i alone, in double: false where it is bad (det F <= 0 or a non-finite
/// stress); an inactive row gets zero stress and is not bad.
template <bool EulerAlmansi>
inline bool stress_row(const StressInput& in, const StressOutput& out, std::size_t i) {
  if (!in.active.empty() && in.active[i] == 0) {
    out.sxx[i] = out.syy[i] = out.sxy[i] = out.szz[i] = 0;
    out.Pxx[i] = out.Pxy[i] = out.Pyx[i] = out.Pyy[i] = 0;
    return true;
  }
  const ElasticConstants& c = in.constants[in.material[i]];
  const double dp = in.p.empty() ? 0.0 : in.p[i] - in.p0;
  const double dT = in.T.empty() ? 0.0 : in.T[i] - in.T0;
  const double coupling = c.biot * dp + c.thermal * dT;  // isotropic, compressive when > 0
  const double F[4] = {in.Fxx[i], in.Fxy[i], in.Fyx[i], in.Fyy[i]};
  const double s0[4] = {in.s0xx[i], in.s0yy[i], in.s0xy[i], in.s0zz[i]};
  double s[4], P[4];
  const double J = stress_law<EulerAlmansi>(F, s0, c.lambda, c.shear, coupling, s, P);
  out.sxx[i] = s[0];
  out.syy[i] = s[1];
  out.sxy[i] = s[2];
  out.szz[i] = s[3];
  out.Pxx[i] = P[0];
  out.Pxy[i] = P[1];
  out.Pyx[i] = P[2];
  out.Pyy[i] = P[3];
  return J > 0 && std::isfinite(P[0] + P[1] + P[2] + P[3] + s[3]);
}

}  // namespace htmsph
