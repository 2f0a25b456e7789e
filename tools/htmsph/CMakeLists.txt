# cli: the htmsph command line.
add_executable(htmsph
  main.cpp
  cli_args.cpp
  cmd_validate.cpp
)
target_link_libraries(htmsph PRIVATE htmsph_sim htmsph_sweep htmsph_validate)
if(TARGET htmsph_sweep_mpi)  # htmsph sweep under mpirun (engine/CMakeLists.txt, HTMSPH_MPI)
  target_link_libraries(htmsph PRIVATE htmsph_sweep_mpi)
  target_compile_definitions(htmsph PRIVATE HTMSPH_MPI=1)
endif()
set_target_properties(htmsph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
