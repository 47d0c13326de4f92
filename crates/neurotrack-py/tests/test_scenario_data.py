"""Scenarios as data: `get(path)`, `to_dict()` and `from_dict()` agree with `to_toml()` and `set`,
and unknown paths and keys are refused by name."""

import pytest

import neurotrack as nt


def test_get_to_dict_and_from_dict_round_trip_the_scenario():
    scn = nt.Scenario.preset("paper")
    assert scn.get("disturbance.d1.sines.0.amp") == 0.5
    assert scn.get("reference.kind") == "lissajous"
    d = scn.to_dict()
    assert d["dt"] == scn.get("dt") and isinstance(d["controllers"], dict)
    back = nt.Scenario.from_dict(d)
    assert back.to_toml() == scn.to_toml()
    # A value set is the value read back; an unknown path names the keys known there.
    scn.set("disturbance.d2.offset", 0.2)
    assert scn.get("disturbance.d2.offset") == 0.2
    with pytest.raises(nt.ConfigError) as e:
        scn.get("disturbance.d3")
    assert "d1" in e.value.rule and e.value.field == "disturbance.d3"
    with pytest.raises(nt.ConfigError):
        scn.get("disturbance.d1.sines.9")
    d["duration"] = -1.0
    with pytest.raises(nt.ConfigError) as e:
        nt.Scenario.from_dict(d).check()
    assert e.value.field == "duration"
    with pytest.raises(nt.ParseError):
        nt.Scenario.from_dict({"no_such_field": 1})


def test_set_takes_numpy_scalars_bools_and_arrays_as_their_python_values():
    import numpy as np

    scn = nt.Scenario.preset("noisy")
    scn.set("noise.seed", np.int64(4))
    assert scn.get("noise.seed") == 4 and isinstance(scn.get("noise.seed"), int)
    scn.set("initial_pose.x", np.float32(1.0))
    assert scn.get("initial_pose.x") == 1.0
    k = np.array([[1.75, 0.0, 3.4097], [0.0, 1.55, 0.0]])
    scn.set("controllers.dnn_ism.k", k)
    assert scn.get("controllers.dnn_ism.k") == k.tolist()
    scn.set("controllers.dnn_ism.dnn.allow_sigmoid_poles", np.bool_(True))
    assert scn.get("controllers.dnn_ism.dnn.allow_sigmoid_poles") is True
    # An array is bounded by its size before it is copied, naming the field.
    with pytest.raises(nt.ConfigError) as e:
        scn.set("controllers.dnn_ism.k", np.zeros(10_000_000))
    assert e.value.field == "controllers.dnn_ism.k"
    # A string array is not a number: refused as before.
    with pytest.raises((TypeError, nt.ConfigError)):
        scn.set("initial_pose.x", np.array(["a"]))
