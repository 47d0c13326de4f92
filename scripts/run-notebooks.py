#!/usr/bin/env python3
"""Execute the example notebooks and fail on the first error of each, or on stored outputs.

Every `examples/notebooks/*.ipynb` (or the notebooks given as arguments) is first checked to be
stored clean: no code cell with outputs or an execution count. Then each is executed in memory
with nbclient, in a fresh kernel of *this* interpreter, with the repository root as working
directory and a timeout of 300 s per cell. Nothing is written: the executed notebooks are thrown
away, the repository is left as it was.

The kernel: a kernel spec `python3` written into a temporary directory (argv: this interpreter,
`-m ipykernel_launcher`), read by a KernelSpecManager that looks only there. So no kernel spec
has to be installed (`python -m ipykernel install --user` is not needed) and a `python3` kernel
of another environment, installed for the user or the system, is never picked up.

Needs, in the interpreter that runs it: nbclient, nbformat, ipykernel, and what the notebooks
import (neurotrack, numpy, pandas, matplotlib):

    pip install nbclient nbformat ipykernel matplotlib pandas
    python scripts/run-notebooks.py [NOTEBOOK.ipynb ...]

A cell is named by its index among all the notebook's cells (0-based, markdown included, as
nbformat counts them) and its first line. Prints each notebook's wall time (kernel start
included). Exit status: 0 when every notebook is clean and runs; 1 when
one is not (each failure named by notebook and cell); 2 on bad usage.
"""

from __future__ import annotations

import os
import pathlib
import re
import sys
import tempfile
import time
from typing import List, Optional, Tuple

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "examples" / "notebooks"
CELL_TIMEOUT_S = 300
KERNEL_NAME = "python3"
ANSI = re.compile(r"\x1b\[[0-9;]*m")  # the colours of IPython's tracebacks


def rel(path: pathlib.Path) -> str:
    """`path` relative to the repository root when it is inside it."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def first_line(source: str) -> str:
    """The first non-empty line of a cell's source, shortened (to name the cell)."""
    for line in source.splitlines():
        if line.strip():
            return line.strip()[:70]
    return "(empty)"


def stored_outputs(nb) -> List[str]:
    """Why `nb` is not stored clean: one entry per code cell with outputs or an execution count."""
    problems = []
    for i, cell in enumerate(nb.cells):
        if cell.get("cell_type") != "code":
            continue
        what = []
        if cell.get("outputs"):
            what.append(f"{len(cell['outputs'])} stored output(s)")
        if cell.get("execution_count") is not None:
            what.append(f"execution_count {cell['execution_count']}")
        if what:
            problems.append(f"cell {i} ({first_line(cell.get('source', ''))!r}): {', '.join(what)}")
    return problems


def execute(nb, kernel_dirs: List[str]) -> Tuple[Optional[str], float]:
    """Run every code cell of `nb` (in memory) in a fresh kernel; return (error or None, wall s).

    The error names the cell (index and first line) and carries the kernel's traceback.
    """
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    ksm = KernelSpecManager(kernel_dirs=kernel_dirs, ensure_native_kernel=False)
    km = AsyncKernelManager(kernel_name=KERNEL_NAME, kernel_spec_manager=ksm)
    client = NotebookClient(
        nb,
        km=km,
        timeout=CELL_TIMEOUT_S,
        allow_errors=False,
        resources={"metadata": {"path": str(ROOT)}},
    )
    env = dict(os.environ)
    env.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")  # ipykernel's debugger warning on 3.11+
    t0 = time.perf_counter()
    n = 0
    try:
        with client.setup_kernel(cleanup_kc=True, env=env):
            for i, cell in enumerate(nb.cells):
                if cell.get("cell_type") != "code":
                    continue
                n += 1
                try:
                    client.execute_cell(cell, i, execution_count=n)
                except (CellExecutionError, CellTimeoutError, DeadKernelError) as exc:
                    name = f"cell {i} ({first_line(cell.get('source', ''))!r})"
                    text = ANSI.sub("", str(exc))
                    return f"{name} failed: {type(exc).__name__}:\n{text}", time.perf_counter() - t0
    except Exception as exc:  # the kernel did not start, or died outside a cell
        return f"kernel failure: {type(exc).__name__}: {exc}", time.perf_counter() - t0
    return None, time.perf_counter() - t0


def main(argv: List[str]) -> int:
    try:
        import nbformat
    except ImportError as exc:
        print(f"run-notebooks: {exc}: pip install nbclient nbformat ipykernel", file=sys.stderr)
        return 2
    try:
        import ipykernel.kernelspec
        import nbclient  # noqa: F401
    except ImportError as exc:
        print(f"run-notebooks: {exc}: pip install nbclient nbformat ipykernel", file=sys.stderr)
        return 2

    if any(a.startswith("-") for a in argv):
        print(__doc__, file=sys.stderr)
        return 2
    paths = [pathlib.Path(a) for a in argv] or sorted(NOTEBOOKS.glob("*.ipynb"))
    if not paths:
        print(f"run-notebooks: no notebook in {rel(NOTEBOOKS)}", file=sys.stderr)
        return 1

    failures: List[str] = []
    notebooks = []
    for path in paths:
        try:
            nb = nbformat.read(str(path), as_version=4)
        except Exception as exc:
            failures.append(f"{rel(path)}: cannot be read as a notebook: {exc}")
            continue
        problems = stored_outputs(nb)
        if problems:
            failures.append(
                f"{rel(path)}: stored with outputs (clear them before committing):\n  "
                + "\n  ".join(problems)
            )
        notebooks.append((path, nb))

    with tempfile.TemporaryDirectory(prefix="run-notebooks-") as tmp:
        kernels = pathlib.Path(tmp) / "kernels"
        kernels.mkdir()
        ipykernel.kernelspec.write_kernel_spec(path=str(kernels / KERNEL_NAME))
        print(f"kernel: {sys.executable} (ipykernel {ipykernel.__version__}), cwd {ROOT}")
        total = 0.0
        for path, nb in notebooks:
            error, wall = execute(nb, [str(kernels)])
            total += wall
            status = "ok" if error is None else "FAILED"
            print(f"{rel(path)}: {status} in {wall:.1f} s", flush=True)
            if error is not None:
                failures.append(f"{rel(path)}: {error}")
        print(f"{len(notebooks)} notebook(s) executed in {total:.1f} s")

    if failures:
        print(f"\n{len(failures)} failure(s):", file=sys.stderr)
        for f in failures:
            print(f"- {f}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
