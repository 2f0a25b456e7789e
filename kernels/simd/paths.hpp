#pragma once
// The run-time SIMD paths' entry points: each is one template of kernels/simd/*_rows.hpp
// compiled for one instruction set in its own translation unit (kernels/simd/path_*.cpp,
// built with that set's flags: kernels/CMakeLists.txt), gathered in that unit's table.
// HTMSPH_SIMD_<SET> is 1 where the build holds the set's unit. A kernel calls the entry of
// simd::kernels() (the chosen path's table) or, where that is null, its scalar reference.
#include <cstddef>
#include <cstdint>
#include <span>

#ifndef HTMSPH_SIMD_SSE2
#define HTMSPH_SIMD_SSE2 0
#endif
#ifndef HTMSPH_SIMD_AVX2
#define HTMSPH_SIMD_AVX2 0
#endif
#ifndef HTMSPH_SIMD_NEON
#define HTMSPH_SIMD_NEON 0
#endif

namespace htmsph {

struct AdvectionOperator;
struct MomentumInput;
struct MomentumOptions;
struct DiffusionOperator;
struct ScalarGradientInput;
struct ScalarGradientOutput;
struct TensorOutput;
struct VectorGradientInput;
struct StressInput;
struct ContactInput;
struct ContactOptions;
struct LinkFailureInput;
struct LinkFailureOutput;
struct StressOutput;
struct StressStatus;
enum class StrainKind;

/// diffusion_explicit's arguments (kernels/diffusion.hpp), `packed` its records.
struct DiffusionExplicitArgs {
  const DiffusionOperator& op;
  std::span<const double> phi, volume, capacity, source;
  std::span<const std::uint8_t> fixed;
  double dt;
  std::span<double> out;
  std::span<const double> packed;
};

/// csr_apply's arguments (kernels/diffusion.hpp), the off-diagonal entries double or float.
template <class Entry>
struct CsrApplyArgs {
  std::span<const std::uint32_t> offsets, neighbour;
  std::span<const double> diag;
  std::span<const Entry> offdiag;
  std::span<const double> x;
  std::span<double> y;
};

/// A row with the quadratic surface correction: the scalar loop (kernels/momentum.cpp), on
/// every path.
void momentum_surface_row(const MomentumInput& in, const MomentumOptions& options,
                          std::span<double> fx, std::span<double> fy, std::size_t i);

/// The contact force on row i of link k (a contact mode), added to (cx, cy), its spring
/// advanced by options.dt: the reference's per-link code (kernels/contact.cpp), which the SIMD
/// path takes for the links of a row short of a register.
void contact_link(const ContactInput& in, const ContactOptions& options, std::span<double> slip,
                  std::size_t i, std::uint32_t k, double& cx, double& cy);

namespace simd {

/// One run-time path's entry points: the templates of kernels/simd/*_rows.hpp instantiated
/// for one instruction set (make_kernels, kernels/simd/kernels_table.hpp), one table per
/// kernels/simd/path_*.cpp.
struct Kernels {
  void (*diffusion_explicit)(const DiffusionExplicitArgs& a, std::size_t begin, std::size_t end);
  double (*csr_apply)(const CsrApplyArgs<double>& a, std::size_t begin, std::size_t end);
  double (*csr_apply_float)(const CsrApplyArgs<float>& a, std::size_t begin, std::size_t end);
  void (*scalar_gradient)(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                          std::size_t begin, std::size_t end);
  void (*advection_entries)(const AdvectionOperator& op, std::span<double> diag,
                            std::span<double> offdiag, std::size_t begin, std::size_t end);
  void (*vector_gradient)(const VectorGradientInput& in, const TensorOutput& out,
                          bool add_identity, std::size_t begin, std::size_t end);
  void (*momentum)(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                   std::span<double> fy, std::size_t begin, std::size_t end);
  StressStatus (*stress)(const StressInput& in, const StressOutput& out, StrainKind strain,
                         std::size_t begin, std::size_t end);
  void (*failure_bounds)(const LinkFailureInput& in, std::span<double> bounds,
                         std::size_t begin, std::size_t end);
  std::size_t (*fail_links)(const LinkFailureInput& in, const LinkFailureOutput& out,
                            std::int32_t step, std::size_t begin, std::size_t end);
  void (*contact_forces)(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                         std::span<double> fx, std::span<double> fy, std::size_t begin,
                         std::size_t end);
};

#if HTMSPH_SIMD_SSE2
extern const Kernels kSse2;
#endif
#if HTMSPH_SIMD_AVX2
extern const Kernels kAvx2;
#endif
#if HTMSPH_SIMD_NEON
extern const Kernels kNeon;
#endif

/// The chosen path's table (simd_path(), kernels/simd.hpp); nullptr on the scalar path.
[[nodiscard]] const Kernels* kernels();

}  // namespace simd

}  // namespace htmsph
