"""The golden traces (crates/neurotrack/tests/golden/traces.json) through Python: each case's
series from `nt.run` and the commands of `nt.ControlLoop` fed with its poses have the committed
digests, computed here by an independent implementation of the digest rule."""

import json
import pathlib
import struct

import neurotrack as nt

GOLDEN = pathlib.Path(__file__).resolve().parents[2] / "neurotrack" / "tests" / "golden" / "traces.json"


def fnv1a64(rows):
    h = 0xCBF29CE484222325
    for row in rows:
        for x in row:
            for b in struct.pack("<d", float(x)):
                h ^= b
                h = (h * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def test_python_reproduces_the_golden_runs_and_loops():
    want = json.loads(GOLDEN.read_text())
    assert want["series_columns"] == ["t", "x", "y", "theta", "theta_d", "v", "omega"]
    for t in want["traces"]:
        what = f"{t['scenario']} / {t['controller']}"
        scn = nt.Scenario.preset(t["scenario"])
        r = nt.run(scn, controller=t["controller"], duration=t["steps"] * t["dt"])
        cols = [r.series[c] for c in want["series_columns"]]
        rows = list(zip(*cols))
        assert len(rows) == t["steps"] + 1, what
        assert fnv1a64(rows) == t["series_digest"], what
        for k, row in t["series_samples"]:
            assert list(rows[k]) == row, what
        lp = nt.ControlLoop(scn, controller=t["controller"], dt=t["dt"])
        cmds = []
        for tt, x, y, th, thd, _, _ in rows:
            cmds.append(lp.update(tt, (x, y, th), scn.reference(tt, thd)))
        assert fnv1a64(cmds) == t["loop_digest"], what
        for k, u in t["loop_samples"]:
            assert list(cmds[k]) == u, what
