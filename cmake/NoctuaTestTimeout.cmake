# Included by ctest when it runs (through TEST_INCLUDE_FILES, cmake/NoctuaTesting.cmake),
# so that NOCTUA_TEST_TIMEOUT_SCALE is read at test time, not at configure time.
# noctua_scaled_timeout(OUT SECONDS): SECONDS x NOCTUA_TEST_TIMEOUT_SCALE (default 1;
# a positive decimal such as 3 or 2.5), rounded up to whole seconds.
function(noctua_scaled_timeout out seconds)
  set(scale "$ENV{NOCTUA_TEST_TIMEOUT_SCALE}")
  if(scale STREQUAL "")
    set(scale 1)
  endif()
  if(NOT scale MATCHES "^([0-9]+)(\\.([0-9]*))?$")
    message(FATAL_ERROR "NOCTUA_TEST_TIMEOUT_SCALE = ${scale}: give a positive number (e.g. 3 or 2.5)")
  endif()
  # math() is integer only: the scale in thousandths (the leading 1 keeps "05" decimal).
  set(frac "${CMAKE_MATCH_3}000")
  string(SUBSTRING "${frac}" 0 3 frac)
  math(EXPR milli "${CMAKE_MATCH_1} * 1000 + 1${frac} - 1000")
  if(milli LESS_EQUAL 0 OR milli GREATER 1000000)
    message(FATAL_ERROR "NOCTUA_TEST_TIMEOUT_SCALE = ${scale}: give a number in (0, 1000]")
  endif()
  math(EXPR t "(${seconds} * ${milli} + 999) / 1000")
  set(${out} ${t} PARENT_SCOPE)
endfunction()
