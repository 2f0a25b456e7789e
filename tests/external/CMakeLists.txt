# An outside project built against the installed htmsph package (find_package(htmsph)):
# tests/external/run.cmake installs htmsph into a temporary prefix, builds this, runs it.
cmake_minimum_required(VERSION 3.25)
project(htmsph_external LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(htmsph 0.1 REQUIRED)
add_executable(external_app main.cpp)
target_link_libraries(external_app PRIVATE htmsph::htmsph)
# The C API's own test program against the shared library (htmsph::shared).
add_executable(capi_shared ${CAPI_TEST})
set_target_properties(capi_shared PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(capi_shared PRIVATE htmsph::shared m)
