// The run-time SIMD path for avx2 (kernels/simd.hpp): the templates of kernels/simd/
// instantiated for xsimd::avx2. Built with that instruction set's flags only (kernels/CMakeLists.txt).
#include "kernels/simd/advection_rows.hpp"
#include "kernels/simd/contact_rows.hpp"
#include "kernels/simd/csr_rows.hpp"
#include "kernels/simd/diffusion_rows.hpp"
#include "kernels/simd/failure_rows.hpp"
#include "kernels/simd/gradient_rows.hpp"
#include "kernels/simd/momentum_rows.hpp"
#include "kernels/simd/stress_rows.hpp"
#include "kernels/simd/vector_gradient_rows.hpp"

namespace htmsph::simd {

void diffusion_explicit_avx2(const DiffusionExplicitArgs& a, std::size_t begin, std::size_t end) {
  diffusion_explicit_rows<xsimd::avx2>(a, begin, end);
}

double csr_apply_avx2(const CsrApplyArgs<double>& a, std::size_t begin, std::size_t end) {
  return csr_rows<xsimd::avx2>(a, begin, end);
}

double csr_apply_avx2(const CsrApplyArgs<float>& a, std::size_t begin, std::size_t end) {
  return csr_rows<xsimd::avx2>(a, begin, end);
}

void scalar_gradient_avx2(const ScalarGradientInput& in, const ScalarGradientOutput& out,
                          std::size_t begin, std::size_t end) {
  scalar_gradient_rows<xsimd::avx2>(in, out, begin, end);
}

void advection_entries_avx2(const AdvectionOperator& op, std::span<double> diag,
                            std::span<double> offdiag, std::size_t begin, std::size_t end) {
  advection_rows<xsimd::avx2>(op, diag, offdiag, begin, end);
}

void vector_gradient_avx2(const VectorGradientInput& in, const TensorOutput& out,
                          bool add_identity, std::size_t begin, std::size_t end) {
  vector_gradient_rows<xsimd::avx2>(in, out, add_identity, begin, end);
}

void momentum_avx2(const MomentumInput& in, const MomentumOptions& o, std::span<double> fx,
                   std::span<double> fy, std::size_t begin, std::size_t end) {
  momentum_rows<xsimd::avx2>(in, o, fx, fy, begin, end);
}

StressStatus stress_avx2(const StressInput& in, const StressOutput& out, StrainKind strain,
                          std::size_t begin, std::size_t end) {
  return stress_rows<xsimd::avx2>(in, out, strain, begin, end);
}

std::size_t fail_links_avx2(const LinkFailureInput& in, const LinkFailureOutput& out,
                            std::int32_t step, std::size_t begin, std::size_t end) {
  return fail_links_rows<xsimd::avx2>(in, out, step, begin, end);
}

void failure_bounds_avx2(const LinkFailureInput& in, std::span<double> bounds,
                         std::size_t begin, std::size_t end) {
  failure_bounds_rows<xsimd::avx2>(in, bounds, begin, end);
}

void contact_forces_avx2(const ContactInput& in, const ContactOptions& o, std::span<double> slip,
                         std::span<double> fx, std::span<double> fy, std::size_t begin,
                         std::size_t end) {
  contact_rows<xsimd::avx2>(in, o, slip, fx, fy, begin, end);
}

}  // namespace htmsph::simd
