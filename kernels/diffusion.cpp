// Link-based diffusion operator (see diffusion.hpp for the equations and signs).
#include "kernels/diffusion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "kernels/simd.hpp"
#include "kernels/simd/paths.hpp"

namespace htmsph {

namespace {

/// f_k A_j lambda_ij c_k of link k (i -> j): 0 for an inactive end, and for a broken link
/// unless the operator gives a broken-link conductivity (then that one's link mean).
inline double link_weight(const DiffusionOperator& op, std::size_t i, std::uint32_t k) {
  const std::uint32_t j = op.neighbour[k];
  if (!takes_part(op.active, j)) return 0.0;
  return op.area[j] * link_lambda(op, i, k) * op.radial[k];
}

}  // namespace

void radial_factors(std::span<const std::uint32_t> offsets,
                    std::span<const std::uint32_t> neighbour, std::span<const double> X,
                    std::span<const double> Y, const SphKernel& kernel, std::span<double> c,
                    std::size_t begin, std::size_t end, const CorrectionView& B) {
  const bool corrected = !B.xx.empty();
  for (std::size_t i = begin; i < end; ++i) {
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const std::uint32_t j = neighbour[k];
      const double dx = X[j] - X[i], dy = Y[j] - Y[i];
      const double r = std::hypot(dx, dy);
      double ck = r > 0 ? -2.0 * kernel.derivative(r) / r : 0.0;
      if (corrected && r > 0) {
        const double ex = dx / r, ey = dy / r;
        auto quad = [&](std::size_t p) {
          return B.xx[p] * ex * ex + (B.xy[p] + B.yx[p]) * ex * ey + B.yy[p] * ey * ey;
        };
        ck *= 0.5 * (quad(i) + quad(j));
      }
      c[k] = ck;
    }
  }
}

void diffusion_apply(const DiffusionOperator& op, std::span<const double> phi,
                     std::span<double> out, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    double s = 0;
    if (takes_part(op.active, i)) {
      const double pi = phi[i];
      for (std::uint32_t k = op.offsets[i]; k < op.offsets[i + 1]; ++k) {
        s += link_weight(op, i, k) * (phi[op.neighbour[k]] - pi);
      }
    }
    out[i] = s;
  }
}

void diffusion_explicit_reference(const DiffusionOperator& op, std::span<const double> phi,
                                  std::span<const double> volume,
                                  std::span<const double> capacity,
                                  std::span<const double> source,
                                  std::span<const std::uint8_t> fixed, double dt,
                                  std::span<double> out, std::size_t begin, std::size_t end) {
  const bool broken = !op.broken_conductivity.empty();
  for (std::size_t i = begin; i < end; ++i) {
    const double pi = phi[i];
    if (fixed[i] != 0 || !takes_part(op.active, i)) {
      out[i] = pi;
      continue;
    }
    // In quads (kernels/simd/lanes.hpp): lane l sums the links k0 + 4 b + l, the lanes past
    // the row's end add +0, the lane sums are added in lane order. Each term as the SIMD
    // paths form it: (A_j lambda_ij) c_k (phi_j - phi_i), A_j 0 for an inactive j.
    const double li = op.conductivity[i], bi = broken ? op.broken_conductivity[i] : 0.0;
    double lane[4] = {0.0, 0.0, 0.0, 0.0};
    const std::uint32_t k0 = op.offsets[i], k1 = op.offsets[i + 1];
    for (std::uint32_t k = k0; k < k1; ++k) {
      const std::uint32_t j = op.neighbour[k];
      const double Aj = takes_part(op.active, j) ? op.area[j] : 0.0;
      double lam = 0.0;
      if (op.intact[k] != 0) lam = link_conductivity(op.mean, li, op.conductivity[j]);
      else if (broken) lam = link_conductivity(op.mean, bi, op.broken_conductivity[j]);
      lane[(k - k0) % 4] += ((Aj * lam) * op.radial[k]) * (phi[j] - pi);
    }
    for (std::uint32_t l = (k1 - k0) % 4; l != 0 && l < 4; ++l) lane[l] += 0.0;
    const double s = ((lane[0] + lane[1]) + lane[2]) + lane[3];
    out[i] = pi + dt * (volume[i] * s + source[i]) / capacity[i];
  }
}

void pack_diffusion(const DiffusionOperator& op, std::span<const double> phi,
                    std::span<double> packed, std::size_t begin, std::size_t end) {
  const bool broken = !op.broken_conductivity.empty();
  for (std::size_t i = begin; i < end; ++i) {
    double* r = packed.data() + 4 * i;
    r[0] = phi[i];
    r[1] = takes_part(op.active, i) ? op.area[i] : 0.0;
    r[2] = op.conductivity[i];
    r[3] = broken ? op.broken_conductivity[i] : 0.0;
  }
}

void diffusion_explicit(const DiffusionOperator& op, std::span<const double> phi,
                        std::span<const double> volume, std::span<const double> capacity,
                        std::span<const double> source, std::span<const std::uint8_t> fixed,
                        double dt, std::span<double> out, std::size_t begin, std::size_t end,
                        std::span<const double> packed) {
  const std::size_t n = op.offsets.size() - 1;
  if (packed.size() >= 4 * n) {
    const DiffusionExplicitArgs a{op, phi, volume, capacity, source, fixed, dt, out, packed};
    if (const simd::Kernels* k = simd::kernels()) return k->diffusion_explicit(a, begin, end);
  }
  diffusion_explicit_reference(op, phi, volume, capacity, source, fixed, dt, out, begin, end);
}

