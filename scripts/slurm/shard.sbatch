#!/usr/bin/env bash
#SBATCH --job-name=neurotrack-shard
#SBATCH --cpus-per-task=1
# One shard of a neurotrack sweep, as one element of a Slurm job array.
#
#   sbatch --array=0-$((N-1)) scripts/slurm/shard.sbatch SWEEP.toml OUT N
#
# Array element I runs `neurotrack sweep --shards N` (shard I of N, from SLURM_ARRAY_TASK_ID)
# with one worker thread per allocated CPU (`sbatch -c 4` gives 4), and leaves its outputs in
# OUT/shard-I-of-N/ (runs.csv, summary.json, summary.md, sweep.json). OUT must be on a
# filesystem that the compute nodes and the merge job share.
#
# Re-running an element is safe and idempotent: it works in OUT/.shard-I-of-N.partial/ and only
# when the sweep has succeeded replaces OUT/shard-I-of-N/ by it; it touches no other shard's
# folder. A killed or failed element leaves the previous complete OUT/shard-I-of-N/ (or none),
# never a partial one. Do not run the same element twice at the same time.
#
# The binary is $NEUROTRACK if set (scripts/slurm/submit.sh sets it to an absolute path),
# otherwise `neurotrack` from PATH; sbatch passes the submitting shell's environment on.
set -euo pipefail
unset CDPATH

if [ $# -ne 3 ]; then
  echo "usage: sbatch --array=0-\$((N-1)) $0 SWEEP.toml OUT N" >&2
  exit 2
fi
config=$1
out=$2
n=$3
# N as neurotrack merge accepts it (at most 100000 shards); the digits are checked before any
# arithmetic, so a huge N cannot overflow it.
if ! [[ $n =~ ^[1-9][0-9]{0,5}$ ]] || [ "$n" -gt 100000 ]; then
  echo "error: N must be an integer from 1 to 100000, not '$n'" >&2
  exit 2
fi
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "error: SLURM_ARRAY_TASK_ID is not set: submit this script as a job array (sbatch --array=0-$((n - 1)))" >&2
  exit 2
fi
i=$SLURM_ARRAY_TASK_ID
# The index becomes part of folder names that are removed and replaced below: only a plain
# integer in 0..N-1 (no sign, no leading zero, no path) is accepted.
if ! [[ $i =~ ^(0|[1-9][0-9]{0,5})$ ]] || [ "$i" -ge "$n" ]; then
  echo "error: SLURM_ARRAY_TASK_ID must be an integer from 0 to $((n - 1)) (the shard index), not '$(printf '%q' "$i" | cut -c1-80)'" >&2
  exit 2
fi
bin=${NEUROTRACK:-neurotrack}
final=$out/shard-$i-of-$n
partial=$out/.shard-$i-of-$n.partial
old=$out/.shard-$i-of-$n.old

echo "neurotrack shard $i of $n: job ${SLURM_ARRAY_JOB_ID:-?}_$i on $(hostname), ${SLURM_CPUS_PER_TASK:-1} CPU(s)"
mkdir -p -- "$out"
rm -rf -- "$partial" "$old"
# `--shards N` takes the shard index from SLURM_ARRAY_TASK_ID and checks that it is below N.
"$bin" sweep --config "$config" --shards "$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$partial"
if [ -e "$final" ]; then
  mv -- "$final" "$old"
fi
mv -- "$partial" "$final"
rm -rf -- "$old"
echo "shard $i of $n complete: $final"
