#!/usr/bin/env bash
# The main job: builds ibatm if needed, renders the five panels of the paper's Figure 1
# (A dvr, B max_intensity, C max_gradient, D mip, E mgmp) of the built-in head phantom
# into results/fig1_phantom/ with a captioned montage, and measures the caption's claim
# (the contrast of the air cavities' outline in each panel, against the phantom's labels)
# and the panels' aliasing (step 0.5 against 1/8, the phantom at 128³ against 256³).
# results/fig1_phantom/README.md gets the tables.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/ibatm ] || bash scripts/build.sh
out=results/fig1_phantom
for experiment in panels step size; do
  build/ibatm run "configs/demo/fig1_$experiment.yaml" --out "$out" "$@"
done
cp "$out/panels/montage.png" "$out/montage.png"
/usr/bin/python3 experiments/claims/fig1_table.py "$out" > "$out/README.md"
cat "$out/README.md"
echo "montage: $out/montage.png"
