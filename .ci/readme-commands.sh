#!/usr/bin/env bash
# Run every command of the README's shell blocks, and then of docs/usage.md's (the reference the
# README points to), as a new user would type them after the documented install step, and fail
# when one fails.
#
# Which commands: every line of every ```sh block of README.md, then of docs/usage.md (a trailing
# `# comment` is dropped), in order. A block is skipped when the line just before its opening fence is an HTML
# comment `<!-- not-run: REASON -->`. Use that for commands that need root or that another CI step
# runs; the reason is printed. Blocks in other languages (```toml, ```text, ...) are never run.
#
# Changes made to keep within the budget, each printed when applied:
# - `cargo bench ...` runs with `-- --test` (each benchmark once, as a test).
# - The 1,000-sample robustness study crates/neurotrack/sweeps/paper-mc.toml runs as a copy with
#   20 samples and duration = 10 s.
# - `cargo install` installs into a temporary root (CARGO_INSTALL_ROOT), which comes first on the
#   PATH, so that the `neurotrack` commands use the binary just installed and nothing outside
#   the clone is changed. CARGO_TARGET_DIR (target/ unless already set) lets it reuse the release
#   build: every build shares one feature set of the dependencies (.ci/features.sh), so after the
#   tests step `cargo install`, `cargo run` and the examples compile nothing but the binaries'
#   links, and the benches only the workspace's crates in the bench profile.
# - Two commands are the CI's own steps and are not run twice: `cargo test --workspace --release`
#   (step "tests") and `cargo build -p neurotrack-core --no-default-features` (step "no_std core").
# Output folders that the commands create (out/, paper-out/, compare-out/) are removed at the end
# unless they existed before.
#
# Budget: 6 minutes on 2 cores after the tests step (only the bench and example targets and the
# binary's links are compiled; the bench profile is the release profile).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD

tmp=$(mktemp -d)
created=()
for d in out paper-out compare-out; do
  [ -e "$d" ] || created+=("$d")
done
cleanup() {
  rm -rf "$tmp"
  for d in "${created[@]}"; do rm -rf "${repo:?}/$d"; done
}
trap cleanup EXIT

export CARGO_INSTALL_ROOT=$tmp/root
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$repo/target}
export PATH=$CARGO_INSTALL_ROOT/bin:$PATH

# The shortened robustness study.
cp crates/neurotrack/sweeps/paper-mc.toml crates/neurotrack/sweeps/paper-mc-scenario.toml "$tmp/"
sed -i -e 's/^samples = 1000$/samples = 20/' -e 's/^duration = 60.0$/duration = 10.0/' "$tmp/paper-mc.toml"
grep -q '^samples = 20$' "$tmp/paper-mc.toml" || { echo "paper-mc.toml changed: update $0" >&2; exit 1; }

python3 - README.md docs/usage.md >"$tmp/commands" <<'EOF'
import re, sys
lines = []
for path in sys.argv[1:]:
    lines += open(path, encoding="utf-8").read().splitlines() + [""]
i, prev = 0, ""
while i < len(lines):
    line = lines[i]
    if line.strip() == "```sh":
        skip = re.match(r"\s*<!--\s*not-run:\s*(.*?)\s*-->", prev)
        i += 1
        while i < len(lines) and lines[i].strip() != "```":
            cmd = re.sub(r"\s+#.*$", "", lines[i]).strip()
            if cmd and not cmd.startswith("#"):
                print("\x1f".join(("SKIP", skip.group(1), cmd) if skip else ("RUN", "-", cmd)))
            i += 1
    if line.strip():
        prev = line
    i += 1
EOF

n_run=0
n_skip=0
while IFS=$'\x1f' read -r what reason cmd; do
  if [ "$what" = SKIP ]; then
    echo "-- skipped ($reason): $cmd"
    n_skip=$((n_skip + 1))
    continue
  fi
  case "$cmd" in
  "cargo test --workspace --release" | "cargo build -p neurotrack-core --no-default-features")
    echo "-- skipped (a step of .ci/run of its own): $cmd"
    n_skip=$((n_skip + 1))
    continue
    ;;
  esac
  run=$cmd
  case "$run" in
  "cargo bench "*)
    if [[ "$run" == *" -- "* ]]; then run="$run --test"; else run="$run -- --test"; fi
    ;;
  esac
  run=${run//crates\/neurotrack\/sweeps\/paper-mc.toml/$tmp\/paper-mc.toml}
  [ "$run" = "$cmd" ] || echo "   (run as: $run)"
  echo "-> $cmd"
  t0=$SECONDS
  if ! bash -c "set -euo pipefail; $run" >"$tmp/log" 2>&1 </dev/null; then
    echo "FAIL: README command failed: $cmd" >&2
    tail -n 30 "$tmp/log" >&2
    exit 1
  fi
  echo "   ok ($((SECONDS - t0)) s)"
  n_run=$((n_run + 1))
done <"$tmp/commands"
echo "readme: $n_run passed, 0 failed, $n_skip skipped"
