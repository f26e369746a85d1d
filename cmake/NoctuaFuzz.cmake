# -DNOCTUA_FUZZ=ON: libFuzzer targets (tests/fuzz). libFuzzer ships with clang
# (Debian: clang-14, libclang-rt-14-dev), so the build needs clang. Every library
# is compiled with the fuzzer's coverage hooks (fuzzer-no-link) on top of the
# sanitizers that noctua_apply_sanitizers() adds; only the fuzz targets link the
# libFuzzer runtime and its main() (noctua_add_fuzzer in tests/fuzz).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "NOCTUA_FUZZ needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++-14 (Debian packages clang-14, libclang-rt-14-dev)")
endif()
add_compile_options(-fsanitize=fuzzer-no-link -Wno-unknown-warning-option)
