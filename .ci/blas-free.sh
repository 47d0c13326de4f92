#!/usr/bin/env bash
# The default build needs no system BLAS/LAPACK/Fortran, and the opt-in OpenBLAS build gives the
# same designs (docs/linear-algebra.md).
#
# 1. The default release binary and every release test binary link no BLAS, LAPACK or Fortran
#    library (readelf -d NEEDED entries and ldd), and the binary defines dsyevr_ & co. itself.
# 2. The designs (P from (15), K from Theorem 2) of the default build are recorded for several
#    presets with `neurotrack design --json`.
# 3. libopenblas-dev is installed if missing (for this step only), neurotrack-lapack and
#    neurotrack-design are tested with `--features openblas` (the same routine tests, now against
#    OpenBLAS), and the CLI is built with it.
# 4. Both builds' designs agree: ||dP||/||P|| and ||dK||/||K|| <= 1e-6, both certified (a K on
#    its norm cap, a face of optimal solutions: K to 1e-3 and its closed loop's slowest pole to
#    1e-6).
# The default binary is rebuilt at the end, so that later steps see the default build.
#
# Measured end to end in a clean clone whose target dir held the default build
# (libopenblas-dev already installed): 2 min 41 s wall, load average ~1. Parts 1-4
# all ran: the default binary and its test binaries link no BLAS/LAPACK/Fortran, the OpenBLAS
# build links libopenblas.so.0 and check_elf rejects it, and the five presets' designs agree
# (||dP||/||P|| = 3.3e-16, ||dK||/||K|| <= 6.2e-9, all certified). It is the last step of .ci/run,
# so the OpenBLAS package it installs cannot affect the other steps.
# Budget: 5 minutes on 2 cores after the tests step (it recompiles only the four crates that
# depend on the feature).
set -euo pipefail
cd "$(dirname "$0")/.."

FOREIGN='openblas|lapack|libblas|blas\.so|gfortran|quadmath|mkl|flexiblas'
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cargo build --release --quiet
bin=target/release/neurotrack

# 1. What the binaries link. Three independent checks, none of which depends on whether
#    libopenblas-dev (or any BLAS) happens to be installed on this machine:
#    - readelf's NEEDED entries are written into the file by the linker: a dynamic link of
#      libopenblas/liblapack/libgfortran is listed there whether or not the library is present;
#    - ldd adds the libraries those pull in (a missing one still shows, as "not found");
#    - nm: a static link would define LAPACK's internals (xerbla_, ilaenv_, dlamch_, dsytrd_, the
#      tridiagonal solvers dsyevr_ calls), OpenBLAS's own entry points (openblas_*, gotoblas) or the
#      Fortran runtime (_gfortran_*); the Rust provider defines none of them.
#    The same function is run on the OpenBLAS build below and must fail there (a check that can fail).
FOREIGN_SYMS=' (xerbla_|ilaenv_|dlamch_|dsytrd_|dstemr_|dormtr_|openblas_[a-z_]*|gotoblas[A-Za-z_]*|_gfortran_[a-z_]*)$'
check_elf() {
  local f=$1 quiet=${2:-}
  local bad=0
  readelf -d "$f" >"$work/readelf"
  ldd "$f" >"$work/ldd"
  { nm "$f" 2>/dev/null || true; nm -D "$f" 2>/dev/null || true; } >"$work/syms"
  if grep -Eiq "NEEDED.*($FOREIGN)" "$work/readelf"; then
    [ -n "$quiet" ] || { echo "FAIL: $f links a BLAS/LAPACK/Fortran library:" >&2; grep NEEDED "$work/readelf" >&2; }
    bad=1
  fi
  if grep -Eiq "$FOREIGN" "$work/ldd"; then
    [ -n "$quiet" ] || { echo "FAIL: ldd $f:" >&2; cat "$work/ldd" >&2; }
    bad=1
  fi
  if grep -Eq "$FOREIGN_SYMS" "$work/syms"; then
    [ -n "$quiet" ] || { echo "FAIL: $f defines or imports BLAS/LAPACK/Fortran internals:" >&2; grep -E "$FOREIGN_SYMS" "$work/syms" | head >&2; }
    bad=1
  fi
  return $bad
}
check_elf "$bin"
# (nm's output is saved first: `nm | grep -q` fails under pipefail when grep exits early.)
nm "$bin" >"$work/nm"
# The eight that Clarabel references (dgesv_, dgemv_, dsymv_ are not, and the linker drops them).
for sym in dsyevr_ dpotrf_ dpotrs_ dgesdd_ dgesvd_ dgemm_ dsyrk_ dsyr2k_; do
  if ! grep -Eq " T $sym\$" "$work/nm"; then
    echo "FAIL: $bin does not define $sym (the Rust provider is not linked)" >&2
    exit 1
  fi
