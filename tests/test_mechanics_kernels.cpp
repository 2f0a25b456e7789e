// The mechanics kernels on their own (kernels/): deformation gradient, constitutive law,
// momentum, integration. References: exact reproduction of affine fields (the patch test),
// the closed-form constitutive law, conservation of linear momentum.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/links/links.hpp"
#include "kernels/contact.hpp"
#include "kernels/deformation_gradient.hpp"
#include "kernels/integrate.hpp"
#include "kernels/momentum.hpp"
#include "kernels/principal.hpp"
#include "kernels/simd.hpp"
#include "kernels/stress.hpp"

using namespace htmsph;

namespace {

/// A square-lattice block nx x ny at spacing dx with its links.
struct Block {
  std::size_t n = 0;
  double dx = 0;
  std::vector<double> X, Y, area, volume, mass;
  std::vector<std::uint16_t> material;
  Links links;

  Block(int nx, int ny, double spacing, bool correction = true, double support_factor = 3.015)
      : dx(spacing) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        X.push_back((i + 0.5) * dx);
        Y.push_back((j + 0.5) * dx);
      }
    }
    n = X.size();
    area.assign(n, dx * dx);
    volume.assign(n, dx * dx * 1.0);
    mass.assign(n, 2600 * dx * dx);
    material.assign(n, 0);
    links = build_links(X, Y, area,
                        LinkOptions{SphKernel{KernelShape::cubic_spline, support_factor * dx},
                                    correction, {}});
  }
  [[nodiscard]] LinkView view() const {
    return {links.offsets, links.neighbour, links.twin, links.intact, links.W, links.dWx,
            links.dWy,     links.Wf,        links.dWxf, links.dWyf};
  }
};

struct Tensor {
  std::vector<double> xx, xy, yx, yy;
  explicit Tensor(std::size_t n) : xx(n), xy(n), yx(n), yy(n) {}
  TensorOutput out() { return {xx, xy, yx, yy}; }
};

}  // namespace

// Patch test: an affine displacement u = A X + b gives F = I + A exactly at every particle,
// interior and boundary, with the corrected gradient (reference: first-order consistency of
// the correction, kernels/gradient_correction.hpp). Tolerance 1e-10.
TEST(DeformationGradient, PatchTestAffineFieldIsExactEverywhere) {
  const Block b(16, 12, 0.1);
  const double A[2][2] = {{1.5e-3, -0.7e-3}, {2.1e-3, -0.4e-3}};
  std::vector<double> ux(b.n), uy(b.n);
  for (std::size_t i = 0; i < b.n; ++i) {
    ux[i] = A[0][0] * b.X[i] + A[0][1] * b.Y[i] + 0.3;
    uy[i] = A[1][0] * b.X[i] + A[1][1] * b.Y[i] - 0.2;
  }
  Tensor F(b.n);
  vector_gradient({b.view(), b.area, ux, uy}, F.out(), true, 0, b.n);
  for (std::size_t i = 0; i < b.n; ++i) {
    EXPECT_NEAR(F.xx[i], 1 + A[0][0], 1e-10) << i;
    EXPECT_NEAR(F.xy[i], A[0][1], 1e-10) << i;
    EXPECT_NEAR(F.yx[i], A[1][0], 1e-10) << i;
    EXPECT_NEAR(F.yy[i], 1 + A[1][1], 1e-10) << i;
  }
}

// A large rotation: F equals the rotation matrix and the stress stays zero (objectivity of
// both strain measures).
TEST(DeformationGradient, RigidRotationGivesRotationAndNoStress) {
  const Block b(10, 10, 0.1);
  const double th = 0.6, c = std::cos(th), s = std::sin(th);
  std::vector<double> ux(b.n), uy(b.n);
  for (std::size_t i = 0; i < b.n; ++i) {
    ux[i] = c * b.X[i] - s * b.Y[i] - b.X[i];
    uy[i] = s * b.X[i] + c * b.Y[i] - b.Y[i];
  }
  Tensor F(b.n);
  vector_gradient({b.view(), b.area, ux, uy}, F.out(), true, 0, b.n);
  const std::vector<ElasticConstants> mat{ElasticConstants::from(3.6e9, 0.3, 2600, 1, 0)};
  const std::vector<double> zero(b.n, 0.0);
  for (StrainKind k : {StrainKind::euler_almansi, StrainKind::green_lagrange}) {
    Tensor sig(b.n), P(b.n);
    std::vector<double> szz(b.n);
    const StressInput in{F.xx, F.xy, F.yx, F.yy, zero, zero, zero, zero, b.material, mat,
                         {}, {}, 0, 0, {}};
    const StressStatus st =
        stress(in, {sig.xx, sig.yy, sig.xy, szz, P.xx, P.xy, P.yx, P.yy}, k, 0, b.n);
    ASSERT_TRUE(st.ok());
    for (std::size_t i = 0; i < b.n; ++i) {
      EXPECT_NEAR(F.xx[i], c, 1e-10);
      EXPECT_NEAR(F.yx[i], s, 1e-10);
      EXPECT_NEAR(sig.xx[i], 0, 1e-10 * 3.6e9);
      EXPECT_NEAR(sig.xy[i], 0, 1e-10 * 3.6e9);
      EXPECT_NEAR(szz[i], 0, 1e-10 * 3.6e9);
    }
  }
}

// Without the correction the boundary particles miss the affine gradient: the test above
// is not vacuous.
TEST(DeformationGradient, WithoutCorrectionTheBoundaryIsWrong) {
  const Block b(12, 12, 0.1, /*correction=*/false);
  std::vector<double> ux(b.n), uy(b.n, 0.0);
  for (std::size_t i = 0; i < b.n; ++i) ux[i] = 1e-3 * b.X[i];
  Tensor F(b.n);
  vector_gradient({b.view(), b.area, ux, uy}, F.out(), true, 0, b.n);
  double worst = 0;
  for (std::size_t i = 0; i < b.n; ++i) worst = std::max(worst, std::abs(F.xx[i] - 1.001));
  EXPECT_GT(worst, 1e-4);
}

// Broken links carry nothing (Eq. 32): a particle whose links are all broken sees F = I.
TEST(DeformationGradient, BrokenLinksCarryNothing) {
  Block b(8, 8, 0.1);
  const std::size_t i = 27;
  for (std::uint32_t k = b.links.offsets[i]; k < b.links.offsets[i + 1]; ++k) b.links.intact[k] = 0;
  std::vector<double> ux(b.n), uy(b.n);
  for (std::size_t p = 0; p < b.n; ++p) ux[p] = 1e-3 * b.X[p] * b.Y[p];
  Tensor F(b.n);
  vector_gradient({b.view(), b.area, ux, uy}, F.out(), true, 0, b.n);
  EXPECT_EQ(F.xx[i], 1.0);
  EXPECT_EQ(F.yy[i], 1.0);
  EXPECT_EQ(F.xy[i], 0.0);
}

