#!/usr/bin/env bash
# The main job on the bundled default data: installs dependencies, builds, fetches
# the data, then
#  1. scores disparity on Middlebury Aloe (full size, from Debian's opencv-doc) with
#     both OpenCV matchers and Noctua's sad5 and sgm (their configs/accuracy presets)
#     and prints the score tables (the README's table);
#  2. runs the end-to-end pipeline (scripts/pipeline.sh, docs/pipeline.md) with
#     configs/pipelines/lwir.json on noctua-synth's lwir-road (rendered on the first
#     run into runs/default/synth), and with configs/pipelines/kit-0023.json on the
#     real KIT sequence when $NOCTUA_DATA has it;
# and ends by printing where each run's report is.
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
echo "Aloe reports: $out/<matcher>/report.json; previews: $out/<matcher>/disp/*.preview.png; error maps: $out/<matcher>/errors/" >&2

# The bundled sequence: lwir-road's 40 frames, rendered once (--resume finishes an interrupted render).
echo "== lwir-road (noctua-synth) through configs/pipelines/lwir.json" >&2
"$bin/noctua-synth" "$root/datasets/synth/lwir-road.json" --out "$out/synth" --resume > "$out/synth-summary.json"
runs=(lwir-road)
scripts/pipeline.sh configs/pipelines/lwir.json "$out/synth/lwir/manifest.json" "$out/lwir-road"

data="${NOCTUA_DATA:-$root/../shared/datasets}"
if [ -d "$data/sequences/kit-2010_03_09_drive_0023" ]; then
  echo "== KIT 2010_03_09_drive_0023 through configs/pipelines/kit-0023.json" >&2
  scripts/kit-sequence.sh "$out/kit-0023-sequence"
  scripts/pipeline.sh configs/pipelines/kit-0023.json "$out/kit-0023-sequence/manifest.json" "$out/kit-0023"
  runs+=(kit-0023)
else
  echo "run: $data/sequences/kit-2010_03_09_drive_0023 not found (set NOCTUA_DATA): KIT run skipped" >&2
fi

# scripts/pipeline.sh writes the report last (or fails before, under set -e).
for name in "${runs[@]}"; do echo "Report ($name): $out/$name/eval/report.html" >&2; done
