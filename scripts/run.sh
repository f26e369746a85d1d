#!/usr/bin/env bash
# The main job on the bundled default data: installs dependencies, builds, fetches
# the data, computes disparity on Middlebury Aloe (full size, from Debian's
# opencv-doc) with both OpenCV matchers and Noctua's sad5 and sgm (their
# configs/accuracy presets), scores them and prints the score tables.
# Outputs go to runs/default/ (git-ignored); a rerun resumes.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
scripts/install-deps.sh
scripts/build.sh build
datasets/fetch.sh

bin="$root/build/tools"
out="$root/runs/default"
manifest="$root/datasets/manifests/aloe.json"
for matcher in opencv-bm opencv-sgbm sad5 sgm; do
  echo "== $matcher on Aloe" >&2
  mkdir -p "$out/$matcher"
  config=()
  [ -f "$root/configs/accuracy/$matcher.json" ] && config=(--config "$root/configs/accuracy/$matcher.json")
  "$bin/noctua-disparity" "${config[@]}" --manifest "$manifest" --matcher "$matcher" --out "$out/$matcher/disp" \
    --preview --resume > "$out/$matcher/disparity-summary.json"
  "$bin/noctua-evaluate" --manifest "$manifest" --estimates "$out/$matcher/disp" \
    --error-maps "$out/$matcher/errors" --output "$out/$matcher/report.json"
done
echo "Reports: $out/<matcher>/report.json; previews: $out/<matcher>/disp/*.preview.png; error maps: $out/<matcher>/errors/" >&2
