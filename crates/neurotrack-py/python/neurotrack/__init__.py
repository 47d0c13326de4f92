"""neurotrack: robust trajectory tracking of unicycle robots, from Python.

The engine of the ``neurotrack`` command-line tool (the paper's DNN identifier + integral
sliding-mode controller, the baselines, the LMI design, sweeps), with the CLI's vocabulary:

>>> import neurotrack as nt
>>> scn = nt.Scenario.preset("paper")
>>> scn.set("disturbance.d2.offset", 0.3)          # validated like a scenario file
>>> r = nt.run(scn, controller="c30", duration=10)
>>> r.status, r.metrics["rms_e"]                    # the keys of metrics.json
>>> r.series["e1"]                                  # float64 NumPy arrays, one per CSV column

Simulations release the GIL (threads run in parallel) and poll for Ctrl-C. Scenarios, specs and
results pickle (a scenario as its TOML text), so they work in multiprocessing/joblib/Dask workers.
"""

from __future__ import annotations

import html as _html
import json as _json
import warnings as _warnings
from enum import Enum
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union
import os

import numpy as _np

from . import _native
from ._errors import (
    ConfigError,
    DesignInfeasible,
    LoopError,
    NeurotrackError,
    NeurotrackWarning,
    OutputError,
    ParseError,
    RunStopped,
)
from ._native import ControlLoop, Scenario, SweepSpec

__version__: str = _native.__version__

#: The columns of ``timeseries.csv``, in order (the keys of :attr:`RunResult.series`).
SERIES_COLUMNS: Tuple[str, ...] = tuple(_native.SERIES_COLUMNS)

#: The metric names of a sweep's runs (``runs.csv`` columns), in order.
SWEEP_METRICS: Tuple[str, ...] = tuple(_native.SWEEP_METRICS)

__all__ = [
    "ConfigError",
    "ControlLoop",
    "DesignInfeasible",
    "LoopError",
    "NeurotrackError",
    "NeurotrackWarning",
    "OutputError",
    "ParseError",
    "RunResult",
    "RunStatus",
    "RunStopped",
    "SERIES_COLUMNS",
    "SWEEP_METRICS",
    "Scenario",
    "SweepResult",
    "SweepSpec",
    "controllers",
    "compare",
    "design",
    "falsify",
    "paper",
    "plot",
    "presets",
    "robot_check",
    "run",
    "sweep",
]


def _warn(messages: Iterable[str], stacklevel: int = 3) -> None:
    """Each distinct message once through :func:`warnings.warn` as a :class:`NeurotrackWarning`."""
    seen = set()
    for m in messages:
        if m not in seen:
            seen.add(m)
            _warnings.warn(m, NeurotrackWarning, stacklevel=stacklevel)


def _html_table(rows: Iterable[Tuple[str, Any]], title: str) -> str:
    """A two-column HTML table (escaped) under a bold title, for ``_repr_html_``."""
    body = "".join(
        f"<tr><td><code>{_html.escape(str(k))}</code></td><td>{_html.escape(_fmt(v))}</td></tr>"
        for k, v in rows
    )
    return f"<div><b>{_html.escape(title)}</b><table><tbody>{body}</tbody></table></div>"


def _fmt(v: Any) -> str:
    """A metric value for a table: floats with 6 significant digits, None as an empty cell."""
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def presets() -> List[str]:
    """The names of the embedded presets (as ``neurotrack presets`` lists them)."""
    return list(_native.PRESETS)


def controllers() -> Dict[str, str]:
    """The controllers, ``{name: one-line description}``, in the CLI's order."""
    return dict(_native.CONTROLLERS)


class RunStatus(str, Enum):
    """How a run ended (the ``status`` of metrics.json); compares equal to its string."""

    OK = "ok"
    BARRIER_VIOLATED = "barrier_violated"
    DIVERGED = "diverged"

    def __str__(self) -> str:
        return self.value


