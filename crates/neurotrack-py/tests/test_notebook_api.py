"""What a notebook needs: field docs, the continuous reference heading, sweeps from objects
(equal to the same sweep written as a TOML file), progress callbacks, configuration warnings
through `warnings`, messages in Python's terms, and results for pandas and Jupyter."""

import math
import pickle
import textwrap
import tomllib
import warnings

import numpy as np
import pytest

import neurotrack as nt

from conftest import REPO


def test_describe_gives_the_value_and_the_clis_field_doc():
    scn = nt.Scenario.preset("paper")
    d = scn.describe("disturbance.d1.sines.0.amp")
    assert d["path"] == "disturbance.d1.sines.0.amp" and d["value"] == 0.5
    assert "amplitude" in d["doc"]
    assert "> 0" in scn.describe("dt")["doc"] and scn.describe("dt")["value"] == scn.dt
    with pytest.raises(nt.ConfigError) as e:
        scn.describe("disturbance.d3")
    assert e.value.field == "disturbance.d3"


def test_to_toml_with_comments_documents_each_field_and_parses_back():
    scn = nt.Scenario.preset("paper")
    plain, documented = scn.to_toml(), scn.to_toml(comments=True)
    assert "#" not in plain
    comments = [l for l in documented.splitlines() if l.startswith("# ")]
    assert "# dt: " + scn.describe("dt")["doc"] in comments
    assert len(comments) > 20
    assert nt.Scenario.from_toml(documented) == scn
    assert tomllib.loads(documented) == tomllib.loads(plain)


def test_reference_gives_the_simulators_continuous_heading():
    # The lemniscate's tangent angle passes pi at t = 3.751 s: the heading must not jump there.
    scn = nt.Scenario.preset("paper")
    r = nt.run(scn, controller="c30", duration=8.0)
    t, theta_d = r.series["t"], r.series["theta_d"]
    ours = np.array([scn.reference(float(x))[2] for x in t[::50]])
    assert np.max(np.abs(ours - theta_d[::50])) < 1e-9
    assert ours.max() > math.pi
    assert np.all(np.abs(np.diff(ours)) < 0.1)
    assert scn.reference(0.0)[2] == scn.theta_d0()
    # An explicit heading is taken as given.
    assert scn.reference(5.0, theta_d=-1.25)[2] == -1.25
    with pytest.raises(nt.ConfigError) as e:
        scn.reference(float("nan"))
    assert e.value.field == "t"


def test_a_control_loop_fed_scenario_reference_across_the_wrap_runs_on():
    scn = nt.Scenario.preset("paper")
    r = nt.run(scn, controller="c30", duration=5.0)
    lp = nt.ControlLoop(scn, controller="c30")
    s = r.series
    for k in range(len(s["t"]) - 1):
        t = float(s["t"][k])
        v, w = lp.update(t, (s["x"][k], s["y"][k], s["theta"][k]), scn.reference(t))
        # c30 is memoryless: the command is the run's to round-off at every sample.
        assert abs(v - s["v"][k]) < 1e-9 and abs(w - s["omega"][k]) < 1e-9, t


SWEEP_TOML = """
name = "grid"
base = "paper"
controllers = ["c30", "kanayama"]
duration = 2.0

[grid]
"disturbance.d2.offset" = [0.1, 0.25]
"initial_pose.theta" = [1.45, 1.55]
"""


def _rows(res):
    df = {k: list(v) for k, v in res.runs["metrics"].items()}
    return (
        list(res.runs["sample"]),
        res.runs["controller"],
        res.runs["status"],
        {k: list(v) for k, v in res.runs["params"].items()},
        df,
    )


