# cli: the htmsph command line.
add_executable(htmsph
  main.cpp
  cli_args.cpp
  cmd_validate.cpp
)
target_link_libraries(htmsph PRIVATE htmsph_sim htmsph_sweep htmsph_validate)
set_target_properties(htmsph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
