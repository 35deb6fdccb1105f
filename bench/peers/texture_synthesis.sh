#!/usr/bin/env bash
# Peer: Embark's texture-synthesis 0.8.3 (guided mode) on the same inputs as `spt synth`.
#
#   bench/peers/texture_synthesis.sh NAME [SIZE]      NAME = asphalt | cells (tests/data/exemplars/NAME)
#
# The exemplar's structure image is the example guide, the PPTBF binary of the same window that
# `spt synth` uses (spt render --binary, same scale) is the target guide; --save-transform keeps the
# peer's coordinate map, which `spt bench synth --score-coords` scores with the same metrics as spt.
# Installs texture-synthesis-cli 0.8.3 into .cache/peers/texture-synthesis (cargo install --locked) if missing.
# Outputs: out/peer/NAME/{target.png,peer.png,peer.xform,score.json} (peer.xform: the peer's own
# transform format, u32 magic 0x12340001, w, h, maps, per map w h, then x y map per pixel; read by
# --score-coords).
set -euo pipefail
cd "$(dirname "$0")/../.."
NAME=${1:-asphalt}
SIZE=${2:-1024}
SPT=./${SPT_BUILD_DIR:-build}/app/spt
ROOT=.cache/peers/texture-synthesis   # ignored by git
TS=$ROOT/bin/texture-synthesis
if [ ! -x "$TS" ]; then
  echo "installing texture-synthesis-cli 0.8.3 into $ROOT (a few minutes)" >&2
  cargo install --locked texture-synthesis-cli --version 0.8.3 --root "$ROOT"
fi
DATA=tests/data/exemplars/$NAME
OUT=out/peer/$NAME
mkdir -p "$OUT"
EXW=$(python3 -c "import struct,sys; f=open('$DATA/exemplar.png','rb'); f.read(16); print(struct.unpack('>I', f.read(4))[0])")
SCALE=$(python3 -c "print(round(400.0/$EXW*512)/512)")   # spt synth's default scale
# The target structure: the thresholded PPTBF of the output window, as spt synth uses it.
"$SPT" -q render --params "$DATA/pptbf_params.txt" --size "${SIZE}x${SIZE}" --scale "$SCALE" --binary "$OUT/target.png"
start=$(date +%s.%N)
"$TS" --out-size "${SIZE}x${SIZE}" --seed 1 --out "$OUT/peer.png" \
  generate --target-guide "$OUT/target.png" --guides "$DATA/structure.png" \
  --save-transform "$OUT/peer.xform" -- "$DATA/exemplar.png"
end=$(date +%s.%N)
echo "texture-synthesis $NAME ${SIZE}x${SIZE}: $(python3 -c "print(f'{$end-$start:.1f}')") s" >&2
"$SPT" bench synth --score-coords "$OUT/peer.xform" --score-case "$NAME" --sizes "$SIZE" \
  --json "$OUT/score.json"
