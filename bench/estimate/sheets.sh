#!/usr/bin/env bash
# The pictures of docs/estimator.md §9, from the outputs of bench/estimate/run.sh (OUT) and
# bench/peers/estimated_photos.sh (out/photos):
#   docs/estimator_sheet.png:  per row exemplar structure | the authors' fit at its natural scale |
#                              spt estimate (asphalt, cells), then the ihc photo's structure | - | estimate;
#   docs/estimator_photos.png: per CC0 photo: photo | its structure (spt structure make) |
#                              estimated structure (the synthesis target) | spt synth --estimate | the peer.
# Every panel 256x256 (resized), grey images shown grey.
set -euo pipefail
cd "$(dirname "$0")/../.."
SPT=${SPT:-build/app/spt}
OUT=${1:-out/estimate-bench}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
rgb() {  # in out: any image → 256x256 RGB
  local ch
  ch=$(oiiotool --info -v "$1" | awk '/channel list/ {print NF - 2}')
  if [ "${ch:-3}" -lt 3 ]; then oiiotool "$1" --ch 0,0,0 --resize 256x256 -o "$2"; else oiiotool "$1" --ch 0,1,2 --resize 256x256 -o "$2"; fi
}
panels=()
for name in asphalt cells; do
  d=tests/data/exemplars/$name
  read -r w h < <(python3 -c "import struct; f = open('$d/structure.png', 'rb'); f.read(16); print(*struct.unpack('>II', f.read(8)))")
  "$SPT" -q render --params "$d/pptbf_params.txt" --size "${w}x${h}" --scale "$(python3 -c "print(400/$w)")" --binary "$T/$name-authors.png"
  rgb "$d/structure.png" "$T/$name-1.png"; rgb "$T/$name-authors.png" "$T/$name-2.png"; rgb "$OUT/$name/structure.png" "$T/$name-3.png"
  panels+=("$T/$name-1.png" "$T/$name-2.png" "$T/$name-3.png")
done
rgb "$OUT/inputs/ihc_exemplar.png" "$T/ihc-1.png"; oiiotool --pattern constant:color=0.5,0.5,0.5 256x256 3 -o "$T/ihc-2.png"
rgb "$OUT/ihc_exemplar/structure.png" "$T/ihc-3.png"
panels+=("$T/ihc-1.png" "$T/ihc-2.png" "$T/ihc-3.png")
oiiotool "${panels[@]}" --mosaic:pad=6 3x3 -o docs/estimator_sheet.png
panels=()
for name in brick grass gravel; do
  d=out/photos/$name
  rgb "tests/data/exemplars/cc0/$name.png" "$T/$name-1.png"; rgb "$d/exemplar_structure.png" "$T/$name-2.png"
  rgb "$d/structure.png" "$T/$name-3.png"; rgb "$d/albedo.png" "$T/$name-4.png"; rgb "$d/peer.png" "$T/$name-5.png"
  panels+=("$T/$name-1.png" "$T/$name-2.png" "$T/$name-3.png" "$T/$name-4.png" "$T/$name-5.png")
done
oiiotool "${panels[@]}" --mosaic:pad=6 5x3 -o docs/estimator_photos.png
echo "wrote docs/estimator_sheet.png docs/estimator_photos.png"