def _status(s: str) -> Union[RunStatus, str]:
    try:
        return RunStatus(s)
    except ValueError:
        return s


class RunResult:
    """The result of :func:`run`: what ``neurotrack run`` writes, in memory.

    Attributes:
        status: a :class:`RunStatus` (``ok``, ``barrier_violated``, ``diverged``).
        metrics: the metrics.json object as a dict (same keys, same float values).
        series: ``{column: numpy.ndarray}``, float64, one per timeseries.csv column.
        controller, preset, message, warnings: shortcuts into ``metrics``.

    A stopped run is a result, as in the CLI; :meth:`raise_for_status` raises
    :class:`RunStopped` for callers who want an exception. Results pickle.
    """

    __slots__ = {
        "metrics": "The metrics.json object as a dict (same keys, same float values).",
        "series": "``{column: numpy.ndarray}``, float64, one per timeseries.csv column.",
    }

    def __init__(self, metrics: Dict[str, Any], series: Dict[str, _np.ndarray]) -> None:
        self.metrics = metrics
        self.series = series

    @property
    def status(self) -> Union[RunStatus, str]:
        """How the run ended."""
        return _status(self.metrics["status"])

    @property
    def ok(self) -> bool:
        """Whether the status is ``ok``."""
        return self.metrics["status"] == "ok"

    @property
    def controller(self) -> str:
        """The controller's name."""
        return self.metrics["controller"]

    @property
    def requirements(self) -> Dict[str, Dict[str, Any]]:
        """The margins of the scenario's ``[requirements]``: per requirement that applies,
        ``{"margin", "satisfied", "t_worst", "stopped"}`` (empty without requirements)."""
        req: Dict[str, Dict[str, Any]] = self.metrics.get("requirements", {})
        return req

    @property
    def preset(self) -> str:
        """The scenario's name."""
        return self.metrics["preset"]

    @property
    def message(self) -> Optional[str]:
        """The diagnosis when the run stopped, else None."""
        return self.metrics.get("message")

    @property
    def warnings(self) -> List[str]:
        """The validation warnings."""
        return list(self.metrics.get("warnings", []))

    def raise_for_status(self) -> "RunResult":
        """Raise :class:`RunStopped` unless the status is ``ok``; return ``self`` otherwise."""
        if not self.ok:
            raise RunStopped(
                f"{self.preset} / {self.controller}: status {self.metrics['status']}"
                + (f": {self.message}" if self.message else ""),
                self,
            )
        return self

    def to_pandas(self, index: Optional[str] = None) -> Any:
        """The series as a ``pandas.DataFrame``: the columns of timeseries.csv with a range index
        (the default), or indexed by the column ``index`` (``to_pandas(index="t")``: time as the
        index, for ``df.plot()`` and ``df.loc[10:20]``).

        pandas is not a dependency of neurotrack: this raises ImportError without it.
        """
        import pandas as pd

        if index is not None and index not in SERIES_COLUMNS:
            raise ValueError(f"index {index!r} is not a series column: one of {SERIES_COLUMNS}")
        df = pd.DataFrame({k: self.series[k] for k in SERIES_COLUMNS})
        return df.set_index(index) if index is not None else df

    def flat_metrics(self) -> Dict[str, Any]:
        """The metrics as one flat dict: nested objects joined with dots
        (``requirements.error_after.margin``, ``diagnostics.<key>``), lists of numbers indexed
        (``name.0``), the ``warnings`` list left out (see :attr:`warnings`). For
        ``pandas.Series(r.flat_metrics())`` or a DataFrame row per run."""
        out: Dict[str, Any] = {}

        def walk(prefix: str, v: Any) -> None:
            if isinstance(v, dict):
                for k, x in v.items():
                    walk(f"{prefix}.{k}" if prefix else str(k), x)
            elif isinstance(v, list):
                for i, x in enumerate(v):
                    walk(f"{prefix}.{i}", x)
            else:
                out[prefix] = v

        for k, v in self.metrics.items():
            if k != "warnings":
                walk(k, v)
        return out

    def _repr_html_(self) -> str:
        """The status and the scalar metrics as an HTML table (Jupyter)."""
        rows = [(k, v) for k, v in self.flat_metrics().items() if not isinstance(v, str)]
        title = (
            f"RunResult: {self.preset} / {self.controller}, status {self.metrics['status']}, "
            f"{len(self.series.get('t', []))} rows"
        )
        msg = f"<p>{_html.escape(self.message)}</p>" if self.message else ""
        return _html_table(rows, title) + msg

    def __getstate__(self) -> Tuple[Dict[str, Any], Dict[str, _np.ndarray]]:
        return (self.metrics, self.series)

    def __setstate__(self, state: Tuple[Dict[str, Any], Dict[str, _np.ndarray]]) -> None:
        self.metrics, self.series = state

    def __repr__(self) -> str:
        rms = self.metrics.get("rms_e")
        return (
            f"RunResult(preset={self.preset!r}, controller={self.controller!r}, "
            f"status={self.metrics['status']!r}, rms_e={rms!r}, rows={len(self.series['t'])})"
        )


