#!/usr/bin/env bash
# Mutation testing of the core: cargo-mutants over crates/neurotrack-core/src, each mutant tested
# by the core's own tests (`cargo test -p neurotrack-core --features lanes`: its unit tests,
# integration tests and doc tests; no other crate's tests).
#
#   scripts/mutants.sh                         every file of crates/neurotrack-core/src
#   scripts/mutants.sh FILE...                 only these files (paths from the repository root)
#   scripts/mutants.sh --in-diff REV [FILE...] only the lines changed since REV (`git diff REV`:
#                                              commits after REV and uncommitted edits; a new
#                                              file counts once it is `git add`ed)
#   scripts/mutants.sh ... -- ARGS...          pass ARGS on to cargo mutants (e.g. --shard 0/4,
#                                              or --cargo-arg=--test=math_accuracy to build
#                                              and run only that test target)
#
# Settings for the shared 2-core machine: one job (`-j 1`), the incremental `mutants` profile of
# the root Cargo.toml (a mutant rebuilds only what it changed), `nice`, a test timeout per mutant
# (MUTANTS_TIMEOUT, default 300 s) and a build timeout (MUTANTS_BUILD_TIMEOUT, default 600 s).
# cargo-mutants works in a copy of the tree, so the work tree is never mutated; the unmutated
# tests run first (the baseline) and a red baseline stops the run.
#
# Output: $MUTANTS_OUT (default target/mutants-core)/mutants.out/, and on stdout a table per file
# (mutants, caught, missed, unviable, timeouts) read from outcomes.json, then every missed or
# timed-out mutant. Exit status: 0 if none was missed or timed out, 1 otherwise, 2 on bad usage,
# 3 if cargo-mutants failed otherwise (e.g. a red baseline).
#
# Budget: a full run of the core is about 2700 mutants (many unviable: they fail to build in a
# few seconds); expect several hours on 2 cores. The --in-diff form of a typical change takes
# minutes. Needs cargo-mutants (`cargo install --locked cargo-mutants`,
# 27.x) and python3.
set -euo pipefail
cd "$(dirname "$0")/.."

CORE=crates/neurotrack-core
usage() {
    sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
    exit "${1:-2}"
}

rev=""
files=()
extra=()
while [ $# -gt 0 ]; do
    case "$1" in
        --in-diff)
            [ $# -ge 2 ] || { echo "mutants.sh: --in-diff needs a commit" >&2; exit 2; }
            git rev-parse --verify --quiet "$2^{commit}" >/dev/null || {
                echo "mutants.sh: --in-diff: $2 is not a commit" >&2
                exit 2
            }
            rev=$2
            shift 2
            ;;
        --)
            shift
            extra=("$@")
            break
            ;;
        -h | --help) usage 0 ;;
        -*) echo "mutants.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
        *)
            case "$1" in
                "$CORE"/src/*.rs) ;;
                *) echo "mutants.sh: $1 is not a .rs file under $CORE/src" >&2; exit 2 ;;
            esac
            [ -f "$1" ] || { echo "mutants.sh: no such file: $1" >&2; exit 2; }
            files+=("$1")
            shift
            ;;
    esac
done

command -v cargo-mutants >/dev/null || {
    echo "mutants.sh: cargo-mutants not found (cargo install --locked cargo-mutants)" >&2
    exit 2
}

out=${MUTANTS_OUT:-${CARGO_TARGET_DIR:-target}/mutants-core}
mkdir -p "$out"
out=$(cd "$out" && pwd)

args=(
    -p neurotrack-core
    --features lanes
    -j 1
    --profile mutants
    --timeout "${MUTANTS_TIMEOUT:-300}"
    --build-timeout "${MUTANTS_BUILD_TIMEOUT:-600}"
    --no-shuffle
    --output "$out"
)
# Without files, -p neurotrack-core mutates every file of the core.
for f in "${files[@]}"; do args+=(--file "$f"); done

commit=$(git rev-parse --short HEAD)
git diff --quiet HEAD -- "$CORE" || commit="$commit+uncommitted"
if [ -n "$rev" ]; then
    diff="$out/in-diff.patch"
    git diff "$rev" -- "$CORE/src" > "$diff"
    if [ ! -s "$diff" ]; then
        echo "mutants.sh: no change to $CORE/src since $rev: nothing to mutate"
        exit 0
    fi
    args+=(--in-diff "$diff")
    echo "mutants.sh: the lines of $CORE/src changed since $rev ($(grep -c '^+[^+]' "$diff") added)"
fi

echo "mutants.sh: cargo mutants ${args[*]} ${extra[*]}"
t0=$SECONDS
status=0
nice -n "${MUTANTS_NICE:-10}" cargo mutants "${args[@]}" "${extra[@]}" || status=$?
# cargo-mutants: 0 all caught, 2 some missed, 3 some timed out; 1 usage, 4 baseline failed.
case $status in
    0 | 2 | 3) ;;
    *) echo "mutants.sh: cargo mutants failed (exit $status); see $out/mutants.out" >&2; exit 3 ;;
esac

echo
echo "measured at $commit in $((SECONDS - t0)) s; outcomes in $out/mutants.out/outcomes.json"
python3 - "$out/mutants.out/outcomes.json" "$CORE/src/" <<'PY'
import json, sys
from collections import defaultdict

path, prefix = sys.argv[1], sys.argv[2]
with open(path) as f:
    outcomes = json.load(f)["outcomes"]
cols = {"CaughtMutant": "caught", "MissedMutant": "missed", "Unviable": "unviable",
        "Timeout": "timeouts"}
rows = defaultdict(lambda: defaultdict(int))
bad = []
for o in outcomes:
    scenario = o["scenario"]
    if not isinstance(scenario, dict) or "Mutant" not in scenario:
        continue  # the baseline
    m = scenario["Mutant"]
    name = m["file"].removeprefix(prefix)
    col = cols.get(o["summary"], o["summary"])
    rows[name]["mutants"] += 1
    rows[name][col] += 1
    if col in ("missed", "timeouts"):
        label = "timeout" if col == "timeouts" else col
        bad.append(f"{label}: {m.get('name', name).removeprefix(prefix)}")
if not rows:
    print("no mutants")
    sys.exit(0)
keys = ["mutants", "caught", "missed", "unviable", "timeouts"]
print("| file | " + " | ".join(keys) + " |")
print("|---|" + "---:|" * len(keys))
total = defaultdict(int)
for name in sorted(rows):
    print(f"| `{name}` | " + " | ".join(str(rows[name][k]) for k in keys) + " |")
    for k in keys:
        total[k] += rows[name][k]
if len(rows) > 1:
    print("| all | " + " | ".join(str(total[k]) for k in keys) + " |")
other = {k for r in rows.values() for k in r} - set(keys)
if other:
    print("other outcomes: " + ", ".join(sorted(other)))
for b in bad:
    print(b)
PY
[ "$status" -eq 0 ] || exit 1
