# Install the Python module from BUILD into a temporary prefix (the python component) and
# import it from PREFIX/SITE as a user would, with PYTHONPATH set to that directory.
#   cmake -DBUILD=... -DPYTHON=... -DSITE=... -DWORK=... -P install.cmake
file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix} --component python
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install --component python failed (${rc})")
endif()
file(GLOB modules ${prefix}/${SITE}/htmsph*.so)
if(NOT modules)
  message(FATAL_ERROR "no module installed in ${prefix}/${SITE}")
endif()
if(NOT EXISTS ${prefix}/${SITE}/htmsph.pyi)
  message(FATAL_ERROR "no type stubs installed beside the module")
endif()
# From WORK, so that the build tree is not on the path: the module comes from the prefix.
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${SITE} ${PYTHON} -c
    "import os, sys, htmsph; d = os.path.dirname(htmsph.__file__); assert os.path.samefile(d, sys.argv[1]), d; print('imported', htmsph.__version__, 'from', htmsph.__file__)"
    ${prefix}/${SITE}
  WORKING_DIRECTORY ${WORK}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed module does not import (${rc})")
endif()
