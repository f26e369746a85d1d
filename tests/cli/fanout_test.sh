#!/usr/bin/env bash
# Issue 10 "fan-out": scripts/pipeline.sh with configs/pipelines/lwir.json over the
# same sequence run locally, with GNU parallel (two sequences, 2 shards each; one job
# per sequence) and as Slurm job arrays (2 shards, then the finish array; one task per
# sequence) on a single-node cluster started on loopback (scripts/slurm/local-cluster.sh)
# gives byte-identical outputs: every image, sidecar, map, detection, score and the
# HTML report, in reproducible mode (SOURCE_DATE_EPOCH). Usage: fanout_test.sh TOOLS_DIR. Exit 77 (CTest: skipped)
# when not root or when parallel / slurm-wlm / munge are missing.
#
# No daemon outlives the test, however it ends. The test body runs in a process
# group of its own and the cluster's daemons in another (local-cluster.sh):
#  - SIGTERM / SIGINT (ctest's timeout, Ctrl-C) and errors: the trap ends the body's
#    group, stops the cluster and removes the work directory;
#  - SIGKILL (no trap runs): the cluster's watcher sees this script gone and stops it;
#  - and if even the watcher was killed: every run registers its work directory in
#    ${TMPDIR:-/tmp}/noctua-fanout-runs/<pid>, and a later run (or `fanout_test.sh
#    --reap-only TOOLS_DIR`) stops the clusters of registered runs that are gone.
# Waits scale with NOCTUA_TEST_TIMEOUT_SCALE (default 1; scripts/test.sh).
set -euo pipefail
reap_only=""
if [ "${1:-}" = "--reap-only" ]; then reap_only=1; shift; fi
tools="$(realpath "${1:?usage: $0 [--reap-only] TOOLS_DIR}")"
root="$(cd "$(dirname "$0")/../.." && pwd)"
skip() { echo "SKIPPED fanout_cli_test: $*" >&2; exit 77; }
fail() { echo "FAILED fanout_cli_test: $*" >&2; exit 1; }
scaled() { awk -v n="$1" -v s="${NOCTUA_TEST_TIMEOUT_SCALE:-1}" 'BEGIN { n *= s; printf "%d", n == int(n) ? n : int(n) + 1 }'; }
start_time() {  # field 22 of /proc/PID/stat: with the pid, it names one process for good
  local s
  s="$(cat "/proc/$1/stat" 2>/dev/null)" || return 1
  s="${s##*) }"
  # shellcheck disable=SC2086
  set -- $s
  echo "${20}"
}
cluster="$root/scripts/slurm/local-cluster.sh"
runs="${TMPDIR:-/tmp}/noctua-fanout-runs"

# Runs registered here whose process is gone: their clusters are stopped (by the
# pid files in them) and their work directories removed.
reap_leftovers() {
  local entry pid dir started
  for entry in "$runs"/*; do
    [ -f "$entry" ] || continue
    pid="$(basename "$entry")"
    read -r dir started < "$entry" || true
    [ "$(start_time "$pid" || true)" = "$started" ] && continue  # still running
    case "$dir" in */noctua-fanout-*) ;; *) rm -f "$entry"; continue ;; esac  # not one of ours
    echo "fanout_cli_test: stopping the leftovers of killed run $pid ($dir)" >&2
    "$cluster" stop "$dir/cluster" || true
    rm -rf "$dir"
    rm -f "$entry"
  done
}
if [ -n "$reap_only" ]; then
  reap_leftovers
  exit 0
fi

[ "$(id -u)" -eq 0 ] || skip "needs root (the test cluster runs with SlurmUser=root, as CI does)"
for c in parallel sbatch sinfo slurmctld slurmd munged mungekey jq ss awk setsid; do
  command -v "$c" >/dev/null || skip "$c not found (scripts/install-deps.sh installs parallel, slurm-wlm, munge)"
done
mkdir -p "$runs"
reap_leftovers

