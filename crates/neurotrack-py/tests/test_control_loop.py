"""ControlLoop: the Rust control loop's contract, from Python."""

import math

import pytest

import neurotrack as nt

DT = 1e-3


def feed(scn, k, off=0.01):
    t = k * DT
    r = scn.reference(t)
    return t, (r[0] + off, r[1], r[2]), r


class Measured:
    """The simulator's measurements of a run: (t, pose, reference sample) at step k."""

    def __init__(self, scn, controller, duration):
        self.scn = scn
        self.s = nt.run(scn, controller=controller, duration=duration).series

    def __call__(self, k):
        s = self.s
        t = s["t"][k]
        return t, (s["x"][k], s["y"][k], s["theta"][k]), self.scn.reference(t, s["theta_d"][k])


CONTROLLERS = list(nt.controllers())
STATELESS = ["c30", "kanayama", "fosm", "approx-lin"]


def test_every_controller_has_a_control_loop():
    scn = nt.Scenario.preset("paper")
    assert set(STATELESS) <= set(CONTROLLERS)
    for name in CONTROLLERS:
        lp = nt.ControlLoop(scn, controller=name)
        assert lp.controller == name
        assert lp.last_time is None


@pytest.mark.parametrize("controller", STATELESS)
def test_stateless_controller_gives_the_simulators_commands(controller):
    # The contract: with a fixed rate, a controller without states gives exactly the simulator's
    # commands on the same measurements. The simulator's measurements and its theta_d are in the
    # run's series.
    scn = nt.Scenario.preset("paper")
    run = nt.run(scn, controller=controller, duration=2)
    s = run.series
    lp = nt.ControlLoop(scn, controller=controller)
    for k in range(len(s["t"]) - 1):
        t = s["t"][k]
        r = scn.reference(t, s["theta_d"][k])
        assert r[:3] == (s["x_d"][k], s["y_d"][k], s["theta_d"][k]), k
        v, w = lp.update(t, (s["x"][k], s["y"][k], s["theta"][k]), r)
        assert (v, w) == (s["v"][k], s["omega"][k]), k


def test_refused_updates_leave_the_state_unchanged():
    # The paper's DNN + ISM (stateful: identifier, weights, sliding integral) on the
    # simulator's measurements.
    scn = nt.Scenario.preset("paper")
    m = Measured(scn, "dnn-ism", 0.2)
    a = nt.ControlLoop(scn, controller="dnn-ism")
    b = nt.ControlLoop(scn, controller="dnn-ism")
    assert a.last_time is None and a.last_input is None
    for k in range(50):
        assert a.update(*m(k)) == b.update(*m(k))
    t0, u0 = a.last_time, a.last_input
    _, pose, r = m(49)
    far = (3.0, 0.0, 1.5)  # Delta^T P Delta beyond the barrier Delta^+
    bad = [
        ((t0, pose, r), "non_monotonic"),
        ((t0 - DT, pose, r), "non_monotonic"),
        ((math.nan, pose, r), "non_monotonic"),
        ((t0 + 5 * DT + 1e-9, pose, r), "step_too_large"),
        ((t0 + 1.0, pose, r), "step_too_large"),
        ((t0 + DT, (math.nan, 0.0, 1.5), r), "non_finite"),
        ((t0 + DT, pose, (r[0], r[1], r[2], math.inf, r[4])), "non_finite"),
        ((t0 + DT, far, m(50)[2]), "controller"),
    ]
    for args, kind in bad:
        with pytest.raises(nt.LoopError) as e:
            a.update(*args)
        assert e.value.kind == kind, (args, e.value)
        assert "state unchanged" in str(e.value)
        assert (a.last_time, a.last_input) == (t0, u0)
    # After the refusals the loop goes on exactly as one that never saw them.
    for k in range(50, 150):
        assert a.update(*m(k)) == b.update(*m(k)), k


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_every_controller_refuses_bad_updates_without_changing_state(controller):
    # The contract's refusals that do not depend on the controller, for each of them (the
    # DNN + ISM's own barrier refusal is above).
    scn = nt.Scenario.preset("paper")
    m = Measured(scn, controller, 0.1)
    a = nt.ControlLoop(scn, controller=controller)
    b = nt.ControlLoop(scn, controller=controller)
    for k in range(30):
        assert a.update(*m(k)) == b.update(*m(k))
    t0, u0 = a.last_time, a.last_input
    _, pose, r = m(29)
    bad = [
        ((t0, pose, r), "non_monotonic"),
        ((math.nan, pose, r), "non_monotonic"),
        ((t0 + 5 * DT + 1e-9, pose, r), "step_too_large"),
        ((t0 + DT, (math.nan, 0.0, 1.5), r), "non_finite"),
        ((t0 + DT, pose, (r[0], r[1], r[2], r[3], math.inf)), "non_finite"),
    ]
    for args, kind in bad:
        with pytest.raises(nt.LoopError) as e:
            a.update(*args)
        assert e.value.kind == kind, (args, e.value)
        assert (a.last_time, a.last_input) == (t0, u0)
    for k in range(30, 90):
        assert a.update(*m(k)) == b.update(*m(k)), k