DesignArg = Union[None, str, "os.PathLike[str]", Dict[str, Any]]


def run(
    scenario: Scenario,
    controller: Any = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    design: DesignArg = None,
    series: bool = True,
    label: Optional[str] = None,
) -> RunResult:
    """Simulate ``scenario`` with one controller, as ``neurotrack run`` does.

    Args:
        scenario: the scenario (not modified).
        controller: a name from :func:`controllers`; None runs the scenario's own
            ``controller``; or your own controller: any object with
            ``update(t, pose, ref) -> (v, omega)`` (``pose = (x, y, theta)``,
            ``ref = (x_d, y_d, theta_d, v_d, omega_d)``) and optionally ``reset(scenario)``,
            called once before the run. It is sampled as a built-in controller is (every step,
            or every control period of a ``[robot]``), with the same metrics and series. An
            exception raised in ``update`` stops the run and is raised by ``run`` with a note
            giving ``t``. Its run holds the GIL (one Python call per sample).
        label: the name of your controller in the result (default: its class's name).
        duration: override of the horizon, s (``--duration``).
        dt: override of the step, s (``--dt``).
        design: the nominal gain K from an LMI design (``--design``): ``"auto"`` designs now,
            a path reads a design JSON file, a dict is a design as :func:`design` returns it.
        series: keep the time series (default); ``False`` computes only the metrics (as a
            sweep does) and leaves ``series`` empty, for long horizons or many runs.

    Returns:
        a :class:`RunResult` with the status, the metrics (the metrics.json object) and the
        series (NumPy float64 arrays built in Rust: no Python runs per simulation step).

    Raises:
        ConfigError: a rule is broken (the same field, rule and message as the CLI), or the
            series (21 float64 columns per step) cannot be allocated (field ``duration``).
        DesignInfeasible: ``design="auto"`` and the LMIs are infeasible.
        OutputError: a design file cannot be read.
        KeyboardInterrupt: Ctrl-C during the run on the main thread (seen within 4096 steps,
            a few ms; the run is abandoned).

    The GIL is released while simulating: runs in several threads run in parallel.
    """
    text, cols = _native.run(scenario, controller, duration, dt, design, series, label)
    result = RunResult(_json.loads(text), dict(zip(SERIES_COLUMNS, cols)))
    _warn(result.warnings)
    return result


def design(scenario: Scenario) -> Dict[str, Any]:
    """The LMI design of ``scenario``: the dict ``neurotrack design --json`` prints.

    P from inequality (15) and K from Theorem 2, certified, and the check of the paper's printed
    P and K. Raises :class:`DesignInfeasible` (with the report as ``.design``) when an LMI is
    infeasible, :class:`ConfigError` for a bad scenario.
    """
    text, failure = _native.design(scenario)
    report = _json.loads(text)
    if failure is not None:
        raise DesignInfeasible(failure, report)
    return report


