#!/usr/bin/env bash
# docs/smears_asphalt.png and docs/smears_gravel.png: 2× crops of `spt synth` before and after
# issue 13 (coordinates kept in each level's valid region). "Before" is the same run replayed from
# its recipe with synthesis.valid_region = 0 and the pass schedule and sign weights of then, which
# is how a recipe from before reruns (clamped
# coordinates: border pixels repeated along rows and columns), so one binary makes both.
#   bench/smears/crops.sh        (after scripts/build.sh; writes out/smears/ and docs/)
set -euo pipefail
cd "$(dirname "$0")/../.."
SPT=./${SPT_BUILD_DIR:-build}/app/spt
O=out/smears
mkdir -p "$O"
E=tests/data/exemplars
"$SPT" -q synth --exemplar "$E/asphalt/exemplar.png" --structure "$E/asphalt/structure.png" \
  --preset cells/cracked_asphalt_160796_seg_scrop --size 768x512 --seed 1 --out "$O/asphalt"
"$SPT" -q structure make --exemplar "$E/cc0/gravel.png" --foreground bright --clean 1 --out "$O/gravel_structure.png"
"$SPT" -q synth --exemplar "$E/cc0/gravel.png" --structure "$O/gravel_structure.png" \
  --preset piles/pebbles_seg_scrop --scale 3 --threshold 0.63 --size 512x512 --out "$O/gravel"
for n in asphalt gravel; do
  python3 - "$O/$n/recipe.json" "$O/${n}_before.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
r["synthesis"]["valid_region"] = 0
# and the synthesis settings of then (issue 13 item 4 changed them since)
r["synthesis"]["passes"] = [1, 2]
r["synthesis"]["sign_weight"] = 16.0
r["synthesis"]["sign_weight_finest"] = -1.0
json.dump(r, open(sys.argv[2], "w"), indent=2)
PY
  "$SPT" -q synth --recipe "$O/${n}_before.json" --out "$O/${n}_before"
  # 192×128 from the middle, 2× nearest: before | after. Grey exemplars (PNG colour type 0/4) as grey.
  CH=$(python3 -c "f=open('$O/$n/albedo.png','rb'); f.read(25); print('0,0,0' if f.read(1)[0] in (0, 4) else 'R,G,B')")
  oiiotool "$O/${n}_before/albedo.png" --ch "$CH" --cut 192x128+160+160 --resize:filter=box 384x256 \
    "$O/$n/albedo.png" --ch "$CH" --cut 192x128+160+160 --resize:filter=box 384x256 \
    --mosaic:pad=8 2x1 -o "docs/smears_$n.png"
  echo "wrote docs/smears_$n.png (left: before, right: after)" >&2
done
