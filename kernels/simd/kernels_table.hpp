#pragma once
// make_kernels<A>: every run-time kernel template of kernels/simd/ instantiated for the xsimd
// architecture A, as one table (kernels/simd/paths.hpp). Included by kernels/simd/path_*.cpp
// only, each built for its instruction set alone.
#include "kernels/simd/advection_rows.hpp"
#include "kernels/simd/contact_rows.hpp"
#include "kernels/simd/csr_rows.hpp"
#include "kernels/simd/diffusion_rows.hpp"
#include "kernels/simd/failure_rows.hpp"
#include "kernels/simd/gradient_rows.hpp"
#include "kernels/simd/momentum_rows.hpp"
#include "kernels/simd/paths.hpp"
#include "kernels/simd/stress_rows.hpp"
#include "kernels/simd/vector_gradient_rows.hpp"

namespace htmsph::simd {

template <class A>
constexpr Kernels make_kernels() {
  return Kernels{&diffusion_explicit_rows<A>, &csr_rows<A, double>, &csr_rows<A, float>,
                 &scalar_gradient_rows<A>,    &advection_rows<A>,   &vector_gradient_rows<A>,
                 &momentum_rows<A>,           &stress_rows<A>,      &failure_bounds_rows<A>,
                 &fail_links_rows<A>,         &contact_rows<A>};
}

}  // namespace htmsph::simd
