// Kernel-gradient correction, B_i = [sum_j V_j grad_i W_ij (x) (X_j - X_i)]^-1
// (see gradient_correction.hpp).
#include "kernels/gradient_correction.hpp"

#include <cmath>

namespace htmsph {

std::size_t correct_gradients(const GradientCorrectionInput& in,
                              const GradientCorrectionOutput& out, std::size_t begin,
                              std::size_t end) {
  const bool masked = !in.intact.empty();
  std::size_t singular = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t k0 = in.offsets[i];
    const std::size_t k1 = in.offsets[i + 1];
    const double xi = in.X[i];
    const double yi = in.Y[i];
    // M_ab = sum_j V_j g_a dX_b
    double mxx = 0, mxy = 0, myx = 0, myy = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      if (masked && in.intact[k] == 0) continue;
      const std::uint32_t j = in.neighbour[k];
      const double dx = in.X[j] - xi;
      const double dy = in.Y[j] - yi;
      const double vgx = in.area[j] * in.dWx[k];
      const double vgy = in.area[j] * in.dWy[k];
      mxx += vgx * dx;
      mxy += vgx * dy;
      myx += vgy * dx;
      myy += vgy * dy;
    }
    const double det = mxx * myy - mxy * myx;
    const double norm2 = mxx * mxx + mxy * mxy + myx * myx + myy * myy;
    double bxx = 1, bxy = 0, byx = 0, byy = 1;
    // A non-finite M (bad input) counts as singular too.
    if (std::isfinite(det) && std::abs(det) > in.singular_rel_det * norm2) {
      const double inv = 1.0 / det;
      bxx = myy * inv;
      bxy = -mxy * inv;
      byx = -myx * inv;
      byy = mxx * inv;
    } else {
      ++singular;
    }
    out.Bxx[i] = bxx;
    out.Bxy[i] = bxy;
    out.Byx[i] = byx;
    out.Byy[i] = byy;
    for (std::size_t k = k0; k < k1; ++k) {
      const double gx = in.dWx[k];
      const double gy = in.dWy[k];
      out.dWx[k] = bxx * gx + bxy * gy;
      out.dWy[k] = byx * gx + byy * gy;
    }
  }
  return singular;
}