def test_fosm_period_rule_is_checked_at_the_loops_period():
    # (k / beta) dt < 2 is a rule on the control period: the paper's FOSM gains (50 / 0.07) are
    # stable at the scenario's 1 ms but not at 10 ms, where the loop is refused with the field.
    scn = nt.Scenario.preset("paper")
    assert scn.dt == DT
    nt.ControlLoop(scn, controller="fosm", dt=2.0 * DT)
    with pytest.raises(nt.ConfigError) as e:
        nt.ControlLoop(scn, controller="fosm", dt=10 * DT)
    assert e.value.field == "controllers.fosm.k1"
    assert "dt must be < 2" in e.value.rule


def test_bad_argument_shapes_and_config():
    scn = nt.Scenario.preset("paper")
    lp = nt.ControlLoop(scn, controller="kanayama")
    with pytest.raises((TypeError, ValueError)):
        lp.update(0.0, (1.0, 0.0), scn.reference(0.0))
    with pytest.raises(nt.ConfigError) as e:
        nt.ControlLoop(scn, controller="c30", max_dt=0.0)
    assert e.value.field == "max_dt" and "must be finite and > 0 (it is 0)" in e.value.rule
    with pytest.raises(nt.ConfigError) as e:
        nt.ControlLoop(scn, hold="sometimes")
    assert e.value.field == "hold"
    assert nt.ControlLoop(scn).controller == scn.controller


def test_reset_and_resume():
    scn = nt.Scenario.preset("paper")
    lp = nt.ControlLoop(scn, controller="c30")
    for k in range(10):
        lp.update(*feed(scn, k))
    t1 = lp.last_time
    with pytest.raises(nt.LoopError):
        lp.update(t1 + 1.0, *feed(scn, 10)[1:])
    lp.resume_at(t1 + 1.0 - DT)
    lp.update(t1 + 1.0, *feed(scn, 10)[1:])
    lp.reset()
    assert lp.last_time is None
    lp.update(*feed(scn, 0))


def test_the_loop_takes_the_reference_heading_modulo_two_pi():
    # The paper's heading crosses pi at t = 3.751 s: Scenario.reference wraps it to (-pi, pi],
    # and the loop takes it modulo 2 pi. dnn-ism runs through the wrap (it raised LoopError),
    # and c30 (linear in e1) gives the command of the continuous heading (the run's theta_d).
    scn = nt.Scenario.preset("paper")
    columns = ("t", "x", "y", "theta", "theta_d")
    # dnn-ism's loop on its own run's poses (the identifier follows its own commands).
    r = nt.run(scn, controller="dnn-ism", duration=5.0)
    dnn = nt.ControlLoop(scn, controller="dnn-ism")
    for t, x, y, th, _ in zip(*(r.series[c] for c in columns)):
        v, w = dnn.update(t, (x, y, th), scn.reference(t))
        assert math.isfinite(v) and math.isfinite(w)
    r = nt.run(scn, controller="c30", duration=5.0)
    wrapped = nt.ControlLoop(scn, controller="c30")
    continuous = nt.ControlLoop(scn, controller="c30")
    for t, x, y, th, thd in zip(*(r.series[c] for c in columns)):
        a = wrapped.update(t, (x, y, th), scn.reference(t))
        b = continuous.update(t, (x, y, th), scn.reference(t, thd))
        assert abs(a[1] - b[1]) <= 1e-6 * max(1.0, abs(b[1])), t
        assert abs(a[0] - b[0]) <= 1e-6 * max(1.0, abs(b[0])), t
