// The run-time SIMD path for avx2 (kernels/simd.hpp): the templates of kernels/simd/
// instantiated for xsimd::avx2. Built with that instruction set's flags only (kernels/CMakeLists.txt).
#include "kernels/simd/kernels_table.hpp"

namespace htmsph::simd {

constinit const Kernels kAvx2 = make_kernels<xsimd::avx2>();

}  // namespace htmsph::simd
