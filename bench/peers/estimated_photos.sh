#!/usr/bin/env bash
# The photo-to-texture path (issue 16) against the peer on the same photo: for each CC0 photo,
# `spt synth --estimate` (structure made from the photo, parameters estimated, synthesized), then
# Embark's texture-synthesis 0.8.3 in guided mode with the same guides — the photo's structure as
# the example guide, spt's target structure (DIR/structure.png) as the target guide — and both
# coordinate maps scored by `spt bench synth --score-coords --score-recipe` (same target, same
# metrics).
#   bench/peers/estimated_photos.sh [SIZE] [PHOTO...]     (default 512; brick grass gravel)
# Outputs: out/photos/NAME/ (spt synth's files), out/photos/NAME/peer.{png,xform},
# out/photos/NAME/{spt,peer}_score.json and out/photos/summary.tsv.
set -euo pipefail
cd "$(dirname "$0")/../.."
SIZE=${1:-512}
shift || true
PHOTOS=${*:-brick grass gravel}
SPT=./${SPT_BUILD_DIR:-build}/app/spt
TS=.cache/peers/texture-synthesis/bin/texture-synthesis
if [ ! -x "$TS" ]; then
  echo "installing texture-synthesis-cli 0.8.3 into .cache/peers/texture-synthesis (a few minutes)" >&2
  cargo install --locked texture-synthesis-cli --version 0.8.3 --root .cache/peers/texture-synthesis
fi
mkdir -p out/photos
summary=out/photos/summary.tsv
printf 'photo\ttool\tadherence\tenergy_ratio\tlargest_verbatim\tcolour_emd\tborder\tduplicates\tseconds\n' > "$summary"
score() {  # name tool coords seconds
  "$SPT" -q bench synth --score-coords "$3" --score-recipe "out/photos/$1/recipe.json" --json "out/photos/$1/$2_score.json" > /dev/null
  python3 - "$1" "$2" "out/photos/$1/$2_score.json" "$4" >> "$summary" <<'PY'
import json, sys
q = json.load(open(sys.argv[3]))["score"]
print("\t".join([sys.argv[1], sys.argv[2]] + ["%.4f" % q[k] for k in
      ("structure_adherence", "patch_energy_ratio", "largest_verbatim", "colour_emd", "border_share", "duplicate_share")] + [sys.argv[4]]))
PY
}
for name in $PHOTOS; do
  d=out/photos/$name
  t0=$(date +%s.%N)
  "$SPT" -q synth --exemplar "tests/data/exemplars/cc0/$name.png" --estimate --size "${SIZE}x${SIZE}" --out "$d"
  t1=$(date +%s.%N)
  "$TS" --out-size "${SIZE}x${SIZE}" --seed 1 --out "$d/peer.png" \
    generate --target-guide "$d/structure.png" --guides "$d/exemplar_structure.png" \
    --save-transform "$d/peer.xform" -- "tests/data/exemplars/cc0/$name.png"
  t2=$(date +%s.%N)
  score "$name" spt "$d/coords.exr" "$(python3 -c "print(f'{$t1-$t0:.1f}')")"
  score "$name" peer "$d/peer.xform" "$(python3 -c "print(f'{$t2-$t1:.1f}')")"
done
column -t "$summary"
