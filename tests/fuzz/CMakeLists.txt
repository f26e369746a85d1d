# libFuzzer targets (-DNOCTUA_FUZZ=ON; scripts/fuzz.sh builds and runs them).
# One executable per loader, <name>_fuzz, with its seed corpus in corpus/<name>/.
# The harnesses are instrumented like the libraries (noctua_apply_sanitizers
# leaves code under tests/ plain): they are small, and boxes_fuzz compiles two
# library sources itself.
set(fuzz_flags -fsanitize=${NOCTUA_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
add_library(noctua_fuzz_input OBJECT fuzz_input.cpp)
target_compile_options(noctua_fuzz_input PRIVATE ${fuzz_flags})
target_link_libraries(noctua_fuzz_input PRIVATE noctua_core)

set(fuzz_targets "")
function(noctua_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cpp ${F_SOURCES} $<TARGET_OBJECTS:noctua_fuzz_input>)
  target_include_directories(${name}_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name}_fuzz PRIVATE ${F_LIBS})
  target_compile_options(${name}_fuzz PRIVATE ${fuzz_flags})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  set(fuzz_targets ${fuzz_targets} ${name} PARENT_SCOPE)
endfunction()

noctua_add_fuzzer(netpbm LIBS noctua_io)
noctua_add_fuzzer(image_png LIBS noctua_io)
noctua_add_fuzzer(image_exr LIBS noctua_io)
noctua_add_fuzzer(disparity LIBS noctua_io)
noctua_add_fuzzer(sidecar LIBS noctua_io)
noctua_add_fuzzer(manifest LIBS noctua_io)
noctua_add_fuzzer(config LIBS noctua_app noctua_rig)
noctua_add_fuzzer(rig LIBS noctua_rig noctua_io)
# noctua-detect's box reader without the rest of lib/detect and lib/stereo,
# which the fuzz build does not compile: the two sources it needs.
noctua_add_fuzzer(boxes LIBS noctua_io
                  SOURCES ${CMAKE_SOURCE_DIR}/lib/detect/roi_depth.cpp ${CMAKE_SOURCE_DIR}/lib/stereo/range.cpp)
foreach(format opencv_yaml ros kalibr middlebury kitti)
  noctua_add_fuzzer(calib_${format} LIBS noctua_calib noctua_io)
endforeach()

# The target names, one a line, for scripts/fuzz.sh.
list(JOIN fuzz_targets "\n" names)
file(WRITE ${CMAKE_BINARY_DIR}/fuzz_targets.txt "${names}\n")
