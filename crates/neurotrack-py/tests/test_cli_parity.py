"""`neurotrack.run` gives exactly what `neurotrack run` writes: metrics.json and timeseries.csv."""

import csv
import json

import numpy as np
import pytest

import neurotrack as nt
from conftest import run_cli

CONTROLLERS = list(nt.controllers())


def test_every_cli_controller_is_listed(cli):
    out = run_cli(cli, "presets").stdout
    listed = [line.split()[0] for line in out.split("controllers:")[1].strip().splitlines()]
    assert listed == CONTROLLERS
    # The extensions are among them, so the parity tests below run them too.
    assert {"fosm", "approx-lin"} <= set(CONTROLLERS)
    assert nt.presets()[0] == "paper"
    for name in nt.presets():
        assert f"  {name} " in out


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_metrics_and_series_equal_the_cli(cli, tmp_path, controller):
    out = tmp_path / controller
    proc = run_cli(cli, "run", "--preset", "paper", "--controller", controller, "--out", str(out))
    assert proc.returncode in (0, 4), proc.stderr
    want = json.loads((out / "metrics.json").read_text())

    r = nt.run(nt.Scenario.preset("paper"), controller=controller)

    # Exactly the same keys and the same floats (JSON numbers are printed shortest-round-trip),
    # but the wall times of mpc's solves, which no two runs share.
    got = r.metrics
    if controller == "mpc":
        for d in (got, want):
            assert d["mpc"]["max_solve_s"] > 0
            d["mpc"] = {k: v for k, v in d["mpc"].items() if not k.endswith("_solve_s")}
    assert got == want
    assert r.status == want["status"] and r.controller == controller

    with open(out / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(nt.SERIES_COLUMNS) == header
    assert list(r.series) == header
    table = np.array(body, dtype=np.float64)
    for k, name in enumerate(header):
        col = r.series[name]
        assert col.dtype == np.float64 and col.ndim == 1
        assert len(col) == len(body)
        # The CSV holds shortest-round-trip floats: parsing them gives the same numbers.
        np.testing.assert_array_equal(col, table[:, k], err_msg=name)


def test_scenario_controller_and_overrides_are_the_cli(cli, tmp_path):
    # controller=None runs the scenario's own; duration and dt override as --duration and --dt.
    proc = run_cli(cli, "run", "--preset", "circle", "--duration", "3", "--dt", "0.002",
                   "--out", str(tmp_path))
    assert proc.returncode in (0, 4), proc.stderr
    want = json.loads((tmp_path / "metrics.json").read_text())
    r = nt.run(nt.Scenario.preset("circle"), duration=3, dt=0.002)
    assert r.metrics == want and r.controller == nt.Scenario.preset("circle").controller
    rows = (tmp_path / "timeseries.csv").read_text().count("\n") - 1
    assert len(r.series["t"]) == rows


def test_design_json_equals_the_cli(cli, tmp_path):
    proc = run_cli(cli, "design", "--preset", "paper", "--json")
    assert proc.returncode == 0, proc.stderr
    want = json.loads(proc.stdout)
    got = nt.design(nt.Scenario.preset("paper"))
    drop = {"solve_ms"}  # wall-clock times differ from run to run

    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if k not in drop}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v

    assert strip(got) == strip(want)
    assert got["status"] == want["status"]


def test_run_with_a_design_equals_the_cli(cli, tmp_path):
    d = nt.design(nt.Scenario.preset("paper"))
    (tmp_path / "design.json").write_text(json.dumps(d))
    out = tmp_path / "run"
    proc = run_cli(cli, "run", "--preset", "paper", "--duration", "5", "--design",
                   str(tmp_path / "design.json"), "--out", str(out))
    assert proc.returncode in (0, 4), proc.stderr
    want = json.loads((out / "metrics.json").read_text())
    scn = nt.Scenario.preset("paper")
    assert nt.run(scn, duration=5, design=d).metrics == want
    assert nt.run(scn, duration=5, design=tmp_path / "design.json").metrics == want


def test_pandas_frame_when_pandas_is_installed():
    pd = pytest.importorskip("pandas")
    r = nt.run(nt.Scenario.preset("paper"), controller="c30", duration=1)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(nt.SERIES_COLUMNS) and len(df) == 1001


def test_failed_design_is_the_cli_failure(cli, tmp_path):
    # The CLI exits 3 (infeasible/failed design, the report still printed) or 2 (invalid input):
    # the API raises DesignInfeasible with the same report, or ConfigError, with its message.
    f = tmp_path / "q.toml"
    f.write_text('base = "paper"\n[design]\nq = -1.0\n')
    proc = run_cli(cli, "design", "--config", str(f), "--json")
    assert proc.returncode in (2, 3), proc.stderr
    # The CLI prints the design's notes (`note: ...`) to stderr before the error; the API keeps
    # them in the report. The error is the rest.
    error = "\n".join(l for l in proc.stderr.splitlines() if not l.startswith("note: ")).strip()
    scn = nt.Scenario.from_file(f)
    if proc.returncode == 3:
        with pytest.raises(nt.DesignInfeasible) as e:
            nt.design(scn)
        assert "error: " + str(e.value) == error
        assert e.value.design["status"] == json.loads(proc.stdout)["status"]
        notes = [l[len("note: "):] for l in proc.stderr.splitlines() if l.startswith("note: ")]
        assert e.value.design["notes"] == notes
    else:
        with pytest.raises(nt.ConfigError) as e:
            nt.design(scn)
        assert "error: " + str(e.value) == error
