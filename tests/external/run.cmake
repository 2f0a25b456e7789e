# Install htmsph from BUILD into a temporary PREFIX, configure and build the project in
# tests/external against it with find_package(htmsph) (a C++ program on htmsph::htmsph, the C
# API test on htmsph::shared) and run both on SCENE; then the C API test built with nothing
# but `pkg-config --cflags --libs htmsph`, libhtmsph.so loaded by Python's ctypes, and the
# shared library's exports (htmsph_* only).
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
          lib/cmake/htmsph/htmsphTargets.cmake include/htmsph/htmsph.h
          include/htmsph/engine/capi/htmsph.h include/htmsph/engine/sim/simulation.hpp
          lib/libhtmsph_sim.a lib/libhtmsph.so lib/pkgconfig/htmsph.pc bin/htmsph)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
set(args -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
if(CXX)
  list(APPEND args -DCMAKE_CXX_COMPILER=${CXX})
endif()
list(APPEND args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}"
     -DCAPI_TEST=${SOURCE}/tests/capi/capi_test.c)
step(${CMAKE_COMMAND} -S ${SOURCE}/tests/external -B ${WORK}/build -G Ninja ${args})
step(${CMAKE_COMMAND} --build ${WORK}/build)
step(${WORK}/build/external_app ${SCENE} ${WORK}/out)
if(NOT EXISTS ${WORK}/out/run.h5)
  message(FATAL_ERROR "the external program wrote no run.h5")
endif()
step(${WORK}/build/capi_shared ${SCENE} ${WORK}/shared_out)

# pkg-config alone: the C99 program compiled and linked from the .pc file's flags.
set(ENV{PKG_CONFIG_PATH} ${prefix}/lib/pkgconfig)
execute_process(COMMAND pkg-config --cflags --libs htmsph OUTPUT_VARIABLE pc_flags
                RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config --cflags --libs htmsph failed (${rc})")
endif()
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
step(cc -std=c99 -Wall -Wextra -Werror ${SOURCE}/tests/capi/capi_test.c ${pc_flags} -lm
     -o ${WORK}/capi_pkgconfig)
set(ENV{LD_LIBRARY_PATH} ${prefix}/lib)
step(${WORK}/capi_pkgconfig ${SCENE} ${WORK}/pkgconfig_out)

# ctypes: the shared library from Python, a scene run to its end.
step(python3 -c "
import ctypes, sys
lib = ctypes.CDLL(sys.argv[1])
lib.htmsph_version.restype = ctypes.c_char_p
lib.htmsph_last_error.restype = ctypes.c_char_p
lib.htmsph_step_count.restype = ctypes.c_int64
sim = ctypes.c_void_p()
rc = lib.htmsph_create_from_file(sys.argv[2].encode(), None, ctypes.c_size_t(0), None, ctypes.byref(sim))
assert rc == 0, lib.htmsph_last_error()
assert lib.htmsph_run(sim) == 0, lib.htmsph_last_error()
steps = lib.htmsph_step_count(sim)
lib.htmsph_destroy(sim)
assert steps == 120, steps
print('ctypes: htmsph', lib.htmsph_version().decode(), steps, 'steps')
" ${prefix}/lib/libhtmsph.so ${SCENE} WORKING_DIRECTORY ${WORK})

# The shared library exports the C API and nothing else.
execute_process(COMMAND nm -D --defined-only ${prefix}/lib/libhtmsph.so OUTPUT_VARIABLE syms
                RESULT_VARIABLE rc)
string(REGEX MATCHALL "[^\n]+" lines "${syms}")
set(exported 0)
foreach(line IN LISTS lines)
  if(NOT line MATCHES " htmsph_[a-z_]+$")
    message(FATAL_ERROR "libhtmsph.so exports a symbol outside the C API: ${line}")
  endif()
  math(EXPR exported "${exported} + 1")
endforeach()
if(exported LESS 20)
  message(FATAL_ERROR "libhtmsph.so exports ${exported} symbols; the C API has more")
endif()
