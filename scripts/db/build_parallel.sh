#!/usr/bin/env bash
# Builds a structure database in K shards with GNU parallel (locally, or on other hosts over ssh)
# and merges them:
#
#   scripts/db/build_parallel.sh --count N --shards K --out DB [--jobs J] [--sshlogin LOGIN]...
#                                [--spt PATH] [--seed S] [--descriptor NAME] [--batch B]
#                                [--keep-shards] [-- PARALLEL_OPTION...]
#
# --jobs J: shards run at once per host (default 1: one spt process already uses every core of a
# lavapipe machine or a whole GPU). --sshlogin LOGIN (repeatable, GNU parallel's syntax, e.g.
# 4/user@node1, ':' for this host) runs shards on those hosts; they must see the spt binary
# (--spt, default: build/app/spt of this repository, else `spt` on PATH) and the output folder at
# the same paths. Shards go to DB.shards/ with parallel's job log; everything after `--` is passed
# to parallel. Run it again after a failure: finished shards are up to date at once, interrupted
# ones resume from their checkpoints. The merged database is byte-identical to
# `spt db build --count N --out DB` on the same kind of device.
set -euo pipefail

usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
die() { echo "build_parallel.sh: error: $*" >&2; exit 2; }

count="" shards="" out="" seed="" descriptor="" batch="" keep=0 spt="" jobs=1
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ -x "$here/../../build/app/spt" ] && spt="$here/../../build/app/spt"
logins=() extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --count) count="${2:-}"; shift 2 ;;
    --shards) shards="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --jobs|-j) jobs="${2:-}"; shift 2 ;;
    --sshlogin|-S) logins+=(--sshlogin "${2:-}"); shift 2 ;;
    --spt) spt="${2:-}"; shift 2 ;;
    --seed) seed="${2:-}"; shift 2 ;;
    --descriptor) descriptor="${2:-}"; shift 2 ;;
    --batch) batch="${2:-}"; shift 2 ;;
    --keep-shards) keep=1; shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) usage ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[[ "$jobs" =~ ^[0-9]+%?$ ]] || die "--jobs J: an integer is required"
command -v parallel > /dev/null || die "GNU parallel not found (Debian: apt-get install parallel)"
# shellcheck source=common.sh
source "$here/common.sh"
db_prepare

echo "build_parallel.sh: $shards shards of $count samples -> $out (-j $jobs${logins:+, ${#logins[@]} ssh logins})" >&2
seq 0 $((shards - 1)) | parallel --will-cite --halt now,fail=1 -j "$jobs" "${logins[@]}" --joblog "$dir/joblog" \
  --line-buffer --tagstring "shard {}/$shards" "${extra[@]}" \
  "$spt" db build "${opts[@]}" --shard "{}/$shards" --out "$dir/shard-{}-of-$shards.sptdb" ||
  die "a shard failed (see above and $dir/joblog); run the same command again to resume"

files=()
for ((i = 0; i < shards; i++)); do files+=("$dir/shard-$i-of-$shards.sptdb"); done
"$spt" db merge --out "$out" "${files[@]}"
[ "$keep" = 1 ] || rm -rf "$dir"
echo "build_parallel.sh: $out" >&2