// The run-time SIMD paths of vector_gradient (kernels/simd.hpp, over the records) against the
// scalar reference for a random field with broken links and rows of every length (a 22 x 18
// block: edge rows of 9 to 28 links, so every tail length), double and float link data: every
// path the build and CPU have gives the reference's bits, for any split of the rows.
TEST(DeformationGradient, EveryPathGivesTheReferenceBitwise) {
  Block b(22, 18, 0.1);
  Links& L = b.links;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<double> ux(b.n), uy(b.n);
  for (std::size_t p = 0; p < b.n; ++p) {
    ux[p] = 1e-3 * d(rng) + 2.0;  // a large rigid part, as in a moving slab
    uy[p] = 1e-3 * d(rng) - 1.0;
  }
  for (std::size_t k = 0; k < L.size(); k += 7) {
    if (L.twin[k] > k) L.intact[k] = L.intact[L.twin[k]] = 0;
  }
  std::vector<std::uint32_t> lengths;
  for (std::size_t i = 0; i < b.n; ++i) lengths.push_back(L.offsets[i + 1] - L.offsets[i]);
  for (std::uint32_t tail = 0; tail < 4; ++tail) {
    EXPECT_TRUE(std::any_of(lengths.begin(), lengths.end(),
                            [&](std::uint32_t m) { return m % 4 == tail; }))
        << tail;
  }
  for (const bool single : {false, true}) {
    SCOPED_TRACE(single ? "float link data" : "double link data");
    set_float_copies(L, single);
    VectorGradientInput in{b.view(), b.area, ux, uy};
    alignas(32) static double storage[4 * 22 * 18];
    const std::span<double> records(storage, 4 * b.n);
    pack_vector_gradient(in, records, 0, b.n);
    in.packed = records;
    Tensor R(b.n), S(b.n), P(b.n);
    vector_gradient_reference(in, R.out(), true, 0, b.n);
    for (const SimdPath path : simd_paths_available()) {
      SCOPED_TRACE(std::string(simd_path_name(path)));
      const SimdPathScope scope(path);
      vector_gradient(in, S.out(), true, 0, b.n);
      for (std::size_t r = 0; r < b.n; r += 5) vector_gradient(in, P.out(), true, r, std::min(b.n, r + 5));
      for (const auto& [s_, r_] : {std::pair{&S.xx, &R.xx}, {&S.xy, &R.xy}, {&S.yx, &R.yx},
                                   {&S.yy, &R.yy}, {&P.xx, &R.xx}, {&P.yy, &R.yy}}) {
        EXPECT_EQ(0, std::memcmp(s_->data(), r_->data(), b.n * sizeof(double)));
      }
    }
    // without records: the reference, bitwise
    in.packed = {};
    vector_gradient(in, S.out(), true, 0, b.n);
    EXPECT_EQ(S.xy, R.xy);
  }
}

// scalar_gradient (the Darcy velocity's grad H and grad T): the run-time SIMD paths
// (kernels/simd.hpp) over pack_scalar_gradient's records against the scalar reference on a
// block with broken links (every 5th pair) and inactive particles (every 11th), one and two
// fields: every path the build and CPU have gives the reference's bits, for any split of the
// rows, inactive rows 0; the gradient of an affine field on the interior rows is its slope
// (the corrected gradients: 1e-9).
TEST(ScalarGradient, EveryPathGivesTheReferenceBitwise) {
  Block b(22, 18, 0.1);
  Links& L = b.links;
  const std::size_t n = b.n;
  std::vector<double> a(n), t(n);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> d(-1, 1);
  for (std::size_t p = 0; p < n; ++p) {
    a[p] = 3.0 + 2.0 * b.X[p] - 0.5 * b.Y[p];
    t[p] = 50 + d(rng);
  }
  {
    const ScalarGradientInput affine{b.view(), b.area, a};
    std::vector<double> gx(n), gy(n);
    scalar_gradient_reference(affine, {gx, gy}, 0, n);
    const std::size_t centre = 9 * 22 + 11;
    EXPECT_NEAR(gx[centre], 2.0, 1e-9);
    EXPECT_NEAR(gy[centre], -0.5, 1e-9);
  }
  for (std::size_t k = 0; k < L.size(); k += 5) {
    if (L.twin[k] > k) L.intact[k] = L.intact[L.twin[k]] = 0;
  }
  std::vector<std::uint8_t> active(n, 1);
  for (std::size_t p = 3; p < n; p += 11) active[p] = 0;
  alignas(32) static double storage[4 * 22 * 18];
  const std::span<double> records(storage, 4 * n);
  for (const bool two : {false, true}) {
    SCOPED_TRACE(two ? "two fields" : "one field");
    ScalarGradientInput in{b.view(), b.area, a, two ? std::span<const double>(t) : std::span<const double>{},
                           active};
    std::vector<double> r[4], s4[4], p4[4];
    for (int c = 0; c < 4; ++c) r[c].assign(n, 0), s4[c].assign(n, 0), p4[c].assign(n, 0);
    const auto outs = [&](std::vector<double>* v) {
      return two ? ScalarGradientOutput{v[0], v[1], v[2], v[3]} : ScalarGradientOutput{v[0], v[1]};
    };
    scalar_gradient_reference(in, outs(r), 0, n);
    pack_scalar_gradient(in, records, 0, n);
    in.packed = records;
    for (const SimdPath path : simd_paths_available()) {
      SCOPED_TRACE(std::string(simd_path_name(path)));
      const SimdPathScope scope(path);
      for (int c = 0; c < 4; ++c) s4[c].assign(n, -1.0), p4[c].assign(n, -1.0);
      scalar_gradient(in, outs(s4), 0, n);
      for (std::size_t q = 0; q < n; q += 5) scalar_gradient(in, outs(p4), q, std::min(n, q + 5));
      for (int c = 0; c < (two ? 4 : 2); ++c) {
        EXPECT_EQ(0, std::memcmp(s4[c].data(), r[c].data(), n * sizeof(double))) << c;
        EXPECT_EQ(0, std::memcmp(p4[c].data(), r[c].data(), n * sizeof(double))) << c;
        for (std::size_t i = 0; i < n; ++i) {
          if (!active[i]) {
            EXPECT_EQ(s4[c][i], 0.0) << i;
          }
        }
      }
    }
    EXPECT_GT(*std::max_element(r[0].begin(), r[0].end()), 0.0);
  }
}

// The run-time paths (kernels/simd.hpp): scalar first, sse2 on every x86-64 build, avx2
// where the CPU has it; the widest taken unless one is forced; a path the build or CPU lacks
// refused, naming those allowed. The kernels take a SIMD path on every path but scalar.
TEST(Simd, PathsChosenAtRunTime) {
  const std::vector<SimdPath>& paths = simd_paths_available();
  ASSERT_FALSE(paths.empty());
  EXPECT_EQ(paths.front(), SimdPath::scalar);
#if defined(__x86_64__)
  EXPECT_NE(std::find(paths.begin(), paths.end(), SimdPath::sse2), paths.end());
  const bool cpu_avx2 = __builtin_cpu_supports("avx2") != 0;
  EXPECT_EQ(std::find(paths.begin(), paths.end(), SimdPath::avx2) != paths.end(), cpu_avx2);
  if (std::getenv("HTMSPH_SIMD") == nullptr) {
    EXPECT_EQ(simd_path(), paths.back());
  }
#endif
  for (const SimdPath p : paths) {
    const SimdPathScope scope(p);
    EXPECT_EQ(simd_instruction_set(), simd_path_name(p));
    EXPECT_EQ(momentum_has_simd_path(), p != SimdPath::scalar);
    EXPECT_EQ(vector_gradient_has_simd_path(), p != SimdPath::scalar);
    EXPECT_EQ(kernel_simd_paths().size(), 9u);
  }
  if (std::find(paths.begin(), paths.end(), SimdPath::neon) == paths.end()) {
    try {
      set_simd_path(SimdPath::neon);
      ADD_FAILURE() << "neon taken on a build without it";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("allowed: scalar"), std::string::npos) << e.what();
    }
  }
}

