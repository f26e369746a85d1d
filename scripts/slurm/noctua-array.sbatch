#!/usr/bin/env bash
# One Slurm array task of a fan-out submitted by scripts/slurm/submit.sh (not
# meant to be sbatch'ed by hand). Arguments: PHASE OUTROOT, with PHASE
#   all:    task i runs every stage of sequence i;
#   shard:  task i runs the frame-wise stages of sequence i / N as shard (i % N)/N;
#   finish: task i runs the whole-sequence stages of sequence i.
# N, the preset and the runner come from OUTROOT/.fanout/submit.env, the sequences
# from OUTROOT/.fanout/sequences.tsv (line i+1). A failed task can be rerun alone
# (sbatch --array=<i> ...): every stage resumes.
#SBATCH --job-name=noctua
set -euo pipefail
phase="${1:?phase}" outroot="${2:?outroot}"
# shellcheck source=/dev/null
source "$outroot/.fanout/submit.env"  # NOCTUA_ROOT, preset, shards
export NOCTUA_ROOT
source "$NOCTUA_ROOT/scripts/fanout/common.sh"
i="${SLURM_ARRAY_TASK_ID:?not a Slurm array task}"
# The task's CPUs, not the node's: tools default to every core they see.
threads=()
[ -n "${SLURM_CPUS_PER_TASK:-}" ] && threads=(--threads "$SLURM_CPUS_PER_TASK")
case "$phase" in
  all|finish) seq_index="$i" ;;
  shard) seq_index=$((i / shards)) shard="$((i % shards))/$shards" ;;
  *) echo "noctua-array: unknown phase $phase" >&2; exit 2 ;;
esac
line="$(sed -n "$((seq_index + 1))p" "$outroot/.fanout/sequences.tsv")"
[ -n "$line" ] || { echo "noctua-array: task $i: no sequence $seq_index" >&2; exit 2; }
name="${line%%$'\t'*}" manifest="${line#*$'\t'}"
echo "noctua-array: task $i ($phase) on $(hostname): $name" >&2
case "$phase" in
  all) exec "$NOCTUA_PIPELINE" "$preset" "$manifest" "$outroot/$name" "${threads[@]}" ;;
  shard) exec "$NOCTUA_PIPELINE" "$preset" "$manifest" "$outroot/$name" --shard "$shard" \
    --stages "$NOCTUA_SHARD_STAGES" "${threads[@]}" ;;
  finish) exec "$NOCTUA_PIPELINE" "$preset" "$manifest" "$outroot/$name" --stages "$NOCTUA_FINISH_STAGES" "${threads[@]}" ;;
esac
