cmake_minimum_required(VERSION 3.18)
project(noctua VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the tools are batch workhorses.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# -DNOCTUA_SANITIZE=address,undefined builds the libraries and tools instrumented
# and links everything with the runtime (cmake/NoctuaSanitize.cmake).
set(NOCTUA_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")
# -DNOCTUA_FUZZ=ON (scripts/fuzz.sh): only the libFuzzer targets of tests/fuzz and
# the libraries they link, built with clang under ASan+UBSan (cmake/NoctuaFuzz.cmake).
option(NOCTUA_FUZZ "Build only the libFuzzer targets (tests/fuzz); needs clang" OFF)
if(NOCTUA_FUZZ AND NOT NOCTUA_SANITIZE)
  set(NOCTUA_SANITIZE address,undefined)
endif()
if(NOCTUA_SANITIZE)
  add_link_options(-fsanitize=${NOCTUA_SANITIZE})
  # For code that must know it runs under a sanitizer but is not instrumented itself.
  add_compile_definitions(NOCTUA_SANITIZED)
endif()
# lld (Debian package lld) links in a fraction of GNU ld's time: noctua-rectify
# 0.04 s instead of 0.75 s of CPU, for some 35 executables per build. GNU ld otherwise.
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld NOCTUA_HAVE_LLD)
if(NOCTUA_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()
# nlohmann-json trips GCC 12 false positives (maybe-uninitialized).
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers -Wno-maybe-uninitialized)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(NoctuaDeps)
include(NoctuaVersion)
include(NoctuaPch)
include(NoctuaSanitize)

enable_testing()
include(NoctuaTesting)

# The fuzz build stops here: the libraries its targets link, and the targets.
if(NOCTUA_FUZZ)
  include(NoctuaFuzz)
  foreach(area core io viz rig calib app)
    add_subdirectory(lib/${area})
  endforeach()
  add_subdirectory(tests/fuzz)
  noctua_apply_sanitizers()
  return()
endif()

# Library areas, bottom-up: a lower area never links a higher one.
add_subdirectory(lib/core)
add_subdirectory(lib/io)
add_subdirectory(lib/viz)
add_subdirectory(lib/synth)
add_subdirectory(lib/rig)
add_subdirectory(lib/calib)
add_subdirectory(lib/stereo)
add_subdirectory(lib/filter)
add_subdirectory(lib/grid)
add_subdirectory(lib/detect)
add_subdirectory(lib/capture)
add_subdirectory(lib/eval)
add_subdirectory(lib/app)

add_subdirectory(tools)
option(NOCTUA_BENCH "Build the Google Benchmark executables" ON)
add_subdirectory(tests)
# After every target exists: gives each one the shared precompiled headers, then
# the sanitizer flags (the PCHs' own targets included).
noctua_enable_pch()
noctua_apply_sanitizers()
