# Revision stamped into one generated source at every build (cmake/version.cmake: the
# commit, "-dirty" with uncommitted changes), rewritten only when it changes, so that a new
# commit rebuilds one file and a result file names the source it came from.
set(HTMSPH_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
set(HTMSPH_VERSION_COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in
  -DOUT=${HTMSPH_VERSION_CPP} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DPROJECT_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake)
execute_process(COMMAND ${HTMSPH_VERSION_COMMAND})
add_custom_target(htmsph_version_stamp
  COMMAND ${HTMSPH_VERSION_COMMAND}
  BYPRODUCTS ${HTMSPH_VERSION_CPP}
  COMMENT "" VERBATIM)

# The core is a few small libraries, so that a change rebuilds and relinks little:
#   state  particle arrays and region table; the names, units and text helpers of engine/
#   links  CSR links, neighbour search, reference kernel data (on kernels)
#   scene  units, the scene model and parser, geometry and discretisation
#   graph  the step graph on oneTBB flow graph
add_library(htmsph_state STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  quantities.cpp
  text.cpp
  state/particles.cpp
)
target_link_libraries(htmsph_state PUBLIC htmsph_warnings)
add_dependencies(htmsph_state htmsph_version_stamp)

add_library(htmsph_links STATIC
  links/build_links.cpp
)
target_link_libraries(htmsph_links PUBLIC htmsph_kernels PRIVATE TBB::tbb)

add_library(htmsph_scene STATIC
  units.cpp
  scene/names.cpp
  scene/parse.cpp
  scene/overrides.cpp
  scene/parse_sections.cpp
  scene/parse_materials.cpp
  scene/parse_conditions.cpp
  scene/parse_run_control.cpp
  scene/domain_shape.cpp
  geometry/domain.cpp
  scene/fitted_points.cpp
)
target_link_libraries(htmsph_scene PUBLIC htmsph_state PRIVATE tomlplusplus::tomlplusplus)

add_library(htmsph_graph STATIC
  graph/step_graph.cpp
)
target_link_libraries(htmsph_graph PUBLIC htmsph_warnings TBB::tbb)

add_library(htmsph_core INTERFACE)
target_link_libraries(htmsph_core INTERFACE htmsph_state htmsph_links htmsph_scene htmsph_graph htmsph_kernels)

# io: the HDF5 result file, XDMF, monitor CSVs.
add_library(htmsph_io STATIC
  io/result_writer.cpp
  io/result_h5_objects.cpp
  io/result_frames.cpp
  io/result_monitors.cpp
  io/result_xdmf.cpp
  io/result_names.cpp
  io/result_reader.cpp
  io/resume_source.cpp
  io/checkpoint_file.cpp
)
target_link_libraries(htmsph_io PUBLIC htmsph_state PRIVATE HDF5::HDF5)

# sim: stages, the time loop, frames and monitors; what the command line and embedders call.
add_library(htmsph_sim STATIC
  sim/assemble.cpp
  sim/boundary.cpp
  sim/mechanics/mechanics_model.cpp
  sim/mechanics/stage_conditions.cpp
  sim/mechanics/wall_ghosts.cpp
  sim/mechanics/excavation.cpp
  sim/mechanics/support_forces.cpp
  sim/mechanics/surface_correction.cpp
  sim/mechanics/closed_cracks.cpp
  sim/mechanics/coupling_work.cpp
  sim/mechanics/coupling_ramp.cpp
  sim/fracture.cpp
  sim/thermal.cpp
  sim/seepage.cpp
  sim/active_coupling.cpp
  sim/diffusion_driver.cpp
  sim/wall_mirror.cpp
  sim/diffusion_solve.cpp
  sim/output.cpp
  sim/progress.cpp
  sim/simulation.cpp
  sim/run_loop.cpp
  sim/frame_log.cpp
  sim/field_audit.cpp
  sim/checkpointing.cpp
  sim/guards.cpp
  sim/stop_signal.cpp
  sim/time_step.cpp
)
target_link_libraries(htmsph_sim PUBLIC htmsph_core htmsph_io PRIVATE Eigen3::Eigen)

# sweep: sweep files, their cases, the runner (one child process per case) and the summary.
add_library(htmsph_sweep STATIC
  sweep/sweep_file.cpp
  sweep/sweep_cases.cpp
  sweep/sweep_run.cpp
  sweep/summary.cpp
  sweep/files.cpp
  sweep/link_cache.cpp
)
target_link_libraries(htmsph_sweep PUBLIC htmsph_sim PRIVATE tomlplusplus::tomlplusplus HDF5::HDF5 Threads::Threads)
# sweep_mpi: htmsph sweep under mpirun (sweep/sweep_mpi.cpp, the only source that includes
# mpi.h). Optional: without MPI the engine builds and `htmsph sweep` refuses to run under an
# mpirun of more than one rank. Linked by the htmsph binary only, so that the installed
# package needs no MPI.
find_package(MPI COMPONENTS C QUIET)
include(CMakeDependentOption)
cmake_dependent_option(HTMSPH_MPI "Build htmsph sweep for mpirun (needs MPI)" ON "MPI_C_FOUND" OFF)
if(HTMSPH_MPI)
  add_library(htmsph_sweep_mpi STATIC sweep/sweep_mpi.cpp)
  target_link_libraries(htmsph_sweep_mpi PUBLIC htmsph_sweep PRIVATE MPI::MPI_C Threads::Threads)
  # the C API only: not the C++ bindings mpi.h pulls in for C++ (libmpi_cxx)
  target_compile_definitions(htmsph_sweep_mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

# validate: the analytic validation cases (htmsph validate) and their references, which the
# test suites share; the cases' scenes compiled in (validate/scenes.cmake).
include(validate/scenes.cmake)
add_library(htmsph_validate STATIC
  validate/validate.cpp
  validate/cases.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/validation_scenes.cpp
)
target_link_libraries(htmsph_validate PUBLIC htmsph_sim)

# capi: the C API (capi/htmsph.h) and the embedded run it and the Python module drive. The
# header is also <htmsph/htmsph.h>: copied into the build tree's include/ (and installed there).
add_library(htmsph_capi STATIC
  capi/embedded.cpp
  capi/htmsph_capi.cpp
)
target_link_libraries(htmsph_capi PUBLIC htmsph_sim Threads::Threads)
configure_file(capi/htmsph.h ${PROJECT_BINARY_DIR}/include/htmsph/htmsph.h COPYONLY)
target_include_directories(htmsph_capi PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)

# libhtmsph.so: the C API as one shared library, for programs that load it at run time
# (Python's ctypes, Julia's ccall, Fortran's iso_c_binding) or link it dynamically. It holds
# the whole engine and exports the htmsph_* functions only (capi/htmsph.map).
add_library(htmsph_shared SHARED capi/embedded.cpp capi/htmsph_capi.cpp)
target_link_libraries(htmsph_shared PRIVATE htmsph_sim htmsph_warnings Threads::Threads)
target_include_directories(htmsph_shared INTERFACE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
target_link_options(htmsph_shared PRIVATE
  "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/capi/htmsph.map")
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")  # a sanitizer's runtime comes with the program
  target_link_options(htmsph_shared PRIVATE "LINKER:--no-undefined")
endif()
set_target_properties(htmsph_shared PROPERTIES OUTPUT_NAME htmsph EXPORT_NAME shared
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/capi/htmsph.map)
