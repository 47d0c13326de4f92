"""The trap of a designed K written by path (issue: u0 = -K e by default, the design's K is for
u0 = +K e): refused naming nominal_sign; Scenario.apply_design sets everything the design
implies, and runs as run(design=...) does."""

import pytest

import neurotrack as nt


def test_a_designed_k_by_path_is_refused_and_apply_design_is_run_design():
    scn = nt.Scenario.preset("paper")
    d = nt.design(scn)
    trap = scn.copy()
    with pytest.raises(nt.ConfigError) as e:
        trap.set("controllers.dnn_ism.k", d["theorem2"]["K"])
    assert e.value.field == "controllers.dnn_ism.nominal_sign"
    assert "nominal_sign = 1" in e.value.rule
    assert trap.get("controllers.dnn_ism.k") == scn.get("controllers.dnn_ism.k"), "unchanged"
    # With its sign, in one edit, it is accepted.
    trap.update({"controllers.dnn_ism.k": d["theorem2"]["K"], "controllers.dnn_ism.nominal_sign": 1})
    applied = scn.copy()
    applied.apply_design(d)
    assert applied.get("controllers.dnn_ism.nominal_sign") == 1.0
    assert applied.get("controllers.dnn_ism.k") == d["theorem2"]["K"]
    a = nt.run(applied, controller="dnn-ism", duration=3.0, series=False)
    b = nt.run(scn, controller="dnn-ism", duration=3.0, design=d, series=False)
    assert a.status == b.status
    for k in ("rms_e", "max_e", "iae", "effort"):
        assert a.metrics[k] == b.metrics[k], k
    with pytest.raises(nt.ConfigError):
        scn.copy().apply_design({"theorem2": {"status": "infeasible"}})
