"""neurotrack: robust trajectory tracking of unicycle robots, from Python.

The engine of the ``neurotrack`` command-line tool (the paper's DNN identifier + integral
sliding-mode controller, the baselines, the LMI design, sweeps), with the CLI's vocabulary.
Simulations release the GIL and poll for Ctrl-C; scenarios, specs and results pickle.

These stubs follow the runtime exactly (checked by ``python -m mypy.stubtest neurotrack``,
``scripts/stubtest.sh``): parameter names, defaults, static methods and properties are the
ones of ``__init__.py`` and of the native module ``neurotrack._native`` (lib.rs).
"""

import os
import pathlib
from enum import Enum
from typing import (
    Any,
    Callable,
    ClassVar,
    Dict,
    List,
    Mapping,
    Optional,
    Protocol,
    Sequence,
    Tuple,
    Union,
    final,
    type_check_only,
)

import numpy as np
import numpy.typing as npt

from . import plot as plot

from ._errors import (
    ConfigError as ConfigError,
    DesignInfeasible as DesignInfeasible,
    LoopError as LoopError,
    NeurotrackError as NeurotrackError,
    NeurotrackWarning as NeurotrackWarning,
    OutputError as OutputError,
    ParseError as ParseError,
    RunStopped as RunStopped,
)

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

__version__: str
"""The package's version (the workspace's version, as ``neurotrack --version`` prints it)."""

SERIES_COLUMNS: Tuple[str, ...]
"""The columns of ``timeseries.csv``, in order (the keys of :attr:`RunResult.series`)."""

SWEEP_METRICS: Tuple[str, ...]
"""The metric names of a sweep's runs (``runs.csv`` columns), in order."""

_Path = Union[str, "os.PathLike[str]"]
# A value of a scenario field: what ``Scenario.set`` converts (bool, int, float, str, a list,
# tuple or dict of them; NumPy scalars and arrays of bools, integers and floats as their Python
# values; anything else with ``__float__`` as a float).
_Value = Union[
    bool, int, float, str, Sequence[Any], Dict[str, Any], np.generic, npt.NDArray[Any]
]
# The reference sample ``(x_d, y_d, theta_d, v_d, omega_d)``.
_RefSample = Tuple[float, float, float, float, float]

@type_check_only
class _UserController(Protocol):
    """Your own controller, as :func:`run` and :func:`compare` call it: ``update(t, pose, ref)``
    with ``pose = (x, y, theta)`` and ``ref = (x_d, y_d, theta_d, v_d, omega_d)`` (tuples of
    floats, passed by position), returning the command ``(v, omega)`` as a tuple of two floats.
    An optional ``reset(scenario)`` is called once before each run (not part of this protocol:
    it may be absent)."""

    def update(
        self, t: float, pose: Tuple[float, float, float], ref: _RefSample, /
    ) -> Tuple[float, float]:
        """The command ``(v, omega)`` at ``t`` on the measured pose and the reference sample."""

def presets() -> List[str]:
    """The names of the embedded presets (as ``neurotrack presets`` lists them)."""

def controllers() -> Dict[str, str]:
    """The controllers, ``{name: one-line description}``, in the CLI's order."""

