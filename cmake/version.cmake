# Writes OUT (engine/version.cpp) from IN (engine/version.cpp.in) with the source tree's
# revision, at every build: `git rev-parse --short=12 HEAD`, "-dirty" when tracked files
# differ from it, "unknown" outside a git checkout. The file is replaced only when its text
# changes, so a build without a new commit or edit recompiles nothing.
# Run as: cmake -DIN=... -DOUT=... -DSOURCE_DIR=... -DPROJECT_VERSION=... -P version.cmake
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${SOURCE_DIR}
  OUTPUT_VARIABLE HTMSPH_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE rc ERROR_QUIET)
if(NOT rc EQUAL 0 OR NOT HTMSPH_GIT_REVISION)
  set(HTMSPH_GIT_REVISION "unknown")
else()
  execute_process(COMMAND git diff-index --quiet HEAD --
    WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE dirty ERROR_QUIET)
  if(NOT dirty EQUAL 0)
    string(APPEND HTMSPH_GIT_REVISION "-dirty")
  endif()
endif()
configure_file(${IN} ${OUT}.tmp @ONLY)
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.tmp)
