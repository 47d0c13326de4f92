"""User code of the public API, with type annotations: checked by ``mypy --strict`` against the
stubs (``__init__.pyi``) in ``scripts/stubtest.sh``, so that typical code type-checks as written.

Not a test module (pytest collects ``test_*.py`` only; nothing here is named ``test_*``), and
importing it runs nothing: every call is inside a function. ``python typing_sample.py`` runs the
samples but ``files_sample`` (short runs and sweeps, 200 control-loop updates: about a second).
"""

import math
import pathlib
import warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

import neurotrack as nt

Pose = Tuple[float, float, float]
Ref = Tuple[float, float, float, float, float]

SWEEP = """
name = "typing-sample"
base = "paper"
controllers = ["c30"]
duration = 0.5
[grid]
"controllers.c30.kx" = [1.0, 2.0, 3.0]
"""


class Proportional:
    """A user controller: ``update(t, pose, ref) -> (v, omega)``, optional ``reset``."""

    def __init__(self, k: float = 1.0) -> None:
        self.k = k
        self.calls = 0

    def reset(self, scenario: nt.Scenario) -> None:
        self.calls = 0

    def update(self, t: float, pose: Pose, ref: Ref) -> Tuple[float, float]:
        self.calls += 1
        x, y, theta = pose
        x_d, y_d, theta_d, v_d, omega_d = ref
        e_theta = math.atan2(math.sin(theta_d - theta), math.cos(theta_d - theta))
        return v_d + self.k * math.hypot(x_d - x, y_d - y), omega_d + self.k * e_theta


class LooselyTyped:
    """A user controller whose parameters are typed more loosely (any sequences)."""

    def update(self, t: float, pose: Sequence[float], ref: Sequence[float]) -> Tuple[float, float]:
        return float(ref[3]), float(ref[4])


def scenario_sample() -> nt.Scenario:
    """Build and edit a scenario (validated like a scenario file)."""
    assert "paper" in nt.presets()
    names: Dict[str, str] = nt.controllers()
    assert "c30" in names
    scn = nt.Scenario.preset("paper")
    scn.set("disturbance.d2.offset", 0.3)
    scn.set("disturbance.d2.offset", np.float64(0.25))
    scn.update({"duration": 5.0, "dt": 1e-3})
    scn.update([("duration", 4.0)])
    offset: Any = scn.get("disturbance.d2.offset")
    assert isinstance(offset, float)
    table: Dict[str, Any] = scn.to_dict()
    again = nt.Scenario.from_dict(table)
    assert again == scn
    text: str = scn.to_toml()
    assert nt.Scenario.from_toml(text) == scn
    scn.check()
    copy = scn.copy()
    duration: float = copy.duration + copy.dt + copy.window_start
    label: str = copy.name + copy.description + copy.controller
    assert duration > 0 and label
    r0: Ref = scn.reference(0.0)
    assert math.isclose(r0[2], scn.theta_d0())
    try:
        scn.set("dt", -1.0)
    except nt.ConfigError as e:
        field: Optional[str] = e.field
        rule: str = e.rule
        assert field == "dt" and rule and scn.dt > 0
    try:
        scn.set("disturbance.d2.offset", "not a number")
    except nt.ParseError as e:
        assert e.field is None and e.what
    return scn


def describe_sample(scn: nt.Scenario) -> None:
    """Describe a field, the commented TOML, the rich display."""
    info = scn.describe("disturbance.d2.offset")
    doc: Optional[str] = info["doc"]
    commented: str = scn.to_toml(comments=True)
    assert nt.Scenario.from_toml(commented) == scn
    html: str = scn._repr_html_()
    print(info["path"], info["value"], doc, len(html))


def run_sample(scn: nt.Scenario) -> nt.RunResult:
    """Run built-in and user controllers; read the metrics and the series."""
    r = nt.run(scn, controller="c30", duration=1.0)
    if r.status == nt.RunStatus.OK:
        assert r.ok
    status: str = str(r.status)
    rms: float = r.metrics["rms_e"]
    e1: npt.NDArray[np.float64] = r.series["e1"]
    peak = float(np.max(np.abs(e1)))
    assert math.isfinite(peak) and status and rms >= 0
    columns: List[str] = [c for c in nt.SERIES_COLUMNS if c in r.series]
    assert columns == list(nt.SERIES_COLUMNS)
    message: Optional[str] = r.message
    margins: Dict[str, Dict[str, Any]] = r.requirements
    print(r.controller, r.preset, message, r.warnings, margins)
    mine = nt.run(scn, controller=Proportional(0.5), duration=1.0, label="prop")
    assert mine.controller == "prop"
    nt.run(scn, controller=LooselyTyped(), duration=0.2, series=False)
    try:
        r.raise_for_status()
    except nt.RunStopped as stopped:
        print(stopped.result, stopped.status)
    return r


