"""`nt.compare` from Python: the built-ins' metrics equal the CLI's compare, a Python
controller that wraps c30's ControlLoop runs beside them with c30's metrics bit for bit, and an
exception raised in `update` is raised with its time."""

import json
import subprocess

import pytest

import neurotrack as nt


class WrappedC30:
    """c30 through its ControlLoop: the same law on the same pose and reference."""

    def reset(self, scenario):
        self.lp = nt.ControlLoop(scenario, controller="c30")

    def update(self, t, pose, ref):
        return self.lp.update(t, pose, ref)


class Fails:
    def update(self, t, pose, ref):
        if t > 0.5:
            raise RuntimeError("boom")
        return (0.1, 0.0)


def test_compare_runs_python_controllers_beside_the_built_ins(tmp_path, cli):
    scn = nt.Scenario.preset("paper")
    got = nt.compare(scn, tmp_path / "py", controllers=["c30", "kanayama", ("wrapped-c30", WrappedC30())], duration=5.0)
    assert list(got["runs"]) == ["c30", "kanayama", "wrapped-c30"]
    keys = [k for k in got["runs"]["c30"] if k not in ("controller", "preset")]
    for k in keys:
        assert got["runs"]["wrapped-c30"][k] == got["runs"]["c30"][k], k
    subprocess.run([str(cli), "compare", "--preset", "paper", "--controllers", "c30,kanayama", "--duration", "5", "--out", str(tmp_path / "cli")], check=True, capture_output=True)
    want = json.loads((tmp_path / "cli" / "metrics.json").read_text())
    for c in ("c30", "kanayama"):
        assert got["runs"][c] == want["runs"][c], c
    assert (tmp_path / "py" / "compare_xy.svg").is_file()


def test_an_exception_in_update_is_raised_with_its_time(tmp_path):
    scn = nt.Scenario.preset("paper")
    with pytest.raises(RuntimeError) as e:
        nt.compare(scn, tmp_path / "x", controllers=["c30", Fails()], duration=2.0)
    assert "t = 0.501" in "".join(getattr(e.value, "__notes__", [])), e.value.__notes__
    with pytest.raises(nt.ConfigError):
        nt.compare(scn, tmp_path / "y", controllers=["lqr"])
