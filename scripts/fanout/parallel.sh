#!/usr/bin/env bash
# Fans the pipeline out with GNU parallel over sequences, or over shards of them.
#   scripts/fanout/parallel.sh [--shards N] [--jobs J] [--threads T] [--sshlogin LOGINS] PRESET OUTROOT SEQUENCE...
# SEQUENCE: a manifest or its directory, NAME=SEQUENCE, or @LISTFILE (one per line).
# Each sequence's outputs go to OUTROOT/NAME/ in the run layout of docs/pipeline.md.
#   --shards 1 (default): one job per sequence, every stage.
#   --shards N: N jobs per sequence run the frame-wise stages with --shard K/N, then
#               one job per sequence runs the whole-sequence stages (grid, detect, evaluate).
#   --jobs J: jobs at once (parallel's -j; default: one per core).
#   --threads T: each tool's --threads (default 0: every core; set J x T <= cores).
#   --sshlogin: passed to parallel (other machines sharing OUTROOT and this checkout's path).
# Every stage runs with --resume: rerunning the same command redoes only what failed.
# The job log (parallel --joblog) is OUTROOT/.fanout/parallel-<phase>.log.
set -euo pipefail
NOCTUA_ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
export NOCTUA_ROOT
# shellcheck source=common.sh
source "$NOCTUA_ROOT/scripts/fanout/common.sh"
shards=1 jobs="" threads="" sshlogin=""
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="${2:-}"; shift 2 ;;
    --jobs) jobs="${2:-}"; shift 2 ;;
    --threads) threads="${2:-}"; shift 2 ;;
    --sshlogin) sshlogin="${2:-}"; shift 2 ;;
    -h|--help) sed -n '2,/^set /p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
    --*) fanout_die "unknown option $1" ;;
    *) break ;;
  esac
done
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || fanout_die "--shards $shards: expected a count >= 1"
[ -z "$jobs" ] || [[ "$jobs" =~ ^[1-9][0-9]*$ ]] || fanout_die "--jobs $jobs: expected a count >= 1"
[ -z "$threads" ] || [[ "$threads" =~ ^[0-9]+$ ]] || fanout_die "--threads $threads: expected a number"
[ $# -ge 3 ] || fanout_die "usage: $0 [--shards N] [--jobs J] [--threads T] PRESET OUTROOT SEQUENCE..."
command -v parallel >/dev/null || fanout_die "GNU parallel not found (Debian package 'parallel')"
preset="$(realpath "$1")" outroot="$2"
shift 2
[ -f "$preset" ] || fanout_die "$preset: preset not found"
mkdir -p "$outroot/.fanout"
outroot="$(realpath "$outroot")"
table="$outroot/.fanout/sequences.tsv"
fanout_table "$table" "$@"

# shellcheck disable=SC2054  # "soon,fail=1" is one argument
popts=(--halt soon,fail=1 --colsep '\t' --tagstring '{1}')
[ -n "$jobs" ] && popts+=(-j "$jobs")
[ -n "$sshlogin" ] && popts+=(--sshlogin "$sshlogin" --workdir "$PWD")
run=("$NOCTUA_PIPELINE" "$preset" '{2}' "$outroot/{1}")
[ -n "$threads" ] && run+=(--threads "$threads")
if [ "$shards" -eq 1 ]; then
  parallel "${popts[@]}" --joblog "$outroot/.fanout/parallel-all.log" "${run[@]}" :::: "$table"
else
  # Phase 1: (sequence x shard) jobs; phase 2 starts when all of them succeeded.
  parallel "${popts[@]}" --joblog "$outroot/.fanout/parallel-shard.log" \
    "${run[@]}" --shard '{3}/'"$shards" --stages "$NOCTUA_SHARD_STAGES" :::: "$table" ::: $(seq 0 $((shards - 1)))
  parallel "${popts[@]}" --joblog "$outroot/.fanout/parallel-finish.log" \
    "${run[@]}" --stages "$NOCTUA_FINISH_STAGES" :::: "$table"
fi
echo "parallel.sh: done: $(cut -f1 "$table" | sed "s|^|$outroot/|" | tr '\n' ' ')" >&2
