#!/usr/bin/env bash
# The Python package (crates/neurotrack-py): build it with maturin the way the README installs it
# (`pip install ./crates/neurotrack-py`, pip's isolated build) in a fresh virtualenv, check that the
# extension links no BLAS/LAPACK/Fortran library, then run its pytest suite against the release CLI.
# Time budget: 6 minutes on 2 cores. The crate is a (non-default) workspace member, so maturin
# builds in the workspace's target/ with the release profile and reuses the dependencies the
# earlier `cargo test --workspace --release` step compiled with the same features (not all of
# them, see below). Measured (2026-12-16, second session, 2 cores shared with 3 other helpers'
# builds, load average 13 to 15): 18 min 20 s wall, 5 min 38 s of user CPU, of which 6 min 10 s
# (wall) built the release CLI with `cargo build -p neurotrack-cli` (now the test step's binary,
# a no-op after it), about 9 min maturin's build of the extension (its feature resolution for
# `-p neurotrack-py` differs from the test step's, so the library crates are compiled again)
# and 85 s pytest (45 tests, 1 skipped without pandas). Since then the workspace hack
# (crates/neurotrack-workspace-hack, checked by .ci/features.sh) gives `-p neurotrack-py` the test
# step's features: `cargo +nightly build --release -p neurotrack-py --lib --unit-graph` after the
# test step's units has 15 units left to compile (pyo3, numpy, ndarray and the extension; was 29,
# with Clarabel and the library crates). Not yet timed again.
set -euo pipefail
cd "$(dirname "$0")/.."

FOREIGN='openblas|lapack|libblas|blas\.so|gfortran|quadmath|mkl|flexiblas'

# The CLI the tests compare against: the binary of the README's test command (`cargo test
# --workspace --release`, the step before this one in .ci/run), so this is a no-op there.
# `cargo build -p neurotrack-cli` would resolve the dependencies' features for the CLI alone and
# compile most of the workspace again (6 min on 2 loaded cores).
cargo test --workspace --release --no-run -q

# Debian's and Ubuntu's python3 ship `venv` without ensurepip (package python3-venv).
if ! python3 -c 'import ensurepip' 2>/dev/null; then
  apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
fi

venv=$(mktemp -d)/venv
trap 'rm -rf "$(dirname "$venv")"' EXIT
python3 -m venv "$venv"
"$venv/bin/python" -m pip install -q --upgrade pip
"$venv/bin/python" -m pip install -q maturin pytest numpy
"$venv/bin/python" -m pip install -q ./crates/neurotrack-py

# The package's version is the workspace's (version.workspace = true, read by maturin).
ws=$(sed -n '/^\[workspace.package\]/,/^\[/s/^version = "\(.*\)"/\1/p' Cargo.toml)
py=$("$venv/bin/python" -c 'import neurotrack; print(neurotrack.__version__)')
if [ "$ws" != "$py" ]; then
  echo "the installed package has version $py but the workspace has $ws" >&2
  exit 1
fi

# The default build is BLAS-free: so is the extension. And it is an extension module (maturin sets
# PYO3_BUILD_EXTENSION_MODULE): it takes Python's symbols from the interpreter, not libpython.
so=$("$venv/bin/python" -c 'import neurotrack._native as m; print(m.__file__)')
# ldd's output in a variable, then grep: `ldd | grep -q` under pipefail can read as "no match"
# when grep exits early and ldd gets SIGPIPE.
libs=$(ldd "$so")
if grep -Eiq "$FOREIGN" <<<"$libs"; then
  echo "FAIL: $so links a BLAS/LAPACK/Fortran library:" >&2
  echo "$libs" >&2
  exit 1
fi
if grep -Eiq 'libpython' <<<"$libs"; then
  echo "FAIL: $so links libpython (not built as an extension module):" >&2
  echo "$libs" >&2
  exit 1
fi
echo "$so links no BLAS/LAPACK/Fortran library and no libpython:"
echo "$libs"

# pytest exits 5 when it collected no test: that must fail this step too (set -e).
NEUROTRACK_CLI="$PWD/target/release/neurotrack" \
  "$venv/bin/python" -m pytest -q -p no:cacheprovider crates/neurotrack-py/tests
