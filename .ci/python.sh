#!/usr/bin/env bash
# The Python package (crates/neurotrack-py), as a user without Rust gets it:
#   1. in a build virtualenv, maturin builds the one abi3 wheel (CPython >= 3.9) of the package;
#      its platform tag must be manylinux (maturin's own auditwheel check picks and checks it), and
#      the sdist is built and a wheel built from it (`pip wheel` of the .tar.gz);
#   2. the wheel is installed into a fresh virtualenv whose PATH has no cargo and no rustc, and
#      everything below runs against that install: the version, no BLAS/LAPACK/libpython linked,
#      pytest, the stubs (scripts/stubtest.sh: stubtest, docstrings, mypy --strict) and the
#      notebooks of examples/notebooks (scripts/run-notebooks.py, executed by nbclient).
# Time budget: 8 minutes on 2 cores after the test step (whose release build the wheel reuses:
# the crate is a workspace member and the workspace hack gives it the test step's features).
# Measured on the 2-core machine, warm: wheel 2 s, sdist 2 s, wheel from the sdist 69 s (its
# path crates are compiled again, the registry ones reused through CARGO_TARGET_DIR), the test
# virtualenv's packages about 60 s, pytest 30 s, stubtest.sh 15 s, notebooks 10 s.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

FOREIGN='openblas|lapack|libblas|blas\.so|gfortran|quadmath|mkl|flexiblas'

# The CLI the tests compare against: the binary of the README's test command (`cargo test
# --workspace --release`, the step before this one in .ci/run), so this is a no-op there.
cargo test --workspace --release --no-run -q

# Debian's and Ubuntu's python3 ship `venv` without ensurepip (package python3-venv).
if ! python3 -c 'import ensurepip' 2>/dev/null; then
  apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# 1. Build: the wheel, the sdist, and a wheel from the sdist.
python3 -m venv "$tmp/build"
"$tmp/build/bin/python" -m pip install -q --upgrade pip
"$tmp/build/bin/python" -m pip install -q 'maturin>=1.9.4,<2'
"$tmp/build/bin/maturin" build --release -q -m crates/neurotrack-py/Cargo.toml --out "$tmp/dist"
"$tmp/build/bin/maturin" sdist -m crates/neurotrack-py/Cargo.toml --out "$tmp/dist" 2>/dev/null
wheel=$(ls "$tmp"/dist/*.whl)
sdist=$(ls "$tmp"/dist/*.tar.gz)
echo "wheel: $(basename "$wheel")"
echo "sdist: $(basename "$sdist")"
case $(basename "$wheel") in
  neurotrack-*-cp39-abi3-manylinux_*_x86_64.whl | neurotrack-*-cp39-abi3-manylinux*_aarch64.whl) ;;
  *)
    echo "FAIL: the wheel is not one abi3 (cp39) manylinux wheel: $(basename "$wheel")" >&2
    exit 1
    ;;
esac
CARGO_TARGET_DIR="$root/target" "$tmp/build/bin/python" -m pip wheel -q --no-deps \
  -w "$tmp/from-sdist" "$sdist"
ls "$tmp"/from-sdist/neurotrack-*.whl >/dev/null
echo "the sdist builds: $(basename "$(ls "$tmp"/from-sdist/neurotrack-*.whl)")"

# 2. Install the wheel where there is no Rust: a PATH without any folder holding cargo or rustc.
no_rust_path=
IFS=: read -ra dirs <<<"$PATH"
for d in "${dirs[@]}"; do
  [ -n "$d" ] && [ ! -e "$d/cargo" ] && [ ! -e "$d/rustc" ] && no_rust_path+="$d:"
done
python3 -m venv "$tmp/user"
export PATH="$tmp/user/bin:${no_rust_path%:}"
export VIRTUAL_ENV="$tmp/user"
if command -v cargo >/dev/null || command -v rustc >/dev/null; then
  echo "FAIL: cargo or rustc is still on the PATH of the install test" >&2
  exit 1
fi
python -m pip install -q --upgrade pip
# The wheel itself (nothing to compile), and what the tests, the stubs and the notebooks use.
python -m pip install -q "$wheel" pytest pandas matplotlib tqdm 'mypy==2.5.0' nbclient ipykernel

# The package's version is the workspace's (version.workspace = true, read by maturin).
ws=$(sed -n '/^\[workspace.package\]/,/^\[/s/^version = "\(.*\)"/\1/p' Cargo.toml)
py=$(cd "$tmp" && python -c 'import neurotrack; print(neurotrack.__version__)')
if [ "$ws" != "$py" ]; then
  echo "the installed package has version $py but the workspace has $ws" >&2
  exit 1
fi

# The default build is BLAS-free: so is the extension. And it is an extension module (maturin sets
# PYO3_BUILD_EXTENSION_MODULE): it takes Python's symbols from the interpreter, not libpython.
so=$(cd "$tmp" && python -c 'import neurotrack._native as m; print(m.__file__)')
case $so in
  "$tmp/user/"*) ;;
  *)
    echo "FAIL: neurotrack is imported from $so, not from the installed wheel" >&2
    exit 1
    ;;
esac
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

# pytest against the installed wheel (sys.path gets the tests' folder, never the checkout's
# python/ folder: the `neurotrack` imported is the installed one, as checked above).
# pytest exits 5 when it collected no test: that must fail this step too (set -e).
NEUROTRACK_CLI="$root/target/release/neurotrack" \
  python -m pytest -q -p no:cacheprovider crates/neurotrack-py/tests
bash scripts/stubtest.sh "$tmp/user/bin/python"
python scripts/run-notebooks.py
