#!/usr/bin/env bash
# docs/synth_side_by_side.png: per case (asphalt, cells), the exemplar, its structure, the target
# structure, spt synth and the peer (texture-synthesis guided), each output cut to the exemplar's
# size from the top-left of the 1024² window at origin 0,0 (the bench's), at the exemplar's scale.
# Needs bench/peers/texture_synthesis.sh NAME 1024 to have run for both cases (out/peer/NAME/).
set -euo pipefail
cd "$(dirname "$0")/../.."
SPT=./${SPT_BUILD_DIR:-build}/app/spt
rows=()
for n in asphalt cells; do
  E=tests/data/exemplars/$n
  [ -f "out/peer/$n/peer.png" ] || { echo "out/peer/$n/peer.png missing: run bench/peers/texture_synthesis.sh $n 1024" >&2; exit 2; }
  "$SPT" -q synth --exemplar "$E/exemplar.png" --structure "$E/structure.png" --params "$E/pptbf_params.txt" \
    --size 1024x1024 --out "out/peer/$n/spt"
  W=$(python3 -c "import struct; f=open('$E/exemplar.png','rb'); f.read(16); print(struct.unpack('>I', f.read(4))[0])")
  C="${W}x${W}+0+0"
  oiiotool "$E/exemplar.png" --ch R,G,B "$E/structure.png" --ch R,G,B "out/peer/$n/spt/structure.png" --ch 0,0,0 --cut "$C" \
    "out/peer/$n/spt/albedo.png" --ch R,G,B --cut "$C" "out/peer/$n/peer.png" --ch R,G,B --cut "$C" \
    --mosaic:pad=6 5x1 --resize 1500x0 -o "out/peer/$n/row.png"
  rows+=("out/peer/$n/row.png")
done
oiiotool "${rows[@]}" --mosaic:pad=6 1x2 -o docs/synth_side_by_side.png
echo "wrote docs/synth_side_by_side.png" >&2
