"""Type stubs of the neurotrack package (the public API)."""

import os
from enum import Enum
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._errors import (
    ConfigError as ConfigError,
    DesignInfeasible as DesignInfeasible,
    LoopError as LoopError,
    NeurotrackError as NeurotrackError,
    OutputError as OutputError,
    ParseError as ParseError,
    RunStopped as RunStopped,
)

__version__: str
SERIES_COLUMNS: Tuple[str, ...]
SWEEP_METRICS: Tuple[str, ...]

_Path = Union[str, "os.PathLike[str]"]
_Value = Union[bool, int, float, str, Sequence[Any], Mapping[str, Any], np.generic, npt.NDArray[Any]]

def presets() -> List[str]:
    """The names of the embedded presets."""

def controllers() -> Dict[str, str]:
    """The controllers, ``{name: one-line description}``."""

class Scenario:
    """A complete scenario (reference, disturbances, initial pose, horizon, controllers).

    Built from a preset, TOML text or a file, exactly as the CLI reads them; changed field by
    field with :meth:`set` / :meth:`update`, validated like a scenario file. Pickles as its TOML
    text; compares by value.
    """

    @staticmethod
    def preset(name: str) -> "Scenario":
        """An embedded preset (see :func:`presets`). Raises ConfigError for an unknown name."""
    @staticmethod
    def from_toml(text: str) -> "Scenario":
        """A scenario from TOML text (``base = "preset"`` resolved). Raises ConfigError/ParseError;
        ConfigError for a text of more than 1 MiB (the CLI's cap on a file), before parsing."""
    @staticmethod
    def from_file(path: _Path) -> "Scenario":
        """A scenario file, as ``--config`` reads it (at most 1 MiB, only a regular file: not a
        FIFO or a device). Raises OutputError if it cannot be read."""
    def to_toml(self) -> str:
        """The complete scenario as TOML text (as ``neurotrack presets --show`` prints it)."""
    def get(self, path: str) -> Any:
        """The value of one field by its dotted path, as Python data (ConfigError if unknown)."""
    def to_dict(self) -> Dict[str, Any]:
        """The complete scenario as a dict (the table ``to_toml`` prints)."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Scenario":
        """A scenario from a dict of its fields, read as ``from_toml`` reads a file."""
    def set(self, path: str, value: _Value) -> None:
        """Set one field by its dotted path (``"disturbance.d2.offset"``, ``"reference.sines.0.amp"``),
        then validate the whole scenario as the CLI does (same rules and messages). Raises
        ConfigError (with ``.field`` and ``.rule``) and leaves the scenario unchanged on error.
        NumPy bools, integers, floats and arrays of them are taken as their Python values.

        Bounded: the path at most 256 bytes and 16 components; the value at most 32 lists/dicts
        deep (a list that contains itself is refused) and no larger than a 1 MiB scenario file
        (one unit per number, list, dict and character); ints within 64 bits. Beyond a bound:
        ConfigError naming the field."""
    def update(self, edits: Union[Mapping[str, _Value], Sequence[Tuple[str, _Value]]]) -> None:
        """Set several dotted paths at once, validated once at the end (for fields that are only
        valid together). The bounds of :meth:`set`, the size one budget for all the values."""
    def apply_design(self, design: Union[str, Dict[str, Any]]) -> None:
        """Use a design (the dict of :func:`design`, or its JSON text): its gain ``K`` with
        ``nominal_sign = 1`` (``u0 = +K e``), everything the design implies. A ``K`` set by path
        without ``nominal_sign`` that only ``u0 = +K e`` stabilises is refused (ConfigError on
        ``controllers.dnn_ism.nominal_sign``) when the DNN + ISM is built."""
    def check(self) -> None:
        """Validate as ``neurotrack run`` does before simulating; raises ConfigError."""
    def copy(self) -> "Scenario":
        """An independent copy."""
    def reference(self, t: float, theta_d: Optional[float] = None) -> Tuple[float, float, float, float, float]:
        """The reference sample ``(x_d, y_d, theta_d, v_d, omega_d)`` at ``t`` (for
        :meth:`ControlLoop.update`); ``theta_d`` defaults to the tangent angle at ``t`` in
        ``(-pi, pi]``, which the loop takes modulo ``2 pi`` (the representative nearest its
        previous update's), so a wrapped and a continuous heading give the same commands."""
    def theta_d0(self) -> float:
        """The reference's heading at ``t = 0``."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def window_start(self) -> float: ...
    @property
    def controller(self) -> str: ...

class RunStatus(str, Enum):
    """How a run ended."""

    OK = "ok"
    BARRIER_VIOLATED = "barrier_violated"
    DIVERGED = "diverged"

class RunResult:
    """The result of :func:`run`."""

    metrics: Dict[str, Any]
    series: Dict[str, npt.NDArray[np.float64]]
    def __init__(self, metrics: Dict[str, Any], series: Dict[str, npt.NDArray[np.float64]]) -> None: ...
    @property
    def status(self) -> Union[RunStatus, str]: ...
    @property
    def ok(self) -> bool: ...
    @property
    def controller(self) -> str: ...
    @property
    def preset(self) -> str: ...
    @property
    def requirements(self) -> Dict[str, Dict[str, Any]]:
        """The margins of the scenario's ``[requirements]``, per requirement that applies."""
    @property
    def message(self) -> Optional[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    def raise_for_status(self) -> "RunResult":
        """Raise RunStopped unless the status is ``ok``."""
    def to_pandas(self) -> Any:
        """The series as a pandas DataFrame (needs pandas)."""

def run(
    scenario: Scenario,
    controller: Any = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    design: Union[None, str, "os.PathLike[str]", Dict[str, Any]] = None,
    series: bool = True,
    label: Optional[str] = None,
) -> RunResult:
    """Simulate ``scenario`` with one controller, as ``neurotrack run`` does (GIL released)."""

def design(scenario: Scenario) -> Dict[str, Any]:
    """The LMI design: the dict ``neurotrack design --json`` prints. Raises DesignInfeasible."""

class SweepSpec:
    """A grid or Monte-Carlo sweep, as ``neurotrack sweep --config`` reads it. Pickles."""

    @staticmethod
    def from_toml(text: str, base_dir: Optional[_Path] = None) -> "SweepSpec":
        """A sweep from TOML text (at most 1 MiB); a relative ``scenario`` path is resolved
        against ``base_dir`` (default: the current folder), made absolute now: a pickled spec
        reads the same scenario file wherever it is unpickled."""
    @staticmethod
    def from_file(path: _Path) -> "SweepSpec":
        """A sweep file (``scenario`` paths relative to its folder, kept as an absolute path;
        only a regular file of at most 1 MiB is read)."""
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def controllers(self) -> List[str]: ...
    @property
    def params(self) -> List[str]: ...
    @property
    def n_samples(self) -> int: ...
    @property
    def text(self) -> str: ...
    @property
    def base_dir(self) -> str: ...

class SweepResult:
    """The result of :func:`sweep`: runs as columns, summary.json, summary.md."""

    runs: Dict[str, Any]
    summary: Dict[str, Any]
    summary_md: str
    shard: Tuple[int, int]
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any: ...

def sweep(
    spec: SweepSpec,
    jobs: Optional[int] = None,
    shard: Union[None, str, Tuple[int, int]] = None,
    lanes: int = 4,
    lane_math: str = "exact",
    controllers: Optional[Dict[str, Any]] = None,
) -> SweepResult:
    """Run a sweep in parallel (GIL released, Ctrl-C between chunks); ``lanes`` 4 or 1;
    ``controllers`` ``{label: factory(scenario) -> controller}`` adds your own (then serially);
    ``lane_math`` ``"exact"`` or ``"vector"``. ``jobs`` above the runs of the shard or 4 per
    available core is lowered to that, with a RuntimeWarning."""

def paper(
    out_dir: _Path,
    force: bool = False,
    duration: Optional[float] = None,
    robot: Optional[str] = None,
) -> Dict[str, Any]:
    """Reproduce the paper into ``out_dir`` (the CLI's output-folder rules; GIL released,
    Ctrl-C raises KeyboardInterrupt once the runs stop, and nothing is written); ``robot`` puts
    a robot preset between every run's controller and plant."""

def robot_check(
    scenario: Scenario,
    out_dir: _Path,
    controllers: Optional[List[str]] = None,
    force: bool = False,
) -> Dict[str, Any]:
    """``neurotrack robot-check`` on a scenario with a robot: every controller at control
    periods of dt, 10, 20 and 50 ms, with and without one period of delay, on the reference as
    it is and time-scaled to fit; writes verdicts.json/.md, the figure and report.html, returns
    verdicts.json as a dict."""

def compare(
    scenario: Scenario,
    out_dir: _Path,
    controllers: Optional[Sequence[Any]] = None,
    force: bool = False,
    duration: Optional[float] = None,
) -> Dict[str, Any]:
    """``neurotrack compare``: built-in names, controller objects or ``(label, object)`` pairs;
    writes metrics.json, metrics.md and the figures, returns metrics.json as a dict."""

def falsify(
    spec: Union[str, "os.PathLike[str]", Dict[str, Any]],
    out_dir: _Path,
    force: bool = False,
    base_dir: Union[str, "os.PathLike[str]", None] = None,
) -> Dict[str, Any]:
    """``neurotrack falsify``: search a box for each controller's smallest requirement margin;
    writes search.csv, falsify.json, worst.toml and report.html, returns falsify.json as a
    dict."""

class ControlLoop:
    """A controller built from a scenario, stepped by a robot program.

    The contract of the Rust ``ControlLoop``: ``t`` strictly increasing, the held command is
    integrated over ``[t_prev, t]`` (RK4 sub-steps no longer than ``max_substep``), intervals up
    to ``max_dt`` accepted; a refused update raises LoopError and leaves the state unchanged.
    Any controller of ``controllers()``; its parameters are validated as ``run`` validates them
    (ConfigError with the CLI's field and rule), the rules on the period at the loop's ``dt``.
    At construction, ConfigError unless ``dt``, ``max_dt`` and ``max_substep`` are finite and
    > 0, ``ceil(max_dt / max_substep)`` (the sub-steps of one update, which holds the GIL) is at
    most 10000, and both limits of ``saturation = (v_max, omega_max)`` are finite and > 0.
    """

    def __init__(
        self,
        scenario: Scenario,
        controller: Optional[str] = None,
        dt: Optional[float] = None,
        max_dt: Optional[float] = None,
        max_substep: Optional[float] = None,
        saturation: Optional[Tuple[float, float]] = None,
        hold: str = "linear",
    ) -> None: ...
    def update(
        self,
        t: float,
        pose: Sequence[float],
        reference: Sequence[float],
    ) -> Tuple[float, float]:
        """Advance to ``t`` on the measured ``pose = (x, y, theta)`` and the reference sample
        ``(x_d, y_d, theta_d, v_d, omega_d)``; returns the command ``(v, omega)``."""
    def reset(self) -> None:
        """Forget everything: the next update initialises the controller again."""
    def resume_at(self, t: float) -> None:
        """Keep the state, continue from ``t`` without integrating the gap."""
    @property
    def last_time(self) -> Optional[float]: ...
    @property
    def last_input(self) -> Optional[Tuple[float, float]]: ...
    @property
    def controller(self) -> str: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def diagnostics(self) -> Dict[str, Any]:
        """The controller's diagnostics of its last sample (NaN where not applicable)."""