@final
class Scenario:
    """A complete scenario: reference, disturbances, initial pose, horizon and controllers.

    Build it with :meth:`preset`, :meth:`from_toml`, :meth:`from_file` or :meth:`from_dict`,
    exactly as the CLI reads them; change fields with :meth:`set` / :meth:`update`, validated
    like a scenario file. Pickles as its TOML text; compares by value (and is not hashable).
    """

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @staticmethod
    def preset(name: str) -> "Scenario":
        """An embedded preset (see :func:`presets`); ConfigError for an unknown name."""
    @staticmethod
    def from_toml(text: str) -> "Scenario":
        """A scenario from TOML text, read as ``--config`` reads a file (``base = "preset"``
        resolved, unknown keys and wrong types rejected: ParseError; more than the 1 MiB of a
        file: ConfigError, before parsing)."""
    @staticmethod
    def from_file(path: _Path) -> "Scenario":
        """A scenario file, as ``--config`` reads it (at most 1 MiB, only a regular file: not a
        FIFO or a device; OutputError if it cannot be read). Read without the GIL."""
    @staticmethod
    def from_dict(d: Dict[str, Any]) -> "Scenario":
        """A scenario from a dict of its fields (complete, as :meth:`to_dict` gives it, or
        partial with ``base``), read as :meth:`from_toml` reads a file (unknown keys and wrong
        types: ParseError; :meth:`check` validates the rules)."""
    def to_toml(self, comments: bool = False) -> str:
        """The complete scenario as TOML text. ``comments=True`` puts a ``# path: unit; rule``
        line before every documented field (as ``neurotrack presets --show`` prints it); the
        text parses back to the same scenario either way."""
    def to_dict(self) -> Dict[str, Any]:
        """The complete scenario as a dict (the table :meth:`to_toml` prints; :meth:`from_dict`
        reads it back)."""
    def get(self, path: str) -> Any:
        """The value of one field by its dotted path (as :meth:`set` takes it; numeric
        components index arrays), as Python data (float, int, bool, str, list, dict) of the
        complete scenario; ConfigError for an unknown path, naming the keys known where it
        stops."""
    def describe(self, path: str) -> Dict[str, Any]:
        """One field by its dotted path (as :meth:`get` takes it): ``{"path", "value", "doc"}``,
        with ``doc`` the field's unit and rule as the CLI documents them (``neurotrack presets
        --show``), or None for a field without a documentation line. ConfigError for an unknown
        path."""
    def set(self, path: str, value: _Value) -> None:
        """Set one field by its dotted path (``"disturbance.d2.offset"``; numeric components
        index arrays: ``"disturbance.d1.sines.0.amp"``), then validate the whole scenario as the
        CLI does. On error (ConfigError with ``.field`` and ``.rule``) the scenario is unchanged.
        NumPy bools, integers, floats and arrays of them are taken as their Python values.

        Bounded: the path at most 256 bytes and 16 components; the value at most 32 lists/dicts
        deep (a list that contains itself is refused) and no larger than a 1 MiB scenario file
        (one unit per number, list, dict and character); ints within 64 bits. Beyond a bound:
        ConfigError naming the field."""
    def update(
        self, edits: Union[Dict[str, Any], Sequence[Tuple[str, _Value]]]
    ) -> None:
        """Set several dotted paths at once (a dict or ``(path, value)`` pairs), validated once
        at the end (for fields that are only valid together). The bounds of :meth:`set`, the
        size one budget for all the values."""
    def apply_design(self, design: Union[str, Dict[str, Any]]) -> None:
        """Use a design (a dict as :func:`design` returns it, or its JSON text): everything it
        implies, the gain ``K`` of Theorem 2 and ``nominal_sign = 1`` (``u0 = +K e``), as
        ``run(design=...)`` does. ConfigError if the design has no solved ``K``; the scenario is
        then unchanged."""
    def check(self) -> None:
        """Validate as ``neurotrack run`` does before simulating (ConfigError)."""
    def copy(self) -> "Scenario":
        """An independent copy."""
    def reference(self, t: float, theta_d: Optional[float] = None) -> _RefSample:
        """The reference sample ``(x_d, y_d, theta_d, v_d, omega_d)`` at ``t``, for
        :meth:`ControlLoop.update`; ``theta_d`` defaults to the continuous heading of eq. (3)
        that the simulator integrates (the tangent angle followed from ``t = 0``, not wrapped).
        The loop takes any representative modulo ``2 pi`` (the one nearest its previous
        update's)."""
    def theta_d0(self) -> float:
        """The reference's heading at ``t = 0`` (the simulator's initial ``theta_d``)."""
    def _repr_html_(self) -> str:
        """An HTML table of the scenario's top-level fields and their documentation
        (Jupyter)."""
    @property
    def name(self) -> str:
        """The scenario's name (``name``; a preset's name for a preset)."""
    @property
    def description(self) -> str:
        """The scenario's one-line description (``description``)."""
    @property
    def duration(self) -> float:
        """The horizon, s (``duration``)."""
    @property
    def dt(self) -> float:
        """The integration step, s (``dt``)."""
    @property
    def window_start(self) -> float:
        """The start of the metrics' steady-state window, s (``window_start``)."""
    @property
    def controller(self) -> str:
        """The name of the scenario's own controller (``controller``; what :func:`run` runs
        with ``controller=None``)."""
    def __eq__(self, other: object, /) -> bool:
        """Equal when ``other`` is a Scenario with the same fields."""

