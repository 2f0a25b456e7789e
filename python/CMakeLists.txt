# The Python module `htmsph` (pybind11 from Debian): built into ${PROJECT_BINARY_DIR}/python,
# where PYTHONPATH finds it, with its type stubs (htmsph.pyi); installed into
# PREFIX/${HTMSPH_PYTHON_INSTALL_DIR}. On by default where pybind11 is found.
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

# Where `cmake --install` puts the module, relative to the prefix: lib/pythonX.Y/dist-packages
# for an interpreter with Debian's layout (on its path for the prefixes /usr and /usr/local),
# lib/pythonX.Y/site-packages for any other; PYTHONPATH=PREFIX/<this> for another prefix.
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
    "import sys, sysconfig; print('lib/python%d.%d/%s' % (sys.version_info[0], sys.version_info[1], 'dist-packages' if 'dist-packages' in sysconfig.get_path('platlib') else 'site-packages'))"
  OUTPUT_VARIABLE htmsph_python_site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(HTMSPH_PYTHON_INSTALL_DIR "${htmsph_python_site}" CACHE STRING
    "Install directory of the Python module, relative to the prefix")

include(GNUInstallDirs)
pybind11_add_module(htmsph_python MODULE htmsph_module.cpp)
target_link_libraries(htmsph_python PRIVATE htmsph_capi htmsph_sweep htmsph_warnings)
# Sweeps run their cases with the htmsph executable: the installed one beside an installed
# module (PREFIX/bin), else this build's.
file(RELATIVE_PATH htmsph_python_to_bin /${HTMSPH_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_BINDIR})
target_compile_definitions(htmsph_python PRIVATE
  HTMSPH_DEFAULT_EXECUTABLE="$<TARGET_FILE:htmsph>"
  HTMSPH_BUILD_MODULE_DIR="${PROJECT_BINARY_DIR}/python"
  HTMSPH_INSTALLED_EXECUTABLE="${htmsph_python_to_bin}/htmsph")
set_target_properties(htmsph_python PROPERTIES OUTPUT_NAME htmsph
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
add_dependencies(htmsph_python htmsph)
configure_file(htmsph.pyi ${PROJECT_BINARY_DIR}/python/htmsph.pyi COPYONLY)

install(TARGETS htmsph_python LIBRARY DESTINATION ${HTMSPH_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES htmsph.pyi DESTINATION ${HTMSPH_PYTHON_INSTALL_DIR} COMPONENT python)

if(HTMSPH_BUILD_TESTS)
  add_test(NAME python.module
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
            HTMSPH=$<TARGET_FILE:htmsph> SRC=${PROJECT_SOURCE_DIR}
            WORK=${CMAKE_CURRENT_BINARY_DIR}/test_out
            ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/test_module.py)
  set_tests_properties(python.module PROPERTIES TIMEOUT 300)
  # `cmake --install --component python` into a temporary prefix; the interpreter imports
  # the module from PREFIX/${HTMSPH_PYTHON_INSTALL_DIR} and finds its stubs beside it.
  add_test(NAME python.install
    COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DPYTHON=${Python_EXECUTABLE}
            -DSITE=${HTMSPH_PYTHON_INSTALL_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_out
            -P ${PROJECT_SOURCE_DIR}/tests/python/install.cmake)
  set_tests_properties(python.install PROPERTIES TIMEOUT 120)
endif()
