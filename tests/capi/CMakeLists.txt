# The C API from a C11 program (<htmsph/htmsph.h>).
add_executable(capi_test capi_test.c)
set_target_properties(capi_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(capi_test PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${HTMSPH_WERROR}>:-Werror>)
target_link_libraries(capi_test PRIVATE htmsph_capi m)
add_test(NAME capi.c_program
  COMMAND capi_test ${PROJECT_SOURCE_DIR}/tests/data/small_block.toml
          ${CMAKE_CURRENT_BINARY_DIR}/out)
set_tests_properties(capi.c_program PROPERTIES TIMEOUT 300)