class RunStatus(str, Enum):
    """How a run ended (the ``status`` of metrics.json); compares equal to its string."""

    OK = "ok"
    """The run reached its horizon."""
    BARRIER_VIOLATED = "barrier_violated"
    """The run stopped: the barrier of the DNN + ISM controller was reached."""
    DIVERGED = "diverged"
    """The run stopped: the state diverged (non-finite or beyond the divergence bounds)."""

    def __new__(cls, value: str) -> "RunStatus":
        """The member whose value is ``value`` (ValueError for any other string)."""
    @property
    def value(self) -> str:
        """The status as metrics.json writes it (``"ok"``, ``"barrier_violated"``,
        ``"diverged"``)."""
    def __str__(self) -> str:
        """The value (``"ok"``, ...), not ``RunStatus.OK``."""

class RunResult:
    """The result of :func:`run`: what ``neurotrack run`` writes, in memory.

    A stopped run is a result, as in the CLI; :meth:`raise_for_status` raises
    :class:`RunStopped` for callers who want an exception. Results pickle.
    """

    metrics: Dict[str, Any]
    """The metrics.json object as a dict (same keys, same float values)."""
    series: Dict[str, npt.NDArray[np.float64]]
    """``{column: numpy.ndarray}``, float64, one per timeseries.csv column (see
    :data:`SERIES_COLUMNS`); empty after ``run(..., series=False)``."""
    def __init__(
        self, metrics: Dict[str, Any], series: Dict[str, npt.NDArray[np.float64]]
    ) -> None:
        """A result from its metrics dict and series (as :func:`run` builds it)."""
    @property
    def status(self) -> Union[RunStatus, str]:
        """How the run ended: a :class:`RunStatus` (or the string for a status it does not
        know)."""
    @property
    def ok(self) -> bool:
        """Whether the status is ``ok``."""
    @property
    def controller(self) -> str:
        """The controller's name (the label of your own controller)."""
    @property
    def requirements(self) -> Dict[str, Dict[str, Any]]:
        """The margins of the scenario's ``[requirements]``: per requirement that applies,
        ``{"margin", "satisfied", "t_worst", "stopped"}`` (empty without requirements)."""
    @property
    def preset(self) -> str:
        """The scenario's name."""
    @property
    def message(self) -> Optional[str]:
        """The diagnosis when the run stopped, else None."""
    @property
    def warnings(self) -> List[str]:
        """The validation warnings."""
    def raise_for_status(self) -> "RunResult":
        """Raise :class:`RunStopped` unless the status is ``ok``; return ``self`` otherwise."""
    def to_pandas(self, index: Optional[str] = None) -> Any:
        """The series as a ``pandas.DataFrame``: the columns of timeseries.csv with a range index
        (the default), or indexed by the column ``index`` (``to_pandas(index="t")``: time as the
        index, for ``df.plot()`` and ``df.loc[10:20]``; ValueError for a name that is not a
        column). pandas is not a dependency of neurotrack: this raises ImportError without it."""
    def flat_metrics(self) -> Dict[str, Any]:
        """The metrics as one flat dict: nested objects joined with dots
        (``requirements.error_after.margin``, ``diagnostics.<key>``), lists of numbers indexed
        (``name.0``), the ``warnings`` list left out. For ``pandas.Series(r.flat_metrics())``
        or a DataFrame row per run."""
    def _repr_html_(self) -> str:
        """The status and the scalar metrics as an HTML table (Jupyter)."""

def run(
    scenario: Scenario,
    controller: Union[None, str, _UserController] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    design: Union[None, str, "os.PathLike[str]", Dict[str, Any]] = None,
    series: bool = True,
    label: Optional[str] = None,
) -> RunResult:
    """Simulate ``scenario`` with one controller, as ``neurotrack run`` does.

    Args:
        scenario: the scenario (not modified).
        controller: a name from :func:`controllers`; None runs the scenario's own
            ``controller``; or your own controller: any object with
            ``update(t, pose, ref) -> (v, omega)`` and optionally ``reset(scenario)``, sampled
            as a built-in controller is. An exception raised in ``update`` stops the run and is
            raised by ``run`` with a note giving ``t``. Its run holds the GIL.
        duration: override of the horizon, s (``--duration``).
        dt: override of the step, s (``--dt``).
        design: the nominal gain K from an LMI design (``--design``): ``"auto"`` designs now,
            a path reads a design JSON file, a dict is a design as :func:`design` returns it.
        series: keep the time series (default); ``False`` computes only the metrics.
        label: the name of your controller in the result (default: its class's name).

    The validation warnings (``RunResult.warnings``) are also issued as
    :class:`NeurotrackWarning`. Raises ConfigError (a broken rule, as the CLI), DesignInfeasible
    (``design="auto"``), OutputError (a design file), KeyboardInterrupt (Ctrl-C on the main
    thread). The GIL is released while simulating.
    """