// The constitutive law in closed form for a small uniaxial strain, plane strain: both
// strain measures agree to O(strain^2) with Hooke's law; the pore pressure and temperature
// terms follow Biot (a rise in p makes the stress more compressive) and thermoelasticity.
TEST(Stress, HookeBiotAndThermalTermsInPlaneStrain) {
  const double E = 10e9, nu = 0.25, alpha = 0.8, beta = 1e-5;
  const ElasticConstants c = ElasticConstants::from(E, nu, 2500, alpha, beta);
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), G = E / (2 * (1 + nu));
  EXPECT_NEAR(c.lambda, lam, 1e-6);
  EXPECT_NEAR(c.shear, G, 1e-6);
  EXPECT_NEAR(c.wave_speed, std::sqrt((lam + 2 * G) / 2500), 1e-9);
  const std::vector<ElasticConstants> mat{c};
  const double eps = 1e-6;
  const std::vector<double> Fxx{1 + eps}, Fxy{0}, Fyx{0}, Fyy{1}, s0xx{-1e6}, s0yy{-2e6},
      s0xy{0.5e6}, s0zz{-1.5e6}, p{3e6}, T{70};
  const std::vector<std::uint16_t> m{0};
  for (StrainKind k : {StrainKind::euler_almansi, StrainKind::green_lagrange}) {
    std::vector<double> sxx(1), syy(1), sxy(1), szz(1), Pxx(1), Pxy(1), Pyx(1), Pyy(1);
    const StressInput in{Fxx, Fxy, Fyx, Fyy, s0xx, s0yy, s0xy, s0zz, m, mat, p, T, 1e6, 20, {}};
    ASSERT_TRUE(stress(in, {sxx, syy, sxy, szz, Pxx, Pxy, Pyx, Pyy}, k, 0, 1).ok());
    const double coupling = alpha * (3e6 - 1e6) + E / (1 - 2 * nu) * beta * (70 - 20);
    const double tol = 1e-3 * (lam + 2 * G) * eps + 2e-9 * 2e6;  // O(eps^2) terms
    EXPECT_NEAR(sxx[0], -1e6 + (lam + 2 * G) * eps - coupling, 3 * tol) << int(k);
    EXPECT_NEAR(syy[0], -2e6 + lam * eps - coupling, 3 * tol);
    EXPECT_NEAR(szz[0], -1.5e6 + lam * eps - coupling, 3 * tol);
    EXPECT_NEAR(sxy[0], 0.5e6, 3 * tol + 1e-3);
    EXPECT_LT(coupling, sxx[0] - (-1e6 + (lam + 2 * G) * eps) + 1e9);  // sanity
  }
}

// P = J sigma F^-T for a finite homogeneous deformation, and sigma = P F^T / J (Eq. 21).
TEST(Stress, PiolaIsJSigmaFInverseTranspose) {
  const std::vector<ElasticConstants> mat{ElasticConstants::from(1e9, 0.3, 2000, 1, 0)};
  const std::vector<double> Fxx{1.1}, Fxy{0.2}, Fyx{-0.05}, Fyy{0.9}, z{0};
  const std::vector<std::uint16_t> m{0};
  for (StrainKind k : {StrainKind::euler_almansi, StrainKind::green_lagrange}) {
    std::vector<double> sxx(1), syy(1), sxy(1), szz(1), Pxx(1), Pxy(1), Pyx(1), Pyy(1);
    const StressInput in{Fxx, Fxy, Fyx, Fyy, z, z, z, z, m, mat, {}, {}, 0, 0, {}};
    ASSERT_TRUE(stress(in, {sxx, syy, sxy, szz, Pxx, Pxy, Pyx, Pyy}, k, 0, 1).ok());
    const double J = 1.1 * 0.9 + 0.2 * 0.05;
    // sigma = P F^T / J
    EXPECT_NEAR((Pxx[0] * 1.1 + Pxy[0] * 0.2) / J, sxx[0], 1e-6);
    EXPECT_NEAR((Pyx[0] * -0.05 + Pyy[0] * 0.9) / J, syy[0], 1e-6);
    EXPECT_NEAR((Pxx[0] * -0.05 + Pxy[0] * 0.9) / J, sxy[0], 1e-6);
    EXPECT_NEAR((Pyx[0] * 1.1 + Pyy[0] * 0.2) / J, sxy[0], 1e-6);  // symmetric
  }
}

TEST(Stress, InvertedParticleIsReported) {
  const std::vector<ElasticConstants> mat{ElasticConstants::from(1e9, 0.3, 2000, 1, 0)};
  const std::vector<double> Fxx{1, -0.5, 1}, Fxy{0, 0, 0}, Fyx{0, 0, 0}, Fyy{1, 1, 1}, z(3, 0.0);
  const std::vector<std::uint16_t> m(3, 0);
  std::vector<double> o1(3), o2(3), o3(3), o4(3), o5(3), o6(3), o7(3), o8(3);
  const StressInput in{Fxx, Fxy, Fyx, Fyy, z, z, z, z, m, mat, {}, {}, 0, 0, {}};
  const StressStatus st =
      stress(in, {o1, o2, o3, o4, o5, o6, o7, o8}, StrainKind::euler_almansi, 0, 3);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.particle, 1u);
  EXPECT_DOUBLE_EQ(st.det_F, -0.5);
}

// stress() on every run-time SIMD path against stress_reference: 103 particles (a tail on
// every register width), F random about I, two materials and one, with and without p and T,
// every 9th particle inactive, two particles inverted (det F < 0, the first one reported),
// both strain measures, whole and split ranges: the same bits and the same status.
TEST(Stress, EveryPathGivesTheReferenceBitwise) {
  const std::size_t n = 103;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<double> F[4], s0[4], p(n), T(n);
  for (auto& v : F) v.resize(n);
  for (auto& v : s0) v.resize(n);
  std::vector<std::uint16_t> mat(n);
  std::vector<std::uint8_t> active(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    F[0][i] = 1 + 1e-3 * d(rng);
    F[1][i] = 1e-3 * d(rng);
    F[2][i] = 1e-3 * d(rng);
    F[3][i] = 1 + 1e-3 * d(rng);
    for (auto& v : s0) v[i] = 1e6 * d(rng);
    p[i] = 1e6 + 1e5 * d(rng);
    T[i] = 20 + 10 * d(rng);
    mat[i] = static_cast<std::uint16_t>(i % 3 == 0 ? 1 : 0);
    if (i % 9 == 4) active[i] = 0;
  }
  F[0][37] = -0.4;  // inverted
  F[0][61] = -0.2;
  const std::vector<ElasticConstants> two{ElasticConstants::from(3.6e9, 0.3, 2600, 0.8, 1e-5),
                                          ElasticConstants::from(20e9, 0.2, 2700, 0.6, 8e-6)};
  const std::vector<std::uint16_t> zeros(n, 0);
  int compared = 0;
  for (const bool several : {false, true}) {
    for (const bool fields : {false, true}) {
      for (const StrainKind kind : {StrainKind::euler_almansi, StrainKind::green_lagrange}) {
        StressInput in{F[0], F[1], F[2], F[3], s0[0], s0[1], s0[2], s0[3],
                       several ? std::span<const std::uint16_t>(mat) : zeros,
                       several ? std::span<const ElasticConstants>(two)
                               : std::span<const ElasticConstants>(two).first(1),
                       {}, {}, 1e6, 20, active};
        if (fields) {
          in.p = p;
          in.T = T;
        }
        std::vector<double> r(8 * n), o(8 * n);
        const auto outs = [n](std::vector<double>& v) {
          const std::span<double> a(v);
          return StressOutput{a.subspan(0, n),     a.subspan(n, n),     a.subspan(2 * n, n),
                              a.subspan(3 * n, n), a.subspan(4 * n, n), a.subspan(5 * n, n),
                              a.subspan(6 * n, n), a.subspan(7 * n, n)};
        };
        const StressStatus ref = stress_reference(in, outs(r), kind, 0, n);
        ASSERT_EQ(ref.particle, 37u);
        EXPECT_EQ(r[4], 0.0);  // inactive: zero stress
        for (const SimdPath path : simd_paths_available()) {
          SCOPED_TRACE(std::string(simd_path_name(path)) + (several ? " two materials" : "") +
                       (fields ? " p, T" : ""));
          const SimdPathScope scope(path);
          std::fill(o.begin(), o.end(), -1.0);
          const StressStatus st = stress(in, outs(o), kind, 0, n);
          EXPECT_EQ(st.particle, ref.particle);
          EXPECT_EQ(std::memcmp(&st.det_F, &ref.det_F, sizeof(double)), 0);
          EXPECT_EQ(0, std::memcmp(o.data(), r.data(), o.size() * sizeof(double)));
          std::fill(o.begin(), o.end(), -1.0);
          for (std::size_t b = 0; b < n; b += 7) {
            const StressStatus part = stress(in, outs(o), kind, b, std::min(n, b + 7));
            if (b == 35) {
              EXPECT_EQ(part.particle, 37u);
            }
            if (b == 56) {
              EXPECT_EQ(part.particle, 61u);
            }
          }
          EXPECT_EQ(0, std::memcmp(o.data(), r.data(), o.size() * sizeof(double)));
          ++compared;
        }
      }
    }
  }
  EXPECT_EQ(compared, 8 * static_cast<int>(simd_paths_available().size()));
}

