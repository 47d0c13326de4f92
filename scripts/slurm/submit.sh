#!/usr/bin/env bash
# Submit a neurotrack sweep to Slurm: a job array with one element per shard (shard.sbatch) and a
# merge job (merge.sbatch) that runs only after every element has succeeded.
#
#   scripts/slurm/submit.sh [--array LIST] SWEEP.toml OUT N [SBATCH_OPTION...]
#
# OUT must be on a filesystem shared by the compute nodes. Outputs: OUT/shard-I-of-N/ per shard,
# OUT/merged/ for the whole sweep, OUT/logs/ for the jobs' output. SBATCH_OPTIONs (e.g.
# --partition=short --time=01:00:00 --cpus-per-task=4) are passed to both sbatch calls.
# --array LIST submits only these shards (e.g. `--array 3` or `--array 1,5-6`) and a new merge:
# the way to resume after a shard failed; the other shards' folders are reused as they are.
# The binary is $NEUROTRACK, else `neurotrack` on PATH, else target/release/neurotrack of this
# repository; it is passed to the jobs as an absolute path.
# Prints the two job ids, one line each: "shards: job ID ..." and "merge: job ID ...".
set -euo pipefail
# A relative `cd` below must mean the current folder, never one found through CDPATH.
unset CDPATH

usage() {
  echo "usage: $0 [--array LIST] SWEEP.toml OUT N [SBATCH_OPTION...]" >&2
  exit 2
}
array=
if [ "${1:-}" = --array ]; then
  [ $# -ge 2 ] || usage
  array=$2
  shift 2
fi
[ $# -ge 3 ] || usage
config=$1
out=$2
n=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)

if ! [[ $n =~ ^[1-9][0-9]{0,5}$ ]] || [ "$n" -gt 100000 ]; then
  echo "error: N must be an integer from 1 to 100000, not '$n'" >&2
  exit 2
fi
# sbatch's --output treats a backslash as "no replacement at all", so the logs' %a/%j would stay.
case $out in
  *\\*)
    echo "error: OUT must not contain a backslash (sbatch gives it a meaning in --output): '$out'" >&2
    exit 2
    ;;
esac
# An absolute path, so that `cd` never takes OUT for an option or `-` (the previous folder).
abs() {
  case $1 in
    /*) printf '%s\n' "$1" ;;
    *) printf '%s/%s\n' "$PWD" "$1" ;;
  esac
}
if [ ! -f "$config" ]; then
  echo "error: sweep file $config does not exist" >&2
  exit 2
fi
array=${array:-0-$((n - 1))}
if ! [[ $array =~ ^[0-9,-]+$ ]]; then
  echo "error: --array takes indices and ranges such as 3 or 0,2-4, not '$array'" >&2
  exit 2
fi

if ! command -v sbatch >/dev/null; then
  echo "error: sbatch not found: run this on a machine of a Slurm cluster (a login node)" >&2
  exit 2
fi
bin=${NEUROTRACK:-}
if [ -z "$bin" ]; then
  bin=$(command -v neurotrack || true)
fi
if [ -z "$bin" ] && [ -x "$here/../../target/release/neurotrack" ]; then
  bin=$here/../../target/release/neurotrack
fi
if [ -z "$bin" ] || [ ! -x "$bin" ]; then
  echo "error: no neurotrack binary: set NEUROTRACK=/path/to/neurotrack, put it on PATH, or run cargo build --release" >&2
  exit 2
fi
NEUROTRACK=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
export NEUROTRACK
config=$(cd -- "$(dirname -- "$(abs "$config")")" && pwd)/$(basename -- "$config")
out=$(abs "$out")
mkdir -p -- "$out/logs"
out=$(cd -- "$out" && pwd)
# sbatch expands %-patterns in --output: a literal % of OUT is written %%.
logs=${out//%/%%}/logs

shards=$(sbatch --parsable --array="$array" --output="$logs/shard-%a-job%A.out" "$@" \
  "$here/shard.sbatch" "$config" "$out" "$n")
shards=${shards%%;*}
merge=$(sbatch --parsable --dependency="afterok:$shards" --kill-on-invalid-dep=yes \
  --output="$logs/merge-job%j.out" "$@" "$here/merge.sbatch" "$out" "$n")
merge=${merge%%;*}
echo "shards: job $shards, array $array of 0-$((n - 1)) -> $out/shard-I-of-$n/ (logs in $out/logs/)"
echo "merge: job $merge, runs after job $shards succeeds -> $out/merged/"
