#!/usr/bin/env bash
# Builds Noctua and runs every test: the Release build, then the same suite under
# AddressSanitizer + UndefinedBehaviorSanitizer. Tests that need ../shared/datasets
# (NOCTUA_DATA) or the fetched opencv-doc data say so and skip when it is absent.
# The sanitizer pass leaves out tests labelled "slow" (whole-dataset regression
# runs, which the Release pass covers) and instruments the libraries and tools
# but not the test sources (cmake/NoctuaSanitize.cmake), to keep CI well under
# 30 minutes. Last, every libFuzzer target runs for 20 s (scripts/fuzz.sh, tests/fuzz).
# NOCTUA_TEST_TIMEOUT_SCALE (default 1; e.g. 3 on a machine shared with other
# jobs) multiplies every test timeout: ctest's TIMEOUT, the CLI tests' per-process
# limit (tests/cli/cli_helpers.hpp, which also extends it by itself, up to 3x,
# while the load average exceeds the CPUs), the unit tests' per-test watchdog and
# the waits of tests/cli/fanout_test.sh. A timed-out CLI child's failure gives its
# CPU time and the load average: a hang, a loop and a starved child read apart.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
scripts/install-deps.sh
datasets/fetch.sh || echo "test: opencv-doc data unavailable; tests that need it will skip" >&2
export NOCTUA_DATA="${NOCTUA_DATA:-$root/../shared/datasets}"
jobs="${NOCTUA_JOBS:-$(nproc)}"

# ctest in build dir $1 (further args passed on), then the tests that skipped
# inside passing suites (one CTest entry runs a whole suite), with their reasons.
run_ctest() {
  local dir="$1" status=0
  shift
  ctest --test-dir "$dir" --output-on-failure -j "$jobs" "$@" || status=$?
  local log="$dir/Testing/Temporary/LastTest.log" skipped
  skipped="$(grep -E '^\[  SKIPPED \] [A-Za-z_][^ ]*$' "$log" | sort -u || true)"
  if [ -n "$skipped" ]; then
    echo "== skipped tests in $dir (reasons: the 'Skipped' lines of $log):" >&2
    echo "$skipped" >&2
    grep -A1 -E ': Skipped$' "$log" | grep -vE ': Skipped$|^--$' | sort | uniq -c >&2 || true
  fi
  return $status
}

echo "== Release build and tests" >&2
scripts/build.sh build
run_ctest build

echo "== Sanitizer build (address,undefined) and tests" >&2
# -O1 -g1: quick to build, still symbolised reports; benchmarks are not needed here.
# UBSan's null and alignment checks are left out: they double the compile time
# (cmake/NoctuaSanitize.cmake), and ASan catches null dereferences itself.
NOCTUA_BUILD_TYPE=RelWithDebInfo scripts/build.sh build-asan -DNOCTUA_SANITIZE=address,undefined \
  -DNOCTUA_SANITIZE_OMIT=null,alignment -DNOCTUA_BENCH=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 run_ctest build-asan -LE slow

echo "== Fuzzing (libFuzzer under ASan+UBSan, 20 s per target; tests/fuzz)" >&2
# Last: a finding fails the run after every test result above is in.
scripts/fuzz.sh 20