def results_sample(r: nt.RunResult, res: nt.SweepResult) -> None:
    """Flat metrics, DataFrames (when pandas is installed), the rich display."""
    flat: Dict[str, Any] = r.flat_metrics()
    html: str = r._repr_html_() + res._repr_html_()
    print(len(flat), len(html))
    try:
        frame: Any = r.to_pandas(index="t")
        table: Any = res.to_pandas()
        print(frame.shape, table.shape)
    except ImportError:
        pass


def control_loop_sample(scn: nt.Scenario, steps: int = 200) -> Tuple[float, float]:
    """Step a controller as a robot program does, with NumPy and plain measurements."""
    lp = nt.ControlLoop(scn, controller="c30", saturation=(2.0, 8.0), hold="linear")
    dt = scn.dt
    u: Tuple[float, float] = (0.0, 0.0)
    for k in range(steps):
        t = k * dt
        ref = scn.reference(t)
        pose = (ref[0] + 0.01, ref[1], ref[2])
        if k % 2:
            u = lp.update(t, np.array(pose), ref)
        else:
            u = lp.update(t, list(pose), np.asarray(ref))
    v, omega = u
    last: Optional[float] = lp.last_time
    held: Optional[Tuple[float, float]] = lp.last_input
    assert last is not None and held == (v, omega)
    diag: Dict[str, Any] = lp.diagnostics()
    max_dt: float = lp.config["max_dt"]
    print(lp.controller, lp.warnings, diag["barrier"], max_dt)
    try:
        lp.update(0.0, np.zeros(3), scn.reference(0.0))  # not after the last time: refused
    except nt.LoopError as e:
        kind: str = e.kind
        when: Optional[float] = e.t
        assert kind == "non_monotonic" and when == 0.0
    lp.resume_at(steps * dt)
    lp.reset()
    return v, omega


def sweep_sample() -> nt.SweepResult:
    """A grid sweep from TOML text, its columns and summary."""
    spec = nt.SweepSpec.from_toml(SWEEP, base_dir=pathlib.Path("."))
    n: int = spec.n_samples
    folder: pathlib.Path = spec.base_dir
    assert spec.kind == "grid" and spec.controllers == ["c30"] and n == 3 and folder.is_absolute()
    res = nt.sweep(spec, jobs=1, shard=(0, 1))
    assert len(res) == 3 and res.shard == (0, 1)
    rms: npt.NDArray[np.float64] = res.runs["metrics"]["rms_e"]
    statuses: List[str] = res.runs["status"]
    print(spec.name, spec.params, float(np.nanmax(rms)), statuses, res.summary_md[:20])
    own = nt.sweep(spec, controllers={"prop": lambda scn: Proportional(0.5)}, lanes=1)
    summary: Dict[str, Any] = own.summary
    assert summary
    return res


def spec_sample(scn: nt.Scenario) -> None:
    """Sweep specs built from a scenario, with progress reports."""
    grid = nt.SweepSpec.grid(
        scn, {"controllers.c30.kx": [1.0, 2.0]}, controllers=["c30"], duration=0.5
    )
    mc = nt.SweepSpec.monte_carlo(
        scn,
        {"disturbance.d2.offset": {"uniform": [0.0, 0.3]}},
        samples=4,
        seed=1,
        controllers=["c30"],
        name="mc-sample",
        duration=0.5,
    )

    def on_progress(done: int, total: int) -> None:
        print(f"{done}/{total}")

    nt.sweep(grid, progress=False)
    nt.sweep(mc, progress=on_progress)
    with warnings.catch_warnings():
        warnings.simplefilter("error", nt.NeurotrackWarning)
        nt.sweep(grid, progress=None)


def files_sample(scn: nt.Scenario, out: pathlib.Path) -> None:
    """The commands that write folders (not run here: they take seconds to minutes)."""
    design: Dict[str, Any] = nt.design(scn)
    scn.apply_design(design)
    nt.run(scn, controller="dnn-ism", design="auto")
    nt.run(scn, controller="dnn-ism", design=out / "design.json")
    paper: Dict[str, Any] = nt.paper(out / "paper", force=True, duration=2.0)
    robot = scn.copy()
    robot.set("robot", "turtlebot3-burger")
    nt.robot_check(robot, str(out / "robot"), controllers=["c30"])
    nt.compare(scn, out / "compare", controllers=["c30", Proportional(), ("p2", Proportional(2.0))])
    nt.falsify(out / "falsify.toml", out / "falsify")
    nt.falsify({"name": "f", "base": "paper"}, out / "falsify2", base_dir=out)
    print(paper["findings"])
    try:
        nt.Scenario.from_file(out / "missing.toml")
    except nt.OutputError as e:
        print(e.path, e.reason)
    except nt.ParseError as e:
        print(e.what)
    try:
        nt.design(scn)
    except nt.DesignInfeasible as e:
        report: Optional[Dict[str, Any]] = e.design
        print(report)
    except nt.NeurotrackError:
        raise


def main() -> None:
    """The light samples."""
    print("neurotrack", nt.__version__)
    scn = scenario_sample()
    describe_sample(scn)
    r = run_sample(scn)
    print("command", control_loop_sample(scn))
    res = sweep_sample()
    results_sample(r, res)
    spec_sample(scn)


if __name__ == "__main__":
    main()
