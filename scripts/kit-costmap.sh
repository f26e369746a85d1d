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

# 1. The manifest, the linked pairs and 2. the poses (camera 1.58 m above the road).
"$root/scripts/kit-sequence.sh" "$out" "${2:-$root/build}"
cam_h=1.58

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
