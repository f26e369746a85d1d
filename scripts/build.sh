#!/usr/bin/env bash
# Configures and builds Noctua. Usage: scripts/build.sh [BUILD_DIR] [extra cmake args...]
# Default BUILD_DIR is build/ (Release). Reuses an existing configuration.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="${1:-$root/build}"
shift || true
jobs="${NOCTUA_JOBS:-$(nproc)}"
# Unity build (NOCTUA_UNITY=OFF to turn off, e.g. for incremental work under
# ccache): each target's sources compile in batches, which share the parse and
# the template instantiations of the heavy headers; a clean build takes about
# 40% less compile time. SIMD sources with their own flags stay separate.
cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="${NOCTUA_BUILD_TYPE:-Release}" \
  -DCMAKE_UNITY_BUILD="${NOCTUA_UNITY:-ON}" "$@" >/dev/null
cmake --build "$dir" -j "$jobs"
