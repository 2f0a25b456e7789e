#pragma once
// The instruction set the link loops' SIMD paths were built for (momentum, F, the explicit
// Laplacian, the Darcy velocity, the upwind operator): "avx2", or "none" for a build
// without AVX2 (-DHTMSPH_NATIVE=OFF on a machine without it, or another architecture),
// where every kernel runs its scalar reference. A run writes it to /meta/simd.
#include <string_view>

namespace htmsph {

std::string_view simd_instruction_set();

}  // namespace htmsph