work="$(mktemp -d "${TMPDIR:-/tmp}/noctua-fanout-XXXXXX")"
echo "$work $(start_time $$)" > "$runs/$$"
body=""
cleanup() {
  local status=$?
  trap '' TERM INT
  if [ -n "$body" ] && kill -0 -- "-$body" 2>/dev/null; then
    kill -TERM -- "-$body" 2>/dev/null || true
    for _ in $(seq "$(scaled 50)"); do kill -0 -- "-$body" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$body" 2>/dev/null || true
  fi
  "$cluster" stop "$work/cluster" || true
  if [ -n "${NOCTUA_KEEP_TEST_DIRS:-}" ]; then echo "kept $work" >&2; else rm -rf "$work"; fi
  rm -f "$runs/$$"
  exit "$status"
}
trap cleanup EXIT
trap 'echo "fanout_cli_test: terminated; cleaning up" >&2; exit 143' TERM
trap 'echo "fanout_cli_test: interrupted; cleaning up" >&2; exit 130' INT
export NOCTUA_BIN="$tools" SOURCE_DATE_EPOCH=1700000000
unset NOCTUA_PIPELINE NOCTUA_SHARD_STAGES NOCTUA_FINISH_STAGES
preset="$root/configs/pipelines/lwir.json"

test_body() {
# The cluster first: it comes up while the local and GNU parallel runs go (and a
# killed test has daemons to clean up from the start).
echo "== [${SECONDS}s] Slurm: single-node cluster on loopback" >&2
"$cluster" start "$work/cluster" $$
export SLURM_CONF="$work/cluster/slurm.conf"

# A malformed SOURCE_DATE_EPOCH is a one-line usage error naming it.
if out="$(SOURCE_DATE_EPOCH=yesterday "$tools/noctua-disparity" --left a.png --right b.png --out x 2>&1)"; then
  fail "SOURCE_DATE_EPOCH=yesterday was accepted"
else
  code=$?
  [ "$code" -eq 2 ] && [ "$(echo "$out" | wc -l)" -eq 1 ] && [[ "$out" == *"SOURCE_DATE_EPOCH = yesterday"* ]] ||
    fail "SOURCE_DATE_EPOCH=yesterday: exit $code, stderr: $out"
fi

# lwir-road at a quarter of its pixels (same optics), 4 frames: seconds to render.
jq '.rigs[0].width = 320 | .rigs[0].height = 256 | .rigs[0].pixel_pitch_um = 34' \
  "$root/datasets/synth/lwir-road.json" > "$work/scene.json"
"$tools/noctua-synth" "$work/scene.json" --out "$work/synth" --frames 4 --supersampling 1 --progress never > /dev/null
seq="$work/synth/lwir/manifest.json"

echo "== [${SECONDS}s] local run" >&2
"$root/scripts/pipeline.sh" "$preset" "$seq" "$work/local" 2> "$work/local.log" ||
  { cat "$work/local.log" >&2; fail "the local pipeline run failed"; }
for d in disp filt; do
  n="$(find "$work/local/$d" -name '*.exr.json' ! -name '*.removed.*' | wc -l)"
  [ "$n" -eq 4 ] || fail "local run: $n sidecars in $d/, expected 4"
done
for f in grid/map.json grid/terrain/map.json detect/000003.json eval/report.json eval/report.html; do
  [ -f "$work/local/$f" ] || fail "local run: no $f"
done
# Reproducible mode: the stamp is SOURCE_DATE_EPOCH and no measured time is written.
[ "$(jq -r .provenance.started "$work/local/disp/000000.exr.json")" = "2023-11-14T22:13:20Z" ] ||
  fail "disp/000000.exr.json: provenance.started is not SOURCE_DATE_EPOCH"
if grep -rlE --include='*.json' '"(seconds|timings|([a-z]+_)*ms(_[a-z]+)*)"[[:space:]]*:' "$work/local"/{disp,filt,grid,detect,eval}; then
  fail "measured times in reproducible outputs (files above)"
fi

# Identical trees of outputs: every file byte for byte. Excluded, by design: logs/
# (each tool's stdout summary and stderr, with clock times) and run*.json
# (pipeline.sh's bookkeeping: clock times, durations, the commands with their
# --shard/--threads, and one file per shard, so a split run has other ones).
# The fan-out's own job logs are in OUTROOT/.fanout, outside the compared trees.
same_tree() {
  local got="$1" n
  diff -r --exclude=logs --exclude="run*.json" "$work/local" "$got" >&2 ||
    fail "$got differs from the local run"
  n="$(cd "$got" && find disp filt grid detect eval -type f | wc -l)"
  [ "$n" -gt 20 ] || fail "$got: only $n output files"
  echo "identical: $got ($n files)" >&2
}

echo "== [${SECONDS}s] GNU parallel: 2 sequences x 2 shards" >&2
"$root/scripts/fanout/parallel.sh" --shards 2 --jobs 2 --threads 1 "$preset" "$work/parallel" "a=$seq" "b=$seq"
same_tree "$work/parallel/a"
same_tree "$work/parallel/b"
echo "== [${SECONDS}s] GNU parallel: one job per sequence" >&2
"$root/scripts/fanout/parallel.sh" "$preset" "$work/parallel-whole" "c=$seq"
same_tree "$work/parallel-whole/c"

echo "== [${SECONDS}s] Slurm: 2 shards then the finish array" >&2
# First with frame 000003 unreadable: its shard task (1/2: frames 1 and 3) fails, the
# finish array is cancelled, and resubmitting the same command redoes only what is missing.
left3="$work/synth/lwir/left/000003.png"
cp "$left3" "$work/000003.png"
echo "not a PNG" > "$left3"
if "$root/scripts/slurm/submit.sh" --shards 2 --wait "$preset" "$work/slurm" "road=$seq" > /dev/null; then
  fail "submit.sh --wait succeeded with a failing shard task"
fi
[ ! -e "$work/slurm/road/grid" ] || fail "the finish array ran after a failed shard task"
[ -f "$work/slurm/road/disp/000001.exr.json" ] && [ ! -e "$work/slurm/road/disp/000003.exr.json" ] ||
  fail "the failing shard task did not finish its other frames"
cp "$work/000003.png" "$left3"
echo "== [${SECONDS}s] Slurm: resubmitted, and one task per sequence beside it" >&2
# Waited for here (squeue every 0.25 s), not with --wait (tested above): sbatch --wait
# polls after 2, 10 and 42 s, so a finish task ending at 11 s cost half a minute.
whole="$("$root/scripts/slurm/submit.sh" "$preset" "$work/slurm-whole" "road=$seq")"
ids="$("$root/scripts/slurm/submit.sh" --shards 2 "$preset" "$work/slurm" "road=$seq")"
[ "$(echo "$ids" | wc -l)" -eq 2 ] || fail "submit.sh printed '$ids', expected the array and finish job ids"
for job in $ids $whole; do
  for _ in $(seq "$(scaled 480)"); do [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break; sleep 0.25; done
  states="$(scontrol show job -o "$job" | grep -o 'JobState=[A-Z_]*' | sort -u)"
  [ "$states" = "JobState=COMPLETED" ] ||
    { tail -n 20 "$work"/slurm*/.fanout/*.out >&2 || true; fail "Slurm job $job did not complete: $states"; }
done
same_tree "$work/slurm/road"
same_tree "$work/slurm-whole/road"
[ "$(jq .skipped "$work/slurm/road/logs/disparity.shard-1-of-2.json")" = 1 ] ||
  fail "the resubmitted shard 1/2 did not resume (logs/disparity.shard-1-of-2.json)"
echo "fanout_cli_test: local, GNU parallel and Slurm outputs are byte-identical (${SECONDS} s)" >&2
}

# The body as a job of its own process group (set -m), waited for here: `wait`
# returns as soon as a trapped signal arrives, and the trap ends the whole group.
set -m
test_body &
body=$!
wait "$body"
