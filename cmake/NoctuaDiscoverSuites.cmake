# Run at build time (POST_BUILD) by noctua_add_test: lists the GoogleTest suites
# of TEST_EXECUTABLE and writes OUT, a CTest file with one entry per suite
# (PREFIX<Suite>, running --gtest_filter=<Suite>.*). One process per suite instead
# of one per test: a test process spends about a second just loading its shared
# libraries (OpenImageIO pulls in some 260), which dominated the CI time.
# A suite passes or fails as a whole; tests skipped inside a passing suite are
# listed by scripts/test.sh after the run (no skip regex here: it would also
# hide a failure in the same suite).
execute_process(COMMAND "${TEST_EXECUTABLE}" --gtest_list_tests
                OUTPUT_VARIABLE listing RESULT_VARIABLE status ERROR_VARIABLE err TIMEOUT 60)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${TEST_EXECUTABLE} --gtest_list_tests failed (${status}): ${err}")
endif()
string(REPLACE "\n" ";" lines "${listing}")
# 900 s x NOCTUA_TEST_TIMEOUT_SCALE, computed when ctest reads this file.
set(body "noctua_scaled_timeout(noctua_timeout 900)\n")
foreach(line IN LISTS lines)
  # Suite lines start in column 0 and end with '.', optionally "  # TypeParam = ...".
  if(line MATCHES "^([^ #][^ ]*)\\.( +#.*)?$")
    set(suite "${CMAKE_MATCH_1}")
    string(APPEND body
      "add_test([=[${PREFIX}${suite}]=] [=[${TEST_EXECUTABLE}]=] [=[--gtest_filter=${suite}.*]=])\n"
      "set_tests_properties([=[${PREFIX}${suite}]=] PROPERTIES TIMEOUT \${noctua_timeout} LABELS [=[${LABELS}]=]"
      " WORKING_DIRECTORY [=[${WORKING_DIRECTORY}]=])\n")
  endif()
endforeach()
if(NOT body MATCHES "add_test")
  message(FATAL_ERROR "${TEST_EXECUTABLE}: no test suites listed")
endif()
file(WRITE "${OUT}.tmp" "${body}")
file(RENAME "${OUT}.tmp" "${OUT}")
