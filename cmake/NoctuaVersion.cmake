# The git revision goes into --version and every sidecar's provenance block.
find_package(Git QUIET)
set(NOCTUA_GIT_REVISION "unknown")
if(GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE NOCTUA_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(NOT NOCTUA_GIT_REVISION)
    set(NOCTUA_GIT_REVISION "unknown")
  endif()
endif()
configure_file(${CMAKE_SOURCE_DIR}/lib/core/version.hpp.in
               ${CMAKE_BINARY_DIR}/generated/core/version.hpp @ONLY)
