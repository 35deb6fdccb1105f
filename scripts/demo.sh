#!/usr/bin/env bash
# The main job on bundled data: installs what is missing, builds, then
#   1. renders published PPTBF structures (field + binary structure) to out/;
#   2. makes a semi-procedural gravel texture from the bundled CC0 photo
#      tests/data/exemplars/cc0/gravel.png: its binary structure (spt structure make: Otsu,
#      the bright stones as foreground, cleaned with radius 1), then `spt synth` fills the
#      published piles/pebbles structure with the photo's details → out/gravel/albedo.png
#      (512x512) + coords.exr, structure.png, band.png, recipe.json.
# The pebbles are about 4x the size of the photo's stones at the default scale
# (400 / exemplar width = 0.78 world units per pixel), so --scale 3 matches the feature size;
# --threshold 0.63 matches the photo's foreground fraction.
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
"$SPT" structure make --exemplar tests/data/exemplars/cc0/gravel.png --foreground bright --clean 1 \
  --out out/gravel_structure.png
"$SPT" synth --exemplar tests/data/exemplars/cc0/gravel.png --structure out/gravel_structure.png \
  --preset piles/pebbles_seg_scrop --scale 3 --threshold 0.63 --size 512x512 --out out/gravel
echo "wrote out/gravel/albedo.png (and coords.exr, structure.png, band.png, recipe.json)"
# Every shader variant the 147 published files use, compiled once per machine in the background
# (a few minutes on 2 cores; until then a file renders with the general shader, 3-4x slower).
nohup nice -n 10 "$SPT" -q presets warm > /dev/null 2>&1 &
echo "compiling the shader variants of the 147 published files in the background (spt presets warm, pid $!)"
