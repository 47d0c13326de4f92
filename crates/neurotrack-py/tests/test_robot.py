"""The robot layer from Python: a preset by name, a table over a preset, and bad names refused
with the field (the same rules as the CLI's `[robot]`)."""

import json

import pytest

import neurotrack as nt


def test_robot_preset_and_table_run_as_the_cli_defines_them():
    scn = nt.Scenario.preset("paper")
    scn.set("robot", "clearpath-jackal")
    ok = nt.run(scn, controller="c30", duration=12)
    assert ok.status == "ok"
    # The limits act: the command on the wheels never exceeds the Jackal's 2 m/s and 4 rad/s.
    assert max(abs(v) for v in ok.series["v"]) <= 2.0
    assert max(abs(w) for w in ok.series["omega"]) <= 4.0
    scn.set("robot", {"preset": "turtlebot3-burger", "control_period": 0.05})
    burger = nt.run(scn, controller="c30", duration=12)
    assert burger.status == "not_tracking"
    assert max(abs(v) for v in burger.series["v"]) <= 0.22


def test_unknown_robots_and_bad_fields_are_refused_with_the_field():
    scn = nt.Scenario.preset("paper")
    before = scn.to_toml()
    with pytest.raises(nt.ConfigError) as e:
        scn.set("robot", "nao")
    assert e.value.field == "robot" and "turtlebot3-burger" in e.value.rule
    with pytest.raises(nt.ConfigError) as e:
        scn.set("robot", {"control_period": 0.0215})
    assert e.value.field == "robot.control_period"
    assert scn.to_toml() == before


def test_the_new_metrics_are_in_every_run_and_the_saturation_counts_the_limited_steps():
    scn = nt.Scenario.preset("paper")
    free = nt.run(scn, controller="c30", duration=3)
    for key in nt.SWEEP_METRICS:
        assert key in free.metrics, key
    assert free.metrics["saturation_fraction"] == 0.0
    assert free.metrics["max_lateral"] <= free.metrics["max_e"]
    scn.set("robot", "turtlebot3-burger")
    r = nt.run(scn, controller="c30", duration=3)
    # Counted from the series: the Burger preset limits |v| <= 0.22 and |omega| <= 2.84 only
    # (no wheel-speed limit), so a limited step has |v| or |omega| exactly at its bound. The
    # last row's input is never applied.
    limited = sum(
        1
        for v, w in zip(r.series["v"][:-1], r.series["omega"][:-1])
        if abs(v) == 0.22 or abs(w) == 2.84
    )
    n = len(r.series["t"]) - 1
    assert limited > 0
    assert abs(r.metrics["saturation_fraction"] - limited / n) < 1e-9


def test_robot_check_from_python_equals_the_cli_and_refuses_a_robotless_scenario(tmp_path):
    scn = nt.Scenario.preset("circle")
    scn.set("duration", 2.0)
    with pytest.raises(nt.ConfigError) as e:
        nt.robot_check(scn, tmp_path / "none")
    assert e.value.field == "robot"
    assert not (tmp_path / "none").exists()
    scn.set("robot", "turtlebot3-burger")
    check = nt.robot_check(scn, tmp_path / "rc", controllers=["c30"])
    assert check["robot"] == "turtlebot3-burger"
    assert check["time_scale"]["limit"] == "v_max"
    assert len(check["verdicts"]) == 16
    on_disk = json.loads((tmp_path / "rc" / "verdicts.json").read_text())
    assert on_disk == check
    with pytest.raises(nt.ConfigError):
        nt.robot_check(scn, tmp_path / "bad", controllers=["nope"])

