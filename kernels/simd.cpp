#include "kernels/simd.hpp"

namespace htmsph {

std::string_view simd_instruction_set() {
#if defined(__AVX2__)
  return "avx2";
#else
  return "none";
#endif
}

}  // namespace htmsph
