# htmsph_tests builds every test program registered here (the asan preset builds it alone).
add_custom_target(htmsph_tests)

# The include layers of engine/, kernels/ and tools/: no include of a higher layer, no folder
# cycle, heavy library headers only in .cpp files and the private headers (the layer order is
# in the script).
add_test(NAME layers.includes
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)

# The unit tests, the checkpoint, bad-input and sweep-runner tests: every build.
htmsph_add_test(test_scene SOURCES test_units.cpp test_scene.cpp test_scene_errors.cpp test_geometry.cpp LIBS htmsph_scene)
htmsph_add_test(test_links SOURCES test_sph_kernel.cpp test_links.cpp LIBS htmsph_links)
htmsph_add_test(test_io SOURCES test_io.cpp LIBS htmsph_io HDF5::HDF5)
htmsph_add_test(test_engine SOURCES test_graph.cpp test_graph_audit.cpp test_simulation.cpp LIBS htmsph_sim)
htmsph_add_test(test_fracture SOURCES test_fracture.cpp LIBS htmsph_sim)
htmsph_add_test(test_mechanics SOURCES test_mechanics_kernels.cpp test_mechanics.cpp LIBS htmsph_sim)
htmsph_add_test(test_heat SOURCES test_heat.cpp LIBS htmsph_sim)
htmsph_add_test(test_seepage SOURCES test_seepage.cpp LIBS htmsph_sim)
htmsph_add_test(test_rock_laws SOURCES test_rock_laws.cpp LIBS htmsph_sim)
htmsph_add_test(test_coupling SOURCES test_coupling.cpp LIBS htmsph_sim)
# Sweeps run their cases with the htmsph binary.
htmsph_add_test(test_sweep SOURCES test_sweep.cpp LIBS htmsph_sweep)
add_dependencies(test_sweep htmsph)
htmsph_add_test(test_checkpoint SOURCES test_checkpoint.cpp LIBS htmsph_sim HDF5::HDF5)
htmsph_add_test(test_diffusion_solve SOURCES test_diffusion_solve.cpp LIBS htmsph_sim)
htmsph_add_test(test_bad_input SOURCES test_bad_input.cpp LIBS htmsph_io htmsph_scene HDF5::HDF5)

# The long tests (HTMSPH_LONG_TESTS, off in the asan preset: under the sanitizers they would
# take most of CI's time, and they still run in the release build of tools/test).
if(NOT HTMSPH_LONG_TESTS)
  return()
endif()
htmsph_add_test(test_fracture_scenes SOURCES test_fracture_scenes.cpp LIBS htmsph_sim)
htmsph_add_test(test_kirsch SOURCES test_kirsch.cpp LIBS htmsph_sim)

# The command line, end to end: exit codes, messages, files written.
add_test(NAME cli.end_to_end
  COMMAND ${CMAKE_COMMAND} -E env HTMSPH=$<TARGET_FILE:htmsph> SRC=${PROJECT_SOURCE_DIR}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)
set_tests_properties(cli.end_to_end PROPERTIES TIMEOUT 300)
# run.xdmf in ParaView's own readers (tools/check-xdmf); skipped without pvpython.
add_test(NAME cli.xdmf_in_paraview
  COMMAND ${CMAKE_COMMAND} -E env HTMSPH=$<TARGET_FILE:htmsph> SRC=${PROJECT_SOURCE_DIR}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/xdmf_reader_test.sh)
set_tests_properties(cli.xdmf_in_paraview PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
# The run-time SIMD paths on aarch64 (tools/cross-check: the kernels and
# tests/cross/kernel_paths.cpp cross-compiled, run under qemu-user, NEON against the scalar
# references bitwise); skipped without the cross compiler or qemu-aarch64.
add_test(NAME cross.aarch64_kernel_paths
  COMMAND bash ${PROJECT_SOURCE_DIR}/tools/cross-check ${PROJECT_BINARY_DIR}/cross)
set_tests_properties(cross.aarch64_kernel_paths PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
# Embedding (docs/EMBEDDING.md): the C API from C, and the installed package from an outside
# project (installed into a temporary prefix, configured, built and run).
add_subdirectory(capi)
add_test(NAME embedding.external_project
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/external -DSCENE=${PROJECT_SOURCE_DIR}/tests/data/small_block.toml
          -DCXX=${CMAKE_CXX_COMPILER} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
          "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/external/run.cmake)
set_tests_properties(embedding.external_project PROPERTIES TIMEOUT 600)
# htmsph validate (docs/VALIDATION.md): the framework and references, then every case at
# its quick size through the command line (exit code 1 when a case fails its tolerance).
htmsph_add_test(test_validate SOURCES test_validate.cpp LIBS htmsph_validate)
add_test(NAME validate.quick COMMAND $<TARGET_FILE:htmsph> validate --quick --threads 2)
set_tests_properties(validate.quick PROPERTIES TIMEOUT 300)
# The paper's cases, reduced: the deep roadway's failure, settlement and convergence; the
# Daqiang roadway's temperature symmetry and trough (docs/CASES.md).
htmsph_add_test(test_cases_roadway SOURCES test_cases_roadway.cpp LIBS htmsph_sim)
# The borehole cold shock's pore pressure against the thermoporoelastic solution (docs/CASES.md).
htmsph_add_test(test_cases_borehole SOURCES test_cases_borehole.cpp LIBS htmsph_sweep)
# htmsph sweep under mpirun -np 2 (skipped where mpirun is missing); built without MPI, the
# refusal to run under mpirun.
htmsph_add_test(test_sweep_mpi SOURCES test_sweep_mpi.cpp LIBS htmsph_sweep)
add_dependencies(test_sweep_mpi htmsph)
target_compile_definitions(test_sweep_mpi PRIVATE HTMSPH_WITH_MPI=$<BOOL:${HTMSPH_MPI}>)
