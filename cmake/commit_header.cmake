# Writes OUT (a header defining TALUS_COMMIT) from `git describe` of SOURCE_DIR,
# rewriting it only when the text changes, so that a build is stamped with
# the commit it was built from without rebuilding what includes it every time.
#   cmake -DSOURCE_DIR=... -DOUT=... -P cmake/commit_header.cmake
execute_process(
  COMMAND git -C "${SOURCE_DIR}" describe --always --dirty --abbrev=12 --exclude "*"
  OUTPUT_VARIABLE commit
  OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET
  RESULT_VARIABLE status)
if(NOT status EQUAL 0 OR commit STREQUAL "")
  set(commit "unknown (not built from a git checkout)")
endif()
set(text "#pragma once\n// Generated at build time by cmake/commit_header.cmake.\n#define TALUS_COMMIT \"${commit}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