namespace {

struct MomentumCase {
  Block b{22, 18, 0.1};
  std::vector<double> ux, uy, vx, vy;
  Tensor F{0}, P{0};
  std::vector<double> sxx, syy, sxy, szz;
  std::vector<ElasticConstants> mat{ElasticConstants::from(3.6e9, 0.3, 2600, 1, 0)};
  Tensor Q{0};                  // P B, refreshed by input()
  std::vector<double> density;  // m / V
  std::vector<double> records;  // pack_momentum's, with the hourglass values (any options)

  explicit MomentumCase(double amplitude, std::uint32_t seed = 1)
      : ux(b.n), uy(b.n), vx(b.n), vy(b.n), F(b.n), P(b.n), sxx(b.n), syy(b.n), sxy(b.n), szz(b.n),
        Q(b.n), density(b.n, 2600) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> d(-1, 1);
    for (std::size_t i = 0; i < b.n; ++i) {
      ux[i] = amplitude * d(rng) * b.dx;
      uy[i] = amplitude * d(rng) * b.dx;
      vx[i] = d(rng);
      vy[i] = d(rng);
    }
    update();
  }
  void update() {
    vector_gradient({b.view(), b.area, ux, uy}, F.out(), true, 0, b.n);
    const std::vector<double> z(b.n, 0.0);
    const StressInput in{F.xx, F.xy, F.yx, F.yy, z, z, z, z, b.material, mat, {}, {}, 0, 0, {}};
    stress(in, {sxx, syy, sxy, szz, P.xx, P.xy, P.yx, P.yy}, StrainKind::euler_almansi, 0, b.n);
  }
  MomentumInput input() {
    const Links& L = b.links;
    correct_piola(P.xx, P.xy, P.yx, P.yy, L.Bxx, L.Bxy, L.Byx, L.Byy, Q.xx, Q.xy, Q.yx, Q.yy, 0,
                  b.n);
    MomentumInput in{b.view(), b.X, b.Y, ux, uy, vx, vy, F.xx, F.xy, F.yx, F.yy,
                     P.xx, P.xy, P.yx, P.yy, b.volume, b.area, b.mass, b.material, mat,
                     L.Bxx, L.Bxy, L.Byx, L.Byy, Q.xx, Q.xy, Q.yx, Q.yy, density};
    // the SIMD path's records (momentum runs the reference without them)
    const std::size_t stride = momentum_pack_stride(true);
    records.assign(b.n * stride, 0.0);
    pack_momentum(in, true, records, 0, b.n);
    in.packed = records;
    in.packed_stride = stride;
    return in;
  }
};

}  // namespace

// Linear momentum: the pair terms are equal and opposite, so sum_i f_i = 0 to round-off for
// any displacement and velocity field, with viscosity and hourglass control on (reference:
// Newton's third law of the pairwise forms in kernels/momentum.hpp). Tolerance 1e-9 of the
// largest particle force.
TEST(Momentum, ConservesLinearMomentum) {
  MomentumCase c(0.01);
  std::vector<double> fx(c.b.n), fy(c.b.n);
  const MomentumOptions opt{1.0, 2.0, 0.15, 5.0};
  momentum(c.input(), opt, fx, fy, 0, c.b.n);
  double sx = 0, sy = 0, fmax = 0;
  for (std::size_t i = 0; i < c.b.n; ++i) {
    sx += fx[i];
    sy += fy[i];
    fmax = std::max({fmax, std::abs(fx[i]), std::abs(fy[i])});
  }
  ASSERT_GT(fmax, 0);
  EXPECT_LT(std::abs(sx), 1e-9 * fmax);
  EXPECT_LT(std::abs(sy), 1e-9 * fmax);
}

// A uniform stress gives no force on interior particles (the divergence of a constant);
// interior: two support radii from the edge, so that every neighbour has a full row too.
TEST(Momentum, UniformStressHasNoInteriorForce) {
  MomentumCase c(0.0);
  std::fill(c.vx.begin(), c.vx.end(), 0.0);
  std::fill(c.vy.begin(), c.vy.end(), 0.0);
  std::fill(c.P.xx.begin(), c.P.xx.end(), -5e6);
  std::fill(c.P.yy.begin(), c.P.yy.end(), -2e6);
  std::fill(c.P.xy.begin(), c.P.xy.end(), 1e6);
  std::fill(c.P.yx.begin(), c.P.yx.end(), 1e6);
  std::vector<double> fx(c.b.n), fy(c.b.n);
  momentum(c.input(), {}, fx, fy, 0, c.b.n);
  const double scale = 5e6 * c.b.dx;  // a typical boundary force (N)
  for (std::size_t i = 0; i < c.b.n; ++i) {
    const bool interior = c.b.X[i] > 0.65 && c.b.X[i] < 1.55 && c.b.Y[i] > 0.65 && c.b.Y[i] < 1.15;
    if (interior) {
      EXPECT_LT(std::hypot(fx[i], fy[i]), 1e-9 * scale) << i;
    }
  }
}

// The hourglass control leaves an affine motion alone (delta = 0) and resists a
// zero-energy perturbation (it does work against it).
TEST(Momentum, HourglassControlIgnoresAffineAndOpposesNoise) {
  MomentumCase affine(0.0);
  for (std::size_t i = 0; i < affine.b.n; ++i) {
    affine.ux[i] = 2e-3 * affine.b.X[i] - 1e-3 * affine.b.Y[i];
    affine.uy[i] = 0.5e-3 * affine.b.X[i];
  }
  affine.update();
  std::vector<double> f0x(affine.b.n), f0y(affine.b.n), f1x(affine.b.n), f1y(affine.b.n);
  momentum(affine.input(), {0, 0, 0.15, 0}, f0x, f0y, 0, affine.b.n);
  momentum(affine.input(), {0, 0, 0.15, 10}, f1x, f1y, 0, affine.b.n);
  for (std::size_t i = 0; i < affine.b.n; ++i) {
    EXPECT_NEAR(f1x[i], f0x[i], 1e-9 * std::abs(f0x[i]) + 1e-3);
    EXPECT_NEAR(f1y[i], f0y[i], 1e-9 * std::abs(f0y[i]) + 1e-3);
  }
  // Noise: the hourglass force alone does negative work on the perturbation.
  MomentumCase noisy(1e-4, 3);
  std::vector<double> gx(noisy.b.n), gy(noisy.b.n);
  momentum(noisy.input(), {0, 0, 0.15, 0}, f0x, f0y, 0, noisy.b.n);
  momentum(noisy.input(), {0, 0, 0.15, 10}, gx, gy, 0, noisy.b.n);
  double work = 0;
  for (std::size_t i = 0; i < noisy.b.n; ++i) {
    work += (gx[i] - f0x[i]) * noisy.ux[i] + (gy[i] - f0y[i]) * noisy.uy[i];
  }
  EXPECT_LT(work, 0);
}

