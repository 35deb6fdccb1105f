#!/usr/bin/env bash
# The main job on bundled data: installs what is missing, builds, and renders published PPTBF
# structures (field + binary structure) to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p out
SPT=./${SPT_BUILD_DIR:-build}/app/spt
for preset in cells/stones_seg_scrop grains/whiteash_seg_scrop lines/phasor_seg_scrop \
              dots/TexturesCom_MetalRivets0059_1_S_seg_scrop; do
  name=$(basename "$preset")
  "$SPT" render --preset "$preset" --size 400x400 --field "out/${name}_field.png" --binary "out/${name}_binary.png"
  echo "wrote out/${name}_field.png out/${name}_binary.png"
done
