#!/usr/bin/env bash
# Accuracy table: every matcher over the 20 ground-truth pairs of
# $NOCTUA_DATA/manifest.json, scored by noctua-evaluate (rows per dataset family,
# including KITTI D1 on the three KITTI frames, and the mean).
# Usage: scripts/accuracy.sh [BUILD_DIR]   (outputs in runs/accuracy/)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build}/tools"
data="${NOCTUA_DATA:-$root/../shared/datasets}"
manifest="$data/manifest.json"
[ -f "$manifest" ] || { echo "accuracy: $manifest not found (set NOCTUA_DATA)" >&2; exit 2; }
out="$root/runs/accuracy"
# name:config — OpenCV matchers with the published reference configuration.
printf "%-32s %8s %8s %8s %8s %8s %8s %8s %8s\n" matcher/family bad-1 bad-2 bad-4 invalid totbad-2 avgerr D1-all density
runs="opencv-bm:configs/opencv-reference.json opencv-sgbm:configs/opencv-reference.json"
for cfg in "$root"/configs/accuracy/*.json; do runs="$runs $(basename "$cfg" .json):configs/accuracy/$(basename "$cfg")"; done
for r in $runs; do
  name="${r%%:*}" cfg="${r#*:}"
  matcher_flag=()
  case "$name" in opencv-*) matcher_flag=(--matcher "$name") ;; esac
  "$bin/noctua-disparity" --config "$root/$cfg" "${matcher_flag[@]}" --manifest "$manifest" \
    --out "$out/$name" --resume --progress never > /dev/null
  "$bin/noctua-evaluate" --manifest "$manifest" --estimates "$out/$name" --label "$name" \
    --output "$out/$name.json" 2>&1 | grep -E "^$name " || true
done
