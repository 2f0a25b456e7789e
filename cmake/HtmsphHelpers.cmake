# Shared build settings and small helpers for htmsph targets.

# Interface target carrying the project's warning flags and include root.
add_library(htmsph_warnings INTERFACE)
# Both apply to htmsph's own build only: an installed package passes on neither its warnings
# nor its source tree (cmake/HtmsphInstall.cmake adds the installed include root).
set(HTMSPH_WARNING_FLAGS
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  $<$<BOOL:${HTMSPH_WERROR}>:-Werror>)
target_compile_options(htmsph_warnings INTERFACE "$<BUILD_INTERFACE:$<$<COMPILE_LANGUAGE:CXX>:${HTMSPH_WARNING_FLAGS}>>")
target_include_directories(htmsph_warnings INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)

add_library(htmsph_arch INTERFACE)
if(HTMSPH_NATIVE)
  target_compile_options(htmsph_arch INTERFACE $<BUILD_INTERFACE:-march=native>)
endif()

# htmsph_add_test(NAME SOURCES... [LIBS ...] [ARGS ...])
# One GoogleTest executable registered with CTest, test cases discovered at run time.
function(htmsph_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  add_dependencies(htmsph_tests ${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main htmsph_warnings)
  target_compile_definitions(${name} PRIVATE
    HTMSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HTMSPH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "HTMSPH_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# htmsph_add_bench(NAME SOURCES... [LIBS ...])
# One Google Benchmark executable, also registered as a quick CTest smoke run.
function(htmsph_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark htmsph_warnings)
  add_test(NAME smoke.${name}
    COMMAND ${name} --benchmark_min_time=0.01 --benchmark_filter=/smoke)
  set_tests_properties(smoke.${name} PROPERTIES LABELS bench TIMEOUT 120)
endfunction()

# htmsph_add_fuzzer(NAME SOURCES... [LIBS ...])
# One libFuzzer executable (HTMSPH_FUZZ builds, clang): the sources define
# LLVMFuzzerTestOneInput; libFuzzer supplies main.
function(htmsph_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS} htmsph_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
