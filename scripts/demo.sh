#!/usr/bin/env bash
# The main job on bundled data: installs what is missing, builds, then
#   1. renders published PPTBF structures (field + binary structure) to out/;
#   2. makes a semi-procedural gravel texture from nothing but the bundled CC0 photo
#      tests/data/exemplars/cc0/gravel.png: `spt synth --estimate` makes its binary structure
#      (as `spt structure make` does), estimates the PPTBF parameters, scale and threshold of that
#      structure from the shipped structure database (spt estimate: query + refinement, about
#      30 s), then fills the estimated structure with the photo's details → out/gravel/albedo.png
#      (512x512) + the estimate (params.txt, estimate.json, comparison.png) and the synthesis'
#      coords.exr, structure.png, band.png, recipe.json (re-run it with --recipe).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p out
SPT=./${SPT_BUILD_DIR:-build}/app/spt
# The general PPTBF shader and the cache pre-passes, compiled once per machine (seconds): any
# published file then renders at once, with its own specialized shaders compiled below.
"$SPT" presets warm --shared-only
for preset in cells/stones_seg_scrop grains/whiteash_seg_scrop lines/phasor_seg_scrop \
              dots/TexturesCom_MetalRivets0059_1_S_seg_scrop; do
  name=$(basename "$preset")
  "$SPT" render --preset "$preset" --size 400x400 --field "out/${name}_field.png" --binary "out/${name}_binary.png"
  echo "wrote out/${name}_field.png out/${name}_binary.png"
done
"$SPT" synth --exemplar tests/data/exemplars/cc0/gravel.png --estimate --size 512x512 --out out/gravel
echo "wrote out/gravel/albedo.png (and params.txt, estimate.json, comparison.png, coords.exr, structure.png, band.png, recipe.json)"
# Every shader variant the 147 published files use, compiled once per machine in the background
# (a few minutes on 2 cores; until then a file renders with the general shader, 3-4x slower).
nohup nice -n 10 "$SPT" -q presets warm > /dev/null 2>&1 &
echo "compiling the shader variants of the 147 published files in the background (spt presets warm, pid $!)"
