#!/usr/bin/env bash
# The estimates behind docs/estimator.md ("Estimation"): writes OUT/<case>/ (spt estimate's files)
# and OUT/summary.tsv (objective J and the check statistic D of spt's estimate, of the best
# database match and, where they exist, of the reference parameters).
#   - asphalt, cells: the authors' segmented structures, their fit scored at its natural scale
#     (exemplar width = 400 world units) and at its best scale;
#   - cc0/{brick,grass,gravel}, ihc: photos through `spt structure make` (defaults);
#   - held-out database samples (indices past the default database's 10000): rendered 256x256 at
#     scale 1 at a place no database window saw, estimated, and their own parameters scored at
#     scale 1 (the same structure elsewhere: what "recovered" looks like).
# Usage: bench/estimate/run.sh [OUT] [HELD_OUT_COUNT]   (SPT=path/to/spt, EXTRA="spt estimate options")
set -euo pipefail
cd "$(dirname "$0")/../.."
SPT=${SPT:-build/app/spt}
OUT=${1:-out/estimate-bench}
N=${2:-20}
EXTRA=${EXTRA:-}
mkdir -p "$OUT"
summary="$OUT/summary.tsv"
printf 'case\tJ\tD\tmatch_J\tmatch_D\tref_J\tref_D\tref_best_J\tref_best_D\tseconds\n' > "$summary"
row() {  # case dir
  python3 - "$1" "$2/estimate.json" >> "$summary" <<'PY'
import json, sys
j = json.load(open(sys.argv[2]))
r = j.get("reference") or {}
f = lambda d, k: "%.4f" % d[k] if d and k in d else "-"
print("\t".join([sys.argv[1], f(j, "distance"), f(j, "structure_distance"), f(j["best_match"], "distance"),
                 f(j["best_match"], "structure_distance"), f(r.get("natural_scale"), "distance"),
                 f(r.get("natural_scale"), "structure_distance"), f(r.get("best_scale"), "distance"),
                 f(r.get("best_scale"), "structure_distance"), "%.1f" % (j["timings_ms"]["total"] / 1000)]))
PY
}
for name in asphalt cells; do
  d=tests/data/exemplars/$name
  "$SPT" -q estimate --structure "$d/structure.png" --reference-params "$d/pptbf_params.txt" $EXTRA --out "$OUT/$name"
  row "$name" "$OUT/$name"
done
for photo in cc0/brick cc0/grass cc0/gravel ihc/exemplar; do
  name=$(echo "$photo" | tr / _)
  mkdir -p "$OUT/inputs"
  "$SPT" -q structure make --exemplar "tests/data/exemplars/$photo.png" --out "$OUT/inputs/$name.png"
  "$SPT" -q estimate --structure "$OUT/inputs/$name.png" $EXTRA --out "$OUT/$name"
  row "$name" "$OUT/$name"
done
done_=0
for ((q = 0; done_ < N && q < 4 * N; q++)); do
  index=$((20000 + 7919 * q))
  level=$(python3 -c "print([0.2, 0.5, 0.8][$q % 3])")
  name=heldout_$index
  "$SPT" db sample "$index" --threshold "$level" > "$OUT/inputs/$name.txt" 2> /dev/null
  # Thresholded as every spt render is (the reference statistics window), so that its own
  # parameters rendered at the estimate's window (origin 0) are the same structure elsewhere.
  ox=$((100000 + 4096 * q)); oy=$((300000 + 2048 * q))
  "$SPT" -q render --params "$OUT/inputs/$name.txt" --size 256x256 --origin "$ox,$oy" --binary "$OUT/inputs/$name.png"
  # A sample whose render is one colour there (the database flags such records degenerate) is skipped.
  if ! "$SPT" -q estimate --structure "$OUT/inputs/$name.png" --reference-params "$OUT/inputs/$name.txt" \
       --reference-scale 1 $EXTRA --out "$OUT/$name"; then
    echo "skipped $name" >&2
    continue
  fi
  row "$name" "$OUT/$name"
  done_=$((done_ + 1))
done
column -t "$summary"