class SweepResult:
    """The result of :func:`sweep`: the runs as columns and the summary.

    Attributes:
        runs: ``{"sample": int64 array, "controller": [str], "status": [str],
            "message": [str | None], "params": {path: float64 array},
            "metrics": {name: float64 array (NaN where the metric is null)}}``,
            one entry per (sample, controller), sorted as in runs.csv.
        summary: the summary.json object (per-controller statistics and worst cases).
        summary_md: the text of summary.md.
        shard: ``(i, N)`` covered.
    """

    __slots__ = {
        "runs": "The runs as columns (see the class docstring), sorted as in runs.csv.",
        "summary": "The summary.json object (per-controller statistics and worst cases).",
        "summary_md": "The text of summary.md.",
        "shard": "``(i, N)``: the shard covered.",
    }

    def __init__(
        self,
        runs: Dict[str, Any],
        summary: Dict[str, Any],
        summary_md: str,
        shard: Tuple[int, int],
    ) -> None:
        self.runs = runs
        self.summary = summary
        self.summary_md = summary_md
        self.shard = shard

    def __len__(self) -> int:
        return len(self.runs["sample"])

    def to_pandas(self) -> Any:
        """The runs as a ``pandas.DataFrame`` (columns as runs.csv; needs pandas)."""
        import pandas as pd

        cols: Dict[str, Any] = {
            "sample": self.runs["sample"],
            "controller": self.runs["controller"],
        }
        cols.update(self.runs["params"])
        cols["status"] = self.runs["status"]
        cols.update(self.runs["metrics"])
        cols["message"] = self.runs["message"]
        return pd.DataFrame(cols)

    def __getstate__(self) -> Tuple[Any, ...]:
        return (self.runs, self.summary, self.summary_md, self.shard)

    def __setstate__(self, state: Tuple[Any, ...]) -> None:
        self.runs, self.summary, self.summary_md, self.shard = state

    def __repr__(self) -> str:
        return f"SweepResult(sweep={self.summary.get('sweep')!r}, runs={len(self)}, shard={self.shard})"

    def _repr_html_(self) -> str:
        """summary.md's tables as HTML (Jupyter): per controller, the status counts and the
        statistics of the metrics."""
        status: Dict[str, Dict[str, int]] = {}
        for c, st in zip(self.runs["controller"], self.runs["status"]):
            status.setdefault(c, {}).setdefault(st, 0)
            status[c][st] += 1
        rows = [(c, ", ".join(f"{k}: {n}" for k, n in sorted(d.items()))) for c, d in status.items()]
        title = f"SweepResult {self.summary.get('sweep')!r}: {len(self)} runs, shard {self.shard}"
        return _html_table(rows, title) + f"<pre>{_html.escape(self.summary_md)}</pre>"


