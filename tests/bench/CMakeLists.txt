# Google Benchmark executables (not CTest tests: timings are never asserted on these
# shared machines). Each <name>_bench.cpp becomes build/tests/bench/noctua_bench_<name>;
# each runs Noctua and its reference (OpenCV, OctoMap, or the stage it follows) in
# the same process and reports the ratio.
file(GLOB NOCTUA_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${NOCTUA_BENCHES})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${stem})
  if(name STREQUAL "grid" AND NOT octomap_FOUND)
    message(STATUS "noctua_bench_grid not built: OctoMap (liboctomap-dev) not found")
    continue()
  endif()
  add_executable(noctua_bench_${name} ${src})
  target_link_libraries(noctua_bench_${name} PRIVATE noctua_filter noctua_stereo noctua_io benchmark::benchmark)
  if(name STREQUAL "grid")
    # The scene and the OctoMap comparison are shared with the grid unit tests.
    target_include_directories(noctua_bench_grid PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/grid ${OCTOMAP_INCLUDE_DIRS})
    target_link_libraries(noctua_bench_grid PRIVATE noctua_grid ${OCTOMAP_LIBRARIES})
  endif()
  if(name STREQUAL "vegetation")
    target_link_libraries(noctua_bench_vegetation PRIVATE noctua_grid)
  endif()
  if(name STREQUAL "detect")
    # The synthetic frames are shared with the detect unit tests.
    target_include_directories(noctua_bench_detect PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/detect)
    target_link_libraries(noctua_bench_detect PRIVATE noctua_detect)
  endif()
  if(name STREQUAL "capture")
    target_link_libraries(noctua_bench_capture PRIVATE noctua_capture)
  endif()
  if(name STREQUAL "terrain")
    target_include_directories(noctua_bench_terrain PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/grid)
    target_link_libraries(noctua_bench_terrain PRIVATE noctua_grid)
  endif()
  if(name STREQUAL "throughput")
    # The whole LWIR preset per frame; its frames are rendered by this build's noctua-synth.
    target_link_libraries(noctua_bench_throughput PRIVATE noctua_calib noctua_grid)
    target_compile_definitions(noctua_bench_throughput PRIVATE NOCTUA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                               NOCTUA_SYNTH_EXE="$<TARGET_FILE:noctua-synth>")
    add_dependencies(noctua_bench_throughput noctua-synth)
  endif()
endforeach()
