# Install htmsph from BUILD into a temporary PREFIX, configure and build the project in
# tests/external against it with find_package(htmsph), and run it on SCENE.
#   cmake -DBUILD=... -DSOURCE=... -DWORK=... -DSCENE=... [-DCXX=... -DCXX_FLAGS=...
#         -DLINKER_FLAGS=...] -P run.cmake
# CXX and the flags are htmsph's build's, so that a sanitizer build's libraries link.
file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
step(${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix})
foreach(f lib/cmake/htmsph/htmsphConfig.cmake lib/cmake/htmsph/htmsphConfigVersion.cmake
          lib/cmake/htmsph/htmsphTargets.cmake include/htmsph/engine/capi/htmsph.h
          include/htmsph/engine/sim/simulation.hpp lib/libhtmsph_sim.a bin/htmsph)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
set(args -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
if(CXX)
  list(APPEND args -DCMAKE_CXX_COMPILER=${CXX})
endif()
list(APPEND args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
step(${CMAKE_COMMAND} -S ${SOURCE}/tests/external -B ${WORK}/build -G Ninja ${args})
step(${CMAKE_COMMAND} --build ${WORK}/build)
step(${WORK}/build/external_app ${SCENE} ${WORK}/out)
if(NOT EXISTS ${WORK}/out/run.h5)
  message(FATAL_ERROR "the external program wrote no run.h5")
endif()
