"""A Python controller in nt.run: the same loop as a built-in (Kanayama's law written in Python
gives the built-in kanayama's metrics to round-off), its label, its reset, and its exception
raised with the time."""

import math

import pytest

import neurotrack as nt


class PyKanayama:
    """Kanayama's law in the paper's error coordinates (4), with the library's default gains."""

    def __init__(self):
        self.kx, self.ky, self.kt = 4.0, 16.0, 8.0
        self.resets = 0

    def reset(self, scenario):
        assert isinstance(scenario, nt.Scenario)
        self.resets += 1

    def update(self, t, pose, ref):
        x, y, th = pose
        xd, yd, thd, vd, wd = ref
        c, s = math.cos(th), math.sin(th)
        e1 = thd - th
        e2 = c * (xd - x) + s * (yd - y)
        e3 = c * (yd - y) - s * (xd - x)
        return vd * math.cos(e1) + self.kx * e2, wd + vd * (self.ky * e3 + self.kt * math.sin(e1))


def test_a_python_law_that_is_kanayama_gives_kanayamas_metrics():
    scn = nt.Scenario.preset("paper")
    ctl = PyKanayama()
    mine = nt.run(scn, controller=ctl, duration=12)
    builtin = nt.run(scn, controller="kanayama", duration=12)
    assert ctl.resets == 1
    assert mine.controller == "PyKanayama" and mine.status == builtin.status
    for key in nt.SWEEP_METRICS:
        a, b = mine.metrics[key], builtin.metrics[key]
        if b is None:
            assert a is None, key
        else:
            # Python's libm against the project's own math: equal to round-off, amplified a
            # little by the closed loop.
            assert abs(a - b) <= 1e-9 * (1 + abs(b)), (key, a, b)
    assert len(mine.series["t"]) == len(builtin.series["t"])
    assert nt.run(scn, controller=ctl, duration=1, label="my-law").controller == "my-law"


class Raises:
    def update(self, t, pose, ref):
        if t > 0.5:
            raise ZeroDivisionError("my bug")
        return ref[3], ref[4]


def test_an_exception_in_update_is_raised_with_its_time():
    with pytest.raises(ZeroDivisionError) as e:
        nt.run(nt.Scenario.preset("paper"), controller=Raises(), duration=2)
    notes = getattr(e.value, "__notes__", [])
    if notes:  # Python >= 3.11
        assert "t = 0.501" in notes[0], notes


def test_bad_controllers_and_labels_are_refused():
    scn = nt.Scenario.preset("paper")
    with pytest.raises(TypeError):
        nt.run(scn, controller=object(), duration=1)
    with pytest.raises(nt.ConfigError) as e:
        nt.run(scn, controller=PyKanayama(), duration=1, label="c30")
    assert e.value.field == "label"

    class Wrong:
        def update(self, t, pose, ref):
            return "fast"

    with pytest.raises(TypeError):
        nt.run(scn, controller=Wrong(), duration=1)


def test_a_sweep_of_python_controllers_equals_the_built_in_law_and_raises_their_exception():
    spec = nt.SweepSpec.from_toml(
        'name = "py"\nbase = "paper"\ncontrollers = ["kanayama"]\nduration = 2.0\n'
        '[monte_carlo]\nsamples = 3\nseed = 5\n[monte_carlo.params]\n'
        '"initial_pose.x" = { uniform = [0.95, 1.05] }\n'
    )
    res = nt.sweep(spec, controllers={"py-kanayama": lambda scenario: PyKanayama()})
    runs = res.runs
    assert list(runs["controller"]) == ["kanayama", "py-kanayama"] * 3
    rms = runs["metrics"]["rms_e"]
    for i in range(0, 6, 2):
        a, b = rms[i + 1], rms[i]
        assert abs(a - b) <= 1e-9 * b, (a, b)
    assert res.summary["controllers"] == ["kanayama", "py-kanayama"]
    with pytest.raises(ZeroDivisionError):
        nt.sweep(spec, controllers={"raises": lambda scenario: Raises()})
    with pytest.raises(TypeError):
        nt.sweep(spec, controllers={"x": PyKanayama()})
