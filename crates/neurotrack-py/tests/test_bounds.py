"""Bounded input: no value, path, size, thread count, reservation or file crashes, hangs or
aborts the interpreter; each is refused with the package's exception (issue 27's Python items).

A call that crashed the interpreter (a segfault, an abort) or blocked it runs in a subprocess,
so that a regression fails the test instead of killing or hanging pytest."""

import math
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import neurotrack as nt


def run_python(code: str, timeout: float = 60, env=None, cwd=None) -> subprocess.CompletedProcess:
    """`code` in a fresh interpreter; a crash is a negative return code, a hang a timeout."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout, env=env, cwd=cwd)


# --- item 1: self-referencing and very deep values, very long paths -------------------------

DEEP_CASES = {
    "self_list": "v = []; v.append(v)",
    "self_dict": "v = {}; v['a'] = v",
    "self_list_twice": "v = []; v.append(v); v.append(v)",  # 2^depth items if only depth were bounded
    "deep_list": "v = 1.0\nfor _ in range(100000): v = [v]",
    "deep_dict": "v = 1.0\nfor _ in range(100000): v = {'a': v}",
}


@pytest.mark.parametrize("case", sorted(DEEP_CASES))
def test_self_referencing_and_deep_values_are_refused(case):
    proc = run_python(
        DEEP_CASES[case]
        + textwrap.dedent(
            """
            import neurotrack as nt
            scn = nt.Scenario.preset("paper")
            before = scn.to_toml()
            try:
                scn.set("initial_pose.x", v)
            except nt.ConfigError as e:
                assert scn.to_toml() == before
                print("ConfigError", e.field, "|", e.rule)
            """
        )
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    out = proc.stdout.strip()
    assert out.startswith("ConfigError initial_pose.x |"), out
    # The rule names the bound that was hit.
    assert "deep" in out or "larger than a scenario file" in out, out


def test_long_paths_are_refused():
    proc = run_python(
        """
        import neurotrack as nt
        scn = nt.Scenario.preset("paper")
        for path in (".".join(["a"] * 100000), "a" * 100000, ".".join(["a"] * 17)):
            try:
                scn.set(path, 1.0)
            except nt.ConfigError as e:
                print("ConfigError", len(e.field), e.rule)
            try:
                scn.update({path: 1.0})
            except nt.ConfigError as e:
                print("ConfigError", len(e.field), e.rule)
        """
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stdout.splitlines()
    assert len(lines) == 6, proc.stdout
    # The field is the path, shortened for the message; the rule gives the cap.
    assert all(line.startswith("ConfigError") for line in lines), lines
    assert "199999 bytes, more than the 256 allowed" in lines[0], lines[0]
    assert "100000 bytes, more than the 256 allowed" in lines[2], lines[2]
    assert "17 components, more than the 16 allowed" in lines[4], lines[4]
    assert all(int(line.split()[1]) <= 64 for line in lines), lines


def test_values_larger_than_a_scenario_file_are_refused():
    scn = nt.Scenario.preset("paper")
    before = scn.to_toml()
    big = [{"amp": 0.0, "freq": 1.0, "phase": 0.0}] * 200_000
    t0 = time.perf_counter()
    with pytest.raises(nt.ConfigError) as e:
        scn.set("disturbance.d1.sines", big)
    assert e.value.field == "disturbance.d1.sines"
    assert "larger than a scenario file" in e.value.rule
    with pytest.raises(nt.ConfigError) as e:
        scn.set("name", "x" * (2 << 20))
    assert "larger than a scenario file" in e.value.rule
    # One budget for all the edits of an update.
    with pytest.raises(nt.ConfigError):
        scn.update([("name", "x" * (600 << 10)), ("description", "y" * (600 << 10))])
    assert time.perf_counter() - t0 < 10
    assert scn.to_toml() == before
    # Values within the bounds are still accepted: a few nested tables and a list.
    scn.set("disturbance.d1.sines", [{"amp": 0.01, "freq": 1.0, "phase": 0.0}] * 3)
    assert scn.to_toml().count("amp = 0.01") == 3


# --- item 14: ints outside the 64-bit range --------------------------------------------------

@pytest.mark.parametrize("value", [10**30, -(10**30), 2**63, 10**5000],
                         ids=["1e30", "-1e30", "2^63", "1e5000"])
def test_huge_ints_are_a_config_error_naming_the_field_and_the_value(value):
    scn = nt.Scenario.preset("paper")
    with pytest.raises(nt.ConfigError) as e:
        scn.set("initial_pose.x", value)
    assert e.value.field == "initial_pose.x"
    assert "64-bit integer" in e.value.rule
    digits = str(value) if abs(value) < 10**100 else None
    if digits is not None:
        assert digits in e.value.rule, e.value.rule
    else:
        assert "digits" in e.value.rule or "bits" in e.value.rule, e.value.rule
    # Inside a list the item is named too.
    with pytest.raises(nt.ConfigError) as e:
        scn.set("controllers.dnn_ism.k1", [1.0, value, 1.0])
    assert e.value.field == "controllers.dnn_ism.k1" and "[1]" in e.value.rule


# --- item 15: the CLI's size cap on TOML text -------------------------------------------------

def test_from_toml_applies_the_cap_of_a_configuration_file():
    cap = 1 << 20
    pad = "# " + "x" * 98 + "\n"
    text = 'base = "paper"\n' + pad * (cap // len(pad) + 1)
    assert len(text) > cap
    t0 = time.perf_counter()
    with pytest.raises(nt.ConfigError) as e:
        nt.Scenario.from_toml(text)
    assert f"{len(text)} bytes, more than the {cap} bytes allowed for a scenario file" in e.value.rule
    with pytest.raises(nt.ConfigError) as e:
        nt.SweepSpec.from_toml(text)
    assert "allowed for a sweep file" in e.value.rule
    assert time.perf_counter() - t0 < 5
    # At the cap, the text is read.
    ok = 'base = "paper"\n' + pad * ((cap - 16) // len(pad))
    assert len(ok) <= cap
    assert nt.Scenario.from_toml(ok) == nt.Scenario.preset("paper")


# --- item 5: the loop's sub-step ratio, FIFOs -------------------------------------------------

def test_a_control_loop_whose_update_would_never_end_is_refused():
    scn = nt.Scenario.preset("paper")
    with pytest.raises(nt.ConfigError) as e:
        nt.ControlLoop(scn, max_dt=1e300, max_substep=1e-300)
    assert e.value.field == "max_substep"
    assert "sub-steps per update, more than the 10000 allowed" in e.value.rule
    h = 1.0 / 1024  # exact in binary: the ratios below are exact
    with pytest.raises(nt.ConfigError) as e:
        nt.ControlLoop(scn, dt=h, max_dt=10001 * h, max_substep=h)
    assert "1.0001e4 sub-steps" in e.value.rule, e.value.rule
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(nt.ConfigError):
            nt.ControlLoop(scn, max_substep=bad)
        with pytest.raises(nt.ConfigError):
            nt.ControlLoop(scn, max_dt=bad)
    # At the bound: 10000 sub-steps, accepted (and an update returns).
    lp = nt.ControlLoop(scn, controller="c30", dt=h, max_dt=10000 * h, max_substep=h)
    for t in (0.0, 10000 * h):
        r = scn.reference(t)
        lp.update(t, r[:3], r)
    assert lp.last_time == 10000 * h


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_files_that_are_not_regular_are_not_read(tmp_path):
    fifo = tmp_path / "scenario.toml"
    os.mkfifo(fifo)
    proc = run_python(
        f"""
        import neurotrack as nt
        scn = nt.Scenario.preset("paper")
        for load in (nt.Scenario.from_file, nt.SweepSpec.from_file,
                     lambda p: nt.run(scn, duration=1, design=p)):
            try:
                load({str(fifo)!r})
            except nt.OutputError as e:
                print("OutputError", e)
        """,
        timeout=30,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = proc.stdout.splitlines()
    assert len(lines) == 3 and all("only regular files are read" in x for x in lines), lines
    with pytest.raises(nt.OutputError, match="a directory: only regular files are read"):
        nt.Scenario.from_file(tmp_path)


# --- item 6: saturation ------------------------------------------------------------------------

@pytest.mark.parametrize("sat", [(-1.0, -1.0), (1.0, 0.0), (math.nan, 1.0), (1.0, math.inf)])
def test_a_bad_saturation_is_refused_at_construction(sat):
    scn = nt.Scenario.preset("paper")
    with pytest.raises(nt.ConfigError) as e:
        nt.ControlLoop(scn, controller="c30", saturation=sat)
    assert e.value.field == "saturation"
    assert "must be finite and > 0" in e.value.rule
    # A good one runs.
    lp = nt.ControlLoop(scn, controller="c30", saturation=(1.0, 2.0))
    v, w = lp.update(0.0, (0.5, 0.0, 0.0), scn.reference(0.0))
    assert abs(v) <= 1.0 and abs(w) <= 2.0


# --- item 3: jobs ------------------------------------------------------------------------------

SWEEP3 = """
name = "three"
base = "paper"
controllers = ["c30"]
duration = 0.5
[grid]
"controllers.c30.kx" = [1.0, 2.0, 3.0]
"""


def test_jobs_are_capped_at_the_runs_and_a_multiple_of_the_cores():
    spec = nt.SweepSpec.from_toml(SWEEP3)
    with pytest.warns(RuntimeWarning, match=r"jobs = 20000 lowered to 3 \(at most one thread per run"):
        res = nt.sweep(spec, jobs=20000)
    assert len(res) == 3 and all(s == "ok" for s in res.runs["status"])
    assert res.summary == nt.sweep(spec, jobs=1).summary
    # Of a shard, the runs of the shard count (samples 0 and 2 of shard 0/2).
    with pytest.warns(RuntimeWarning, match="lowered to 2"):
        assert len(nt.sweep(spec, jobs=50, shard="0/2")) == 2
    # Within the cap, no warning.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        nt.sweep(spec, jobs=3)
    with pytest.raises(nt.ConfigError):
        nt.sweep(spec, jobs=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(nt.ConfigError):
            nt.sweep(spec, jobs=50, shard="2/2")


# --- item 4: a series that cannot be allocated ---------------------------------------------------

@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS as Linux applies it")
def test_a_series_that_cannot_be_allocated_is_an_error_not_an_abort():
    # 20e6 rows x 21 columns x 8 B = 3.36 GB, with 2 GB of address space: the reservation fails.
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    proc = run_python(
        """
        import resource
        import neurotrack as nt
        resource.setrlimit(resource.RLIMIT_AS, (2_000_000_000, resource.RLIM_INFINITY))
        scn = nt.Scenario.preset("paper")
        try:
            nt.run(scn, controller="c30", duration=19999.999)
        except nt.ConfigError as e:
            print("ConfigError", e.field, "|", e.rule)
        # The interpreter is fine afterwards: a short run works under the same limit.
        print(len(nt.run(scn, controller="c30", duration=1).series["t"]))
        """,
        timeout=120,
        env=env,
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("ConfigError duration | the series of 20000000 rows"), lines
    assert "cannot be allocated" in lines[0] and "series=False" in lines[0], lines
    assert lines[1] == "1001", lines


# --- item 16: a pickled SweepSpec keeps an absolute folder --------------------------------------

SCENARIO_SWEEP = """
name = "rel"
scenario = "s.toml"
controllers = ["c30"]
duration = 0.5
[grid]
"controllers.c30.kx" = [1.0, 2.0]
"""


def test_a_pickled_spec_reads_the_same_scenario_in_another_folder(tmp_path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    (a / "s.toml").write_text('base = "paper"\nname = "alpha"\n[initial_pose]\nx = 0.3\n')
    (b / "s.toml").write_text('base = "paper"\nname = "beta"\n[initial_pose]\nx = -0.4\n')
    (a / "sw.toml").write_text(SCENARIO_SWEEP)
    monkeypatch.chdir(a)
    for spec in (nt.SweepSpec.from_toml(SCENARIO_SWEEP), nt.SweepSpec.from_file("sw.toml")):
        assert os.path.isabs(spec.base_dir) and os.path.samefile(spec.base_dir, a)
        want = nt.sweep(spec, jobs=1).summary
        blob = pickle.dumps(spec)
        monkeypatch.chdir(b)
        back = pickle.loads(blob)
        assert os.path.samefile(back.base_dir, a)
        assert nt.sweep(back, jobs=1).summary == want
        monkeypatch.chdir(a)


# --- item 20: Ctrl-C stops paper() ----------------------------------------------------------------

PAPER_CTRL_C = """
import os, signal, sys, threading, time
import neurotrack as nt
signal.signal(signal.SIGINT, signal.default_int_handler)
sent = []
def interrupt():
    sent.append(time.perf_counter())
    os.kill(os.getpid(), signal.SIGINT)
threading.Timer(1.0, interrupt).start()
out = sys.argv[1]
try:
    # 27 runs of 1e6 steps: minutes on 2 cores.
    nt.paper(out, duration=1000.0)
except KeyboardInterrupt:
    print("interrupted after", time.perf_counter() - sent[0])
    print("report" if os.path.exists(os.path.join(out, "report.html")) else "no report")
    sys.exit(0)
print("not interrupted")
sys.exit(1)
"""


def test_ctrl_c_cancels_paper(tmp_path):
    out = tmp_path / "paper"
    proc = subprocess.run([sys.executable, "-c", PAPER_CTRL_C, str(out)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, (proc.stdout, proc.stderr[-2000:])
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("interrupted after"), lines
    # The LMI design is not cancellable (under a second), nor one scenario check (a scan of the
    # reference over the horizon, under a second here); the rest is, within 4096 steps.
    assert float(lines[0].split()[-1]) < 5.0, lines
    assert lines[1] == "no report", lines
    # The folder is usable afterwards (its lock was released).
    got = nt.paper(out, duration=2.0)
    assert (out / "report.html").exists() and got["runs"]
