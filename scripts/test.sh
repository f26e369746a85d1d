#!/usr/bin/env bash
# Builds Noctua and runs every test: the Release build, then the same suite under
# AddressSanitizer + UndefinedBehaviorSanitizer. Tests that need ../shared/datasets
# (NOCTUA_DATA) or the fetched opencv-doc data say so and skip when it is absent.
# The sanitizer pass leaves out tests labelled "slow" (whole-dataset regression
# runs, which the Release pass covers) to keep CI well under 30 minutes.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
scripts/install-deps.sh
datasets/fetch.sh || echo "test: opencv-doc data unavailable; tests that need it will skip" >&2
export NOCTUA_DATA="${NOCTUA_DATA:-$root/../shared/datasets}"
jobs="${NOCTUA_JOBS:-$(nproc)}"

echo "== Release build and tests" >&2
scripts/build.sh build
ctest --test-dir build --output-on-failure -j "$jobs"

echo "== Sanitizer build (address,undefined) and tests" >&2
# -O1 -g1: quick to build, still symbolised reports; benchmarks are not needed here.
NOCTUA_BUILD_TYPE=RelWithDebInfo scripts/build.sh build-asan -DNOCTUA_SANITIZE=address,undefined \
  -DNOCTUA_BENCH=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE slow
