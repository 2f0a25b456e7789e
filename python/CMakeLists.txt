# The Python module `htmsph` (pybind11 from Debian): built into ${PROJECT_BINARY_DIR}/python,
# where PYTHONPATH finds it; on by default where pybind11 is found.
set(PYBIND11_FINDPYTHON ON)
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's interpreter, whose NumPy the module uses
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
# Off by default in sanitizer builds (the asan and fuzz presets): an instrumented module does
# not load into an uninstrumented interpreter.
set(htmsph_python_default ${pybind11_FOUND})
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set(htmsph_python_default OFF)
endif()
option(HTMSPH_PYTHON "Build the Python module (pybind11)" ${htmsph_python_default})
if(NOT HTMSPH_PYTHON)
  return()
endif()
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "HTMSPH_PYTHON is on but pybind11 was not found (Debian: python3-pybind11)")
endif()

pybind11_add_module(htmsph_python MODULE htmsph_module.cpp)
target_link_libraries(htmsph_python PRIVATE htmsph_capi htmsph_sweep htmsph_warnings)
# Sweeps run their cases with the htmsph binary: this build's unless told otherwise.
target_compile_definitions(htmsph_python PRIVATE HTMSPH_DEFAULT_EXECUTABLE="$<TARGET_FILE:htmsph>")
set_target_properties(htmsph_python PROPERTIES OUTPUT_NAME htmsph
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
add_dependencies(htmsph_python htmsph)

if(HTMSPH_BUILD_TESTS)
  add_test(NAME python.module
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
            HTMSPH=$<TARGET_FILE:htmsph> SRC=${PROJECT_SOURCE_DIR}
            WORK=${CMAKE_CURRENT_BINARY_DIR}/test_out
            ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/test_module.py)
  set_tests_properties(python.module PROPERTIES TIMEOUT 300)
endif()