// Viscosity acts only on approaching pairs and removes energy: on a field of separating
// velocities it adds nothing.
TEST(Momentum, ViscosityOnlyOnApproachingPairs) {
  MomentumCase c(0.0);
  for (std::size_t i = 0; i < c.b.n; ++i) {  // uniform expansion: every pair separates
    c.vx[i] = c.b.X[i];
    c.vy[i] = c.b.Y[i];
  }
  std::vector<double> a(c.b.n), b2(c.b.n), d(c.b.n), e(c.b.n);
  momentum(c.input(), {0, 0, 0.15, 0}, a, b2, 0, c.b.n);
  momentum(c.input(), {1, 1, 0.15, 0}, d, e, 0, c.b.n);
  for (std::size_t i = 0; i < c.b.n; ++i) {
    EXPECT_EQ(a[i], d[i]);
    EXPECT_EQ(b2[i], e[i]);
  }
  for (std::size_t i = 0; i < c.b.n; ++i) {  // contraction: viscosity does negative work
    c.vx[i] = -c.b.X[i];
    c.vy[i] = -c.b.Y[i];
  }
  momentum(c.input(), {0, 0, 0.15, 0}, a, b2, 0, c.b.n);
  momentum(c.input(), {1, 0, 0.15, 0}, d, e, 0, c.b.n);
  double work = 0;
  for (std::size_t i = 0; i < c.b.n; ++i) work += (d[i] - a[i]) * c.vx[i] + (e[i] - b2[i]) * c.vy[i];
  EXPECT_LT(work, 0);
}

