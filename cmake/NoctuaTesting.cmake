# noctua_add_test(NAME [GUARDED] SOURCES a.cpp b.cpp LIBS noctua_x [LABELS slow])
# One GoogleTest executable per area; each test suite becomes its own CTest entry
# (cmake/NoctuaDiscoverSuites.cmake, run after every build of the executable).
# GUARDED adds tests/support/test_guard.cpp (address-space cap, 5 s per test) —
# for unit tests, which are fast; CLI and regression tests run tools for longer.
# LABELS slow: left out of the sanitizer pass of scripts/test.sh (whole-dataset runs).
function(noctua_add_test name)
  cmake_parse_arguments(T "GUARDED" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  # In a unity build (scripts/build.sh), test sources compile in batches of four:
  # they instantiate the same GoogleTest, nlohmann-json and OpenCV templates
  # (four cli tests: 36.7 s of compile apart, 21.1 s together); four keeps both
  # cores busy on the smaller test executables.
  set_target_properties(${name} PROPERTIES UNITY_BUILD_BATCH_SIZE 4)
  if(T_GUARDED)
    # Compiled once (an object library) rather than once per test executable.
    if(NOT TARGET noctua_test_guard)
      add_library(noctua_test_guard OBJECT ${CMAKE_SOURCE_DIR}/tests/support/test_guard.cpp)
      target_link_libraries(noctua_test_guard PRIVATE GTest::gtest)
    endif()
    target_link_libraries(${name} PRIVATE noctua_test_guard)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    NOCTUA_SOURCE_DIR="${CMAKE_SOURCE_DIR}" NOCTUA_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set(suites "${CMAKE_CURRENT_BINARY_DIR}/${name}_suites.cmake")
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -D "TEST_EXECUTABLE=$<TARGET_FILE:${name}>" -D "PREFIX=${name}."
            -D "LABELS=${T_LABELS}" -D "WORKING_DIRECTORY=${CMAKE_CURRENT_BINARY_DIR}" -D "OUT=${suites}"
            -P ${CMAKE_SOURCE_DIR}/cmake/NoctuaDiscoverSuites.cmake
    BYPRODUCTS ${suites} VERBATIM)
  # Until the executable is built its suites are unknown: one failing entry says so.
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_include.cmake")
  # The suites' TIMEOUT is scaled when ctest runs (cmake/NoctuaTestTimeout.cmake).
  file(WRITE ${include_file}
       "include(\"${CMAKE_SOURCE_DIR}/cmake/NoctuaTestTimeout.cmake\")\n"
       "if(EXISTS \"${suites}\")\n  include(\"${suites}\")\nelse()\n"
       "  add_test(${name}_NOT_BUILT ${name}_NOT_BUILT)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${include_file})
endfunction()

# noctua_add_script_test(NAME TIMEOUT SECONDS COMMAND cmd args... [PROPERTIES k v ...])
# A test that is not a GoogleTest executable (a shell script), with its TIMEOUT
# scaled by NOCTUA_TEST_TIMEOUT_SCALE when ctest runs, like every other test's:
# it is declared in a file ctest includes rather than by add_test().
function(noctua_add_script_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "COMMAND;PROPERTIES" ${ARGN})
  set(args "")
  foreach(a IN LISTS T_COMMAND)
    string(APPEND args " [==[${a}]==]")
  endforeach()
  set(props "")
  foreach(p IN LISTS T_PROPERTIES)
    string(APPEND props " [==[${p}]==]")
  endforeach()
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_include.cmake")
  file(WRITE ${include_file}
       "include(\"${CMAKE_SOURCE_DIR}/cmake/NoctuaTestTimeout.cmake\")\n"
       "noctua_scaled_timeout(noctua_timeout ${T_TIMEOUT})\n"
       "add_test([==[${name}]==]${args})\n"
       "set_tests_properties([==[${name}]==] PROPERTIES TIMEOUT \${noctua_timeout}${props})\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${include_file})
endfunction()
