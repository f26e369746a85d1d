# shellcheck shell=bash
# Shared by scripts/fanout/parallel.sh and scripts/slurm/*: which runner each job
# calls, which stages shard over frames, and the sequence table. Sourced, not run.

# The per-sequence runner, called as
#   RUNNER PRESET SEQUENCE OUTDIR [--shard K/N] [--stages a,b] [--threads N].
# scripts/pipeline.sh; NOCTUA_PIPELINE overrides it (another runner with the same
# calling convention and run layout).
NOCTUA_PIPELINE="${NOCTUA_PIPELINE:-$NOCTUA_ROOT/scripts/pipeline.sh}"
# Stages that work frame by frame (any frame subset, so --shard K/N splits them) and
# the stages that need the whole sequence (the map, tracks, the report), run once
# all shards are done. A filter chain with "temporal" reads earlier frames' disparity:
# move filter to the finish stages for such a preset (docs/fanout.md).
NOCTUA_SHARD_STAGES="${NOCTUA_SHARD_STAGES:-rectify,disparity,filter}"
NOCTUA_FINISH_STAGES="${NOCTUA_FINISH_STAGES:-grid,detect,evaluate}"

fanout_die() { echo "$(basename "$0"): $*" >&2; exit 2; }

# Reads sequences into the table file $1, one "NAME<TAB>MANIFEST" line each, from the
# remaining arguments: SEQUENCE (a manifest or its directory), NAME=SEQUENCE, or
# @LISTFILE (one such word per line; blank and # lines skipped). NAME defaults to the
# directory holding the manifest; names must be unique (they are the output directories).
fanout_table() {
  local table="$1" word line
  shift
  local words=()
  for word in "$@"; do
    if [[ "$word" == @* ]]; then
      [ -f "${word#@}" ] || fanout_die "${word#@}: sequence list not found"
      while IFS= read -r line || [ -n "$line" ]; do
        line="${line%%#*}"
        line="${line#"${line%%[![:space:]]*}"}" line="${line%"${line##*[![:space:]]}"}"  # trim
        [ -n "$line" ] && words+=("$line")
      done < "${word#@}"
    else
      words+=("$word")
    fi
  done
  [ ${#words[@]} -gt 0 ] || fanout_die "no sequences given"
  : > "$table"
  local name seq
  for word in "${words[@]}"; do
    if [[ "$word" == *=* ]]; then name="${word%%=*}" seq="${word#*=}"; else name="" seq="$word"; fi
    [ -d "$seq" ] && seq="$seq/manifest.json"
    [ -f "$seq" ] || fanout_die "$seq: sequence manifest not found"
    seq="$(realpath "$seq")"
    [ -n "$name" ] || name="$(basename "$(dirname "$seq")")"
    [[ "$name" =~ ^[A-Za-z0-9._-]+$ ]] || fanout_die "$word: sequence name '$name' must be [A-Za-z0-9._-]+"
    if cut -f1 "$table" | grep -qxF "$name"; then
      fanout_die "$word: sequence name '$name' is used twice (write NAME=SEQUENCE)"
    fi
    printf '%s\t%s\n' "$name" "$seq" >> "$table"
  done
}