def design(scenario: Scenario) -> Dict[str, Any]:
    """The LMI design of ``scenario``: the dict ``neurotrack design --json`` prints (P from
    inequality (15), K from Theorem 2, certified, and the check of the paper's printed P and K).
    Raises :class:`DesignInfeasible` (with the report as ``.design``) when an LMI is infeasible,
    :class:`ConfigError` for a bad scenario."""

@final
class SweepSpec:
    """A grid or Monte-Carlo sweep, as ``neurotrack sweep --config`` reads it; run it with
    :func:`sweep`. Pickles as its TOML text and folder, the folder made absolute when the spec
    is built (so an unpickled spec reads the same scenario file in any directory)."""

    @staticmethod
    def from_toml(text: str, base_dir: Optional[_Path] = None) -> "SweepSpec":
        """A sweep from TOML text (at most 1 MiB); a relative ``scenario`` path is resolved
        against ``base_dir`` (default: the current folder), made absolute now: a pickled spec
        reads the same scenario file wherever it is unpickled."""
    @staticmethod
    def from_file(path: _Path) -> "SweepSpec":
        """A sweep file (``scenario`` paths relative to its folder, kept as an absolute path;
        only a regular file of at most 1 MiB is read)."""
    @staticmethod
    def grid(
        scenario: Scenario,
        params: Mapping[str, Sequence[Any]],
        controllers: Optional[Sequence[str]] = None,
        name: Optional[str] = None,
        duration: Optional[float] = None,
        requirements: Optional[Mapping[str, Any]] = None,
    ) -> "SweepSpec":
        """A grid sweep of ``scenario``: ``params`` maps dotted paths to lists of values (the
        cartesian product is run), as a sweep file's ``[grid]``. ``controllers`` default to the
        scenario's own; ``name`` (default ``"grid"``) names the outputs; ``duration`` overrides
        the horizon; ``requirements`` replaces the scenario's ``[requirements]``. Checked as a
        sweep file is (the same rules and messages, before any run); the spec holds the
        scenario (``text`` is a complete sweep file with a ``[base_scenario]`` table), so it
        pickles and can be saved."""
    @staticmethod
    def monte_carlo(
        scenario: Scenario,
        params: Mapping[str, Mapping[str, Sequence[float]]],
        samples: int,
        seed: int = 0,
        controllers: Optional[Sequence[str]] = None,
        name: Optional[str] = None,
        duration: Optional[float] = None,
        requirements: Optional[Mapping[str, Any]] = None,
    ) -> "SweepSpec":
        """A Monte-Carlo sweep of ``scenario``: ``samples`` draws (seeded by ``seed``) of
        ``params``, which maps dotted paths to distributions (``{"uniform": [lo, hi]}``,
        ``{"normal": [mean, std]}``, ``{"choice": [v, ...]}``), as a sweep file's
        ``[monte_carlo]``. The other arguments as in :meth:`grid` (``name`` default
        ``"monte-carlo"``)."""
    @property
    def name(self) -> str:
        """The sweep's name (``name``)."""
    @property
    def kind(self) -> str:
        """``"grid"`` or ``"monte_carlo"``."""
    @property
    def controllers(self) -> List[str]:
        """The names of the controllers run on every sample."""
    @property
    def params(self) -> List[str]:
        """The dotted paths the sweep varies, in order (the ``params`` columns of the runs)."""
    @property
    def n_samples(self) -> int:
        """The number of samples (each run once per controller)."""
    @property
    def text(self) -> str:
        """The sweep's TOML text (what it pickles as)."""
    @property
    def base_dir(self) -> pathlib.Path:
        """The absolute folder that relative ``scenario`` paths are resolved against."""

class SweepResult:
    """The result of :func:`sweep`: the runs as columns and the summary. Results pickle."""

    runs: Dict[str, Any]
    """``{"sample": int64 array, "controller": [str], "status": [str], "message": [str | None],
    "params": {path: float64 array}, "metrics": {name: float64 array (NaN where the metric is
    null)}}``, one entry per (sample, controller), sorted as in runs.csv."""
    summary: Dict[str, Any]
    """The summary.json object (per-controller statistics and worst cases)."""
    summary_md: str
    """The text of summary.md."""
    shard: Tuple[int, int]
    """``(i, N)``: the shard covered (``(0, 1)`` for the whole sweep)."""
    def __init__(
        self,
        runs: Dict[str, Any],
        summary: Dict[str, Any],
        summary_md: str,
        shard: Tuple[int, int],
    ) -> None:
        """A result from its parts (as :func:`sweep` builds it)."""
    def __len__(self) -> int:
        """The number of runs (samples x controllers of the shard)."""
    def to_pandas(self) -> Any:
        """The runs as a ``pandas.DataFrame`` (columns as runs.csv; needs pandas)."""
    def _repr_html_(self) -> str:
        """summary.md's tables as HTML (Jupyter): per controller, the status counts and the
        statistics of the metrics."""

