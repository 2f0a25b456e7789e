#pragma once
// The run-time SIMD paths' entry points: each is one template of kernels/simd/*_rows.hpp
// compiled for one instruction set in its own translation unit (kernels/simd/path_*.cpp,
// built with that set's flags: kernels/CMakeLists.txt). HTMSPH_SIMD_<SET> is 1 where the
// build holds the set's unit. Callers choose by simd_allows() (kernels/simd.hpp).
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

namespace simd {
void diffusion_explicit_sse2(const DiffusionExplicitArgs& a, std::size_t begin, std::size_t end);
void diffusion_explicit_avx2(const DiffusionExplicitArgs& a, std::size_t begin, std::size_t end);
void diffusion_explicit_neon(const DiffusionExplicitArgs& a, std::size_t begin, std::size_t end);
double csr_apply_sse2(const CsrApplyArgs<double>& a, std::size_t begin, std::size_t end);
double csr_apply_sse2(const CsrApplyArgs<float>& a, std::size_t begin, std::size_t end);
double csr_apply_avx2(const CsrApplyArgs<double>& a, std::size_t begin, std::size_t end);
double csr_apply_avx2(const CsrApplyArgs<float>& a, std::size_t begin, std::size_t end);
double csr_apply_neon(const CsrApplyArgs<double>& a, std::size_t begin, std::size_t end);
double csr_apply_neon(const CsrApplyArgs<float>& a, std::size_t begin, std::size_t end);
void scalar_gradient_sse2(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                          std::size_t begin, std::size_t end);
void scalar_gradient_avx2(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                          std::size_t begin, std::size_t end);
void scalar_gradient_neon(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                          std::size_t begin, std::size_t end);
void advection_entries_sse2(const AdvectionOperator& op, std::span<double> diag,
                            std::span<double> offdiag, std::size_t begin, std::size_t end);
void advection_entries_avx2(const AdvectionOperator& op, std::span<double> diag,
                            std::span<double> offdiag, std::size_t begin, std::size_t end);
void advection_entries_neon(const AdvectionOperator& op, std::span<double> diag,
                            std::span<double> offdiag, std::size_t begin, std::size_t end);
void vector_gradient_sse2(const VectorGradientInput& in, const TensorOutput& out,
                          bool add_identity, std::size_t begin, std::size_t end);
void vector_gradient_avx2(const VectorGradientInput& in, const TensorOutput& out,
                          bool add_identity, std::size_t begin, std::size_t end);
void vector_gradient_neon(const VectorGradientInput& in, const TensorOutput& out,
                          bool add_identity, std::size_t begin, std::size_t end);
void momentum_sse2(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                   std::span<double> fy, std::size_t begin, std::size_t end);
void momentum_avx2(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                   std::span<double> fy, std::size_t begin, std::size_t end);
void momentum_neon(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                   std::span<double> fy, std::size_t begin, std::size_t end);
StressStatus stress_sse2(const StressInput& in, const StressOutput& out, StrainKind strain,
                         std::size_t begin, std::size_t end);
StressStatus stress_avx2(const StressInput& in, const StressOutput& out, StrainKind strain,
                         std::size_t begin, std::size_t end);
StressStatus stress_neon(const StressInput& in, const StressOutput& out, StrainKind strain,
                         std::size_t begin, std::size_t end);
std::size_t fail_links_sse2(const LinkFailureInput& in, const LinkFailureOutput& out,
                            std::int32_t step, std::size_t begin, std::size_t end);
std::size_t fail_links_avx2(const LinkFailureInput& in, const LinkFailureOutput& out,
                            std::int32_t step, std::size_t begin, std::size_t end);
std::size_t fail_links_neon(const LinkFailureInput& in, const LinkFailureOutput& out,
                            std::int32_t step, std::size_t begin, std::size_t end);
void failure_bounds_sse2(const LinkFailureInput& in, std::span<double> bounds,
                         std::size_t begin, std::size_t end);
void failure_bounds_avx2(const LinkFailureInput& in, std::span<double> bounds,
                         std::size_t begin, std::size_t end);
void failure_bounds_neon(const LinkFailureInput& in, std::span<double> bounds,
                         std::size_t begin, std::size_t end);
void contact_forces_sse2(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                         std::span<double> fx, std::span<double> fy, std::size_t begin,
                         std::size_t end);
void contact_forces_avx2(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                         std::span<double> fx, std::span<double> fy, std::size_t begin,
                         std::size_t end);
void contact_forces_neon(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                         std::span<double> fx, std::span<double> fy, std::size_t begin,
                         std::size_t end);
}  // namespace simd

}  // namespace htmsph