def sweep(
    spec: SweepSpec,
    jobs: Optional[int] = None,
    shard: Union[None, str, Tuple[int, int]] = None,
    lanes: int = 4,
    lane_math: str = "exact",
    controllers: Optional[Dict[str, Any]] = None,
    progress: Union[None, bool, Callable[[int, int], None]] = None,
) -> SweepResult:
    """Run a grid or Monte-Carlo sweep in parallel, as ``neurotrack sweep`` does (nothing written).

    Args:
        spec: the sweep (:meth:`SweepSpec.from_file` / :meth:`SweepSpec.from_toml`).
        jobs: worker threads (default: all cores). At most the number of runs of the shard and
            4 per available core: a larger value is lowered to that, with a RuntimeWarning.
        shard: only shard ``i`` of ``N`` (0-based): ``"i/N"`` or ``(i, N)``.
        lanes: runs stepped at once per thread, ``4`` (SIMD lanes, the default: four a batch,
            eight on AVX-512) or ``1``, as ``--lanes``; the results are the same bit for bit.
        lane_math: ``"exact"`` or ``"vector"``, as ``--lane-math``: accepted and without
            effect (both give the same bits).
        controllers: your own controllers, ``{label: factory}``, run on every sample after the
            spec's: ``factory(scenario)`` makes the controller of one run (an object with
            ``update(t, pose, ref) -> (v, omega)``, see :func:`run`). With them the sweep runs
            serially (``jobs = 1``: every call holds the GIL); the first exception they raise
            is raised after the sweep, with a note giving the label and ``t``.
        progress: ``None`` (default): a tqdm bar when tqdm is installed (``tqdm.auto``: the
            notebook bar in Jupyter), nothing otherwise; ``True``: the tqdm bar (ImportError
            without tqdm); ``False``: nothing; a callable:
            ``progress(done, total)`` in runs, at the start, at most every 100 ms and at the end
            (from a worker thread, with the GIL; an exception it raises stops the sweep and is
            raised by ``sweep``).

    The GIL is released; Ctrl-C cancels between chunks of about ``2 * jobs`` samples.
    The rows and summary are the same as the CLI's runs.csv and summary.json.
    """
    bar: Any = None
    callback: Optional[Callable[[int, int], None]] = None
    if callable(progress):
        callback = progress
    elif progress is None or progress is True:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            if progress is True:
                raise ImportError("progress=True needs tqdm: pip install tqdm") from None
        else:
            bar = tqdm(total=spec.n_samples * len(spec.controllers), desc=spec.name, unit="run")

            def callback(done: int, total: int) -> None:
                bar.total = total
                bar.n = done
                bar.refresh()

    elif progress is not False:
        raise TypeError("progress must be None, True, False or a callable(done, total)")
    try:
        d = _native.sweep(spec, jobs, shard, lanes, lane_math, controllers, callback)
    finally:
        if bar is not None:
            bar.close()
    runs = {k: d[k] for k in ("sample", "controller", "status", "message", "params", "metrics")}
    return SweepResult(runs, _json.loads(d["summary_json"]), d["summary_md"], tuple(d["shard"]))


def paper(
    out_dir: Union[str, "os.PathLike[str]"],
    force: bool = False,
    duration: Optional[float] = None,
    robot: Optional[str] = None,
) -> Dict[str, Any]:
    """Reproduce the paper into ``out_dir``, as ``neurotrack paper --out OUT_DIR`` does.

    Writes report.html, metrics.json, metrics.md and Figures 2-7 under the CLI's output-folder
    rules (a folder holding files neurotrack did not write is refused unless ``force``).
    Returns ``{"runs": {label: metrics dict}, "findings": [str]}``. ``robot`` puts a robot
    preset between every run's controller and plant (``paper --robot NAME``).

    The GIL is released. Ctrl-C on the main thread raises KeyboardInterrupt once the runs have
    stopped (within 4096 steps; the LMI design that comes first, about a second, is not
    interrupted); nothing is written then and the folder keeps its previous set.
    """
    runs, findings = _native.paper(os.fspath(out_dir), force, duration, robot)
    return {
        "runs": {label: _json.loads(text) for label, text in runs},
        "findings": list(findings),
    }


def robot_check(
    scenario: Scenario,
    out_dir: Union[str, "os.PathLike[str]"],
    controllers: Optional[List[str]] = None,
    force: bool = False,
) -> Dict[str, Any]:
    """Will it run on my robot? ``neurotrack robot-check`` on ``scenario``, which has a robot
    (``scenario.set("robot", "turtlebot3-burger")`` or a ``[robot]`` table).

    Every controller (or those named) at control periods of dt, 10, 20 and 50 ms, with no delay
    and with a delay of one period, on the reference as it is and time-scaled to fit the robot.
    Writes verdicts.json, verdicts.md, robot_check_rms_e.svg/.png and report.html into
    ``out_dir`` under the CLI's output-folder rules, and returns verdicts.json as a dict:
    ``robot``, ``limits``, ``time_scale`` (``factor``, ``time_scale``, ``limit``, the peaks),
    ``periods_s`` and ``verdicts`` (one dict per cell). The GIL is released; Ctrl-C stops it.
    """
    text = _native.robot_check(scenario, os.fspath(out_dir), controllers, force)
    result: Dict[str, Any] = _json.loads(text)
    return result


