// The run-time SIMD path for neon (kernels/simd.hpp): the templates of kernels/simd/
// instantiated for xsimd::neon64. Built with that instruction set's flags only (kernels/CMakeLists.txt).
#include "kernels/simd/kernels_table.hpp"

namespace htmsph::simd {

constinit const Kernels kNeon = make_kernels<xsimd::neon64>();

}  // namespace htmsph::simd
