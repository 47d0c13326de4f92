#!/usr/bin/env bash
# The Python package's type stubs (crates/neurotrack-py/python/neurotrack/__init__.pyi) match the
# runtime and serve user code:
#
#   bash scripts/stubtest.sh PYTHON
#
# PYTHON is the python of a virtualenv in which neurotrack (built from this checkout) and mypy
# are installed. Three checks, and the script exits nonzero if any of them fails:
#   1. `python -m mypy.stubtest neurotrack`: every name, parameter (name, kind, default),
#      static method and property of the stubs is the runtime's, and nothing public is missing
#      (no --ignore-missing-stub; private types of the stubs marked @type_check_only). With
#      crates/neurotrack-py/stubtest-allowlist.txt when that file exists (each entry says why).
#   2. Every public class, function, method, property, enum member and module-level or class
#      attribute of the stubs has a docstring (an AST scan of the .pyi).
#   3. `mypy --strict` on crates/neurotrack-py/tests/typing_sample.py (annotated user code of
#      the whole public API) against the installed package.
# The checks run in a temporary folder (no mypy cache, no config file of the checkout is read).
#
# Time budget: 2 minutes on 2 cores. Measured (mypy 2.5.0): 15 s on an idle machine
# (stubtest 10 s, the docstring scan under 1 s, mypy --strict 3 s), 32 s while a cargo build
# shared the 2 cores. Needs no network and no build: it checks the package already installed.
set -euo pipefail

if [ $# -ne 1 ]; then
    echo "usage: bash $0 PYTHON   (a venv's python with neurotrack and mypy installed)" >&2
    exit 2
fi
PY=$1
# A relative path still names the same python after the `cd` below.
case "$PY" in
    /*) ;;
    */*) PY=$PWD/$PY ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
pkg=$root/crates/neurotrack-py
stub=$pkg/python/neurotrack/__init__.pyi
sample=$pkg/tests/typing_sample.py
allowlist=$pkg/stubtest-allowlist.txt

"$PY" -c 'import neurotrack, mypy' || {
    echo "$PY cannot import neurotrack and mypy: install both into its virtualenv" >&2
    exit 2
}

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# An empty configuration: neither a mypy.ini of the checkout nor the user's is read.
printf '[mypy]\n' >mypy.ini

status=0

echo "-- stubtest neurotrack ($("$PY" -m mypy --version))"
# The stubs are the installed package's: say which, in case another copy is found first.
"$PY" -c 'import neurotrack, os; print("   package:", os.path.dirname(neurotrack.__file__))'
args=(--strict-type-check-only --mypy-config-file mypy.ini)
if [ -f "$allowlist" ]; then
    args+=(--allowlist "$allowlist")
fi
"$PY" -m mypy.stubtest "${args[@]}" neurotrack || status=1

echo "-- docstrings of the stubs"
"$PY" - "$stub" <<'EOF' || status=1
"""Report every public definition of a .pyi without a docstring (exit 1 if any)."""
import ast
import sys

path = sys.argv[1]
tree = ast.parse(open(path, encoding="utf-8").read(), path)
missing = []


def has_doc(body):
    return bool(body) and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
        and isinstance(body[0].value.value, str)


def public(name):
    # Dunders that are methods count (documented behaviour); private names do not.
    return not name.startswith("_") or (name.startswith("__") and name.endswith("__"))


def scan(body, prefix):
    for i, node in enumerate(body):
        nxt = body[i + 1] if i + 1 < len(body) else None
        attr_doc = isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant) \
            and isinstance(nxt.value.value, str)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            if public(node.name) or node.name == "_repr_html_" or isinstance(node, ast.ClassDef):
                if not has_doc(node.body):
                    missing.append(f"{path}:{node.lineno}: {prefix}{node.name}")
            if isinstance(node, ast.ClassDef):
                scan(node.body, f"{prefix}{node.name}.")
        elif isinstance(node, (ast.AnnAssign, ast.Assign)):
            targets = [node.target] if isinstance(node, ast.AnnAssign) else node.targets
            for t in targets:
                # Attributes and enum members; dunder attributes (__all__, __hash__) and private
                # aliases are exempt.
                if isinstance(t, ast.Name) and not t.id.startswith("_") and not attr_doc:
                    missing.append(f"{path}:{node.lineno}: {prefix}{t.id}")


if not has_doc(tree.body):
    missing.append(f"{path}:1: the module")
scan(tree.body, "")
for m in missing:
    print(f"error: no docstring: {m}")
print(f"{len(missing)} public definitions without a docstring" if missing else "   all documented")
sys.exit(1 if missing else 0)
EOF

echo "-- mypy --strict tests/typing_sample.py"
"$PY" -m mypy --strict --cache-dir=/dev/null --config-file mypy.ini "$sample" || status=1

if [ "$status" -ne 0 ]; then
    echo "FAIL: the stubs of neurotrack (see above)" >&2
fi
exit "$status"
