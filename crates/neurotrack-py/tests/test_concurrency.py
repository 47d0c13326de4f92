"""The GIL is released while simulating, Ctrl-C cancels, objects pickle, no Python per step."""

import multiprocessing as mp
import pickle
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np

import neurotrack as nt


def _timed_run(scn, barrier, out, i):
    barrier.wait()
    t0 = time.perf_counter()
    nt.run(scn, controller="dnn-ism")
    out[i] = (t0, time.perf_counter())


def test_two_threads_simulate_at_the_same_time():
    # Each interval is almost all native time. Were the GIL held, the two native parts could not
    # overlap, so the middle halves of the two intervals would be disjoint.
    scn = nt.Scenario.preset("paper")
    for attempt in range(3):
        out = [None, None]
        barrier = threading.Barrier(2)
        ts = [threading.Thread(target=_timed_run, args=(scn, barrier, out, i)) for i in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        mids = [(a + 0.25 * (b - a), b - 0.25 * (b - a)) for a, b in out]
        if max(m[0] for m in mids) < min(m[1] for m in mids):
            return
    raise AssertionError(f"the runs did not overlap: {out}")


def test_python_runs_while_a_simulation_runs():
    scn = nt.Scenario.preset("paper")
    span = {}

    def work():
        span["t0"] = time.perf_counter()
        nt.run(scn, controller="dnn-ism")
        span["t1"] = time.perf_counter()

    ticks = []
    th = threading.Thread(target=work)
    th.start()
    while th.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    th.join()
    a, b = span["t0"], span["t1"]
    inside = [t for t in ticks if a + 0.25 * (b - a) < t < b - 0.25 * (b - a)]
    assert len(inside) >= 3, (len(inside), b - a)


def test_no_python_per_simulation_step():
    scn = nt.Scenario.preset("paper")
    counts = []
    for duration in (1.0, 8.0):
        n = [0]

        def prof(frame, event, arg):
            n[0] += 1

        sys.setprofile(prof)
        try:
            r = nt.run(scn, controller="c30", duration=duration)
        finally:
            sys.setprofile(None)
        counts.append(n[0])
        assert len(r.series["t"]) == int(duration * 1000) + 1
    assert counts[0] == counts[1], counts  # 8x the steps, the same Python calls


def test_pickle_round_trips():
    scn = nt.Scenario.preset("paper")
    scn.set("disturbance.d2.offset", 0.3)
    back = pickle.loads(pickle.dumps(scn))
    assert back == scn and back.to_toml() == scn.to_toml()
    r = nt.run(scn, controller="c30", duration=1)
    r2 = pickle.loads(pickle.dumps(r))
    assert r2.metrics == r.metrics
    for k in nt.SERIES_COLUMNS:
        np.testing.assert_array_equal(r2.series[k], r.series[k])
    spec = nt.SweepSpec.from_toml(SWEEP)
    spec2 = pickle.loads(pickle.dumps(spec))
    assert spec2.text == spec.text and spec2.n_samples == spec.n_samples
    s = nt.sweep(spec, jobs=1)
    s2 = pickle.loads(pickle.dumps(s))
    assert s2.summary == s.summary and s2.runs["status"] == s.runs["status"]


SWEEP = """
name = "kx"
base = "paper"
controllers = ["c30", "kanayama"]
duration = 2.0
[grid]
"controllers.c30.kx" = [1.0, 2.0, 3.0, 4.0, 5.0]
"""


def _rms(scn):
    return nt.run(scn, controller="c30", duration=1).metrics["rms_e"]


def test_works_in_spawned_processes():
    scn = nt.Scenario.preset("paper")
    with mp.get_context("spawn").Pool(2) as pool:
        got = pool.map(_rms, [scn, scn])
    assert got == [_rms(scn)] * 2


def test_sweep_equals_the_cli(cli, tmp_path):
    import csv
    import json

    f = tmp_path / "kx.toml"
    f.write_text(SWEEP)
    out = tmp_path / "out"
    from conftest import run_cli

    proc = run_cli(cli, "sweep", "--config", str(f), "--out", str(out), "--jobs", "2")
    assert proc.returncode == 0, proc.stderr
    want = json.loads((out / "summary.json").read_text())
    res = nt.sweep(nt.SweepSpec.from_file(f), jobs=2)
    assert res.summary == want
    # One run at a time gives the same rows as the default four SIMD lanes.
    one = nt.sweep(nt.SweepSpec.from_file(f), jobs=2, lanes=1)
    assert one.summary == want
    for k, col in res.runs["metrics"].items():
        assert [repr(float(x)) for x in one.runs["metrics"][k]] == [repr(float(x)) for x in col], k
    assert res.summary_md == (out / "summary.md").read_text()
    # --lane-math vector has no effect: the same summary as the default, in the CLI and here.
    proc = run_cli(cli, "sweep", "--config", str(f), "--out", str(tmp_path / "v"), "--lane-math", "vector")
    assert proc.returncode == 0, proc.stderr
    vec = nt.sweep(nt.SweepSpec.from_file(f), jobs=2, lane_math="vector")
    assert vec.summary == json.loads((tmp_path / "v" / "summary.json").read_text()) == want
    assert "lanes" not in vec.summary
    with open(out / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(res) == len(rows) == 10
    for k, row in enumerate(rows):
        assert int(row["sample"]) == res.runs["sample"][k]
        assert row["controller"] == res.runs["controller"][k]
        assert float(row["rms_e"]) == res.runs["metrics"]["rms_e"][k]
    # A shard is the CLI's shard.
    proc = run_cli(cli, "sweep", "--config", str(f), "--out", str(tmp_path / "s1"), "--shard", "1/3")
    assert proc.returncode == 0, proc.stderr
    want = json.loads((tmp_path / "s1" / "summary.json").read_text())
    assert nt.sweep(nt.SweepSpec.from_file(f), jobs=2, shard="1/3").summary == want
    assert nt.sweep(nt.SweepSpec.from_file(f), jobs=1, shard=(1, 3)).summary == want


CTRL_C = textwrap.dedent(
    """
    import os, signal, sys, threading, time
    import neurotrack as nt
    scn = nt.Scenario.preset("paper")
    # 2e6 steps of dnn-ism (about 13 s on an idle core, minutes on a loaded one). Before
    # simulating, `run` validates the scenario as the CLI does, which scans the reference on a
    # grid of min(dt, 10 ms) (about 4e6 cheap evaluations here, a fraction of a second idle) and
    # is not cancellable, in the CLI either: the latency is measured from the signal.
    scn.update({"duration": 4000.0, "dt": 0.002})
    # Python turns SIGINT into KeyboardInterrupt only if SIGINT was not ignored when it started;
    # a test runner started in the background by a non-interactive shell (`cmd &`) passes SIGINT
    # on ignored. Install the handler an interactive Python has, so that the test checks
    # neurotrack's cancellation and not how the runner was started.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    sent = []
    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)
    threading.Timer(0.5, interrupt).start()
    try:
        if sys.argv[1] == "run":
            nt.run(scn, controller="dnn-ism", series=False)
        else:
            spec = nt.SweepSpec.from_toml('''
    name = "mc"
    base = "paper"
    controllers = ["dnn-ism", "c30"]
    duration = 10.0
    [monte_carlo]
    samples = 100000
    [monte_carlo.params]
    "disturbance.d2.offset" = { uniform = [-0.1, 0.1] }
    ''')
            nt.sweep(spec, jobs=2)
    except KeyboardInterrupt:
        print("interrupted after", time.perf_counter() - sent[0])
        sys.exit(0)
    print("not interrupted")
    sys.exit(1)
    """
)


def test_ctrl_c_cancels_a_run_and_a_sweep():
    # Each would take minutes; SIGINT after 0.5 s must end it within a few seconds of the signal.
    for what in ("run", "sweep"):
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", CTRL_C, what], capture_output=True, text=True,
                              timeout=120)
        assert proc.returncode == 0, (what, proc.stdout, proc.stderr)
        assert "interrupted after" in proc.stdout
        after = float(proc.stdout.split()[-1])
        assert after < 5.0, (what, after, time.perf_counter() - t0)


def test_a_run_gives_back_the_wakeup_fd_and_forwards_the_signals_it_saw():
    # While simulating, the run installs its own signal wakeup fd (to see Ctrl-C without the
    # GIL). Afterwards Python's previous one (asyncio's, say) must be installed again and must
    # have received the signal numbers of the signals that arrived meanwhile.
    import os
    import signal
    import socket

    ours_r, ours_w = socket.socketpair()
    ours_r.setblocking(False)
    ours_w.setblocking(False)
    seen = []
    prev_handler = signal.signal(signal.SIGUSR1, lambda num, frame: seen.append(num))
    prev_fd = signal.set_wakeup_fd(ours_w.fileno())
    try:
        scn = nt.Scenario.preset("paper")
        scn.update({"duration": 200.0})
        timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGUSR1))
        timer.start()
        # dnn-ism, 2e5 steps: about 1.3 s on an idle core, so the signal arrives during the run.
        nt.run(scn, controller="dnn-ism", series=False)
        timer.join()
        assert signal.set_wakeup_fd(-1) == ours_w.fileno()
        assert seen == [signal.SIGUSR1]
        assert ours_r.recv(16) == bytes([signal.SIGUSR1])
    finally:
        signal.set_wakeup_fd(prev_fd)
        signal.signal(signal.SIGUSR1, prev_handler)
        ours_r.close()
        ours_w.close()
