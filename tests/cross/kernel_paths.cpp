// The run-time SIMD paths against their scalar references on a machine of another
// instruction set: every dispatched kernel on a synthetic block, each path the build and CPU
// have (kernels/simd.hpp) against the reference bitwise, whole and split ranges. A program of
// the kernels alone (no GoogleTest, threads or engine), so that tools/cross-check can build it
// with a cross compiler and run it under qemu-user (docs/PERFORMANCE.md, "Other instruction
// sets"); the GoogleTest suites check the same on the build machine.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "kernels/advection.hpp"
#include "kernels/contact.hpp"
#include "kernels/deformation_gradient.hpp"
#include "kernels/diffusion.hpp"
#include "kernels/link_failure.hpp"
#include "kernels/momentum.hpp"
#include "kernels/simd.hpp"
#include "kernels/stress.hpp"

namespace {

using namespace htmsph;

/// A square lattice of nx x ny particles, spacing dx, neighbours within 2.1 dx in ascending
/// order (rows of 12 to 21 links: every tail of a register), random link values.
struct Block {
  std::size_t n = 0;
  double dx = 0.1;
  std::vector<double> X, Y, area, volume, mass, density;
  std::vector<std::uint32_t> offsets{0}, neighbour, twin;
  std::vector<std::uint8_t> intact;
  std::vector<double> W, dWx, dWy, radial, Bxx, Bxy, Byx, Byy;
  std::vector<std::uint16_t> material;

  Block(std::size_t nx, std::size_t ny, std::mt19937& rng) : n(nx * ny) {
    std::uniform_real_distribution<double> d(-1, 1);
    for (std::size_t q = 0; q < n; ++q) {
      X.push_back(dx * static_cast<double>(q % nx));
      Y.push_back(dx * static_cast<double>(q / nx));
      area.push_back(dx * dx * (1 + 0.01 * d(rng)));
      volume.push_back(area.back());
      mass.push_back(2600 * area.back());
      density.push_back(2600);
      Bxx.push_back(1 + 0.1 * d(rng));
      Bxy.push_back(0.1 * d(rng));
      Byx.push_back(0.1 * d(rng));
      Byy.push_back(1 + 0.1 * d(rng));
      material.push_back(static_cast<std::uint16_t>(q % 5 == 0 ? 1 : 0));
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        const double r = std::hypot(X[j] - X[i], Y[j] - Y[i]);
        if (j == i || r > 2.1 * dx) continue;
        neighbour.push_back(static_cast<std::uint32_t>(j));
        W.push_back((1 + 0.1 * d(rng)) / (dx * dx));
        dWx.push_back((X[i] - X[j]) / (r * dx * dx * dx) * (1 + 0.1 * d(rng)));
        dWy.push_back((Y[i] - Y[j]) / (r * dx * dx * dx) * (1 + 0.1 * d(rng)));
        radial.push_back((1 + 0.1 * d(rng)) / (dx * dx * dx * dx));
      }
      offsets.push_back(static_cast<std::uint32_t>(neighbour.size()));
    }
    twin.resize(neighbour.size());
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
        const std::uint32_t j = neighbour[k];
        for (std::uint32_t t = offsets[j]; t < offsets[j + 1]; ++t) {
          if (neighbour[t] == i) twin[k] = t;
        }
      }
    }
    intact.assign(neighbour.size(), 1);
    for (std::size_t i = 0; i < n; ++i) {  // every 7th pair broken
      for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
        if (neighbour[k] > i && k % 7 == 3) intact[k] = intact[twin[k]] = 0;
      }
    }
  }
  [[nodiscard]] LinkView view() const { return {offsets, neighbour, twin, intact, W, dWx, dWy}; }
};

std::vector<double> field(std::size_t n, std::mt19937& rng, double mean, double spread) {
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<double> v(n);
  for (double& x : v) x = mean + spread * d(rng);
  return v;
}

/// n doubles of store at a 64-byte boundary (the records' alignment).
std::span<double> aligned(std::vector<double>& store, std::size_t n) {
  store.assign(n + 8, 0.0);
  auto* p = store.data();
  while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
  return {p, n};
}

int failures = 0;
int checks = 0;

template <class T>
void same(const char* what, SimdPath path, const std::vector<T>& a, const std::vector<T>& b) {
  ++checks;
  if (a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0) return;
  ++failures;
  std::printf("FAIL %s on %s: not bitwise equal to the reference\n", what,
              std::string(simd_path_name(path)).c_str());
}

