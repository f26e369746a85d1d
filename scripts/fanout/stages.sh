#!/usr/bin/env bash
# Interim stand-in for scripts/pipeline.sh with the same calling convention:
#   stages.sh PRESET SEQUENCE OUTDIR [--shard K/N] [--stages a,b,..] [--threads N]
# It runs the stages disparity, filter and grid (those the preset names, in that
# order) with the tools directly, each with --resume, and writes the run layout of
# docs/pipeline.md (OUTDIR/disp, OUTDIR/filt, OUTDIR/grid). The fan-out scripts
# call it through NOCTUA_PIPELINE (scripts/fanout/common.sh), so moving them to
# scripts/pipeline.sh is that one line.
#
# PRESET (JSON): {"disparity": {"config": FILE, "set": ["k=v", ..]}, "filter": {..},
#                 "grid": {"command": "occupancy"|"terrain", "config": FILE, "set": [..]}};
# FILE paths are relative to the repository root. Stages the preset does not name
# are skipped. SEQUENCE: a rectified sequence's manifest.json (or its directory).
#
# Tools run with OUTDIR as working directory and stage outputs named relative to
# it (disp/, filt/), so the sidecars' input paths do not depend on where OUTDIR
# is: runs into different directories can be compared byte for byte (with
# SOURCE_DATE_EPOCH set, see docs/fanout.md). --threads N goes to every tool.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
usage() { echo "usage: $0 PRESET SEQUENCE OUTDIR [--shard K/N] [--stages a,b,..] [--threads N]" >&2; exit 2; }
[ $# -ge 3 ] || usage
preset="$1" sequence="$2" outdir="$3"
shift 3
shard="0/1" stages="" threads=""
while [ $# -gt 0 ]; do
  case "$1" in
    --shard) [ $# -ge 2 ] || usage; shard="$2"; shift 2 ;;
    --stages) [ $# -ge 2 ] || usage; stages="$2"; shift 2 ;;
    --threads) [ $# -ge 2 ] || usage; threads="$2"; shift 2 ;;
    *) echo "stages.sh: unknown argument $1" >&2; usage ;;
  esac
done
[ -f "$preset" ] || { echo "stages.sh: $preset: preset not found" >&2; exit 2; }
jq -e 'type == "object"' "$preset" >/dev/null 2>&1 || { echo "stages.sh: $preset: not a JSON object" >&2; exit 2; }
[ -d "$sequence" ] && sequence="$sequence/manifest.json"
[ -f "$sequence" ] || { echo "stages.sh: $sequence: sequence manifest not found" >&2; exit 2; }
manifest="$(realpath "$sequence")"
preset="$(realpath "$preset")"
[[ "$shard" =~ ^[0-9]+/[1-9][0-9]*$ ]] || { echo "stages.sh: --shard $shard: expected K/N" >&2; exit 2; }
[ -z "$threads" ] || [[ "$threads" =~ ^[0-9]+$ ]] || { echo "stages.sh: --threads $threads: expected a number" >&2; exit 2; }
known="disparity filter grid"
if [ -n "$stages" ]; then
  for s in ${stages//,/ }; do
    case " $known rectify detect evaluate " in *" $s "*) ;; *) echo "stages.sh: --stages: unknown stage $s" >&2; exit 2 ;; esac
  done
fi
bin="${NOCTUA_BIN:-$root/build/tools}"
mkdir -p "$outdir/logs"
cd "$outdir"
tag="${shard/\//-of-}"

# Tool flags of stage $1 from the preset: --config (repository-relative) and --set.
stage_args() {
  local c
  c="$(jq -r --arg s "$1" '.[$s].config // empty' "$preset")"
  [ -n "$c" ] && printf '%s\0' --config "$root/$c"
  jq -j --arg s "$1" '(.[$s].set // [])[] | "--set\u0000\(.)\u0000"' "$preset"
}
wanted() {
  jq -e --arg s "$1" 'has($s)' "$preset" >/dev/null || return 1
  [ -z "$stages" ] || [[ ",$stages," == *",$1,"* ]]
}
run_stage() {  # run_stage NAME TOOL ARGS...
  local name="$1" tool="$2"
  shift 2
  local extra=()
  mapfile -d '' extra < <(stage_args "$name")
  echo "== $name (shard $shard) in $outdir" >&2
  "$bin/$tool" "$@" "${extra[@]}" --resume --progress never ${threads:+--threads "$threads"} \
    > "logs/$name-$tag.json"
}
for s in rectify detect evaluate; do
  if jq -e --arg s "$s" 'has($s)' "$preset" >/dev/null && { [ -z "$stages" ] || [[ ",$stages," == *",$s,"* ]]; }; then
    echo "stages.sh: stage $s is not run by this stand-in (scripts/pipeline.sh runs it)" >&2
    exit 2
  fi
done
if wanted disparity; then
  run_stage disparity noctua-disparity --manifest "$manifest" --out disp --shard "$shard"
fi
if wanted filter; then
  run_stage filter noctua-filter --input disp --manifest "$manifest" --out filt --shard "$shard"
fi
if wanted grid; then
  [ "$shard" = "0/1" ] || { echo "stages.sh: grid maps the whole sequence: it takes no --shard" >&2; exit 2; }
  cmd="$(jq -r '.grid.command // "occupancy"' "$preset")"
  input=filt
  wanted filter || jq -e 'has("filter")' "$preset" >/dev/null || input=disp
  run_stage grid noctua-grid "$cmd" --manifest "$manifest" --input "$input" --out grid
fi
