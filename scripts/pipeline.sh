#!/usr/bin/env bash
# End-to-end pipeline over one recorded sequence (issue 10; docs/pipeline.md):
# rectify -> disparity -> filter -> grid -> detect -> evaluate, each stage one
# noctua-* tool run with --resume and the preset's config for that stage, so a
# rerun picks up where the last one stopped. Stage outputs are plain files in
# OUTDIR (layout in docs/pipeline.md); run.json is rewritten after every stage.
# The tools run with OUTDIR as working directory and name its files relative to it
# (disp/, filt/, ...), so no output depends on where OUTDIR lives: runs into other
# directories (scripts/fanout/, scripts/slurm/) give the same bytes (docs/fanout.md).
#
# Usage: scripts/pipeline.sh PRESET SEQUENCE OUTDIR [--shard K/N] [--stages a,b,..]
#                            [--threads N] [--calibration FILE]
#   PRESET    configs/pipelines/<name>.json: {"rectify"?, "disparity"?, "filter"?,
#             "grid"?: {"occupancy"?, "terrain"?}, "detect"?, "evaluate"?} naming each
#             stage's tool config (paths relative to the preset file; absent = defaults)
#   SEQUENCE  a manifest, or a directory holding manifest.json
#   --shard   stateless stages (rectify, disparity, filter, detect without tracking)
#             process frames i % N == K only; grid and evaluate need the whole
#             sequence and run only with N = 1
#   --stages  run only these stages (inputs are the files earlier runs left in OUTDIR)
# Tools come from $NOCTUA_BIN (default build/tools). Needs bash 5 and jq.
set -euo pipefail
# $EPOCHREALTIME and awk's seconds use the locale's radix: run.json needs a point.
export LC_NUMERIC=C
root="$(cd "$(dirname "$0")/.." && pwd)"
# Absolute: the tools run from OUTDIR.
bin="$(realpath -m "${NOCTUA_BIN:-$root/build/tools}")"
all_stages=(rectify disparity filter grid detect evaluate)

usage() {  # exit code: 0 for --help, 2 for a wrong command line
  sed -n '/^# Usage:/,/^# Tools come/p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit "$1"
}
# Usage and configuration errors: one line, exit 2 (the tools' convention).
die() { echo "pipeline: $*" >&2; exit 2; }

positional=() shard="0/1" stages_arg="" threads="" calibration=""
while [ $# -gt 0 ]; do
  case "$1" in
    --shard) [ $# -ge 2 ] || die "--shard needs K/N"; shard="$2"; shift 2 ;;
    --stages) [ $# -ge 2 ] || die "--stages needs a list"; stages_arg="$2"; shift 2 ;;
    --threads) [ $# -ge 2 ] || die "--threads needs N"; threads="$2"; shift 2 ;;
    --calibration) [ $# -ge 2 ] || die "--calibration needs a file"; calibration="$2"; shift 2 ;;
    -h|--help) usage 0 ;;
    -*) die "unknown option $1 (one of --shard, --stages, --threads, --calibration)" ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -eq 3 ] || usage 2
preset="$(realpath -m "${positional[0]}")" sequence="$(realpath -m "${positional[1]}")" out="$(realpath -m "${positional[2]}")"
command -v jq >/dev/null || die "jq not found (scripts/install-deps.sh installs it)"