/// Runs f(begin, end) over [0, n) whole and in parts of 7 rows.
template <class F>
void ranges(std::size_t n, bool split, F&& f) {
  if (!split) return f(std::size_t{0}, n);
  for (std::size_t b = 0; b < n; b += 7) f(b, std::min(n, b + 7));
}

}  // namespace

int main() {
  std::mt19937 rng(17);
  const Block b(19, 13, rng);
  const std::size_t n = b.n, links = b.neighbour.size();
  const std::vector<ElasticConstants> mats{ElasticConstants::from(3.6e9, 0.3, 2600, 0.8, 1e-5),
                                           ElasticConstants::from(20e9, 0.25, 2700, 0.6, 8e-6)};
  std::vector<std::uint8_t> active(n, 1), fixed(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 11 == 4) active[i] = 0;
    if (i % 17 == 2) fixed[i] = 1;
  }
  const std::vector<double> ux = field(n, rng, 0, 1e-4), uy = field(n, rng, 0, 1e-4);
  const std::vector<double> vx = field(n, rng, 0, 1e-2), vy = field(n, rng, 0, 1e-2);
  const std::vector<double> phi = field(n, rng, 20, 5), psi = field(n, rng, 1e6, 1e5);
  const std::vector<double> lambda = field(n, rng, 2.5, 0.5), lambda_b = field(n, rng, 0.6, 0.1);
  const std::vector<double> capacity = field(n, rng, 2e6, 1e5), source = field(n, rng, 0, 10);
  const LinkView L = b.view();
  std::printf("kernel_paths: %zu particles, %zu links; paths:", n, links);
  for (const SimdPath p : simd_paths_available()) std::printf(" %s", std::string(simd_path_name(p)).c_str());
  std::printf("\n");

  // the deformation gradient and the stress, as a step computes them
  VectorGradientInput gin{L, b.area, ux, uy};
  std::vector<double> grec_store;
  const std::span<double> grec = aligned(grec_store, 4 * n);
  pack_vector_gradient(gin, grec, 0, n);
  std::vector<double> F(4 * n);
  const auto tensor = [n](std::vector<double>& v) {
    const std::span<double> s(v);
    return TensorOutput{s.subspan(0, n), s.subspan(n, n), s.subspan(2 * n, n), s.subspan(3 * n, n)};
  };
  set_simd_path(SimdPath::scalar);
  vector_gradient_reference(gin, tensor(F), true, 0, n);
  const std::span<const double> Fxx(F.data(), n), Fxy(F.data() + n, n), Fyx(F.data() + 2 * n, n),
      Fyy(F.data() + 3 * n, n);
  const std::vector<double> s0 = field(4 * n, rng, -1e6, 5e5);
  const StressInput sin_{Fxx, Fxy, Fyx, Fyy,
                         std::span<const double>(s0).subspan(0, n),
                         std::span<const double>(s0).subspan(n, n),
                         std::span<const double>(s0).subspan(2 * n, n),
                         std::span<const double>(s0).subspan(3 * n, n),
                         b.material, mats, psi, phi, 1e6, 20, active};
  std::vector<double> S(8 * n);
  const auto stress_out = [n](std::vector<double>& v) {
    const std::span<double> s(v);
    return StressOutput{s.subspan(0, n),     s.subspan(n, n),     s.subspan(2 * n, n),
                        s.subspan(3 * n, n), s.subspan(4 * n, n), s.subspan(5 * n, n),
                        s.subspan(6 * n, n), s.subspan(7 * n, n)};
  };
  (void)stress_reference(sin_, stress_out(S), StrainKind::euler_almansi, 0, n);
  const std::span<const double> sxx(S.data(), n), syy(S.data() + n, n), sxy(S.data() + 2 * n, n),
      szz(S.data() + 3 * n, n), Pxx(S.data() + 4 * n, n), Pxy(S.data() + 5 * n, n),
      Pyx(S.data() + 6 * n, n), Pyy(S.data() + 7 * n, n);
  std::vector<double> Q(4 * n);
  correct_piola(Pxx, Pxy, Pyx, Pyy, b.Bxx, b.Bxy, b.Byx, b.Byy,
                std::span<double>(Q).subspan(0, n), std::span<double>(Q).subspan(n, n),
                std::span<double>(Q).subspan(2 * n, n), std::span<double>(Q).subspan(3 * n, n),
                0, n);
  MomentumInput min_{L, b.X, b.Y, ux, uy, vx, vy, Fxx, Fxy, Fyx, Fyy, Pxx, Pxy, Pyx, Pyy,
                     b.volume, b.area, b.mass, b.material, mats, b.Bxx, b.Bxy, b.Byx, b.Byy,
                     std::span<const double>(Q).subspan(0, n),
                     std::span<const double>(Q).subspan(n, n),
                     std::span<const double>(Q).subspan(2 * n, n),
                     std::span<const double>(Q).subspan(3 * n, n), b.density};
  std::vector<double> mrec_store;
  const std::span<double> mrec = aligned(mrec_store, n * momentum_pack_stride(true));
  pack_momentum(min_, true, mrec, 0, n);
  min_.packed = mrec;
  min_.packed_stride = momentum_pack_stride(true);
  const MomentumOptions mopt{1.0, 2.0, 0.15, 5.0};

  const DiffusionOperator op{b.offsets, b.neighbour, b.intact, b.radial, b.area, lambda, active,
                             LinkMean::harmonic, lambda_b};
  std::vector<double> drec_store;
  const std::span<double> drec = aligned(drec_store, 4 * n);
  pack_diffusion(op, phi, drec, 0, n);
  ScalarGradientInput sgin{L, b.area, phi, psi, active};
  std::vector<double> srec_store;
  const std::span<double> srec = aligned(srec_store, 4 * n);
  pack_scalar_gradient(sgin, srec, 0, n);
  sgin.packed = srec;
  AdvectionOperator aop{b.offsets, b.neighbour, b.intact, b.radial, b.area, b.X, b.Y, vx, vy,
                        capacity, active};
  std::vector<double> arec_store;
  const std::span<double> arec = aligned(arec_store, 4 * n);
  pack_advection(aop, arec, 0, n);
  aop.packed = arec;
  const std::vector<double> offdiag = field(links, rng, -1, 0.5), diag = field(n, rng, 10, 1);
  std::vector<float> offdiag_f(offdiag.begin(), offdiag.end());

  std::vector<double> tensile = field(n, rng, 1.5e6, 5e5), cohesion = field(n, rng, 4e6, 1e6);
  const std::vector<double> sin_phi{std::sin(0.5), std::sin(0.7)}, cos_phi{std::cos(0.5), std::cos(0.7)};
  LinkFailureInput fin{b.offsets, b.neighbour, b.twin, sxx, syy, sxy, b.X, b.Y, ux, uy, tensile,
                       cohesion, b.material, sin_phi, cos_phi, active};
  fin.szz = szz;
  std::vector<double> bounds(2 * n);
  failure_bounds_reference(fin, bounds, 0, n);
  fin.bounds = bounds;

  std::vector<std::uint8_t> mode(links, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = b.offsets[i]; k < b.offsets[i + 1]; ++k) {
      if (b.neighbour[k] > i && (k % 3 == 1 || k % 5 == 2)) mode[k] = mode[b.twin[k]] = static_cast<std::uint8_t>(1 + k % 5);
    }
  }
  std::vector<double> cux(n), cuy(n);
  for (std::size_t i = 0; i < n; ++i) {
    cux[i] = -1e-3 * b.X[i] + 3e-3 * b.dx * ((i * 7919) % 13 / 6.5 - 1);
    cuy[i] = -1e-3 * b.Y[i] + 3e-3 * b.dx * ((i * 104729) % 11 / 5.5 - 1);
  }
  const std::vector<double> tan_phi{0.5, 0.8};
  const ContactInput cin{L, b.X, b.Y, cux, cuy, vx, vy, b.volume, b.area, b.mass, b.material,
                         mats, mode, tan_phi, active};
  const std::vector<double> slip0 = field(2 * links, rng, 0, 1e-7);

  // the references
  std::vector<double> r_F(4 * n), r_S(8 * n), r_fx(n), r_fy(n), r_diff(n), r_g(4 * n),
      r_ad(n), r_ao(links), r_y(n), r_yf(n), r_bounds(2 * n), r_cx(n, 1), r_cy(n, -1), r_slip(slip0);
  vector_gradient_reference(gin, tensor(r_F), true, 0, n);
  (void)stress_reference(sin_, stress_out(r_S), StrainKind::green_lagrange, 0, n);
  momentum_reference(min_, mopt, r_fx, r_fy, 0, n);
  diffusion_explicit_reference(op, phi, b.volume, capacity, source, fixed, 0.1, r_diff, 0, n);
  const auto grad_out = [n](std::vector<double>& v) {
    const std::span<double> s(v);
    return ScalarGradientOutput{s.subspan(0, n), s.subspan(n, n), s.subspan(2 * n, n), s.subspan(3 * n, n)};
  };
  scalar_gradient_reference(sgin, grad_out(r_g), 0, n);
  advection_entries_reference(aop, r_ad, r_ao, 0, n);
  // csr_apply has no separate reference entry: on the scalar path (set above) it is the reference
  const std::vector<double> r_sum{csr_apply(b.offsets, b.neighbour, diag, offdiag, phi, r_y, 0, n),
                                  csr_apply(b.offsets, b.neighbour, diag, offdiag_f, phi, r_yf, 0, n)};
  failure_bounds_reference(fin, r_bounds, 0, n);
  std::vector<std::uint8_t> r_intact(b.intact), r_mode(links, 0);
  std::vector<std::int32_t> r_step(links, -1);
  const std::size_t r_broken = fail_links_reference(fin, {r_intact, r_mode, r_step}, 3, 0, n);
  contact_forces_reference(cin, {0.5, 1e-5}, r_slip, r_cx, r_cy, 0, n);
  std::printf("reference: %zu pairs broken\n", r_broken);

  for (const SimdPath path : simd_paths_available()) {
    if (path == SimdPath::scalar) continue;
    set_simd_path(path);
    for (const bool split : {false, true}) {
      std::vector<double> o(4 * n, -1);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) {
        VectorGradientInput g = gin;
        g.packed = grec;
        vector_gradient(g, tensor(o), true, lo, hi);
      });
      same("vector_gradient", path, o, r_F);
      std::vector<double> s(8 * n, -1);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) {
        (void)stress(sin_, stress_out(s), StrainKind::green_lagrange, lo, hi);
      });
      same("stress", path, s, r_S);
      std::vector<double> fx(n, -1), fy(n, -1);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) { momentum(min_, mopt, fx, fy, lo, hi); });
      same("momentum x", path, fx, r_fx);
      same("momentum y", path, fy, r_fy);
      std::vector<double> dd(n, -1);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) {
        diffusion_explicit(op, phi, b.volume, capacity, source, fixed, 0.1, dd, lo, hi, drec);
      });
      same("diffusion_explicit", path, dd, r_diff);
      std::vector<double> g(4 * n, -1);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) { scalar_gradient(sgin, grad_out(g), lo, hi); });
      same("scalar_gradient", path, g, r_g);
      std::vector<double> ad(n, -1), ao(links, -1);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) { advection_entries(aop, ad, ao, lo, hi); });
      same("advection_entries diagonal", path, ad, r_ad);
      same("advection_entries off-diagonal", path, ao, r_ao);
      std::vector<double> y(n, -1), yf(n, -1), sums(2, 0.0);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) {
        sums[0] += csr_apply(b.offsets, b.neighbour, diag, offdiag, phi, y, lo, hi);
        sums[1] += csr_apply(b.offsets, b.neighbour, diag, offdiag_f, phi, yf, lo, hi);
      });
      same("csr_apply double", path, y, r_y);
      same("csr_apply float", path, yf, r_yf);
      if (!split) same("csr_apply dot products", path, sums, r_sum);
      std::vector<double> bo(2 * n, -1);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) { failure_bounds(fin, bo, lo, hi); });
      same("failure_bounds", path, bo, r_bounds);
      std::vector<std::uint8_t> it(b.intact), md(links, 0);
      std::vector<std::int32_t> st(links, -1);
      std::size_t broken = 0;
      ranges(n, split, [&](std::size_t lo, std::size_t hi) { broken += fail_links(fin, {it, md, st}, 3, lo, hi); });
      same("fail_links intact", path, it, r_intact);
      same("fail_links mode", path, md, r_mode);
      same("fail_links step", path, st, r_step);
      ++checks;
      if (broken != r_broken) {
        ++failures;
        std::printf("FAIL fail_links count on %s: %zu, reference %zu\n",
                    std::string(simd_path_name(path)).c_str(), broken, r_broken);
      }
      std::vector<double> cx(n, 1), cy(n, -1), sl(slip0);
      ranges(n, split, [&](std::size_t lo, std::size_t hi) {
        contact_forces(cin, {0.5, 1e-5}, sl, cx, cy, lo, hi);
      });
      same("contact_forces x", path, cx, r_cx);
      same("contact_forces y", path, cy, r_cy);
      same("contact_forces springs", path, sl, r_slip);
    }
  }
  std::printf("kernel_paths: %d checks, %d failed\n", checks, failures);
  return failures == 0 && checks > 0 ? 0 : 1;
}
