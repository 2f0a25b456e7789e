# Numerical kernels: pure functions over spans, no engine header, no threads.
add_library(htmsph_kernels STATIC
  sph_kernel.cpp
  gradient_correction.cpp
  deformation_gradient.cpp
  stress.cpp
  momentum.cpp
  integrate.cpp
  link_failure.cpp
  diffusion.cpp
  coupling.cpp
  rock_laws.cpp
  weibull.cpp
)
target_link_libraries(htmsph_kernels PUBLIC htmsph_warnings htmsph_arch xsimd)
target_compile_options(htmsph_kernels PRIVATE -O3)
