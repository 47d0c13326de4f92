"""neurotrack.plot: every helper draws the series it claims, in the report's colours."""

import pathlib
import re
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import neurotrack as nt  # noqa: E402
import neurotrack.plot as ntp  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def scn():
    return nt.Scenario.preset("paper")


@pytest.fixture(scope="module")
def dnn(scn):
    # The paper preset's sigmoids have poles: an expected NeurotrackWarning, not this file's topic.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", getattr(nt, "NeurotrackWarning", UserWarning))
        return nt.run(scn, controller="dnn-ism", duration=2)


@pytest.fixture(scope="module")
def c30(scn):
    return nt.run(scn, controller="c30", duration=2)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def norm_e(r):
    s = r.series
    return np.sqrt(s["e1"] ** 2 + s["e2"] ** 2 + s["e3"] ** 2)


def same(a, b):
    """The same float64 values, bit for bit (NaN equal to NaN)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


def test_import_does_not_import_matplotlib():
    code = "import sys, neurotrack.plot; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_without_matplotlib_a_call_says_how_to_install_it():
    # sys.modules[name] = None makes `import name` raise ImportError, as if not installed.
    code = textwrap.dedent("""
        import sys
        sys.modules["matplotlib"] = None
        sys.modules["matplotlib.pyplot"] = None
        import neurotrack as nt, neurotrack.plot as ntp
        r = nt.run(nt.Scenario.preset("paper"), controller="c30", duration=0.1)
        for f in (ntp.error, ntp.xy, ntp.inputs):
            try:
                f(r)
            except ImportError as e:
                assert "pip install matplotlib" in str(e), e
            else:
                raise SystemExit(f"{f.__name__} did not raise ImportError")
        print("ok")
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_error_plots_the_norm_of_e_against_t_log_scale(dnn, c30):
    ax = ntp.error({"DNN + ISMC": dnn, "controller (30)": c30})
    assert ax.get_yscale() == "log"
    assert [ln.get_label() for ln in ax.lines] == ["DNN + ISMC", "controller (30)"]
    for ln, r in zip(ax.lines, (dnn, c30)):
        assert same(ln.get_xdata(), r.series["t"])
        assert same(ln.get_ydata(), norm_e(r))
        # The norm of the metrics (Rust's Row::e_norm, Fig. 6 of the report).
        assert np.max(ln.get_ydata()) == r.metrics["max_e"]
        assert ln.get_ydata()[-1] == r.metrics["final_e"]
    assert "[s]" in ax.get_xlabel() and "[m, rad]" in ax.get_ylabel()


def test_one_run_or_a_list_labels_by_controller(dnn, c30):
    ax = ntp.error(dnn)
    assert [ln.get_label() for ln in ax.lines] == ["dnn-ism"]
    assert same(ax.lines[0].get_ydata(), norm_e(dnn))
    _, ax2 = plt.subplots()
    assert ntp.error([c30, dnn], ax=ax2) is ax2
    assert [ln.get_label() for ln in ax2.lines] == ["c30", "dnn-ism"]


def test_colours_are_the_controllers(dnn, c30):
    ax = ntp.error([dnn, c30])
    assert [ln.get_color() for ln in ax.lines] == [ntp.COLOURS["dnn-ism"], ntp.COLOURS["c30"]]
    ax = ntp.xy([c30, dnn])
    assert [ln.get_color() for ln in ax.lines[:2]] == [ntp.COLOURS["c30"], ntp.COLOURS["dnn-ism"]]
    fig = ntp.inputs([dnn, c30])
    for a in fig.axes:
        assert [ln.get_color() for ln in a.lines] == [ntp.COLOURS["dnn-ism"], ntp.COLOURS["c30"]]


def test_a_repeated_controller_keeps_its_colour_with_another_dash(dnn):
    ax = ntp.error({"a": dnn, "b": dnn})
    assert [ln.get_color() for ln in ax.lines] == [ntp.COLOURS["dnn-ism"]] * 2
    assert [ln.get_linestyle() for ln in ax.lines] == ["-", "--"]


def test_a_controller_without_a_colour_takes_the_cycle(scn, dnn):
    class Hold:
        def update(self, t, pose, ref):
            return ref[3], ref[4]

    mine = nt.run(scn, controller=Hold(), duration=0.2, label="hold")
    assert mine.controller not in ntp.COLOURS
    ax = ntp.error([dnn, mine])
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    assert ax.lines[0].get_color() == ntp.COLOURS["dnn-ism"]
    assert ax.lines[1].get_color() == cycle[0]


