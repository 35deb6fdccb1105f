# Sourced by build_slurm.sh and build_parallel.sh: checks the options they share and makes the
# paths absolute (every node must see the same paths). Needs count, shards, out, spt, seed,
# descriptor, batch and die(); sets spt, out, dir (DB.shards, created) and opts (spt db build's).
db_prepare() {
  [[ "$count" =~ ^[0-9]+$ && "$count" -ge 1 ]] || die "--count N: a positive integer is required"
  [[ "$shards" =~ ^[0-9]+$ && "$shards" -ge 1 && "$shards" -le 100000 ]] || die "--shards K: an integer in 1..100000 is required"
  [ -n "$out" ] || die "--out DB is required"
  [ -n "$spt" ] || spt="$(command -v spt || true)"
  [ -n "$spt" ] && [ -x "$spt" ] || die "no spt binary (build it, or pass --spt PATH on a shared filesystem)"
  spt="$(cd "$(dirname "$spt")" && pwd)/$(basename "$spt")"
  mkdir -p "$(dirname "$out")"
  out="$(cd "$(dirname "$out")" && pwd)/$(basename "$out")"
  dir="$out.shards"
  mkdir -p "$dir"
  opts=(--count "$count")
  [ -n "$seed" ] && opts+=(--seed "$seed")
  [ -n "$descriptor" ] && opts+=(--descriptor "$descriptor")
  [ -n "$batch" ] && opts+=(--batch "$batch")
  return 0
}
