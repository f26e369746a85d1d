#!/usr/bin/env bash
# Speed tables: Noctua's matchers against OpenCV's StereoBM / StereoSGBM on the
# same images, in the same process, with the same threads, at the sizes the
# issue names, 1 and 2 threads, with peak memory; the filter chain against the
# sad5 match it follows; the occupancy grid against OctoMap. Each benchmark runs both
# matchers back to back per iteration and reports the median ratio, so a noisy
# shared machine slows both alike. Exit 1 when a target ratio is missed.
# Usage: scripts/bench.sh [BUILD_DIR] [google-benchmark flags, e.g. --benchmark_filter=640]
# (Google Benchmark's progress goes to stderr; the tables to stdout.)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="${1:-$root/build}"
shift || true
"$root/scripts/build.sh" "$dir" -DNOCTUA_BENCH=ON
status=0
# Every benchmark binary built (noctua_bench_grid only where OctoMap is installed).
for bench in "$dir"/tests/bench/noctua_bench_*; do
  echo "== $(basename "$bench")"
  "$bench" "$@" || status=1
done
exit $status
