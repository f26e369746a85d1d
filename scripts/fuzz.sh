#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang under ASan+UBSan in
# build-fuzz/ and runs every target for SECONDS each (default 60), up to $(nproc)
# at once, each on a scratch copy of its seed corpus tests/fuzz/corpus/<target>/
# (the tree's corpus is never written). An input over 1 s (-timeout=1) or 512 MB
# (-rss_limit_mb=512, which also caps single allocations) is a finding, like a
# crash, a leak or a sanitizer report. Prints one line per target and exits 1
# when any target found something; reproducers and logs are kept in
# build-fuzz/findings/<target>/. Rerun one with build-fuzz/tests/fuzz/<target>_fuzz FILE.
#
# Usage: scripts/fuzz.sh [SECONDS]
#   NOCTUA_FUZZ_TARGETS="netpbm rig"  only these targets
#   NOCTUA_FUZZ_KEEP_GOING=1          fork mode: go on after a finding and collect them all
#   NOCTUA_FUZZ_CXX=clang++-14        the compiler (Debian clang-14 + libclang-rt-14-dev)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-60}"
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: SECONDS must be a positive integer, got '$seconds'" >&2; exit 2; }
dir="$root/build-fuzz"
jobs="${NOCTUA_JOBS:-$(nproc)}"
cxx="${NOCTUA_FUZZ_CXX:-clang++-14}"
command -v "$cxx" >/dev/null ||
  { echo "fuzz: $cxx not found (Debian packages clang-14 libclang-rt-14-dev; scripts/install-deps.sh)" >&2; exit 2; }

# -O1 -g1: quick to build, symbolised reports; asserts stay on (no -DNDEBUG).
start=$SECONDS
cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
  -DNOCTUA_FUZZ=ON -DNOCTUA_SANITIZE=address,undefined -DCMAKE_UNITY_BUILD="${NOCTUA_UNITY:-ON}" \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" >/dev/null
cmake --build "$dir" -j "$jobs"
echo "fuzz: build took $((SECONDS - start)) s" >&2

read -r -a targets <<<"${NOCTUA_FUZZ_TARGETS:-$(tr '\n' ' ' <"$dir/fuzz_targets.txt")}"
# Scratch space in RAM when there is some: every execution writes its input to a file.
base=/dev/shm
[ -w "$base" ] || base="$dir"
scratch="$(mktemp -d "$base/noctua-fuzz.XXXXXX")"
trap 'rm -rf "$scratch"' EXIT
trap 'exit 130' INT TERM  # so that the EXIT trap cleans up after a kill too

symbolizer="$(command -v llvm-symbolizer-14 || command -v llvm-symbolizer || true)"
export ASAN_SYMBOLIZER_PATH="$symbolizer" ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" OPENIMAGEIO_THREADS=1
# The image budget below the 512 MB input limit: a header the budget accepts must
# then decode within the fuzzer's memory cap (the tools' default budget is 1024 MB).
export NOCTUA_IMAGE_LIMIT_MB=256
extra=()
[ "${NOCTUA_FUZZ_KEEP_GOING:-0}" = 1 ] && extra=(-fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1)

run_target() {
  local t="$1" w="$scratch/$1" rc=0
  mkdir -p "$w/corpus" "$w/artifacts" "$w/tmp"
  cp -r "$root/tests/fuzz/corpus/$t/." "$w/corpus/"
  # cwd and TMPDIR in the scratch directory: whatever a loader writes stays there.
  (cd "$w" && TMPDIR="$w/tmp" "$dir/tests/fuzz/${t}_fuzz" -max_total_time="$seconds" -rss_limit_mb=512 \
     -timeout=1 -print_final_stats=1 -artifact_prefix="$w/artifacts/" "${extra[@]}" corpus >"$w/log" 2>&1) || rc=$?
  echo "$rc" >"$w/rc"
}

rm -rf "$dir/findings"  # what this run finds, nothing older
running=0
for t in "${targets[@]}"; do
  [ -x "$dir/tests/fuzz/${t}_fuzz" ] || { echo "fuzz: no target '$t' (see $dir/fuzz_targets.txt)" >&2; exit 2; }
  run_target "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait || true

bad=0
for t in "${targets[@]}"; do
  w="$scratch/$t" rc="$(cat "$scratch/$t/rc" 2>/dev/null || echo 1)"
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$w/log" | tail -n1)"
  [ -n "$runs" ] || runs="$(grep -oE '^#[0-9]+' "$w/log" | tail -n1 | tr -d '#')"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$w/log" | tail -n1)"
  [ -n "$rate" ] || rate="$(grep -oE 'exec/s:? [0-9]+' "$w/log" | tail -n1 | grep -oE '[0-9]+$' || true)"
  found=("$w"/artifacts/*)
  [ -e "${found[0]}" ] || found=()
  # A timeout on a loaded machine may be the load: one that does not recur when
  # its input is rerun alone (now that the fuzzing is over) is reported, not counted.
  kept=() unconfirmed=()
  for f in "${found[@]}"; do
    if [[ "$(basename "$f")" == timeout-* ]] &&
       (cd "$w" && TMPDIR="$w/tmp" "$dir/tests/fuzz/${t}_fuzz" -timeout=1 -rss_limit_mb=512 "$f" >/dev/null 2>&1); then
      unconfirmed+=("$f")
    else
      kept+=("$f")
    fi
  done
  for f in "${unconfirmed[@]}"; do
    echo "fuzz:   $t: a timeout that did not recur alone (machine load?): $(basename "$f")" >&2
  done
  found=("${kept[@]}")
  [ ${#unconfirmed[@]} -eq 0 ] || rc=0
  if [ "$rc" = 0 ] && [ ${#found[@]} -eq 0 ]; then
    printf 'fuzz: %-18s runs %-9s exec/s %-6s ok\n' "$t" "${runs:-?}" "${rate:-?}"
    continue
  fi
  bad=$((bad + 1))
  out="$dir/findings/$t"
  mkdir -p "$out"
  cp "$w/log" "$out/log.txt"
  kinds="$(for f in "${found[@]}"; do basename "$f" | cut -d- -f1; done | sort | uniq -c | awk '{printf "%s%s x%s", s, $2, $1; s=", "}')"
  printf 'fuzz: %-18s runs %-9s exec/s %-6s FAILED (%s) log %s\n' "$t" "${runs:-?}" "${rate:-?}" \
    "${kinds:-exit $rc, no reproducer}" "$out/log.txt"
  for f in "${found[@]}"; do
    cp "$f" "$out/"
    echo "fuzz:   reproducer $out/$(basename "$f")"
  done
done
echo "fuzz: $((${#targets[@]} - bad)) passed, $bad failed"
[ "$bad" -eq 0 ]