[[ "$shard" =~ ^([0-9]+)/([0-9]+)$ ]] || die "--shard = $shard: expected K/N with 0 <= K < N"
shard_k=$((10#${BASH_REMATCH[1]})) shard_n=$((10#${BASH_REMATCH[2]}))
[ "$shard_n" -ge 1 ] && [ "$shard_k" -lt "$shard_n" ] || die "--shard = $shard: expected K/N with 0 <= K < N"
[ -z "$threads" ] || [[ "$threads" =~ ^[0-9]+$ ]] || die "--threads = $threads: expected a number"

selected=("${all_stages[@]}")
if [ -n "$stages_arg" ]; then
  IFS=, read -r -a selected <<< "$stages_arg"
  for s in "${selected[@]}"; do
    [[ " ${all_stages[*]} " == *" $s "* ]] || die "--stages = $stages_arg: unknown stage '$s' (one of ${all_stages[*]})"
  done
fi
is_selected() { [[ " ${selected[*]} " == *" $1 "* ]]; }

# --- the preset: every key known, every named config file present -------------
[ -f "$preset" ] || die "$preset: preset not found"
jq -e 'type == "object"' "$preset" >/dev/null 2>&1 || die "$preset: not a JSON object"
bad_key="$(jq -r 'keys[] | select(IN("description", "rectify", "disparity", "filter", "grid", "detect", "evaluate") | not)' \
  "$preset" | head -1)"
[ -z "$bad_key" ] || die "$preset: unknown key '$bad_key' (one of description, ${all_stages[*]})"
bad_key="$(jq -r '(.grid // {}) | if type == "object" then keys[] | select(IN("occupancy", "terrain") | not) else "grid" end' \
  "$preset" | head -1)"
[ -z "$bad_key" ] || die "$preset: grid.$bad_key: grid is {\"occupancy\": CONFIG, \"terrain\": CONFIG} (either or both)"
preset_dir="$(dirname "$preset")"
# The config file of a preset key ("filter", "grid.terrain"); "" = the tool's defaults.
stage_config() {
  local key="$1" value
  value="$(jq -r --arg k "$key" 'getpath($k | split(".")) | if . == null then "" elif type == "string" then . else error end' \
    "$preset" 2>/dev/null)" || die "$preset: $key: expected the path of a config file"
  [ -z "$value" ] && return 0
  [[ "$value" == /* ]] || value="$preset_dir/$value"
  [ -f "$value" ] || die "$preset: $key = $value: no such file"
  realpath "$value"
}
declare -A config
for key in rectify disparity filter grid.occupancy grid.terrain detect evaluate; do config[$key]="$(stage_config "$key")"; done
grid_maps=()
for m in occupancy terrain; do jq -e --arg m "$m" '.grid | has($m)' "$preset" >/dev/null 2>&1 && grid_maps+=("$m"); done
[ ${#grid_maps[@]} -gt 0 ] || grid_maps=(occupancy)

# --- the sequence ---------------------------------------------------------------
[ -d "$sequence" ] && sequence="$sequence/manifest.json"
[ -f "$sequence" ] || die "$sequence: sequence manifest not found"
jq -e '.frames | type == "array" and length > 0' "$sequence" >/dev/null 2>&1 \
  || die "$sequence: frames: expected a non-empty list of frames"
seq_dir="$(dirname "$sequence")"
# Rectified when the first left image's sidecar carries a camera model (noctua-rectify and
# noctua-synth write one; raw captures and raw synth rigs do not).
first_left="$(jq -r '.frames[0].left // empty' "$sequence")"
[ -n "$first_left" ] || die "$sequence: frames[0].left missing"
[[ "$first_left" == /* ]] || first_left="$seq_dir/$first_left"
rectified=false
jq -e '.camera | type == "object"' "$first_left.json" >/dev/null 2>&1 && rectified=true
if [ "$rectified" = false ] && [ -z "$calibration" ]; then
  calibration="$(jq -r '.rig.calibration // empty' "$sequence")"
  [ -n "$calibration" ] || die "$sequence: rig.calibration missing: a raw sequence needs one to rectify (or --calibration FILE)"
  [[ "$calibration" == /* ]] || calibration="$seq_dir/$calibration"
fi
[ "$rectified" = true ] || [ -f "$calibration" ] || die "calibration $calibration: no such file"
[ -z "$calibration" ] || calibration="$(realpath "$calibration")"

shard_flags=() shard_tag=""
if [ "$shard_n" -gt 1 ]; then
  shard_flags=(--shard "$shard") shard_tag=".shard-$shard_k-of-$shard_n"
fi
# The manifest every later stage reads, and the --shard it still needs: noctua-rectify
# --shard writes manifest.shard-K-of-N.json listing only its own frames.
if [ "$rectified" = true ]; then
  manifest="$sequence" stage_shard=("${shard_flags[@]}")
else
  manifest="rect/manifest$shard_tag.json" stage_shard=()
fi
# Poses for the maps: a TUM file beside the manifest (scripts/kit-sequence.sh writes
# poses.tum) wins over the manifest's own poses.
grid_poses=()
[ -f "$seq_dir/poses.tum" ] && grid_poses=(--poses "$seq_dir/poses.tum")
has_gt="$(jq '[.frames[] | select(.gt)] | length > 0' "$sequence")"

run_flags=(--progress never)
[ -n "$threads" ] && run_flags+=(--threads "$threads")
common=(--resume "${run_flags[@]}")
# The maps and the tracker integrate every frame, and a tool's --resume compares options,
# not inputs: once this run has recomputed filtered frames they are rebuilt (--overwrite).
# Otherwise a map resumes when up to date and is rebuilt when its options changed
# (noctua-grid refuses a map with other options under --resume alone).
filt_changed=false
recomputed() {  # did stage $1 just redo frames?
  jq -e --arg n "$1" 'any(.[]; .name == $n and .exit_code == 0 and .resumed != .frames)' <<< "$stages_json" >/dev/null
}
whole_sequence_flags() {
  if [ "$filt_changed" = true ]; then printf '%s\n' --overwrite; else printf '%s\n' --resume "$@"; fi
}
with_config() { [ -n "${config[$1]}" ] && printf '%s\n' --config "${config[$1]}"; return 0; }

# --- run.json -------------------------------------------------------------------
mkdir -p "$out/logs"
# From here on the tools' paths inside OUTDIR are relative (see the header); the
# script's own bookkeeping (run.json, logs) keeps absolute ones.
cd "$out"
run_json="$out/run$shard_tag.json"
# Entries of an earlier run stay for the stages this run does not touch (--stages).
stages_json='[]'
[ -f "$run_json" ] && stages_json="$(jq -c '.stages // []' "$run_json" 2>/dev/null || echo '[]')"
write_run_json() {
  local tmp="$out/.noctua-tmp-run.json.$$"
  jq -n --arg preset "$preset" --arg sequence "$sequence" --arg manifest "$manifest" --arg shard "$shard" \
    --argjson rectified "$rectified" --argjson stages "$stages_json" --argjson order "$(printf '%s\n' "${all_stages[@]}" | jq -R . | jq -sc .)" \
    '{preset: $preset, sequence: $sequence, manifest: $manifest, rectified_input: $rectified, shard: $shard,
      stages: ($stages | sort_by([(.name as $n | $order | index($n)), (.step // "")]))}' > "$tmp"
  mv -f "$tmp" "$run_json"
}
# Replaces the entry of (name, step) with $1 (a JSON object) and rewrites run.json.
record() {
  stages_json="$(jq -c --argjson e "$1" 'map(select(.name != $e.name or .step != $e.step)) + [$e]' <<< "$stages_json")"
  write_run_json
}
index_of() { local i; for i in "${!all_stages[@]}"; do [ "${all_stages[$i]}" = "$1" ] && echo $((i + 1)); done; }
note() { echo "[$(index_of "$1")/${#all_stages[@]}] $1${2:+ $2}: $3" >&2; }
skip() {  # stage, step, reason
  note "$1" "$2" "skipped ($3)"
  record "$(jq -nc --arg n "$1" --arg s "$2" --arg r "$3" '{name: $n, step: $s, skipped: $r}')"
}

# Runs one tool: stdout (its JSON summary) to logs/<name>[.step].json, stderr to .log.
# On failure, one line naming the stage, its command and its log; exit with its code.
run_stage() {
  local name="$1" step="$2" summary_file="$3"
  shift 3
  local tag="$name${step:+.$step}$shard_tag"
  local log="$out/logs/$tag.log" summary="$out/logs/$tag.json" started t0 rc=0
  started="$(date -u +%Y-%m-%dT%H:%M:%SZ)" t0=$EPOCHREALTIME
  "$@" > "$summary" 2> "$log" || rc=$?
  local seconds frames resumed
  seconds="$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.3f", b - a }')"
  # Frames: this run's share ("selected" of a shard) from the tool's summary, or the report (evaluate).
  frames="$(jq '.selected // .frames | if type == "array" then length else . end' "${summary_file:-$summary}" 2>/dev/null || echo null)"
  resumed="$(jq '.skipped | if type == "boolean" then (if . then "all" else 0 end) else . end' "$summary" 2>/dev/null || echo null)"
  # A map that is up to date says {"frames": 0, "skipped": true}: its map.json has the count.
  if [ "$resumed" = '"all"' ]; then
    frames="$(jq '.stats.frames // .frames' "$(jq -r .out "$summary")/map.json" 2>/dev/null || echo null)"
  fi
  [ -n "$frames" ] || frames=null
  [ -n "$resumed" ] || resumed=null
  record "$(jq -nc --arg n "$name" --arg s "$step" --arg started "$started" --argjson seconds "$seconds" \
    --argjson frames "$frames" --argjson resumed "$resumed" --argjson rc "$rc" --arg log "$log" --arg summary "$summary" \
    '{name: $n, step: $s, command: $ARGS.positional, started: $started, seconds: $seconds, frames: $frames,
      resumed: $resumed, exit_code: $rc, log: $log, summary: $summary}' --args -- "$@")"
  if [ "$rc" -ne 0 ]; then
    echo "pipeline: stage $name${step:+ $step} failed (exit $rc): $(printf '%q ' "$@")| log: $log" >&2
    exit "$rc"
  fi
  local extra=""
  [ "$resumed" = '"all"' ] && extra=" (resumed)"
  [[ "$resumed" =~ ^[1-9][0-9]*$ ]] && extra=" ($resumed resumed)"
  # The report writes one page, not frames: its line shows the time only.
  local what="$frames frames$extra, "
  [ "$frames" = null ] && what=""
  note "$name" "$step" "$what$seconds s"
}

write_run_json
[ "$shard_n" -gt 1 ] && echo "pipeline: shard $shard: grid and evaluate need the whole sequence and run only with N = 1" >&2

if is_selected rectify; then
  if [ "$rectified" = true ]; then
    skip rectify "" "sequence already rectified: disparity reads $sequence"
  else
    mapfile -t cfg < <(with_config rectify)
    run_stage rectify "" "" "$bin/noctua-rectify" "${cfg[@]}" --manifest "$sequence" --calibration "$calibration" \
      --out rect "${common[@]}" "${shard_flags[@]}"
  fi
fi

if is_selected disparity; then
  mapfile -t cfg < <(with_config disparity)
  run_stage disparity "" "" "$bin/noctua-disparity" "${cfg[@]}" --manifest "$manifest" --out disp \
    "${common[@]}" "${stage_shard[@]}"
  recomputed disparity && filt_changed=true
fi

if is_selected filter; then
  mapfile -t cfg < <(with_config filter)
  run_stage filter "" "" "$bin/noctua-filter" "${cfg[@]}" --input disp --manifest "$manifest" --out filt \
    "${common[@]}" "${stage_shard[@]}"
  recomputed filter && filt_changed=true
fi

if is_selected grid; then
  for m in "${grid_maps[@]}"; do
    if [ "$shard_n" -gt 1 ]; then skip grid "$m" "a map integrates every frame: only with --shard 0/1"; continue; fi
    # The occupancy map is OUTDIR/grid itself; other maps get a subdirectory (both write map.json).
    dir=grid poses=()
    [ "$m" = occupancy ] && poses=("${grid_poses[@]}")
    [ "$m" = occupancy ] || dir="grid/$m"
    mapfile -t cfg < <(with_config "grid.$m")
    mapfile -t flags < <(whole_sequence_flags --overwrite)
    run_stage grid "$m" "" "$bin/noctua-grid" "$m" "${cfg[@]}" --manifest "$manifest" "${poses[@]}" --input filt \
      --out "$dir" "${flags[@]}" "${run_flags[@]}"
  done
fi

if is_selected detect; then
  mapfile -t cfg < <(with_config detect)
  tracking="$("$bin/noctua-detect" "${cfg[@]}" --print-config 2>/dev/null | jq -r '.obstacles' 2>/dev/null || echo true)"
  if [ "$shard_n" -gt 1 ] && [ "$tracking" != false ]; then
    skip detect "" "its obstacle tracking needs the whole sequence: only with --shard 0/1 (or obstacles = false)"
  else
    # Per frame, noctua-detect redoes the frames whose options changed by itself (--resume).
    mapfile -t flags < <(whole_sequence_flags)
    run_stage detect "" "" "$bin/noctua-detect" "${cfg[@]}" --input filt --manifest "$manifest" --out detect \
      "${flags[@]}" "${run_flags[@]}" "${stage_shard[@]}"
  fi
fi

if is_selected evaluate; then
  if [ "$shard_n" -gt 1 ]; then
    skip evaluate "" "scores the whole sequence: only with --shard 0/1"
  else
    mapfile -t cfg < <(with_config evaluate)
    if [ "$has_gt" = true ]; then
      # Evaluate recomputes (seconds for a sequence) rather than resuming: it has no per-frame outputs to skip.
      # The filtered disparity (with what each filter removed) is the run's report.json; the raw one is scored beside it.
      mkdir -p eval
      run_stage evaluate disparity eval/disparity.json "$bin/noctua-evaluate" "${cfg[@]}" --manifest "$manifest" \
        --estimates disp --output eval/disparity.json "${common[@]}"
      run_stage evaluate filter eval/report.json "$bin/noctua-evaluate" "${cfg[@]}" --manifest "$manifest" \
        --estimates filt --removals --error-maps eval/errors --output eval/report.json "${common[@]}"
    else
      skip evaluate "" "no ground truth in $sequence"
    fi
    # The HTML report describes the whole run directory (run.json, sidecars, eval/report.json when there is one),
    # so it comes last.
    mkdir -p eval
    run_stage evaluate report "" "$bin/noctua-evaluate" "${cfg[@]}" --run . --report eval/report.html "${common[@]}"
  fi
fi
echo "pipeline: done: $run_json" >&2