// The run-time SIMD paths of momentum (kernels/simd.hpp: pack_momentum's records, links in
// quads, masked lanes, one division in the viscous term) against the scalar reference
// momentum_reference, which sums in the same order with the same operations, on a field with
// random displacement and velocity, two materials of different density, wave speed and
// stiffness, a tenth of the pairs broken (masked lanes), every combination of viscosity
// (alpha and beta) and hourglass control: every path the build and CPU have gives the
// reference's forces bitwise, for any split of the rows into ranges of 7. Without records,
// or with records short of the hourglass values, momentum is the reference.
TEST(Momentum, EveryPathGivesTheReferenceBitwise) {
  MomentumCase c(0.01, 5);
  c.mat.push_back(ElasticConstants::from(20e9, 0.25, 2900, 1, 0));
  for (std::size_t i = 0; i < c.b.n; ++i) {
    if (c.b.X[i] > 1.1) {
      c.b.material[i] = 1;
      c.density[i] = 2900;
    }
  }
  c.update();
  Links& L = c.b.links;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(0, 1);
  for (std::size_t i = 0; i < c.b.n; ++i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (L.neighbour[k] > i && d(rng) < 0.1) L.intact[k] = L.intact[L.twin[k]] = 0;
    }
  }
  const std::size_t n = c.b.n;
  int compared = 0;
  for (const double alpha : {0.0, 1.0}) {
    for (const double hourglass : {0.0, 5.0}) {
      {
        MomentumInput in = c.input();
        const MomentumOptions opt{alpha, 2.0 * alpha, 0.15, hourglass};
        std::vector<double> rx(n), ry(n);
        momentum_reference(in, opt, rx, ry, 0, n);
        double fmax = 0;
        for (std::size_t i = 0; i < n; ++i) fmax = std::max({fmax, std::abs(rx[i]), std::abs(ry[i])});
        ASSERT_GT(fmax, 0);
        for (const SimdPath path : simd_paths_available()) {
          SCOPED_TRACE(std::string(simd_path_name(path)) + " alpha " + std::to_string(alpha) +
                       " hg " + std::to_string(hourglass));
          const SimdPathScope scope(path);
          std::vector<double> sx(n, -1), sy(n, -1), px(n, -1), py(n, -1);
          momentum(in, opt, sx, sy, 0, n);
          for (std::size_t b = 0; b < n; b += 7) momentum(in, opt, px, py, b, std::min(n, b + 7));
          EXPECT_EQ(0, std::memcmp(sx.data(), rx.data(), n * sizeof(double)));
          EXPECT_EQ(0, std::memcmp(sy.data(), ry.data(), n * sizeof(double)));
          EXPECT_EQ(0, std::memcmp(px.data(), rx.data(), n * sizeof(double)));
          EXPECT_EQ(0, std::memcmp(py.data(), ry.data(), n * sizeof(double)));
        }
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 4);
  // without records momentum is the reference, bitwise
  MomentumInput in = c.input();
  const MomentumOptions opt{1.0, 2.0, 0.15, 5.0};
  std::vector<double> rx(n), ry(n), sx(n), sy(n);
  momentum_reference(in, opt, rx, ry, 0, n);
  in.packed = {};
  momentum(in, opt, sx, sy, 0, n);
  EXPECT_EQ(sx, rx);
  EXPECT_EQ(sy, ry);
  // records without the hourglass values with the control on: the reference too
  std::vector<double> short_records(n * momentum_pack_stride(false));
  pack_momentum(in, false, short_records, 0, n);
  in.packed = short_records;
  in.packed_stride = momentum_pack_stride(false);
  momentum(in, opt, sx, sy, 0, n);
  EXPECT_EQ(sx, rx);
}

// contact_forces on every run-time SIMD path against contact_forces_reference: a block under
// 0.1% compression with noise (about half the broken pairs closed), random velocities and
// springs, a third of the pairs in a contact mode (tension, shear, flaw, released) and some
// excavated, two materials, every 13th row inactive; the dashpot alone, the springs advanced
// and the springs read (rows of every length: every tail of a register, and eight-link words
// of intact links skipped): the same forces and springs bitwise, for any split of the rows.
TEST(Contact, EveryPathGivesTheReferenceBitwise) {
  MomentumCase c(0.0);
  const std::size_t n = c.b.n;
  const Links& L = c.b.links;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<std::uint16_t> material(n);
  std::vector<std::uint8_t> active(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    c.ux[i] = -1e-3 * c.b.X[i] + 3e-3 * c.b.dx * d(rng);
    c.uy[i] = -1e-3 * c.b.Y[i] + 3e-3 * c.b.dx * d(rng);
    c.vx[i] = 1e-3 * d(rng);
    c.vy[i] = 1e-3 * d(rng);
    material[i] = c.b.X[i] > 1.0 ? 1 : 0;
    if (i % 13 == 6) active[i] = 0;
  }
  std::vector<std::uint8_t> mode(L.size(), 0);
  const std::uint8_t kinds[5] = {1, 2, 3, 4, 5};
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (L.neighbour[k] > i && d(rng) < -0.3) {
        mode[k] = mode[L.twin[k]] = kinds[static_cast<std::size_t>(5 * (d(rng) + 1) / 2) % 5];
      }
    }
  }
  const std::vector<ElasticConstants> mats{c.mat[0], ElasticConstants::from(20e9, 0.25, 2700, 1, 0)};
  const std::vector<double> tan_phi{0.5, 0.8};
  const ContactInput in{c.b.view(), c.b.X,    c.b.Y,    c.ux, c.uy, c.vx,    c.vy, c.b.volume,
                        c.b.area,   c.b.mass, material, mats, mode, tan_phi, active};
  std::size_t closed = 0, open = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      ClosedPair cp;
      if (closed_pair(in, i, k, cp)) ++closed;
      else if (contact_mode(mode[k])) ++open;
    }
  }
  std::cout << "contact links: " << closed << " closed, " << open << " open of " << L.size() << "\n";
  EXPECT_GT(closed, L.size() / 20);
  EXPECT_GT(open, L.size() / 20);
  std::vector<double> slip0(2 * L.size());
  for (double& v : slip0) v = 1e-7 * d(rng);
  int compared = 0;
  for (const ContactOptions o : {ContactOptions{0.0, 0.0}, ContactOptions{0.5, 1e-5},
                                 ContactOptions{0.5, 0.0}, ContactOptions{0.05, 1e-3}}) {
    SCOPED_TRACE("kt " + std::to_string(o.shear_stiffness) + " dt " + std::to_string(o.dt));
    std::vector<double> rs(slip0), rx(n, 1.0), ry(n, -1.0);
    contact_forces_reference(in, o, rs, rx, ry, 0, n);
    for (const SimdPath path : simd_paths_available()) {
      SCOPED_TRACE(std::string(simd_path_name(path)));
      const SimdPathScope scope(path);
      for (const std::size_t part : {n, std::size_t{7}}) {
        std::vector<double> ss(slip0), sx(n, 1.0), sy(n, -1.0);
        for (std::size_t b = 0; b < n; b += part) contact_forces(in, o, ss, sx, sy, b, std::min(n, b + part));
        EXPECT_EQ(0, std::memcmp(sx.data(), rx.data(), n * sizeof(double)));
        EXPECT_EQ(0, std::memcmp(sy.data(), ry.data(), n * sizeof(double)));
        EXPECT_EQ(0, std::memcmp(ss.data(), rs.data(), ss.size() * sizeof(double)));
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 4 * static_cast<int>(simd_paths_available().size()));
}

// A closed crack's tangential spring (kernels/contact.hpp; Cundall and Strack 1979: the
// tangential displacement since the contact closed, capped at tan(phi) f_n / k_t). One
// contact pair in a block compressed by 0.1% (every other link intact, which the contact
// kernel skips eight at a time): j slides past i along the contact at v for 100 steps of dt;
// then, at rest, the force on i along the contact is k_t v 100 dt (k_t = 0.5 k_n) and j feels
// the opposite, the normal force pushes them apart (to 1e-12); the dashpot alone
// (shear_stiffness = 0) holds nothing at rest. A slide beyond the friction leaves the spring
// at tan(phi) f_n; rows split in ranges of 7 give the same forces bitwise; an opened contact
// forgets its spring.
TEST(Contact, TangentialSpringHoldsAtRestAndCapsAtTheFriction) {
  MomentumCase c(0.0);
  const std::size_t n = c.b.n;
  for (std::size_t i = 0; i < n; ++i) {
    c.ux[i] = -1e-3 * c.b.X[i];
    c.uy[i] = -1e-3 * c.b.Y[i];
    c.vx[i] = c.vy[i] = 0;
  }
  const Links& L = c.b.links;
  std::size_t i = 0;
  for (std::size_t p = 0; p < n; ++p) {
    if (std::hypot(c.b.X[p] - 1.15, c.b.Y[p] - 0.95) < std::hypot(c.b.X[i] - 1.15, c.b.Y[i] - 0.95)) i = p;
  }
  std::uint32_t k = 0;
  for (std::uint32_t q = L.offsets[i]; q < L.offsets[i + 1]; ++q) {
    const std::uint32_t j = L.neighbour[q];
    if (std::abs(c.b.Y[j] - c.b.Y[i]) < 1e-12 && std::abs(c.b.X[j] - c.b.X[i] - c.b.dx) < 1e-12) k = q;
  }
  ASSERT_NE(k, 0u);
  const std::uint32_t j = L.neighbour[k], twin = L.twin[k];
  std::vector<std::uint8_t> mode(L.size(), 0);
  mode[k] = mode[twin] = 1;  // broken in tension
  const std::vector<double> tan_phi{0.5};
  std::vector<double> slip(2 * L.size(), 0.0);
  const ContactInput in{c.b.view(), c.b.X,    c.b.Y,      c.ux,  c.uy, c.vx,    c.vy, c.b.volume,
                        c.b.area,   c.b.mass, c.b.material, c.mat, mode, tan_phi, {}};
  ClosedPair cp;
  ASSERT_TRUE(closed_pair(in, i, k, cp));
  EXPECT_GT(cp.fn, 0);
  ClosedPair other;
  EXPECT_FALSE(closed_pair(in, i, L.offsets[i] == k ? k + 1 : L.offsets[i], other));  // intact

  const double v = 1e-3, dt = 1e-6, kt = 0.5;
  std::vector<double> fx(n), fy(n), gx(n), gy(n);
  c.vy[j] = v;
  for (int step = 0; step < 100; ++step) contact_forces(in, {kt, dt}, slip, gx, gy, 0, n);
  const double s = 100 * v * dt;
  EXPECT_NEAR(slip[2 * k + 1], s, 1e-12 * s);
  EXPECT_NEAR(slip[2 * twin + 1], -s, 1e-12 * s);
  EXPECT_EQ(slip[2 * k], 0.0);  // the contact is horizontal: nothing along it in x
  ASSERT_LT(kt * cp.kn * s, cp.mu * cp.fn);  // below the friction: held

  c.vy[j] = 0;
  contact_forces(in, {kt, 0.0}, slip, fx, fy, 0, n);
  const double held = kt * cp.kn * s;
  EXPECT_NEAR(fy[i], held, 1e-12 * held);  // drags i with j
  EXPECT_NEAR(fy[j], -held, 1e-12 * held);
  EXPECT_NEAR(fx[i], -cp.fn, 1e-12 * cp.fn);  // pushes i away from j
  EXPECT_NEAR(fx[j], cp.fn, 1e-12 * cp.fn);
  for (std::size_t p = 0; p < n; ++p) {
    if (p != i && p != j) {
      EXPECT_EQ(fx[p], 0.0) << p;  // no other contact
    }
  }
  std::fill(gx.begin(), gx.end(), 0.0);
  std::fill(gy.begin(), gy.end(), 0.0);
  contact_forces(in, {0.0, 0.0}, {}, gx, gy, 0, n);
  EXPECT_EQ(gy[i], 0.0);  // the dashpot alone holds nothing at rest
  EXPECT_EQ(gy[j], 0.0);
  EXPECT_EQ(gx[i], fx[i]);

  // a slide far beyond the friction: the spring stays at tan(phi) f_n
  c.vy[j] = v;
  contact_forces(in, {kt, 1e3 * cp.mu * cp.fn / (kt * cp.kn * v)}, slip, gx, gy, 0, n);
  c.vy[j] = 0;
  std::fill(fx.begin(), fx.end(), 0.0);
  std::fill(fy.begin(), fy.end(), 0.0);
  contact_forces(in, {kt, 0.0}, slip, fx, fy, 0, n);
  EXPECT_NEAR(fy[i], cp.mu * cp.fn, 1e-12 * cp.mu * cp.fn);
  EXPECT_NEAR(fy[j], -cp.mu * cp.fn, 1e-12 * cp.mu * cp.fn);
  // any split of the rows: the same forces
  std::vector<double> px(n, 0.0), py(n, 0.0);
  for (std::size_t b = 0; b < n; b += 7) contact_forces(in, {kt, 0.0}, slip, px, py, b, std::min(n, b + 7));
  EXPECT_EQ(px, fx);
  EXPECT_EQ(py, fy);

  // opened: the spring is forgotten
  c.ux[j] += 0.01 * c.b.dx;
  contact_forces(in, {kt, dt}, slip, gx, gy, 0, n);
  EXPECT_EQ(slip[2 * k], 0.0);
  EXPECT_EQ(slip[2 * k + 1], 0.0);
  EXPECT_EQ(slip[2 * twin + 1], 0.0);
}

// The float link data (discretisation.link_precision = "float"): the SIMD rows read W, dWx,
// dWy from the float copies, widened to double. Reference: the scalar kernel over links whose
// doubles are those copies (exact in double), within the same 1e-12 of the largest force as
// the double path; bitwise the same for any split of the rows; and the rounding itself moves
// the forces (the copies were read). F (vector_gradient) over the copies equals F over the
// rounded doubles bitwise (the same sums in the same order).
TEST(Momentum, FloatLinkDataIsTheKernelOverRoundedGradients) {
  MomentumCase c(0.01, 7);
  Links& L = c.b.links;
  for (std::size_t k = 0; k < L.size(); k += 9) {
    if (L.neighbour[k] > 0 && L.twin[k] > k) L.intact[k] = L.intact[L.twin[k]] = 0;
  }
  const std::size_t n = c.b.n;
  const MomentumOptions opt{1.0, 2.0, 0.15, 5.0};
  std::vector<double> dx(n), dy(n);
  {
    MomentumInput in = c.input();
    momentum(in, opt, dx, dy, 0, n);
  }
  // the rounded doubles, and the reference over them
  Links rounded = L;
  for (std::size_t k = 0; k < L.size(); ++k) {
    rounded.W[k] = static_cast<float>(L.W[k]);
    rounded.dWx[k] = static_cast<float>(L.dWx[k]);
    rounded.dWy[k] = static_cast<float>(L.dWy[k]);
  }
  std::swap(L, rounded);
  std::vector<double> rx(n), ry(n);
  Tensor Fr(n);
  {
    MomentumInput in = c.input();
    momentum_reference(in, opt, rx, ry, 0, n);
    vector_gradient({c.b.view(), c.b.area, c.ux, c.uy}, Fr.out(), true, 0, n);
  }
  std::swap(L, rounded);
  set_float_copies(L, true);
  ASSERT_EQ(L.dWxf.size(), L.size());
  ASSERT_TRUE(c.b.view().float_gradients());
  std::vector<double> sx(n), sy(n), px(n), py(n);
  MomentumInput in = c.input();
  momentum(in, opt, sx, sy, 0, n);
  for (std::size_t b = 0; b < n; b += 5) momentum(in, opt, px, py, b, std::min(n, b + 5));
  double fmax = 0, moved = 0;
  for (std::size_t i = 0; i < n; ++i) fmax = std::max({fmax, std::abs(rx[i]), std::abs(ry[i])});
  ASSERT_GT(fmax, 0);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(sx[i], rx[i], 1e-12 * fmax) << i;
    EXPECT_NEAR(sy[i], ry[i], 1e-12 * fmax) << i;
    EXPECT_EQ(px[i], sx[i]) << i;
    EXPECT_EQ(py[i], sy[i]) << i;
    moved = std::max({moved, std::abs(sx[i] - dx[i]), std::abs(sy[i] - dy[i])});
  }
  if (momentum_has_simd_path()) {
    EXPECT_GT(moved, 0.0);
    EXPECT_LT(moved, 1e-5 * fmax);  // the rounding's size: 6e-8 of each term
  }
  Tensor Ff(n);
  vector_gradient({c.b.view(), c.b.area, c.ux, c.uy}, Ff.out(), true, 0, n);
  EXPECT_EQ(Ff.xx, Fr.xx);
  EXPECT_EQ(Ff.xy, Fr.xy);
  EXPECT_EQ(Ff.yx, Fr.yx);
  EXPECT_EQ(Ff.yy, Fr.yy);
  set_float_copies(L, false);
  EXPECT_TRUE(L.dWxf.empty() && L.Wf.empty() && L.dWyf.empty());
  EXPECT_FALSE(c.b.view().float_gradients());
}

