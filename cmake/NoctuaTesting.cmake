# noctua_add_test(NAME SOURCES a.cpp b.cpp LIBS noctua_x)
# One GoogleTest executable per area; each TEST becomes its own CTest entry.
include(GoogleTest)
function(noctua_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    NOCTUA_SOURCE_DIR="${CMAKE_SOURCE_DIR}" NOCTUA_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
