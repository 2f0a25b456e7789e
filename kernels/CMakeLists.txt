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
target_compile_options(htmsph_kernels PRIVATE -O3)
# Under -fPIC (CMAKE_POSITION_INDEPENDENT_CODE) GCC 12 with -march=native on an AVX-512 host
# reports avx512fintrin.h's own _mm256_undefined_pd, inlined here through xsimd, as maybe
# uninitialised: a false positive in the compiler's header, absent without -fPIC.
set_source_files_properties(momentum.cpp PROPERTIES
  COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
