#!/usr/bin/env bash
# Every build of the CI and of the README resolves the same features of each dependency, so that
# they all share one compiled copy of it (crates/neurotrack-workspace-hack/Cargo.toml says why).
# For each package selection that a step builds, `cargo tree` lists the features each dependency
# gets; a dependency built with different features by two of them is compiled twice (and so is
# everything that depends on it, up to the workspace's own crates). This step fails naming each
# such dependency and the union of its features, to be added to the workspace hack.
# Budget: 10 s (cargo tree resolves, it compiles nothing).
set -euo pipefail
cd "$(dirname "$0")/.."

# label <TAB> cargo tree arguments: the package selection of a build, with dev-dependencies
# when it builds tests, examples or benches.
selections=$(
  cat <<'SEL'
cargo test --workspace	--workspace -e normal,build,dev
cargo build / run / install (default members)	-e normal,build
cargo install --path crates/neurotrack-cli	-p neurotrack-cli -e normal,build
maturin (crates/neurotrack-py)	-p neurotrack-py -e normal,build
examples and benches of neurotrack	-p neurotrack -e normal,build,dev
cargo bench -p neurotrack-design	-p neurotrack-design -e normal,build,dev
blas-free.sh: tests of neurotrack-lapack and neurotrack-design	-p neurotrack-lapack -p neurotrack-design -e normal,build,dev
SEL
)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
i=0
while IFS=$'\t' read -r label args; do
  # shellcheck disable=SC2086 # the arguments are split on purpose
  cargo tree --locked $args -f '{p} [{f}]' --prefix none >"$work/$i.tree"
  echo "$label" >"$work/$i.label"
  i=$((i + 1))
done <<<"$selections"
python3 - "$work" "$i" <<'PY'
import collections, re, sys
work, n = sys.argv[1], int(sys.argv[2])
feats = collections.defaultdict(dict)  # "name vX" -> {label: set of feature lists}
for i in range(n):
    label = open(f"{work}/{i}.label").read().strip()
    for line in open(f"{work}/{i}.tree"):
        m = re.match(r"(\S+ v\S+)( \(([^)]*)\))?.* \[([^\]]*)\]", line.strip())
        if not m or (m.group(3) and not m.group(3).startswith("proc-macro") and "/" in m.group(3)):
            continue  # a workspace crate (a path): its own features are the build's choice
        feats[m.group(1)].setdefault(label, set()).add(m.group(4))
# A change of `cargo tree`'s output format must fail this step, not make it pass on nothing.
for i in range(n):
    label = open(f"{work}/{i}.label").read().strip()
    if not any(label in by for by in feats.values()):
        sys.exit(f"FAIL: no dependency parsed from the cargo tree of '{label}' (format changed?)")
bad = 0
for pkg, by in sorted(feats.items()):
    variants = set().union(*by.values())
    if len(set(frozenset(v) for v in by.values())) > 1:
        union = sorted(set(f for v in variants for f in v.split(",") if f))
        print(f"FAIL: {pkg} is built with different features:", file=sys.stderr)
        for label, v in sorted(by.items()):
            print(f"    {label}: {' | '.join(sorted(v)) or '(none)'}", file=sys.stderr)
        print(f"  add it to crates/neurotrack-workspace-hack with: {union}", file=sys.stderr)
        bad += 1
print(f"{len(feats)} dependencies, {n} package selections: "
      + (f"{bad} built with different features" if bad else "each has one feature set"))
sys.exit(1 if bad else 0)
PY