def compare(
    scenario: Scenario,
    out_dir: Union[str, "os.PathLike[str]"],
    controllers: Optional[Sequence[Any]] = None,
    force: bool = False,
    duration: Optional[float] = None,
) -> Dict[str, Any]:
    """``neurotrack compare`` on ``scenario``: each controller run on it, metrics.json, metrics.md
    and the compare_*.svg/.png figures written into ``out_dir`` under the CLI's output-folder
    rules (``force=True`` as ``--force``). Each item of ``controllers`` is a built-in name, your
    own controller object (``update(t, pose, ref) -> (v, omega)``, optional ``reset(scenario)``;
    labelled by its class's name as in :func:`run`) or a ``(label, object)`` pair; ``None`` runs
    the CLI's default set. Returns metrics.json as a dict (``runs``: label -> the keys of
    ``neurotrack run``'s metrics.json). An exception raised in ``update`` is raised with ``t``.
    """
    text = _native.compare(scenario, os.fspath(out_dir), controllers, force, duration)
    result: Dict[str, Any] = _json.loads(text)
    _warn(w for r in result.get("runs", {}).values() for w in r.get("warnings", []))
    return result


def falsify(
    spec: Union[str, "os.PathLike[str]", Dict[str, Any]],
    out_dir: Union[str, "os.PathLike[str]"],
    force: bool = False,
    base_dir: Union[str, "os.PathLike[str]", None] = None,
) -> Dict[str, Any]:
    """What breaks my controller? ``neurotrack falsify`` on ``spec``: a falsify TOML file's path,
    or its content as a dict (``{"name": ..., "base": "paper", "controllers": [...],
    "requirements": {...}, "falsify": {"budget": 48, "seed": 0, "params": {path: [lo, hi]}}}``,
    relative ``scenario`` paths resolved against ``base_dir``).

    Searches the box for the run of each controller with the smallest requirement margin
    (argmin's particle swarm, each generation in lanes), writes search.csv, falsify.json,
    worst.toml, worst_CONTROLLER.toml, report.html and falsify_*.svg/.png into ``out_dir``
    under the CLI's output-folder rules (``force=True`` as ``--force``), and returns falsify.json
    as a dict: per controller ``violated``, ``first_violation``, ``worst`` (``x``,
    ``min_margin``, ``requirements``, ``status``) and ``progress``. Bad specs raise
    :class:`ConfigError` before any run. The GIL is released; Ctrl-C stops it.
    """
    if isinstance(spec, dict):
        text = _native.falsify(
            os.fspath(out_dir),
            json=_json.dumps(spec),
            base_dir=os.fspath(base_dir) if base_dir is not None else ".",
            force=force,
        )
    else:
        text = _native.falsify(os.fspath(out_dir), path=os.fspath(spec), force=force)
    result: Dict[str, Any] = _json.loads(text)
    return result


def _scenario_from_toml(text: str) -> Scenario:
    """Unpickle a :class:`Scenario` (pickled as its TOML text)."""
    return Scenario.from_toml(text)


def _spec_from_toml(text: str, base_dir: str) -> SweepSpec:
    """Unpickle a :class:`SweepSpec` (pickled as its TOML text and folder)."""
    return SweepSpec.from_toml(text, base_dir)


# Last: `plot` uses RunResult. It imports matplotlib only when a plot is drawn.
from . import plot  # noqa: E402
