# Numerical kernels: pure functions over spans, no engine header, no threads.
add_library(htmsph_kernels STATIC
  sph_kernel.cpp
  gradient_correction.cpp
  deformation_gradient.cpp
  stress.cpp
  momentum.cpp
  contact.cpp
  integrate.cpp
  link_failure.cpp
  diffusion.cpp
  advection.cpp
  coupling_sources.cpp
  rock_laws.cpp
  weibull.cpp
  simd.cpp
)
target_link_libraries(htmsph_kernels PUBLIC htmsph_warnings htmsph_arch xsimd)

# The run-time SIMD paths (kernels/simd.hpp): one unit per instruction set, each built for
# that set alone whatever HTMSPH_NATIVE says (the last -march wins), chosen at start-up. A
# path unit calls no inline function shared with other units unless it is a template over its
# architecture: the linker keeps one copy of such a function, perhaps this unit's.
# No fused multiply-add anywhere on these paths or in their scalar references
# (-ffp-contract=off; AVX2 without -mfma): every path gives the same bits.
set(HTMSPH_NO_CONTRACT $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(htmsph_kernels PRIVATE simd/path_sse2.cpp simd/path_avx2.cpp)
  set_source_files_properties(simd/path_sse2.cpp PROPERTIES
    COMPILE_OPTIONS "-march=x86-64;-mtune=generic;${HTMSPH_NO_CONTRACT}")
  set_source_files_properties(simd/path_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-march=x86-64;-mtune=generic;-mavx2;${HTMSPH_NO_CONTRACT}")
  target_compile_definitions(htmsph_kernels PRIVATE HTMSPH_SIMD_SSE2=1 HTMSPH_SIMD_AVX2=1)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  target_sources(htmsph_kernels PRIVATE simd/path_neon.cpp)
  set_source_files_properties(simd/path_neon.cpp PROPERTIES
    COMPILE_OPTIONS "${HTMSPH_NO_CONTRACT}")
  target_compile_definitions(htmsph_kernels PRIVATE HTMSPH_SIMD_NEON=1)
endif()
# The scalar references of the run-time kernels, without contraction as the paths.
set_source_files_properties(diffusion.cpp deformation_gradient.cpp advection.cpp momentum.cpp
  stress.cpp link_failure.cpp contact.cpp
  PROPERTIES COMPILE_OPTIONS "${HTMSPH_NO_CONTRACT}")
# -O3 for the kernels, but not in the sanitizer builds (asan, fuzz presets): there the preset's
# -O1 compiles the SIMD path units in a third of the time, and what those builds test is
# memory and undefined behaviour, not speed.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_compile_options(htmsph_kernels PRIVATE -O3)
endif()
