#!/usr/bin/env bash
#SBATCH --job-name=neurotrack-merge
#SBATCH --cpus-per-task=1
# Merge the shards of a neurotrack sweep run by shard.sbatch, once all of them have succeeded.
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch OUT N
#
# Reads OUT/shard-0-of-N ... OUT/shard-(N-1)-of-N and writes OUT/merged/ (runs.csv,
# summary.json, summary.md byte-identical to one unsharded run; sweep.json). It refuses, naming
# them, when shard folders are missing, and `neurotrack merge` itself refuses shards that are
# incomplete, of another sweep or of another split. It can also be run directly, without Slurm:
# `bash scripts/slurm/merge.sbatch OUT N`.
set -euo pipefail
unset CDPATH

if [ $# -ne 2 ]; then
  echo "usage: sbatch --dependency=afterok:ARRAY_JOB_ID $0 OUT N" >&2
  exit 2
fi
out=$1
n=$2
# At most 100000 shards, as neurotrack merge accepts (the digits are checked first, so a huge N
# costs nothing).
if ! [[ $n =~ ^[1-9][0-9]{0,5}$ ]] || [ "$n" -gt 100000 ]; then
  echo "error: N must be an integer from 1 to 100000, not '$(printf '%s' "$n" | cut -c1-80)'" >&2
  exit 2
fi
bin=${NEUROTRACK:-neurotrack}

# The complete shard folders, found by name (the cost grows with the folders that exist, not
# with N), in index order.
shopt -s nullglob
present=()
for d in "$out"/shard-*-of-"$n"; do
  i=${d##*/shard-}
  i=${i%-of-"$n"}
  [[ $i =~ ^(0|[1-9][0-9]{0,5})$ ]] && [ "$i" -lt "$n" ] || continue
  if [ -f "$d/sweep.json" ] && [ -f "$d/runs.csv" ] && [ -f "$d/neurotrack-manifest.json" ]; then
    present+=("$i")
  fi
done
dirs=()
if [ ${#present[@]} -gt 0 ]; then
  mapfile -t present < <(printf '%s\n' "${present[@]}" | sort -n)
fi
# The missing shards as ranges (e.g. 2,5-9), from the gaps: at most 20 are listed.
ranges=()
more=0
gap() { # the missing range $1..$2
  if [ "$1" -le "$2" ]; then
    if [ ${#ranges[@]} -ge 20 ]; then
      more=1
    elif [ "$1" -eq "$2" ]; then
      ranges+=("$1")
    else
      ranges+=("$1-$2")
    fi
  fi
}
prev=-1
for i in "${present[@]}"; do
  dirs+=("$out/shard-$i-of-$n")
  gap $((prev + 1)) $((i - 1))
  prev=$i
done
gap $((prev + 1)) $((n - 1))
n_missing=$((n - ${#present[@]}))
if [ "$n_missing" -gt 0 ]; then
  list=$(IFS=,; echo "${ranges[*]}")
  if [ "$more" -eq 1 ]; then
    echo "error: $n_missing of $n shards have no complete output under $out (failed, cancelled or not run yet), among them $list and more." >&2
    echo "Resubmit them, then merge again: scripts/slurm/submit.sh --array LIST SWEEP.toml $out $n" >&2
  else
    echo "error: shard(s) $list of $n have no complete output under $out (failed, cancelled or not run yet)." >&2
    echo "Resubmit them, then merge again, e.g.: scripts/slurm/submit.sh --array $list SWEEP.toml $out $n" >&2
  fi
  exit 1
fi
"$bin" merge "${dirs[@]}" --out "$out/merged"