def test_a_grid_from_objects_equals_the_same_grid_from_a_toml_file():
    scn = nt.Scenario.preset("paper")
    spec = nt.SweepSpec.grid(
        scn,
        {"disturbance.d2.offset": [0.1, 0.25], "initial_pose.theta": np.array([1.45, 1.55])},
        controllers=["c30", "kanayama"],
        duration=2.0,
    )
    ref = nt.SweepSpec.from_toml(SWEEP_TOML)
    assert (spec.kind, spec.n_samples, spec.params) == (ref.kind, ref.n_samples, ref.params)
    a, b = nt.sweep(spec, jobs=2, progress=False), nt.sweep(ref, jobs=2, progress=False)
    assert _rows(a) == _rows(b)
    assert a.summary["controllers"] == b.summary["controllers"]
    # The spec holds its scenario: it pickles, and its text is a sweep file.
    back = pickle.loads(pickle.dumps(spec))
    assert back.text == spec.text and _rows(nt.sweep(back, progress=False)) == _rows(a)
    assert "base_scenario" in tomllib.loads(spec.text)
    # Changing the scenario object afterwards does not change the spec.
    scn.set("disturbance.d1.offset", 0.0)
    assert _rows(nt.sweep(spec, progress=False)) == _rows(a)


def test_a_monte_carlo_from_objects_equals_the_toml_one(tmp_path):
    scn = nt.Scenario.from_file(REPO / "crates/neurotrack/sweeps/paper-mc-scenario.toml")
    params = {
        "disturbance.d1.sines.0.amp": {"uniform": [0.0, 0.6]},
        "initial_pose.theta": {"normal": [1.5, 0.05]},
    }
    spec = nt.SweepSpec.monte_carlo(
        scn, params, samples=6, seed=np.int64(11), controllers=["dnn-ism", "c30"], duration=1.5
    )
    text = textwrap.dedent(
        f"""
        name = "monte-carlo"
        scenario = "{REPO / 'crates/neurotrack/sweeps/paper-mc-scenario.toml'}"
        controllers = ["dnn-ism", "c30"]
        duration = 1.5
        [monte_carlo]
        samples = 6
        seed = 11
        [monte_carlo.params]
        "disturbance.d1.sines.0.amp" = {{ uniform = [0.0, 0.6] }}
        "initial_pose.theta" = {{ normal = [1.5, 0.05] }}
        """
    )
    ref = nt.SweepSpec.from_toml(text)
    a, b = nt.sweep(spec, progress=False), nt.sweep(ref, progress=False)
    assert _rows(a) == _rows(b)
    assert len(a) == 12


def test_sweeps_from_objects_are_checked_as_files_are():
    scn = nt.Scenario.preset("paper")
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.grid(scn, {"disturbance.d9.offset": [0.1, 0.2]}, controllers=["c30"])
    assert e.value.field == 'grid."disturbance.d9.offset"'
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.grid(scn, {"dt": 0.001})
    assert e.value.field == 'grid."dt"' and "list" in e.value.rule
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.monte_carlo(scn, {"dt": [0.001]}, samples=3)
    assert e.value.field == 'monte_carlo.params."dt"' and "uniform" in e.value.rule
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.monte_carlo(scn, {"dt": {"uniform": [1.0, 0.0]}}, samples=3)
    assert e.value.field == 'monte_carlo.params."dt"' and "lo <= hi" in e.value.rule
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.grid(scn, {"dt": [0.001]}, controllers=["no-such"])
    assert e.value.field.startswith("controllers")
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.grid(scn, {"dt": [0.001]}, name="../up")
    assert e.value.field == "name"
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.monte_carlo(scn, {"dt": {"uniform": [0.001, 0.002]}}, samples=0)
    assert e.value.field == "monte_carlo.samples"
    # The TOML file with both a preset and a written-out scenario is refused.
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.from_toml(
            'name = "x"\nbase = "paper"\ncontrollers = ["c30"]\n[base_scenario]\nbase = "paper"\n'
            '[grid]\n"dt" = [0.001]\n'
        )
    assert e.value.field == "base/scenario"


class _Held:
    """A Python controller holding the last command (for the progress count with user runs)."""

    def update(self, t, pose, ref):
        return (ref[3], ref[4])


@pytest.mark.parametrize("lanes", [1, 4])
def test_progress_counts_the_sweeps_runs(lanes):
    # 10 s runs: more than the 4096 steps after which a run reports its own progress, which a
    # sweep must not count as runs.
    spec = nt.SweepSpec.from_toml(SWEEP_TOML.replace("duration = 2.0", "duration = 10.0"))
    calls = []
    res = nt.sweep(
        spec,
        lanes=lanes,
        progress=lambda done, total: calls.append((done, total)),
        controllers={"held": lambda scn: _Held()},
    )
    n = len(res)
    assert n == 4 * 3
    assert calls[0] == (0, n) and calls[-1] == (n, n)
    assert all(t == n for _, t in calls)
    done = [d for d, _ in calls]
    assert done == sorted(done) and max(done) == n


