# Test helpers shared by tests/unit and tests/cli.
add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(cli)
add_subdirectory(regression)
if(NOCTUA_BENCH)
  add_subdirectory(bench)
endif()