void diffusion_system_apply(const DiffusionSystem& s, std::span<const double> x,
                            std::span<double> y, std::size_t begin, std::size_t end) {
  const DiffusionOperator& op = s.op;
  for (std::size_t i = begin; i < end; ++i) {
    const double xi = x[i];
    if (s.fixed[i] != 0 || !takes_part(op.active, i)) {
      y[i] = xi;
      continue;
    }
    double acc = 0;
    for (std::uint32_t k = op.offsets[i]; k < op.offsets[i + 1]; ++k) {
      const std::uint32_t j = op.neighbour[k];
      const double xj = s.fixed[j] != 0 ? 0.0 : x[j];
      acc += link_weight(op, i, k) * (xi - xj);
    }
    y[i] = s.diagonal[i] * xi + s.volume[i] * acc;
    if (!s.wall_diag.empty()) {
      double wall = s.wall_diag[i] * xi;
      for (std::uint32_t k = op.offsets[i]; k < op.offsets[i + 1]; ++k) {
        const std::uint32_t j = op.neighbour[k];
        if (s.fixed[j] == 0 && takes_part(op.active, j)) wall += s.wall_off[k] * x[j];
      }
      y[i] += wall;
    }
  }
}

void diffusion_system_rhs(const DiffusionSystem& s, std::span<const double> phi,
                          std::span<const double> source, std::span<double> b,
                          std::size_t begin, std::size_t end) {
  const DiffusionOperator& op = s.op;
  for (std::size_t i = begin; i < end; ++i) {
    if (s.fixed[i] != 0 || !takes_part(op.active, i)) {
      b[i] = phi[i];
      continue;
    }
    double acc = 0;
    for (std::uint32_t k = op.offsets[i]; k < op.offsets[i + 1]; ++k) {
      const std::uint32_t j = op.neighbour[k];
      if (s.fixed[j] != 0) acc += link_weight(op, i, k) * phi[j];
    }
    b[i] = s.diagonal[i] * phi[i] + source[i] + s.volume[i] * acc;
  }
}

void diffusion_system_entries(const DiffusionSystem& s, std::span<double> diag,
                              std::span<double> offdiag, std::size_t begin, std::size_t end) {
  const DiffusionOperator& op = s.op;
  for (std::size_t i = begin; i < end; ++i) {
    const bool free_row = s.fixed[i] == 0 && takes_part(op.active, i);
    double acc = 0;
    for (std::uint32_t k = op.offsets[i]; k < op.offsets[i + 1]; ++k) {
      if (!free_row) {
        offdiag[k] = 0;
        continue;
      }
      const double w = link_weight(op, i, k);
      acc += w;
      const std::uint32_t j = op.neighbour[k];
      offdiag[k] = s.fixed[j] != 0 ? 0.0 : -s.volume[i] * w;
      if (!s.wall_off.empty() && s.fixed[j] == 0 && takes_part(op.active, j)) {
        offdiag[k] += s.wall_off[k];
      }
    }
    diag[i] = free_row ? s.diagonal[i] + s.volume[i] * acc : 1.0;
    if (free_row && !s.wall_diag.empty()) diag[i] += s.wall_diag[i];
  }
}

namespace {

/// The scalar reference of csr_apply: four partial sums a row, lane l taking the entries
/// k0 + 4 b + l (the last quad's lanes past the row's end add +0), each product rounded before
/// its add, the lanes added in order ((a0 + a1) + a2) + a3: one running sum would make every
/// link wait for the previous add, and this order is the SIMD paths' (kernels/simd/csr_rows.hpp),
/// so that every path gives the same bits. The order is fixed by the row alone, so the result
/// does not depend on how rows are split.
template <class Entry>
double csr_apply_reference(const CsrApplyArgs<Entry>& a, std::size_t begin, std::size_t end) {
  double xy = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint32_t k1 = a.offsets[i + 1];
    std::uint32_t k = a.offsets[i];
    double s[4] = {0, 0, 0, 0};
    for (; k + 4 <= k1; k += 4) {
      for (std::uint32_t l = 0; l < 4; ++l) {
        const double t = double(a.offdiag[k + l]) * a.x[a.neighbour[k + l]];
        s[l] = s[l] + t;
      }
    }
    if (k < k1) {
      for (std::uint32_t l = 0; l < 4; ++l) {
        const double t = k + l < k1 ? double(a.offdiag[k + l]) * a.x[a.neighbour[k + l]] : 0.0;
        s[l] = s[l] + t;
      }
    }
    const double acc = a.diag[i] * a.x[i] + (((s[0] + s[1]) + s[2]) + s[3]);
    a.y[i] = acc;
    xy += a.x[i] * acc;
  }
  return xy;
}

template <class Entry>
double csr_apply_path(const CsrApplyArgs<Entry>& a, std::size_t begin, std::size_t end) {
  if (const simd::Kernels* k = simd::kernels()) {
    if constexpr (std::is_same_v<Entry, float>) return k->csr_apply_float(a, begin, end);
    else return k->csr_apply(a, begin, end);
  }
  return csr_apply_reference(a, begin, end);
}

}  // namespace

double csr_apply(std::span<const std::uint32_t> offsets, std::span<const std::uint32_t> neighbour,
                 std::span<const double> diag, std::span<const double> offdiag,
                 std::span<const double> x, std::span<double> y, std::size_t begin,
                 std::size_t end) {
  return csr_apply_path(CsrApplyArgs<double>{offsets, neighbour, diag, offdiag, x, y}, begin, end);
}

double csr_apply(std::span<const std::uint32_t> offsets, std::span<const std::uint32_t> neighbour,
                 std::span<const double> diag, std::span<const float> offdiag,
                 std::span<const double> x, std::span<double> y, std::size_t begin,
                 std::size_t end) {
  return csr_apply_path(CsrApplyArgs<float>{offsets, neighbour, diag, offdiag, x, y}, begin, end);
}

}  // namespace htmsph
