// The run-time SIMD path for sse2 (kernels/simd.hpp): the templates of kernels/simd/
// instantiated for xsimd::sse2. Built with that instruction set's flags only (kernels/CMakeLists.txt).
#include "kernels/simd/kernels_table.hpp"

namespace htmsph::simd {

constinit const Kernels kSse2 = make_kernels<xsimd::sse2>();

}  // namespace htmsph::simd
