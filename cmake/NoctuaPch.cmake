# Precompiled headers (-DNOCTUA_PCH=ON). Most translation units parse the same
# heavy headers (nlohmann/json, OpenCV core/imgproc, GoogleTest in the tests):
# two shared PCHs, built once per build directory, save that parse in every
# target. noctua_enable_pch() (called last in the top-level CMakeLists) gives every
# library, tool and test target one of them through REUSE_FROM, so targets added
# later need nothing. The PCH is force-included: a file missing an #include still
# compiles with it, which a build with -DNOCTUA_PCH=OFF (the ccache default) shows.
#
# Off by default under ccache: ccache runs PCH users uncached unless sloppiness
# has pch_defines,time_macros, and a PCH embeds its build directory, so builds
# in different worktrees could not share cache entries any more.
if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
  set(noctua_pch_default OFF)
else()
  set(noctua_pch_default ON)
endif()
option(NOCTUA_PCH "Precompile the heavy shared headers (default ON unless built through ccache)"
       ${noctua_pch_default})

set(NOCTUA_PCH_HEADERS
  <algorithm> <cmath> <cstdint> <cstring> <filesystem> <functional> <limits> <map> <memory>
  <optional> <set> <sstream> <string> <vector>
  <nlohmann/json.hpp> <opencv2/core.hpp> <opencv2/imgproc.hpp>)

# Donor targets own the PCHs: one per kind of user, as GCC accepts a PCH only
# when the flags match (-Winvalid-pch, which CMake adds, reports a mismatch):
# static libraries build with -fPIC, executables with -fPIE, so an executable
# donor (a bare main) serves the tools and another one, with gtest, the tests.
function(noctua_add_pch_target name type)
  cmake_parse_arguments(P "" "" "HEADERS;LIBS" ${ARGN})
  set(src "${CMAKE_BINARY_DIR}/generated/${name}.cpp")
  if(type STREQUAL "EXECUTABLE")
    set(text "int main() { return 0; }\n")
  else()
    set(text "// Owner of the ${name} precompiled header (cmake/NoctuaPch.cmake).\n")
  endif()
  file(CONFIGURE OUTPUT "${src}" CONTENT "${text}")
  if(type STREQUAL "EXECUTABLE")
    add_executable(${name} "${src}")
  else()
    add_library(${name} OBJECT "${src}")
  endif()
  target_link_libraries(${name} PRIVATE ${P_LIBS})
  target_precompile_headers(${name} PRIVATE ${P_HEADERS})
endfunction()

# All buildsystem targets defined in directory `dir` and below.
function(noctua_collect_targets dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    noctua_collect_targets("${sub}" sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

# Whether `target` links `lib`, directly or through the libraries it links.
function(noctua_links_to target lib out)
  set(found FALSE)
  set(pending ${target})
  set(seen "")
  while(pending AND NOT found)
    list(POP_FRONT pending t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(type ${t} TYPE)
    set(links "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(links ${t} LINK_LIBRARIES)
    endif()
    get_target_property(iface ${t} INTERFACE_LINK_LIBRARIES)
    foreach(l IN LISTS links iface)
      if(l STREQUAL lib)
        set(found TRUE)
      elseif(l)
        list(APPEND pending ${l})
      endif()
    endforeach()
  endwhile()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

function(noctua_enable_pch)
  if(NOT NOCTUA_PCH)
    return()
  endif()
  noctua_collect_targets("${CMAKE_SOURCE_DIR}" targets)
  set(libs nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
  noctua_add_pch_target(noctua_pch_lib OBJECT_LIBRARY HEADERS ${NOCTUA_PCH_HEADERS} LIBS ${libs})
  noctua_add_pch_target(noctua_pch_tool EXECUTABLE HEADERS ${NOCTUA_PCH_HEADERS} LIBS ${libs})
  noctua_add_pch_target(noctua_pch_test EXECUTABLE HEADERS ${NOCTUA_PCH_HEADERS} <gtest/gtest.h>
                        LIBS ${libs} GTest::gtest)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(NOT type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
      continue()
    endif()
    # Aravis's pkg-config flags carry -pthread (which defines _REENTRANT): GCC
    # refuses a PCH built without it, and the force-included header would then
    # be parsed as text in targets that may lack OpenCV's include path.
    noctua_links_to(${t} PkgConfig::ARAVIS uses_aravis)
    if(uses_aravis)
      continue()
    endif()
    get_target_property(links ${t} LINK_LIBRARIES)
    # In a sanitizer build test code is compiled plain (NoctuaSanitize.cmake):
    # of the PCHs only the tests' one is plain too.
    get_target_property(dir ${t} SOURCE_DIR)
    noctua_is_test_code(${t} "${dir}" test_code)
    if(NOCTUA_SANITIZE AND test_code AND NOT (type STREQUAL "EXECUTABLE" AND "GTest::gtest" IN_LIST links))
      continue()
    endif()
    if(NOT type STREQUAL "EXECUTABLE")
      target_precompile_headers(${t} REUSE_FROM noctua_pch_lib)
    elseif("GTest::gtest" IN_LIST links)
      target_precompile_headers(${t} REUSE_FROM noctua_pch_test)
    else()
      target_precompile_headers(${t} REUSE_FROM noctua_pch_tool)
    endif()
    # Sources built with their own -m flags (the AVX2/AVX-512 kernels) cannot
    # use a PCH built without them.
    get_target_property(sources ${t} SOURCES)
    foreach(src IN LISTS sources)
      get_source_file_property(opts "${src}" DIRECTORY "${dir}" COMPILE_OPTIONS)
      if(opts MATCHES "(^|;)-m")
        set_source_files_properties("${src}" DIRECTORY "${dir}" PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
      endif()
    endforeach()
  endforeach()
endfunction()
