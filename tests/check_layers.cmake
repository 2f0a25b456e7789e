# The include layers of engine/, kernels/ and tools/ (CTest: layers.includes; by hand:
# cmake -DSOURCE=<repository root> -P tests/check_layers.cmake). Reads every #include "..."
# and fails on
#   - an include of a higher layer, or of a folder outside the layers (tests/, bench/, ...);
#   - a cycle between folders (within a layer, where the first rule allows both ways);
#   - a header that includes a heavy library header (toml++, HDF5, Eigen, xsimd, oneTBB,
#     MPI) without being one of the private headers below, or a private header included
#     from another folder's header (they stay inside the .cpp files of one library).
#
# The layers, lowest first; a folder may include its own layer and those below:
#   1  kernels/                                   pure numerical functions
#   2  engine/ (its root files: units, version, text), engine/state/
#   3  engine/graph, io, links, geometry, scene
#   4  engine/sim/
#   5  engine/sweep, validate, capi
#   6  tools/
# "engine/x.hpp" is the root folder `engine`, "engine/sub/x.hpp" the folder `sub`.
cmake_minimum_required(VERSION 3.25)
if(NOT DEFINED SOURCE)
  get_filename_component(SOURCE "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
endif()

set(layer_kernels 1)
set(layer_engine 2)
set(layer_state 2)
foreach(f graph io links geometry scene)
  set(layer_${f} 3)
endforeach()
set(layer_sim 4)
foreach(f sweep validate capi)
  set(layer_${f} 5)
endforeach()
set(layer_tools 6)

# Headers allowed to include a heavy library header (each private to its folder's .cpp
# files: not installed for, nor included by, another folder's headers).
set(private_headers
  engine/scene/toml_reader.hpp     # toml++
  engine/io/h5_handle.hpp          # HDF5
  engine/io/resume_source.hpp      # HDF5, through h5_handle.hpp
  engine/io/result_writer_impl.hpp # HDF5, through h5_handle.hpp
  engine/sim/parallel.hpp          # oneTBB
  kernels/simd/lanes.hpp           # xsimd: the run-time SIMD paths' units only
  kernels/simd/diffusion_rows.hpp  # xsimd, through lanes.hpp
  kernels/simd/gradient_rows.hpp   # xsimd, through lanes.hpp
  kernels/simd/advection_rows.hpp  # xsimd, through lanes.hpp
  kernels/simd/vector_gradient_rows.hpp # xsimd, through lanes.hpp
  kernels/simd/momentum_rows.hpp)  # xsimd, through lanes.hpp
set(heavy_regex "^(toml\\+\\+/|hdf5|H5[A-Za-z]*\\.h|Eigen/|xsimd/|tbb/|oneapi/|mpi\\.h)")

# The folder of a path relative to the root ("engine/sim/x.hpp" -> sim), "" when outside.
function(folder_of path out)
  if(path MATCHES "^kernels/")
    set(f kernels)
  elseif(path MATCHES "^tools/")
    set(f tools)
  elseif(path MATCHES "^engine/([^/]+)/")
    set(f "${CMAKE_MATCH_1}")
  elseif(path MATCHES "^engine/[^/]+$")
    set(f engine)
  elseif(path MATCHES "^([^/]+)/")
    set(f "${CMAKE_MATCH_1}")
  else()
    set(f "")
  endif()
  set(${out} "${f}" PARENT_SCOPE)
endfunction()

set(errors "")
set(folders "")
file(GLOB_RECURSE files RELATIVE "${SOURCE}"
  "${SOURCE}/engine/*.hpp" "${SOURCE}/engine/*.h" "${SOURCE}/engine/*.cpp" "${SOURCE}/engine/*.in"
  "${SOURCE}/kernels/*.hpp" "${SOURCE}/kernels/*.cpp"
  "${SOURCE}/tools/*.hpp" "${SOURCE}/tools/*.cpp")
list(SORT files)
list(LENGTH files file_count)
if(file_count LESS 50)
  message(FATAL_ERROR "check_layers: only ${file_count} sources under ${SOURCE}: wrong SOURCE?")
endif()
set(include_count 0)
foreach(file IN LISTS files)
  folder_of("${file}" src)
  set(src_layer "${layer_${src}}")
  if(src_layer STREQUAL "")
    string(APPEND errors "  ${file}: the folder '${src}' has no layer (add it to tests/check_layers.cmake)\n")
    continue()
  endif()
  list(APPEND folders ${src})
  set(is_header FALSE)
  if(file MATCHES "\\.(hpp|h)$")
    set(is_header TRUE)
  endif()
  file(STRINGS "${SOURCE}/${file}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  foreach(line IN LISTS lines)
    if(line MATCHES "#[ \t]*include[ \t]*\"([^\"]+)\"")
      set(inc "${CMAKE_MATCH_1}")
      math(EXPR include_count "${include_count} + 1")
      if(NOT inc MATCHES "/")
        set(inc "${file}/../${inc}")  # beside the includer
        cmake_path(NORMAL_PATH inc)
      endif()
      folder_of("${inc}" dst)
      set(dst_layer "${layer_${dst}}")
      if(dst_layer STREQUAL "")
        string(APPEND errors "  ${file}: includes \"${inc}\", outside the layers\n")
      elseif(dst_layer GREATER src_layer)
        string(APPEND errors
          "  ${file}: includes \"${inc}\": ${dst} (layer ${dst_layer}) is above ${src} (layer ${src_layer})\n")
      endif()
      if(NOT dst STREQUAL src AND NOT dst_layer STREQUAL "")
        list(APPEND edges_${src} ${dst})
        list(APPEND where_${src}_${dst} "${file} -> ${inc}")
      endif()
      if(is_header AND inc IN_LIST private_headers AND NOT dst STREQUAL src)
        string(APPEND errors "  ${file}: a header that includes the private header \"${inc}\" of ${dst}\n")
      endif()
    elseif(line MATCHES "#[ \t]*include[ \t]*<([^>]+)>")
      set(inc "${CMAKE_MATCH_1}")
      if(is_header AND inc MATCHES "${heavy_regex}" AND NOT file IN_LIST private_headers)
        string(APPEND errors
          "  ${file}: a header that includes <${inc}> (heavy headers stay in .cpp files and the private headers)\n")
      endif()
    endif()
  endforeach()
endforeach()
if(include_count LESS 200)
  string(APPEND errors "  only ${include_count} project includes read: is the #include pattern still right?\n")
endif()

# Folder cycles: the folders each folder reaches; one that reaches itself is on a cycle.
list(REMOVE_DUPLICATES folders)
foreach(f IN LISTS folders)
  if(DEFINED edges_${f})
    list(REMOVE_DUPLICATES edges_${f})
  endif()
  set(reach_${f} ${edges_${f}})
endforeach()
set(changed TRUE)
while(changed)
  set(changed FALSE)
  foreach(f IN LISTS folders)
    foreach(g IN LISTS reach_${f})
      foreach(h IN LISTS reach_${g})
        if(NOT h IN_LIST reach_${f})
          list(APPEND reach_${f} ${h})
          set(changed TRUE)
        endif()
      endforeach()
    endforeach()
  endforeach()
endwhile()
foreach(f IN LISTS folders)
  if(f IN_LIST reach_${f})
    set(back "")
    foreach(g IN LISTS edges_${f})
      if(f IN_LIST reach_${g} OR g STREQUAL f)
        list(GET where_${f}_${g} 0 example)
        string(APPEND back " ${f} -> ${g} (${example});")
      endif()
    endforeach()
    string(APPEND errors "  a folder cycle through ${f}:${back}\n")
  endif()
endforeach()

if(NOT errors STREQUAL "")
  message(FATAL_ERROR "include layers (tests/check_layers.cmake):\n${errors}")
endif()
list(LENGTH folders folder_count)
message(STATUS "include layers: ${file_count} files, ${include_count} includes, ${folder_count} folders; no upward include, no folder cycle")