def sweep(
    spec: SweepSpec,
    jobs: Optional[int] = None,
    shard: Union[None, str, Tuple[int, int]] = None,
    lanes: int = 4,
    lane_math: str = "exact",
    controllers: Optional[Dict[str, Any]] = None,
    progress: Union[None, bool, Callable[[int, int], None]] = None,
) -> SweepResult:
    """Run a grid or Monte-Carlo sweep in parallel, as ``neurotrack sweep`` does (nothing
    written).

    Args:
        spec: the sweep (:meth:`SweepSpec.from_file`, :meth:`SweepSpec.from_toml`, ...).
        jobs: worker threads (default: all cores). At most the number of runs of the shard and
            4 per available core: a larger value is lowered to that, with a RuntimeWarning.
        shard: only shard ``i`` of ``N`` (0-based): ``"i/N"`` or ``(i, N)``.
        lanes: runs stepped at once per thread, ``4`` (the default) or ``1``, as ``--lanes``;
            the results are the same bit for bit.
        lane_math: ``"exact"`` or ``"vector"``, as ``--lane-math`` (same bits).
        controllers: your own controllers, ``{label: factory}`` (a dict), run on every sample
            after the spec's: ``factory(scenario)`` makes the controller of one run (see
            :func:`run`). With them the sweep runs serially; their first exception is raised
            after the sweep, with a note giving the label and ``t``.
        progress: None (default): a tqdm bar when tqdm is installed (``tqdm.auto``), nothing
            otherwise; True: the tqdm bar (ImportError without tqdm); False: nothing; a
            callable: ``progress(done, total)`` in runs, at the start, at most every 100 ms and
            at the end (from a worker thread, with the GIL; an exception it raises stops the
            sweep and is raised by ``sweep``).

    The GIL is released; Ctrl-C cancels between chunks of about ``2 * jobs`` samples. The rows
    and summary are the same as the CLI's runs.csv and summary.json.
    """

def paper(
    out_dir: _Path,
    force: bool = False,
    duration: Optional[float] = None,
    robot: Optional[str] = None,
) -> Dict[str, Any]:
    """Reproduce the paper into ``out_dir``, as ``neurotrack paper --out OUT_DIR`` does.

    Writes report.html, metrics.json, metrics.md and Figures 2-7 under the CLI's output-folder
    rules (a folder holding files neurotrack did not write is refused unless ``force``).
    Returns ``{"runs": {label: metrics dict}, "findings": [str]}``. ``robot`` puts a robot
    preset between every run's controller and plant (``paper --robot NAME``). The GIL is
    released; Ctrl-C raises KeyboardInterrupt once the runs stop, and nothing is written then.
    """

def robot_check(
    scenario: Scenario,
    out_dir: _Path,
    controllers: Optional[Sequence[str]] = None,
    force: bool = False,
) -> Dict[str, Any]:
    """Will it run on my robot? ``neurotrack robot-check`` on ``scenario``, which has a robot.

    Every controller (or those named) at control periods of dt, 10, 20 and 50 ms, with no delay
    and with a delay of one period, on the reference as it is and time-scaled to fit the robot.
    Writes verdicts.json, verdicts.md, the figure and report.html into ``out_dir`` under the
    CLI's output-folder rules, and returns verdicts.json as a dict (``robot``, ``limits``,
    ``time_scale``, ``periods_s``, ``verdicts``). The GIL is released; Ctrl-C stops it.
    """

def compare(
    scenario: Scenario,
    out_dir: _Path,
    controllers: Optional[
        Sequence[Union[str, _UserController, Tuple[str, _UserController]]]
    ] = None,
    force: bool = False,
    duration: Optional[float] = None,
) -> Dict[str, Any]:
    """``neurotrack compare`` on ``scenario``: each controller run on it, metrics.json,
    metrics.md and the compare_*.svg/.png figures written into ``out_dir`` under the CLI's
    output-folder rules (``force=True`` as ``--force``). Each item of ``controllers`` is a
    built-in name, your own controller object (labelled by its class's name) or a
    ``(label, object)`` pair; None runs the CLI's default set. Returns metrics.json as a dict;
    the runs' warnings are issued as :class:`NeurotrackWarning`. An exception raised in
    ``update`` is raised with ``t``.
    """