TEST(Integrate, KickDriftAndDamping) {
  std::vector<double> f{2, -4}, fy{0, 1}, m{2, 1}, vx{0, 1}, vy{0, 0}, ux{0, 0}, uy{0, 0};
  kick({f, fy, m, {}}, 0.5, vx, vy, 0, 2);
  EXPECT_DOUBLE_EQ(vx[0], 0.5);
  EXPECT_DOUBLE_EQ(vx[1], -1.0);
  EXPECT_DOUBLE_EQ(vy[1], 0.5);
  drift(vx, vy, 2.0, {}, ux, uy, 0, 2);
  EXPECT_DOUBLE_EQ(ux[0], 1.0);
  EXPECT_DOUBLE_EQ(uy[1], 1.0);
  // Local damping removes a fraction of |f| against the motion; viscous c m v.
  std::vector<double> gx{10, 10}, gy{0, 0};
  const std::vector<double> wx{1, -1}, wy{0, 0}, mm{1, 1};
  damp({0, 0.5}, mm, wx, wy, gx, gy, 0, 2);
  EXPECT_DOUBLE_EQ(gx[0], 5);
  EXPECT_DOUBLE_EQ(gx[1], 15);
  damp({2.0, 0}, mm, wx, wy, gx, gy, 0, 2);
  EXPECT_DOUBLE_EQ(gx[0], 3);
  EXPECT_DOUBLE_EQ(gx[1], 17);
  EXPECT_DOUBLE_EQ(kinetic_energy(mm, wx, wy, {}, 0, 2), 1.0);
}

TEST(Principal, StressesAndMaximumShear) {
  const Principal p = principal_stresses(-10, -2, 3);
  EXPECT_NEAR(p.s1, -6 + 5, 1e-12);
  EXPECT_NEAR(p.s2, -6 - 5, 1e-12);
  EXPECT_NEAR(p.tau_max, 5, 1e-12);
}

// ---- surface = "consistent": the quadratic correction and the surface-consistency force

namespace {

/// The quadratic correction of a block's rows (kernels/gradient_correction.hpp).
struct Quadratic {
  std::vector<std::uint8_t> on;
  std::vector<double> Axx, Axy, Ayx, Ayy, Cx0, Cx1, Cx2, Cy0, Cy1, Cy2;
  std::size_t count = 0;
  const Block* b = nullptr;

  explicit Quadratic(const Block& block)
      : on(block.n), Axx(block.n), Axy(block.n), Ayx(block.n), Ayy(block.n), Cx0(block.n),
        Cx1(block.n), Cx2(block.n), Cy0(block.n), Cy1(block.n), Cy2(block.n), b(&block) {
    const Links& L = block.links;
    const QuadraticCorrectionInput in{L.offsets, L.neighbour, block.X, block.Y, block.area,
                                      L.dWx,     L.dWy,       L.Bxx,   L.Bxy,   L.Byx,
                                      L.Byy,     L.intact,    block.dx};
    count = quadratic_correction(in, {on, Axx, Axy, Ayx, Ayy, Cx0, Cx1, Cx2, Cy0, Cy1, Cy2}, 0,
                                 block.n);
  }
  [[nodiscard]] QuadraticView view() const {
    return {on, b->X, b->Y, Axx, Axy, Ayx, Ayy, Cx0, Cx1, Cx2, Cy0, Cy1, Cy2, 1.0 / b->dx};
  }
};

/// A quadratic displacement field (m) and its gradient.
void quadratic_field(double X, double Y, double& ux, double& uy, double g[4]) {
  ux = 1e-3 * X * X - 2e-3 * X * Y + 0.5e-3 * Y * Y + 1e-4 * X;
  uy = -0.7e-3 * X * X + 1.5e-3 * X * Y + 2e-3 * Y * Y;
  g[0] = 2e-3 * X - 2e-3 * Y + 1e-4;
  g[1] = -2e-3 * X + 1e-3 * Y;
  g[2] = -1.4e-3 * X + 1.5e-3 * Y;
  g[3] = 1.5e-3 * X + 4e-3 * Y;
}

}  // namespace

// The quadratic correction: the rows of a free surface (within a support radius of an edge)
// get it, the interior rows (point-symmetric neighbourhoods) do not and keep A = B; with it
// a quadratic displacement gives its exact gradient at every particle, corners included
// (reference: the moment conditions of kernels/gradient_correction.hpp; tolerance 1e-9 of
// the largest gradient), where the first-order correction is off by more than 1e-3 of it at
// the edges (so the test can tell the two apart).
TEST(GradientCorrection, QuadraticSurfaceRowsAreExactForQuadraticFields) {
  const Block b(20, 16, 0.1);
  const Quadratic q(b);
  const double delta = 3.015 * b.dx;
  std::size_t edge = 0;
  for (std::size_t i = 0; i < b.n; ++i) {
    const double d = std::min({b.X[i], b.Y[i], 2.0 - b.X[i], 1.6 - b.Y[i]});
    if (d < delta - 0.5 * b.dx) ++edge;
    if (d > delta + 0.5 * b.dx) {
      EXPECT_EQ(q.on[i], 0) << i;
      EXPECT_EQ(q.Axx[i], b.links.Bxx[i]) << i;
      EXPECT_EQ(q.Cx0[i], 0.0) << i;
    } else if (d < delta - 0.5 * b.dx) {
      EXPECT_EQ(q.on[i], 1) << i;
    }
  }
  EXPECT_GE(q.count, edge);
  std::vector<double> ux(b.n), uy(b.n);
  std::vector<std::array<double, 4>> exact(b.n);
  double gmax = 0;
  for (std::size_t i = 0; i < b.n; ++i) {
    quadratic_field(b.X[i], b.Y[i], ux[i], uy[i], exact[i].data());
    for (const double v : exact[i]) gmax = std::max(gmax, std::abs(v));
  }
  const Links& L = b.links;
  Tensor F1(b.n), F2(b.n);
  vector_gradient({b.view(), b.area, ux, uy}, F1.out(), false, 0, b.n);
  vector_gradient({b.view(), b.area, ux, uy, q.view(), L.Bxx, L.Bxy, L.Byx, L.Byy}, F2.out(), false,
                  0, b.n);
  double err1 = 0;
  for (std::size_t i = 0; i < b.n; ++i) {
    const double got[4] = {F2.xx[i], F2.xy[i], F2.yx[i], F2.yy[i]};
    const double first[4] = {F1.xx[i], F1.xy[i], F1.yx[i], F1.yy[i]};
    for (int c = 0; c < 4; ++c) {
      EXPECT_NEAR(got[c], exact[i][c], 1e-9 * gmax) << "particle " << i << " component " << c;
      err1 = std::max(err1, std::abs(first[c] - exact[i][c]));
    }
  }
  EXPECT_GT(err1, 1e-3 * gmax);
}