namespace {

using Matrix5 = double[5][5];

/// M5_i = sum_k V_j w_k p_k p_k^T over row i's (intact) links, p = (dX, dY, q): the
/// moments the quadratic correction inverts.
void quadratic_moments(const QuadraticCorrectionInput& in, std::size_t i, double mxx, double mxy,
                       double myx, double myy, double inv_l, Matrix5& M) {
  const bool masked = !in.intact.empty();
  for (std::uint32_t k = in.offsets[i]; k < in.offsets[i + 1]; ++k) {
    if (masked && in.intact[k] == 0) continue;
    const std::uint32_t j = in.neighbour[k];
    const double dX = in.X[j] - in.X[i], dY = in.Y[j] - in.Y[i];
    const RawLink r = raw_link(mxx, mxy, myx, myy, in.dWx[k], in.dWy[k], dX, dY, inv_l);
    const double p[5] = {dX, dY, r.q0, r.q1, r.q2};
    const double vw = in.area[j] * r.w;
    for (int a = 0; a < 5; ++a) {
      for (int b = a; b < 5; ++b) M[a][b] += vw * p[a] * p[b];
    }
  }
  for (int a = 0; a < 5; ++a) {
    for (int b = 0; b < a; ++b) M[a][b] = M[b][a];
  }
}

/// Whether the odd moments (the linear against the quadratic block) are large against the
/// even blocks: a truncated neighbourhood, where the correction pays.
bool has_odd_moments(const Matrix5& M) {
  double n11 = 0, n22 = 0, odd = 0;
  for (int a = 0; a < 5; ++a) {
    for (int b = 0; b < 5; ++b) {
      const double m2 = M[a][b] * M[a][b];
      if (a < 2 && b < 2) n11 += m2;
      else if (a >= 2 && b >= 2) n22 += m2;
      else if (a < 2) odd += m2;
    }
  }
  return std::isfinite(odd) && std::sqrt(odd) > kSurfaceOddMoment * std::sqrt(std::sqrt(n11 * n22));
}

/// Cholesky M = L L^T in the lower triangle of L; false when a pivot keeps less than
/// kQuadraticRelPivot of its diagonal entry.
bool cholesky5(const Matrix5& M, Matrix5& Lc) {
  for (int a = 0; a < 5; ++a) {
    double d = M[a][a];
    for (int c = 0; c < a; ++c) d -= Lc[a][c] * Lc[a][c];
    if (!(d > kQuadraticRelPivot * M[a][a])) return false;
    Lc[a][a] = std::sqrt(d);
    for (int b = a + 1; b < 5; ++b) {
      double s = M[b][a];
      for (int c = 0; c < a; ++c) s -= Lc[b][c] * Lc[a][c];
      Lc[b][a] = s / Lc[a][a];
    }
  }
  return true;
}

/// Rows 0-1 of M^-1 (= its columns 0-1, M being symmetric) from L; false when not finite.
bool first_inverse_rows(const Matrix5& Lc, double (&Z)[2][5]) {
  for (int e = 0; e < 2; ++e) {
    double y[5];
    for (int a = 0; a < 5; ++a) {  // L y = e_e
      double s = a == e ? 1.0 : 0.0;
      for (int c = 0; c < a; ++c) s -= Lc[a][c] * y[c];
      y[a] = s / Lc[a][a];
    }
    for (int a = 4; a >= 0; --a) {  // L^T z = y
      double s = y[a];
      for (int c = a + 1; c < 5; ++c) s -= Lc[c][a] * Z[e][c];
      Z[e][a] = s / Lc[a][a];
    }
  }
  bool finite = true;
  for (const double v : Z[0]) finite = finite && std::isfinite(v);
  for (const double v : Z[1]) finite = finite && std::isfinite(v);
  return finite;
}

}  // namespace

std::size_t quadratic_correction(const QuadraticCorrectionInput& in,
                                 const QuadraticCorrectionOutput& out, std::size_t begin,
                                 std::size_t end) {
  const double inv_l = 1.0 / in.length;
  std::size_t count = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const double bxx = in.Bxx[i], bxy = in.Bxy[i], byx = in.Byx[i], byy = in.Byy[i];
    const double bdet = bxx * byy - bxy * byx;
    const double mxx = byy / bdet, mxy = -bxy / bdet, myx = -byx / bdet, myy = bxx / bdet;
    double M[5][5] = {};
    quadratic_moments(in, i, mxx, mxy, myx, myy, inv_l, M);
    double Lc[5][5] = {};
    double Z[2][5] = {};
    const bool on = has_odd_moments(M) && cholesky5(M, Lc) && first_inverse_rows(Lc, Z);
    out.on[i] = on ? 1 : 0;
    if (on) {
      ++count;
      out.Axx[i] = Z[0][0];
      out.Axy[i] = Z[0][1];
      out.Ayx[i] = Z[1][0];
      out.Ayy[i] = Z[1][1];
      out.Cx0[i] = Z[0][2];
      out.Cx1[i] = Z[0][3];
      out.Cx2[i] = Z[0][4];
      out.Cy0[i] = Z[1][2];
      out.Cy1[i] = Z[1][3];
      out.Cy2[i] = Z[1][4];
    } else {
      out.Axx[i] = bxx;
      out.Axy[i] = bxy;
      out.Ayx[i] = byx;
      out.Ayy[i] = byy;
      out.Cx0[i] = out.Cx1[i] = out.Cx2[i] = out.Cy0[i] = out.Cy1[i] = out.Cy2[i] = 0;
    }
  }
  return count;
}

}  // namespace htmsph
