#!/usr/bin/env bash
# Submits the pipeline over sequences as a Slurm job array (docs/fanout.md).
#   scripts/slurm/submit.sh [--shards N] [--throttle T] [--wait] PRESET OUTROOT SEQUENCE... [-- SBATCH_ARGS...]
# SEQUENCE: a manifest or its directory, NAME=SEQUENCE, or @LISTFILE (one per line).
# Outputs: OUTROOT/NAME/ per sequence (docs/pipeline.md); task logs in OUTROOT/.fanout/.
#   --shards 1 (default): one array task per sequence, every stage.
#   --shards N: an array of (sequences x N) tasks, task i = sequence i / N, shard (i % N)/N,
#               running the frame-wise stages; then, with --dependency=afterok on that
#               array, an array of one task per sequence running the whole-sequence stages.
#   --throttle T: at most T tasks of an array at once (sbatch --array=...%T).
#   --wait: return when the last job ended, with its exit status (sbatch --wait).
# SBATCH_ARGS after "--" go to every sbatch (--partition, --time, --cpus-per-task, --account ...).
# OUTROOT and this checkout must be on a filesystem every node mounts at the same path.
# Prints the job ids (array, then finish) on stdout.
set -euo pipefail
NOCTUA_ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
export NOCTUA_ROOT
source "$NOCTUA_ROOT/scripts/fanout/common.sh"
shards=1 throttle="" wait=0
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="${2:-}"; shift 2 ;;
    --throttle) throttle="${2:-}"; shift 2 ;;
    --wait) wait=1; shift ;;
    -h|--help) sed -n '2,/^set /p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
    --*) fanout_die "unknown option $1" ;;
    *) break ;;
  esac
done
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || fanout_die "--shards $shards: expected a count >= 1"
[ -z "$throttle" ] || [[ "$throttle" =~ ^[1-9][0-9]*$ ]] || fanout_die "--throttle $throttle: expected a count >= 1"
[ $# -ge 3 ] || fanout_die "usage: $0 [--shards N] [--throttle T] [--wait] PRESET OUTROOT SEQUENCE... [-- SBATCH_ARGS]"
command -v sbatch >/dev/null || fanout_die "sbatch not found (Debian package slurm-client)"
preset="$(realpath "$1")" outroot="$2"
shift 2
[ -f "$preset" ] || fanout_die "$preset: preset not found"
seqs=() sbatch_args=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--" ]; then shift; sbatch_args=("$@"); break; fi
  seqs+=("$1"); shift
done
mkdir -p "$outroot/.fanout"
outroot="$(realpath "$outroot")"
table="$outroot/.fanout/sequences.tsv"
fanout_table "$table" "${seqs[@]}"
n="$(wc -l < "$table")"
{
  printf 'NOCTUA_ROOT=%q\npreset=%q\nshards=%q\n' "$NOCTUA_ROOT" "$preset" "$shards"
} > "$outroot/.fanout/submit.env"
script="$NOCTUA_ROOT/scripts/slurm/noctua-array.sbatch"
pct="${throttle:+%$throttle}"
common=(--parsable --chdir "$outroot" --output "$outroot/.fanout/%x-%A_%a.out" "${sbatch_args[@]}")
waitflag=()
[ "$wait" -eq 1 ] && waitflag=(--wait)
if [ "$shards" -eq 1 ]; then
  id="$(sbatch "${common[@]}" "${waitflag[@]}" --job-name noctua --array "0-$((n - 1))$pct" "$script" all "$outroot")"
  echo "${id%%;*}"
else
  id="$(sbatch "${common[@]}" --job-name noctua-shard --array "0-$((n * shards - 1))$pct" "$script" shard "$outroot")"
  id="${id%%;*}"
  echo "$id"
  # afterok: the finish tasks start only when every shard task succeeded; after a
  # failed shard they stay pending (DependencyNeverSatisfied) until the shard is rerun
  # and the finish array is resubmitted (docs/fanout.md).
  fin="$(sbatch "${common[@]}" "${waitflag[@]}" --job-name noctua-finish --kill-on-invalid-dep=yes \
    --dependency "afterok:$id" --array "0-$((n - 1))$pct" "$script" finish "$outroot")"
  fin="${fin%%;*}"
  echo "$fin"
  if [ "$wait" -eq 1 ]; then
    # sbatch --wait exits 0 for an array cancelled before it started (a failed shard
    # task): ask the controller how the finish tasks ended.
    states="$(scontrol show job -o "$fin" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u || true)"
    if [ -n "$states" ] && [ "$states" != "JobState=COMPLETED" ]; then
      echo "submit.sh: finish array $fin did not complete (${states//$'\n'/ }); shard array $id:" \
        "$outroot/.fanout/noctua-shard-${id}_*.out" >&2
      exit 1
    fi
  fi
fi
