#!/usr/bin/env bash
# The KIT / Karlsruhe sequence 2010_03_09_drive_0023 (112 rectified 1344x372 pairs
# with INS poses) as a Noctua sequence: OUT_DIR/manifest.json, the pairs linked into
# OUT_DIR/rect/{left,right}/ with the camera-model sidecar noctua-rectify would
# write, and OUT_DIR/poses.tum (noctua-grid ins-to-tum). scripts/pipeline.sh reads
# it as it is (a poses.tum beside the manifest gives the maps their poses), and
# scripts/kit-costmap.sh builds on it. Reads the sequence in place from
# $NOCTUA_DATA (default ../shared/datasets).
# Usage: scripts/kit-sequence.sh OUT_DIR [BUILD_DIR]   (BUILD_DIR default build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
[ $# -ge 1 ] || { echo "usage: scripts/kit-sequence.sh OUT_DIR [BUILD_DIR]" >&2; exit 2; }
out="$1"
bin="${2:-$root/build}/tools"
data="${NOCTUA_DATA:-$root/../shared/datasets}"
seq="$data/sequences/kit-2010_03_09_drive_0023/2010_03_09_drive_0023_Images"
[ -f "$seq/insdata.txt" ] || { echo "kit-sequence: $seq/insdata.txt not found (set NOCTUA_DATA)" >&2; exit 2; }
mkdir -p "$out/rect/left" "$out/rect/right"

# Camera model of the rectified images (calib.txt, P1_roi / P2_roi): f = 645.2401,
# cx = 635.9587, cy = 194.1291, baseline = 368.2632 / f = 0.5707 m.
camera='{"camera": {"width": 1344, "height": 372, "fx": 645.2401, "fy": 645.2401, "cx": 635.9587, "cy": 194.1291, "baseline_m": 0.570738, "doffs": 0, "level": 0}, "source": "kit calib.txt P1_roi/P2_roi"}'

# 1. The manifest: frame i = I1/I2_<i> and line i of insdata.txt (its time
# stamp, ns, is the frame's t). The shared folder is read-only to us, so the
# images are linked into OUT_DIR/rect with the sidecar (camera block) that
# noctua-rectify would have written beside a rectified image. Written to a
# temporary sibling and renamed, as the tools write their outputs.
{
  printf '{"version": 1, "note": "KIT 2010_03_09_drive_0023 via scripts/kit-sequence.sh", "frames": [\n'
  i=0
  while read -r ns _; do
    id=$(printf '%06d' "$i")
    for side in left:I1 right:I2; do
      dir="${side%%:*}" cam="${side#*:}"
      ln -sfn "$seq/${cam}_$id.png" "$out/rect/$dir/$id.png"
      printf '%s\n' "$camera" > "$out/rect/$dir/$id.png.json"
    done
    [ "$i" -gt 0 ] && printf ',\n'
    printf '  {"id": "%s", "t": %s.%s, "left": "rect/left/%s.png", "right": "rect/right/%s.png"}' \
      "$id" "${ns:0:${#ns}-9}" "${ns: -9}" "$id" "$id"
    i=$((i + 1))
  done < "$seq/insdata.txt"
  printf '\n]}\n'
} > "$out/.noctua-tmp-manifest.json"
mv -f "$out/.noctua-tmp-manifest.json" "$out/manifest.json"

# 2. Poses. The INS yaw column is the heading up to frame 96 and jumps by
# +118 degrees from frame 97 on (and the second angle column is no pitch), so
# heading and pitch come from the direction of travel (docs/noctua-grid.md).
# Mount: the camera 1.58 m above the road (the INS position taken as the point
# on the road below it) and pitched 5.2 degrees down from it: a plane fitted to
# the road 5-15 m ahead in the point clouds of frames 10, 60 and 100 gives
# 1.576 / 1.573 / 1.588 m and 5.35 / 5.10 / 5.15 degrees (docs/noctua-grid.md).
# Its forward/lateral offset from the INS is unknown and left 0.
"$bin/noctua-grid" ins-to-tum "$seq/insdata.txt" --out "$out/poses.tum" --overwrite \
  --set ins.attitude=travel --set ins.mount_z_m=1.58 --set ins.mount_pitch_deg=5.2 > "$out/poses-summary.json"
echo "kit-sequence: $out/manifest.json, $out/poses.tum" >&2
