#!/usr/bin/env bash
# The KIT / Karlsruhe sequence 2010_03_09_drive_0023 (112 rectified 1344x372
# pairs with INS poses) to an occupancy costmap (issue 7): INS poses -> TUM
# (noctua-grid ins-to-tum), disparity (configs/zed-sgbm.json: 8-path census
# SGM), noctua-filter's default chain, noctua-grid occupancy with --poses.
# Reads the sequence in place from $NOCTUA_DATA (default ../shared/datasets).
# Usage: scripts/kit-costmap.sh [OUT_DIR] [BUILD_DIR]   (default runs/kit-0023, build)
# Result: OUT_DIR/grid/costmap.png (+ .yaml, map.json); a rerun resumes the
# disparity and filter stages.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/runs/kit-0023}"
bin="${2:-$root/build}/tools"
data="${NOCTUA_DATA:-$root/../shared/datasets}"
seq="$data/sequences/kit-2010_03_09_drive_0023/2010_03_09_drive_0023_Images"
[ -f "$seq/insdata.txt" ] || { echo "kit-costmap: $seq/insdata.txt not found (set NOCTUA_DATA)" >&2; exit 2; }
mkdir -p "$out/rect/left" "$out/rect/right"

# Camera model of the rectified images (calib.txt, P1_roi / P2_roi): f = 645.2401,
# cx = 635.9587, cy = 194.1291, baseline = 368.2632 / f = 0.5707 m.
camera='{"camera": {"width": 1344, "height": 372, "fx": 645.2401, "fy": 645.2401, "cx": 635.9587, "cy": 194.1291, "baseline_m": 0.570738, "doffs": 0, "level": 0}, "source": "kit calib.txt P1_roi/P2_roi"}'

# 1. The manifest: frame i = I1/I2_<i> and line i of insdata.txt (its time
# stamp, ns, is the frame's t). The shared folder is read-only to us, so the
# images are linked into OUT_DIR/rect with the sidecar (camera block) that
# noctua-rectify would have written beside a rectified image.
{
  printf '{"version": 1, "note": "KIT 2010_03_09_drive_0023 via scripts/kit-costmap.sh", "frames": [\n'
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
} > "$out/manifest.json"

# 2. Poses. The INS yaw column is the heading up to frame 96 and jumps by
# +118 degrees from frame 97 on (and the second angle column is no pitch), so
# heading and pitch come from the direction of travel (docs/noctua-grid.md).
# Mount: the camera 1.58 m above the road (the INS position taken as the point
# on the road below it) and pitched 5.2 degrees down from it: a plane fitted to
# the road 5-15 m ahead in the point clouds of frames 10, 60 and 100 gives
# 1.576 / 1.573 / 1.588 m and 5.35 / 5.10 / 5.15 degrees (docs/noctua-grid.md).
# Its forward/lateral offset from the INS is unknown and left 0.
cam_h=1.58
"$bin/noctua-grid" ins-to-tum "$seq/insdata.txt" --out "$out/poses.tum" --overwrite \
  --set ins.attitude=travel --set ins.mount_z_m=$cam_h --set ins.mount_pitch_deg=5.2 > "$out/poses-summary.json"

# 3. Disparity and 4. the default filter chain.
"$bin/noctua-disparity" --config "$root/configs/zed-sgbm.json" --manifest "$out/manifest.json" --out "$out/disp" \
  --set depth=false --resume > "$out/disparity-summary.json"
"$bin/noctua-filter" --input "$out/disp" --manifest "$out/manifest.json" --out "$out/filt" --resume \
  > "$out/filter-summary.json"

# 5. The band's ground plane: least squares z = a + b x + c y through the
# points cam_h below the camera positions (the road climbs 0.6 m and falls
# 0.1 m again over the run: a band fixed in map z would cut into it).
read -r gz gx gy < <(awk -v h=$cam_h '!/^#/ {
    x = $2; y = $3; z = $4 - h; n++; sx += x; sy += y; sz += z; sxx += x*x; syy += y*y; sxy += x*y; sxz += x*z; syz += y*z }
  END {
    # Cramer on the normal equations [n sx sy; sx sxx sxy; sy sxy syy] [a b c] = [sz sxz syz].
    d = n*(sxx*syy - sxy*sxy) - sx*(sx*syy - sxy*sy) + sy*(sx*sxy - sxx*sy)
    a = (sz*(sxx*syy - sxy*sxy) - sx*(sxz*syy - sxy*syz) + sy*(sxz*sxy - sxx*syz)) / d
    b = (n*(sxz*syy - syz*sxy) - sz*(sx*syy - sxy*sy) + sy*(sx*syz - sxz*sy)) / d
    c = (n*(sxx*syz - sxy*sxz) - sx*(sx*syz - sxz*sy) + sz*(sx*sxy - sxx*sy)) / d
    printf "%.6f %.6f %.6f\n", a, b, c }' "$out/poses.tum")

# 6. The map: the box covers the run (east 76 m, then south 27 m) and 20 m of
# view beyond it; the band is 0.3..2.0 m above the road plane (curbs and the
# road's own roughness stay out, cars, walls, fences and hedges are in).
"$bin/noctua-grid" occupancy --manifest "$out/manifest.json" --input "$out/filt" --poses "$out/poses.tum" \
  --out "$out/grid" --overwrite \
  --set occupancy.x_min=-5 --set occupancy.x_max=100 --set occupancy.y_min=-50 --set occupancy.y_max=15 \
  --set occupancy.z_min=-2 --set occupancy.z_max=3 \
  --set projection.z_min=0.3 --set projection.z_max=2.0 \
  --set projection.ground_z_m="$gz" --set projection.ground_slope_x="$gx" --set projection.ground_slope_y="$gy" \
  > "$out/grid-summary.json"
echo "kit-costmap: $out/grid/costmap.png (ground plane z = $gz + $gx x + $gy y)" >&2
