htmsph_add_test(test_scene SOURCES test_units.cpp test_scene.cpp test_scene_errors.cpp test_geometry.cpp LIBS htmsph_scene)
htmsph_add_test(test_links SOURCES test_sph_kernel.cpp test_links.cpp LIBS htmsph_links)
htmsph_add_test(test_io SOURCES test_io.cpp LIBS htmsph_io HDF5::HDF5)
htmsph_add_test(test_engine SOURCES test_graph.cpp test_simulation.cpp LIBS htmsph_sim)
htmsph_add_test(test_fracture SOURCES test_fracture.cpp LIBS htmsph_sim)
htmsph_add_test(test_fracture_scenes SOURCES test_fracture_scenes.cpp LIBS htmsph_sim)
htmsph_add_test(test_mechanics SOURCES test_mechanics_kernels.cpp test_mechanics.cpp LIBS htmsph_sim)
htmsph_add_test(test_kirsch SOURCES test_kirsch.cpp LIBS htmsph_sim)

# The command line, end to end: exit codes, messages, files written.
add_test(NAME cli.end_to_end
  COMMAND ${CMAKE_COMMAND} -E env HTMSPH=$<TARGET_FILE:htmsph> SRC=${PROJECT_SOURCE_DIR}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)
set_tests_properties(cli.end_to_end PROPERTIES TIMEOUT 300)
htmsph_add_test(test_heat SOURCES test_heat.cpp LIBS htmsph_sim)
htmsph_add_test(test_seepage SOURCES test_seepage.cpp LIBS htmsph_sim)
htmsph_add_test(test_rock_laws SOURCES test_rock_laws.cpp LIBS htmsph_sim)
htmsph_add_test(test_coupling SOURCES test_coupling.cpp LIBS htmsph_sim)
# Sweeps run their cases with the htmsph binary.
htmsph_add_test(test_sweep SOURCES test_sweep.cpp LIBS htmsph_sweep)
add_dependencies(test_sweep htmsph)
htmsph_add_test(test_checkpoint SOURCES test_checkpoint.cpp LIBS htmsph_sim HDF5::HDF5)
htmsph_add_test(test_diffusion_solve SOURCES test_diffusion_solve.cpp LIBS htmsph_sim)