def test_an_exception_in_the_progress_callback_stops_the_sweep_and_is_raised():
    spec = nt.SweepSpec.from_toml(SWEEP_TOML)

    def boom(done, total):
        if done > 0:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        nt.sweep(spec, jobs=1, progress=boom)
    with pytest.raises(TypeError):
        nt.sweep(spec, progress="yes")


def test_configuration_warnings_go_through_the_warnings_module():
    # The paper's sigma1 has poles, accepted by allow_sigmoid_poles: a warning of every run.
    scn = nt.Scenario.preset("paper")
    with pytest.warns(nt.NeurotrackWarning, match="singular sigmoid"):
        r = nt.run(scn, controller="dnn-ism", duration=0.1)
    assert r.warnings
    with pytest.warns(nt.NeurotrackWarning, match="singular sigmoid"):
        nt.ControlLoop(scn, controller="dnn-ism")
    with warnings.catch_warnings():
        warnings.simplefilter("error", nt.NeurotrackWarning)
        with pytest.raises(nt.NeurotrackWarning):
            nt.run(scn, controller="dnn-ism", duration=0.1)
        # c30 has no such warning.
        nt.run(scn, controller="c30", duration=0.1)
    assert issubclass(nt.NeurotrackWarning, UserWarning)


def test_output_errors_are_oserrors_and_speak_of_force_true(tmp_path):
    (tmp_path / "mine.txt").write_text("not neurotrack's")
    scn = nt.Scenario.preset("paper")
    with pytest.raises(nt.OutputError) as e:
        nt.compare(scn, tmp_path, controllers=["c30"], duration=0.5)
    assert isinstance(e.value, OSError)
    assert "force=True" in str(e.value) and "--force" not in str(e.value)
    assert (tmp_path / "mine.txt").read_text() == "not neurotrack's"


def test_results_for_pandas_and_jupyter():
    pd = pytest.importorskip("pandas")
    scn = nt.Scenario.preset("paper")
    r = nt.run(scn, controller="c30", duration=1.0)
    df = r.to_pandas(index="t")
    assert df.index.name == "t" and list(df.columns) == list(nt.SERIES_COLUMNS[1:])
    assert np.array_equal(df.index.to_numpy(), r.series["t"])
    assert np.array_equal(df["e1"].to_numpy(), r.series["e1"])
    assert list(r.to_pandas().columns) == list(nt.SERIES_COLUMNS)
    with pytest.raises(ValueError):
        r.to_pandas(index="nope")
    flat = pd.Series(r.flat_metrics())
    assert flat["rms_e"] == r.metrics["rms_e"]


def test_flat_metrics_and_html_reprs():
    scn = nt.Scenario.preset("paper")
    scn.set("requirements.error_after", {"t": 0.5, "bound": 0.05})
    r = nt.run(scn, controller="c30", duration=1.0)
    flat = r.flat_metrics()
    assert flat["rms_e"] == r.metrics["rms_e"]
    assert flat["requirements.error_after.margin"] == r.requirements["error_after"]["margin"]
    assert all(not isinstance(v, (dict, list)) for v in flat.values())
    assert "warnings" not in flat
    html = r._repr_html_()
    assert "<table>" in html and "rms_e" in html and f"{r.metrics['rms_e']:.6g}" in html
    # Scenario fields are escaped (a description with markup stays text).
    scn.set("description", "<b>bold</b> & co")
    h = scn._repr_html_()
    assert "&lt;b&gt;bold&lt;/b&gt; &amp; co" in h and "<b>bold</b>" not in h
    assert "integration step" in h
    res = nt.sweep(nt.SweepSpec.from_toml(SWEEP_TOML), progress=False)
    sh = res._repr_html_()
    assert "c30" in sh and "ok: 4" in sh