def _rust_colours():
    """{controller name: "#rrggbb"} as the Rust sources set them (None without the sources)."""
    figures = REPO / "crates/neurotrack/src/figures.rs"
    lib = REPO / "crates/neurotrack-plot/src/lib.rs"
    kind = REPO / "crates/neurotrack/src/controllers/kind.rs"
    if not (figures.exists() and lib.exists() and kind.exists()):
        return None
    rgb = {
        m[1]: "#{:02x}{:02x}{:02x}".format(int(m[2]), int(m[3]), int(m[4]))
        for m in re.finditer(r"pub const (\w+): Rgb = Rgb\((\d+), (\d+), (\d+)\);", lib.read_text())
    }
    body = figures.read_text().split("pub fn controller_style", 1)[1].split("\n}\n", 1)[0]
    by_kind = dict(re.findall(r"ControllerKind::(\w+) => colors::(\w+),", body))
    as_str = kind.read_text().split("pub const fn as_str", 1)[1].split("\n    }\n", 1)[0]
    names = dict(re.findall(r'ControllerKind::(\w+) => "([^"]+)"', as_str))
    return {names[k]: rgb[c] for k, c in by_kind.items()}


def test_colours_are_those_of_the_rust_report():
    rust = _rust_colours()
    if rust is None:
        pytest.skip("the Rust sources are not in this checkout")
    assert len(rust) == len(nt.controllers())
    assert ntp.COLOURS == rust
    assert set(ntp.COLOURS) == set(nt.controllers())


def test_xy_plots_the_path_and_the_reference(dnn, c30):
    ax = ntp.xy({"DNN": dnn, "(30)": c30})
    assert len(ax.lines) == 3
    for ln, r in zip(ax.lines, (dnn, c30)):
        assert same(ln.get_xdata(), r.series["x"])
        assert same(ln.get_ydata(), r.series["y"])
    ref = ax.lines[2]
    assert same(ref.get_xdata(), dnn.series["x_d"])
    assert same(ref.get_ydata(), dnn.series["y_d"])
    assert ref.get_color() == ntp.REFERENCE_COLOUR and ref.get_linestyle() == "--"
    assert ax.get_aspect() == 1.0
    assert "[m]" in ax.get_xlabel() and "[m]" in ax.get_ylabel()


def test_xy_without_reference(dnn):
    ax = ntp.xy(dnn, reference=False)
    assert len(ax.lines) == 1
    assert same(ax.lines[0].get_ydata(), dnn.series["y"])


def test_inputs_plot_v_and_omega(dnn, c30):
    fig = ntp.inputs([dnn, c30])
    av, aw = fig.axes
    for ln, r in zip(av.lines, (dnn, c30)):
        assert same(ln.get_xdata(), r.series["t"])
        assert same(ln.get_ydata(), r.series["v"])
    for ln, r in zip(aw.lines, (dnn, c30)):
        assert same(ln.get_xdata(), r.series["t"])
        assert same(ln.get_ydata(), r.series["omega"])
    assert "[m/s]" in av.get_ylabel() and "[rad/s]" in aw.get_ylabel()
    assert "[s]" in aw.get_xlabel()


def test_inputs_on_one_axes(c30):
    _, ax = plt.subplots()
    assert ntp.inputs(c30, ax=ax) is ax
    v, w = ax.lines
    assert same(v.get_ydata(), c30.series["v"]) and same(w.get_ydata(), c30.series["omega"])
    assert v.get_color() == w.get_color() == ntp.COLOURS["c30"]


def test_identifier_plots_e_against_e_hat(dnn):
    fig = ntp.identifier(dnn)
    assert len(fig.axes) == 3
    for i, a in enumerate(fig.axes, start=1):
        est, real = a.lines
        assert same(est.get_xdata(), dnn.series["t"])
        assert same(est.get_ydata(), dnn.series[f"e_hat{i}"])
        assert same(real.get_ydata(), dnn.series[f"e{i}"])
        assert est.get_color() == ntp.ESTIMATE_COLOUR and real.get_color() == ntp.REAL_COLOUR


def test_identifier_on_one_axes_is_the_identification_error(dnn):
    _, ax = plt.subplots()
    assert ntp.identifier(dnn, ax=ax) is ax
    (ln,) = ax.lines
    s = dnn.series
    delta = np.sqrt(sum((s[f"e_hat{i}"] - s[f"e{i}"]) ** 2 for i in (1, 2, 3)))
    assert same(ln.get_ydata(), delta)
    assert ax.get_yscale() == "log"


def test_identifier_refuses_a_controller_without_identifier(c30):
    with pytest.raises(ValueError, match="c30"):
        ntp.identifier(c30)


def test_a_run_without_series_is_refused(scn):
    r = nt.run(scn, controller="c30", duration=0.1, series=False)
    with pytest.raises(ValueError, match="series=False"):
        ntp.error(r)