// With the quadratic correction the pair terms stay equal and opposite (kernels/momentum.hpp,
// "surface"): sum_i f_i = 0 to 1e-9 of the largest force with viscosity and hourglass control
// on. And the surface path is exact for first-order rows too: with every row flagged but no
// row corrected it gives the plain kernel's forces (1e-12 of the largest).
TEST(Momentum, QuadraticSurfaceConservesLinearMomentum) {
  MomentumCase c(0.01);
  const Quadratic q(c.b);
  ASSERT_GT(q.count, 0u);
  const Links& L = c.b.links;
  const std::size_t n = c.b.n;
  vector_gradient({c.b.view(), c.b.area, c.ux, c.uy, q.view(), L.Bxx, L.Bxy, L.Byx, L.Byy},
                  c.F.out(), true, 0, n);
  const std::vector<double> z(n, 0.0);
  const StressInput sin{c.F.xx, c.F.xy, c.F.yx, c.F.yy, z, z, z, z, c.b.material, c.mat, {}, {}, 0, 0, {}};
  stress(sin, {c.sxx, c.syy, c.sxy, c.szz, c.P.xx, c.P.xy, c.P.yx, c.P.yy},
         StrainKind::euler_almansi, 0, n);
  MomentumInput in = c.input();
  std::vector<double> R[6];
  for (auto& r : R) r.assign(n, 0.0);
  surface_piola(c.P.xx, c.P.xy, c.P.yx, c.P.yy, q.view(),
                {c.Q.xx, c.Q.xy, c.Q.yx, c.Q.yy, R[0], R[1], R[2], R[3], R[4], R[5]}, 0, n);
  const std::vector<std::uint8_t> all(n, 1);
  in.quad = q.view();
  in.surface = all;
  in.Rx0 = R[0], in.Rx1 = R[1], in.Rx2 = R[2], in.Ry0 = R[3], in.Ry1 = R[4], in.Ry2 = R[5];
  std::vector<double> fx(n), fy(n);
  const MomentumOptions opt{1.0, 2.0, 0.15, 5.0};
  momentum(in, opt, fx, fy, 0, n);
  double sx = 0, sy = 0, fmax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sx += fx[i];
    sy += fy[i];
    fmax = std::max({fmax, std::abs(fx[i]), std::abs(fy[i])});
  }
  ASSERT_GT(fmax, 0);
  EXPECT_LT(std::abs(sx), 1e-9 * fmax);
  EXPECT_LT(std::abs(sy), 1e-9 * fmax);

  // First-order rows through the surface path.
  MomentumCase p(0.01);
  MomentumInput plain = p.input();
  std::vector<double> f0x(n), f0y(n), f1x(n), f1y(n);
  momentum(plain, opt, f0x, f0y, 0, n);
  const std::vector<std::uint8_t> off(n, 0);
  QuadraticView none = q.view();
  none.on = off;
  plain.quad = none;
  plain.surface = all;
  plain.Rx0 = plain.Rx1 = plain.Rx2 = plain.Ry0 = plain.Ry1 = plain.Ry2 = z;
  momentum(plain, opt, f1x, f1y, 0, n);
  double f0max = 0;
  for (std::size_t i = 0; i < n; ++i) f0max = std::max({f0max, std::abs(f0x[i]), std::abs(f0y[i])});
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(f1x[i], f0x[i], 1e-12 * f0max) << i;
    EXPECT_NEAR(f1y[i], f0y[i], 1e-12 * f0max) << i;
  }
}

// The surface-consistency force: with c_i = e_i + n_i l_i t (e_i the force of P = I, n_i l_i t
// the outward normal times dx on the outermost particles of each side, both at a corner), a
// uniform stress with the tractions sigma n l t on the outermost particles is an equilibrium
// at every particle (reference: kernels/momentum.hpp, ConsistencyInput; tolerance 1e-9 of
// sigma dx), where without the force the rows beneath the surface carry more than 1% of it.
TEST(Momentum, ConsistencyForceMakesUniformStressAnEquilibriumOfItsTractions) {
  MomentumCase c(0.0);
  const Quadratic q(c.b);
  const std::size_t n = c.b.n;
  const double dx = c.b.dx, W = 2.2, H = 1.8;  // the block is 22 x 18 particles
  std::vector<double> R[6];
  const std::vector<std::uint8_t> surface(n, 1);
  auto run = [&](double pxx, double pxy, double pyy, std::vector<double>& fx, std::vector<double>& fy) {
    std::fill(c.P.xx.begin(), c.P.xx.end(), pxx);
    std::fill(c.P.xy.begin(), c.P.xy.end(), pxy);
    std::fill(c.P.yx.begin(), c.P.yx.end(), pxy);
    std::fill(c.P.yy.begin(), c.P.yy.end(), pyy);
    MomentumInput in = c.input();
    for (auto& r : R) r.assign(n, 0.0);
    surface_piola(c.P.xx, c.P.xy, c.P.yx, c.P.yy, q.view(),
                  {c.Q.xx, c.Q.xy, c.Q.yx, c.Q.yy, R[0], R[1], R[2], R[3], R[4], R[5]}, 0, n);
    in.quad = q.view();
    in.surface = surface;
    in.Rx0 = R[0], in.Rx1 = R[1], in.Rx2 = R[2], in.Ry0 = R[3], in.Ry1 = R[4], in.Ry2 = R[5];
    momentum(in, {}, fx, fy, 0, n);
  };
  std::vector<double> ex(n), ey(n), fx(n), fy(n);
  run(1, 0, 1, ex, ey);
  std::vector<double> nx(n, 0.0), ny(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (c.b.X[i] < dx) nx[i] -= dx;
    if (c.b.X[i] > W - dx) nx[i] += dx;
    if (c.b.Y[i] < dx) ny[i] -= dx;
    if (c.b.Y[i] > H - dx) ny[i] += dx;
  }
  std::vector<std::uint32_t> rows;
  std::vector<double> cx, cy;
  for (std::size_t i = 0; i < n; ++i) {
    rows.push_back(static_cast<std::uint32_t>(i));
    cx.push_back(ex[i] + nx[i]);
    cy.push_back(ey[i] + ny[i]);
  }
  const double sxx = -5e6, sxy = 1e6, syy = -2e6;
  run(sxx, sxy, syy, fx, fy);
  const std::vector<double> f0x(fx), f0y(fy);
  const ConsistencyInput ci{c.b.view(), c.b.volume, c.P.xx, c.P.xy, c.P.yx, c.P.yy, rows, cx, cy};
  consistency_force(ci, fx, fy, 0, rows.size());
  const double scale = 5e6 * dx;
  double beneath = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double tx = sxx * nx[i] + sxy * ny[i], ty = sxy * nx[i] + syy * ny[i];
    EXPECT_LT(std::hypot(fx[i] + tx, fy[i] + ty), 1e-9 * scale) << i;
    if (nx[i] == 0 && ny[i] == 0) beneath = std::max(beneath, std::hypot(f0x[i], f0y[i]));
  }
  EXPECT_GT(beneath, 1e-2 * scale);
}
