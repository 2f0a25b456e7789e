# Installation: headers, the static libraries, the shared C library, the command line, a CMake
# package and a pkg-config file, so that another project writes find_package(htmsph) and links
# htmsph::htmsph (C++) or htmsph::shared (the C API), or `pkg-config --cflags --libs htmsph`
# (docs/EMBEDDING.md).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# htmsph::htmsph: everything an embedding program links (the engine, sweeps, the C API).
add_library(htmsph_library INTERFACE)
target_link_libraries(htmsph_library INTERFACE htmsph_sim htmsph_sweep htmsph_capi)
set_target_properties(htmsph_library PROPERTIES EXPORT_NAME htmsph)
add_library(htmsph::htmsph ALIAS htmsph_library)

set(HTMSPH_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/htmsph)
set(HTMSPH_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/htmsph)
target_include_directories(htmsph_warnings INTERFACE
  $<INSTALL_INTERFACE:${HTMSPH_INSTALL_INCLUDEDIR}>)
# <htmsph/htmsph.h>: the C API header under the include directory itself.
target_include_directories(htmsph_capi PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(htmsph_shared INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

install(TARGETS htmsph_warnings htmsph_arch htmsph_kernels htmsph_state htmsph_links
                htmsph_scene htmsph_graph htmsph_core htmsph_io htmsph_sim htmsph_sweep
                htmsph_capi htmsph_library htmsph_shared
  EXPORT htmsphTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${PROJECT_SOURCE_DIR}/engine/capi/htmsph.h DESTINATION ${HTMSPH_INSTALL_INCLUDEDIR})
# htmsph.pc: the shared library and <htmsph/htmsph.h>, relative to the file's own place, so
# that an installed tree moved elsewhere still works.
file(RELATIVE_PATH htmsph_pc_prefix ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(${PROJECT_SOURCE_DIR}/cmake/htmsph.pc.in ${PROJECT_BINARY_DIR}/htmsph.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/htmsph.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(TARGETS htmsph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Public headers keep their paths ("engine/sim/simulation.hpp"); those that wrap toml++ and
# HDF5 are private to their libraries.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine ${PROJECT_SOURCE_DIR}/kernels
  DESTINATION ${HTMSPH_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h"
  PATTERN "toml_reader.hpp" EXCLUDE PATTERN "h5_handle.hpp" EXCLUDE
  PATTERN "result_writer_impl.hpp" EXCLUDE)
install(EXPORT htmsphTargets NAMESPACE htmsph:: DESTINATION ${HTMSPH_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/htmsphConfig.cmake.in
  ${PROJECT_BINARY_DIR}/htmsphConfig.cmake INSTALL_DESTINATION ${HTMSPH_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/htmsphConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/htmsphConfig.cmake ${PROJECT_BINARY_DIR}/htmsphConfigVersion.cmake
  DESTINATION ${HTMSPH_INSTALL_CMAKEDIR})