def falsify(
    spec: Union[str, "os.PathLike[str]", Dict[str, Any]],
    out_dir: _Path,
    force: bool = False,
    base_dir: Union[str, "os.PathLike[str]", None] = None,
) -> Dict[str, Any]:
    """What breaks my controller? ``neurotrack falsify`` on ``spec``: a falsify TOML file's path,
    or its content as a dict (relative ``scenario`` paths resolved against ``base_dir``).

    Searches the box for the run of each controller with the smallest requirement margin,
    writes search.csv, falsify.json, worst.toml, worst_CONTROLLER.toml, report.html and the
    figures into ``out_dir`` under the CLI's output-folder rules, and returns falsify.json as a
    dict (per controller ``violated``, ``first_violation``, ``worst``, ``progress``). Bad specs
    raise :class:`ConfigError` before any run. The GIL is released; Ctrl-C stops it.
    """

@final
class ControlLoop:
    """A controller built from a scenario, stepped by a robot program (e.g. an rclpy node).

    The contract of the Rust ``ControlLoop``: ``t`` strictly increasing; each update integrates
    the controller's states over ``[t_prev, t]`` holding the previous command (RK4 sub-steps no
    longer than ``max_substep``, intervals up to ``max_dt`` accepted), then samples it on the new
    measurement; a refused update raises LoopError and leaves the state unchanged. Any
    controller of :func:`controllers`; its parameters are validated as :func:`run` validates
    them (ConfigError with the CLI's field and rule), the rules on the period at the loop's
    ``dt``.
    """

    def __new__(
        cls,
        scenario: Scenario,
        controller: Optional[str] = None,
        dt: Optional[float] = None,
        max_dt: Optional[float] = None,
        max_substep: Optional[float] = None,
        saturation: Optional[Tuple[float, float]] = None,
        hold: str = "linear",
    ) -> "ControlLoop":
        """The loop of ``controller`` (default: the scenario's) at period ``dt`` (default: the
        scenario's ``dt``); ``max_dt`` defaults to ``5 dt``, ``max_substep`` to ``dt``,
        ``saturation = (v_max, omega_max)`` to the scenario's; ``hold`` is ``"linear"`` or
        ``"previous"`` (how the measurement is held between updates). ConfigError unless
        ``dt``, ``max_dt`` and ``max_substep`` are finite and > 0, ``ceil(max_dt /
        max_substep)`` is at most 10000 and both limits of ``saturation`` are finite and > 0.
        The controller's validation warnings are issued as :class:`NeurotrackWarning`."""
    def update(
        self, t: float, pose: npt.ArrayLike, reference: npt.ArrayLike
    ) -> Tuple[float, float]:
        """Advance the controller to ``t`` on the measured ``pose = (x, y, theta)`` and the
        reference sample ``(x_d, y_d, theta_d, v_d, omega_d)`` (sequences or 1-d arrays of 3
        and 5 numbers, e.g. :meth:`Scenario.reference`); returns the command ``(v, omega)`` to
        apply until the next update. A refused update raises LoopError (``.kind``, ``.t``) and
        changes nothing."""
    def reset(self) -> None:
        """Forget everything: the next update initialises the controller again."""
    def resume_at(self, t: float) -> None:
        """Keep the controller's state but continue from ``t`` without integrating the gap
        (after a ``step_too_large`` refusal, once the robot was stopped)."""
    def diagnostics(self) -> Dict[str, Any]:
        """The controller's diagnostics of its last sample: ``e_hat`` (3 floats), ``barrier``,
        ``s_norm``, ``w1_norm``, ``w2_norm``, ``min_abs_den`` (NaN where not applicable)."""
    @property
    def last_time(self) -> Optional[float]:
        """The time of the last accepted update, or None before the first one."""
    @property
    def last_input(self) -> Optional[Tuple[float, float]]:
        """The last command ``(v, omega)``, or None before the first update."""
    @property
    def controller(self) -> str:
        """The controller's name."""
    @property
    def warnings(self) -> List[str]:
        """The validation warnings of the controller's parameters."""
    @property
    def config(self) -> Dict[str, Any]:
        """The loop's configuration: ``{"max_dt", "max_substep", "saturation", "hold"}``."""
