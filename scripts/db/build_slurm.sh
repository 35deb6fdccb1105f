#!/usr/bin/env bash
# Builds a structure database as one Slurm job array (one shard per task) and merges the shards:
#
#   scripts/db/build_slurm.sh --count N --shards K --out DB [--spt PATH] [--seed S]
#                             [--descriptor NAME] [--batch B] [--keep-shards] [-- SBATCH_OPTION...]
#
# Needs only that the spt binary (--spt, default: build/app/spt beside this script's repository,
# else `spt` on PATH) and the output folder are on a filesystem every node sees. The shards go to
# DB.shards/ (logs: DB.shards/slurm-<job>_<task>.log) and the script waits for the array
# (sbatch --array=0-(K-1) --wait); everything after `--` is passed to sbatch (e.g. --partition=gpu
# --gres=gpu:1 --time=2:00:00). Run it again after a failure or preemption: finished shards are
# up to date at once and interrupted ones resume from their checkpoints (spt db build). The merged
# database is byte-identical to `spt db build --count N --out DB` on the same kind of device.
set -euo pipefail

usage() { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
die() { echo "build_slurm.sh: error: $*" >&2; exit 2; }

count="" shards="" out="" seed="" descriptor="" batch="" keep=0 spt=""
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ -x "$here/../../build/app/spt" ] && spt="$here/../../build/app/spt"
sbatch_extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --count) count="${2:-}"; shift 2 ;;
    --shards) shards="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --spt) spt="${2:-}"; shift 2 ;;
    --seed) seed="${2:-}"; shift 2 ;;
    --descriptor) descriptor="${2:-}"; shift 2 ;;
    --batch) batch="${2:-}"; shift 2 ;;
    --keep-shards) keep=1; shift ;;
    --) shift; sbatch_extra=("$@"); break ;;
    -h|--help) usage ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
command -v sbatch > /dev/null || die "sbatch not found (Slurm's client commands are needed on this host)"
# shellcheck source=common.sh
source "$here/common.sh"
db_prepare

# The task script: shard $SLURM_ARRAY_TASK_ID of K (spt db build resumes an interrupted shard).
job="$dir/shard_task.sh"
{
  echo '#!/usr/bin/env bash'
  echo 'set -euo pipefail'
  echo 'i="${SLURM_ARRAY_TASK_ID:?not run as a Slurm array task}"'
  printf 'exec %q db build' "$spt"
  printf ' %q' "${opts[@]}"
  printf ' --shard "$i/%d" --out %q"/shard-$i-of-%d.sptdb"\n' "$shards" "$dir" "$shards"
} > "$job.tmp"
chmod +x "$job.tmp"
mv "$job.tmp" "$job"

echo "build_slurm.sh: $shards shards of $count samples -> $out (job array, waiting)" >&2
sbatch --array="0-$((shards - 1))" --wait --job-name=spt-db --output="$dir/slurm-%A_%a.log" \
  "${sbatch_extra[@]}" "$job" || die "the job array failed (logs: $dir/slurm-*.log); run the same command again to resume"

files=()
for ((i = 0; i < shards; i++)); do files+=("$dir/shard-$i-of-$shards.sptdb"); done
"$spt" db merge --out "$out" "${files[@]}"
[ "$keep" = 1 ] || rm -rf "$dir"
echo "build_slurm.sh: $out" >&2