done
tests=$(cargo test --workspace --release --no-run --message-format=json 2>/dev/null |
  python3 -c 'import json,sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable"):
        print(m["executable"])')
n=0
for t in $tests; do
  check_elf "$t"
  n=$((n + 1))
done
echo "default build: $bin and $n test binaries link no BLAS/LAPACK/Fortran library"
readelf -d "$bin" | grep NEEDED

# 2. The default build's designs.
presets="paper paper-as-printed paper-identifier circle slip"
for p in $presets; do
  "$bin" design --preset "$p" --json >"$work/rust-$p.json"
done

# 3. The OpenBLAS build.
if ! dpkg -s libopenblas-dev >/dev/null 2>&1; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq libopenblas-dev >/dev/null
fi
cargo test --release --quiet -p neurotrack-lapack -p neurotrack-design --features neurotrack-design/openblas
cargo build --release --quiet --features openblas
readelf -d "$bin" >"$work/readelf-openblas"
nm "$bin" >"$work/nm-openblas"
if ! grep -q "NEEDED.*libopenblas" "$work/readelf-openblas"; then
  echo "FAIL: the openblas build does not link libopenblas" >&2
  exit 1
fi
if grep -Eq ' T dsyevr_$' "$work/nm-openblas"; then
  echo "FAIL: the openblas build still defines the Rust dsyevr_" >&2
  exit 1
fi
if check_elf "$bin" quiet; then
  echo "FAIL: check_elf does not detect the OpenBLAS build: it proves nothing" >&2
  exit 1
fi
echo "openblas build: links $(grep -o 'libopenblas[^]]*' "$work/readelf-openblas"), and check_elf rejects it"
for p in $presets; do
  "$bin" design --preset "$p" --json >"$work/openblas-$p.json"
done

# 4. Compare.
python3 - "$work" $presets <<'EOF'
import json, math, sys
work, presets = sys.argv[1], sys.argv[2:]

def fro(m):
    return math.sqrt(sum(x * x for row in m for x in row))

def rel(a, b):
    d = [[x - y for x, y in zip(ra, rb)] for ra, rb in zip(a, b)]
    return fro(d) / max(fro(a), 1e-300)

bad = 0
for p in presets:
    r = json.load(open(f"{work}/rust-{p}.json"))
    o = json.load(open(f"{work}/openblas-{p}.json"))
    for key, mat in (("riccati", "P"), ("theorem2", "K")):
        a, b = r[key], o[key]
        # "solved" is only reported for a design that passed its certification.
        if not (a.get("status") == "solved" and b.get("status") == "solved"):
            print(f"FAIL {p} {key}: not certified: {a.get('status')} / {b.get('status')}")
            bad += 1
            continue
        e = rel(a[mat], b[mat])
        ok = e <= 1e-6
        note = ""
        # A K on its norm cap ||K|| <= k_max (both builds) is a point of a face of optimal
        # solutions, not a unique optimum: a perturbation at round-off moves it along the face.
        # There the builds must agree on what the design certifies (the closed loop's slowest
        # pole, to 1e-6 relative) and on K to 1e-3.
        on_cap = key == "theorem2" and all(
            d.get("k_max") and d["k_norm"] >= (1 - 1e-5) * d["k_max"] for d in (a, b)
        )
        if not ok and on_cap:
            pole = abs(a["closed_loop_max_re"] - b["closed_loop_max_re"]) / abs(a["closed_loop_max_re"])
            ok = e <= 1e-3 and pole <= 1e-6
            note = f"  (K on its cap ||K|| = {a['k_norm']:.6g}: slowest pole agrees to {pole:.1e})"
        bad += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {p:18s} {key:9s} ||d{mat}||/||{mat}|| = {e:.1e}"
              f"  solve_ms rust {a['solve_ms']:.2f} openblas {b['solve_ms']:.2f}{note}")
sys.exit(1 if bad else 0)
EOF

# Back to the default build for the steps that follow.
cargo build --release --quiet
check_elf "$bin"
