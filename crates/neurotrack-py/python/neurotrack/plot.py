"""Plotting helpers for notebooks: the report's figures of one or more runs, with matplotlib.

matplotlib is not a dependency of neurotrack: it is imported only when a function is called
(``import neurotrack.plot`` does not import it), and a call without it raises ImportError
saying ``pip install matplotlib``.

Every function takes what :func:`neurotrack.run` returns: one :class:`~neurotrack.RunResult`,
a list of them (labelled by controller) or a dict ``{label: RunResult}``; draws into ``ax`` or
into a new figure; and returns the Axes (the Figure when it draws several axes). A run is drawn
in its controller's colour of the report (:data:`COLOURS`, solid; a second run of the same
controller in one plot dashed, a third dotted); a controller without a colour of its own (your
own controller) takes matplotlib's colour cycle. The reference is black dashed, as in the report.

    import neurotrack as nt
    import neurotrack.plot

    scn = nt.Scenario.preset("paper")
    runs = {c: nt.run(scn, controller=c, duration=20) for c in ("dnn-ism", "c30")}
    nt.plot.error(runs)
    nt.plot.xy(runs)
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import RunResult

__all__ = [
    "COLOURS",
    "REFERENCE_COLOUR",
    "ESTIMATE_COLOUR",
    "REAL_COLOUR",
    "error_norm",
    "error",
    "xy",
    "inputs",
    "identifier",
]

# The colour of each built-in controller in the report's figures, copied from the Rust sources:
# the controller -> colour match of `controller_style` in crates/neurotrack/src/figures.rs, the
# RGB values of the `colors` module in crates/neurotrack-plot/src/lib.rs.
COLOURS: Dict[str, str] = {
    "dnn-ism": "#d62728",  # colors::RED     Rgb(214, 39, 40)
    "c30": "#1f77b4",  # colors::BLUE        Rgb(31, 119, 180)
    "ism": "#ff7f0e",  # colors::ORANGE      Rgb(255, 127, 14)
    "dnn-ism-bl": "#9467bd",  # colors::PURPLE  Rgb(148, 103, 189)
    "super-twisting": "#2ca02c",  # colors::GREEN  Rgb(44, 160, 44)
    "kanayama": "#8c564b",  # colors::BROWN  Rgb(140, 86, 75)
    "fosm": "#e377c2",  # colors::MAGENTA    Rgb(227, 119, 194)
    "approx-lin": "#17becf",  # colors::TEAL  Rgb(23, 190, 207)
    "rpp": "#7f7f7f",  # colors::GRAY        Rgb(127, 127, 127)
    "mpc": "#000000",  # colors::BLACK       Rgb(0, 0, 0)
}

#: The reference trajectory (`REFERENCE` in figures.rs): black, dashed.
REFERENCE_COLOUR: str = "#000000"
#: Fig. 2 of the report: the DNN's estimate e_hat_i solid red, the real e_i dotted blue.
ESTIMATE_COLOUR: str = "#d62728"
REAL_COLOUR: str = "#1f77b4"

_LINESTYLES: Tuple[str, ...] = ("-", "--", ":", "-.")

Results = Union[RunResult, Sequence[RunResult], Mapping[str, RunResult]]


def _pyplot() -> Any:
    """matplotlib.pyplot, imported now (ImportError saying how to install it)."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise ImportError(
            "neurotrack.plot needs matplotlib, which is not a dependency of neurotrack: "
            "pip install matplotlib"
        ) from exc
    return plt


def _labelled(results: Results) -> List[Tuple[str, RunResult]]:
    """``[(label, run)]`` of one run, a list (labels: the controllers) or a dict."""
    if isinstance(results, RunResult):
        pairs = [(results.controller, results)]
    elif isinstance(results, Mapping):
        pairs = [(str(k), v) for k, v in results.items()]
    else:
        pairs = [(r.controller, r) for r in results]
    if not pairs:
        raise ValueError("nothing to plot: no run given")
    for label, r in pairs:
        if not isinstance(r, RunResult):
            raise TypeError(f"{label!r}: expected a neurotrack.RunResult, got {type(r).__name__}")
        if len(r.series.get("t", ())) == 0:
            raise ValueError(
                f"{label!r}: the run has no series (it was run with series=False): "
                "run it with series=True to plot it"
            )
    return pairs


def _styles(pairs: List[Tuple[str, RunResult]]) -> List[Dict[str, Any]]:
    """The line keywords of each run: its controller's colour (none: matplotlib's cycle), solid
    for the first run of a controller, then dashed, dotted, dash-dotted."""
    seen: Dict[str, int] = {}
    out = []
    for label, r in pairs:
        n = seen.get(r.controller, 0)
        seen[r.controller] = n + 1
        kw: Dict[str, Any] = {"label": label, "linestyle": _LINESTYLES[n % len(_LINESTYLES)]}
        colour = COLOURS.get(r.controller)
        if colour is not None:
            kw["color"] = colour
        out.append(kw)
    return out


def _axes(ax: Any, figsize: Tuple[float, float] = (10, 4.5)) -> Any:
    """``ax``, or the Axes of a new figure (matplotlib imported either way)."""
    if ax is None:
        _, ax = _pyplot().subplots(figsize=figsize)
    else:
        _pyplot()
    return ax


def error_norm(result: RunResult) -> np.ndarray:
    """``|e| = sqrt(e1^2 + e2^2 + e3^2)`` of a run's series: the norm of Fig. 6 of the report
    and of the metrics ``rms_e``, ``max_e`` and ``final_e`` (e1 in rad, e2 and e3 in m)."""
    s = result.series
    return np.sqrt(s["e1"] ** 2 + s["e2"] ** 2 + s["e3"] ** 2)


def _log_time_axes(ax: Any, ylabel: str, title: str) -> Any:
    """Finish a log-scale plot over time: labels, title, grid and legend."""
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right")
    return ax


def error(results: Results, ax: Optional[Any] = None) -> Any:
    """The norm of the tracking error ``|e|`` against ``t``, log y-axis (Fig. 6 of the report).

    ``|e| = sqrt(e1^2 + e2^2 + e3^2)`` (:func:`error_norm`), the norm the metrics ``rms_e``,
    ``max_e`` and ``final_e`` are computed on.

    Args:
        results: a RunResult, a list of them (legend: the controllers) or ``{label: RunResult}``.
        ax: the matplotlib Axes to draw into (default: a new figure).

    Returns:
        the Axes, one line per run in the order given.
    """
    pairs = _labelled(results)
    ax = _axes(ax)
    for (_, r), kw in zip(pairs, _styles(pairs)):
        ax.plot(r.series["t"], error_norm(r), lw=0.9, **kw)
    return _log_time_axes(ax, "|e| [m, rad]", "Euclidean norm of the tracking error")


def xy(results: Results, ax: Optional[Any] = None, reference: bool = True) -> Any:
    """The X-Y plane (Fig. 5 of the report): each robot's path ``(x, y)`` and the reference
    ``(x_d, y_d)``, equal aspect.

    Args:
        results: a RunResult, a list of them (legend: the controllers) or ``{label: RunResult}``.
        ax: the matplotlib Axes to draw into (default: a new figure).
        reference: draw the reference of the first run, black dashed, last (on top, so that it
            stays visible over paths that track it closely).

    Returns:
        the Axes: one line per run in the order given, then the reference if drawn.
    """
    pairs = _labelled(results)
    ax = _axes(ax, figsize=(7, 7))
    for (_, r), kw in zip(pairs, _styles(pairs)):
        ax.plot(r.series["x"], r.series["y"], lw=0.9, **kw)
    if reference:
        s = pairs[0][1].series
        ax.plot(s["x_d"], s["y_d"], color=REFERENCE_COLOUR, linestyle="--", lw=0.9,
                label="reference")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("X-Y plane")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    return ax


def inputs(results: Results, ax: Optional[Any] = None) -> Any:
    """The applied inputs ``v`` and ``omega`` against ``t`` (Fig. 7 of the report).

    Args:
        results: a RunResult, a list of them (legend: the controllers) or ``{label: RunResult}``.
        ax: None (a new figure with two axes: v above, omega below, sharing t), a pair of Axes
            ``(ax_v, ax_omega)``, or one Axes (v solid and omega dotted on it; a second run of
            the same controller is then told apart by its colour only if it has none of its own).

    Returns:
        the Figure with two axes (``ax`` None or a pair), or the one Axes given.
    """
    pairs = _labelled(results)
    styles = _styles(pairs)
    plt = _pyplot()
    if ax is None:
        fig, (av, aw) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    elif isinstance(ax, (list, tuple)):
        av, aw = ax
        fig = av.figure
    else:
        for (label, r), kw in zip(pairs, styles):
            kw = dict(kw)
            kw.pop("label")
            kw.pop("linestyle")
            (line,) = ax.plot(r.series["t"], r.series["v"], lw=0.9, linestyle="-",
                              label=f"v, {label}", **kw)
            kw["color"] = line.get_color()
            ax.plot(r.series["t"], r.series["omega"], lw=0.9, linestyle=":",
                    label=f"ω, {label}", **kw)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("v [m/s], ω [rad/s]")
        ax.set_title("Inputs")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right")
        return ax
    for (_, r), kw in zip(pairs, styles):
        av.plot(r.series["t"], r.series["v"], lw=0.9, **kw)
        aw.plot(r.series["t"], r.series["omega"], lw=0.9, **kw)
    av.set_ylabel("v [m/s]")
    av.set_title("Linear velocity v")
    aw.set_ylabel("ω [rad/s]")
    aw.set_title("Angular velocity ω")
    aw.set_xlabel("t [s]")
    for a in (av, aw):
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right")
    if ax is None:
        fig.tight_layout()
    return fig


_COMPONENTS: Tuple[Tuple[str, str, str], ...] = (
    ("e1", "e_hat1", "rad"),
    ("e2", "e_hat2", "m"),
    ("e3", "e_hat3", "m"),
)


def identifier(result: RunResult, ax: Optional[Any] = None) -> Any:
    """The DNN identifier of a run (dnn-ism, dnn-ism-bl, ism): the tracking error ``e`` against
    its estimate ``e_hat`` (Fig. 2 of the report), or the identification error
    ``|Delta| = |e_hat - e|`` (Fig. 3a).

    Args:
        result: one RunResult of a controller with the identifier.
        ax: None (a new figure with three axes, one per component: ``e_hat_i`` solid red,
            ``e_i`` dotted blue, drawn on top, as in Fig. 2), a sequence of three Axes to draw
            those into, or one Axes: the identification error ``|e_hat - e|`` against ``t``,
            log y-axis.

    Returns:
        the Figure of the three axes, or the one Axes given.

    Raises:
        ValueError: the run's controller has no identifier (its ``e_hat`` columns are NaN,
            e.g. c30), naming the controller.
    """
    if not isinstance(result, RunResult):
        raise TypeError(f"expected one neurotrack.RunResult, got {type(result).__name__}")
    ((label, r),) = _labelled(result)
    s = r.series
    if any(k not in s or np.isnan(s[k]).all() for _, k, _ in _COMPONENTS):
        raise ValueError(
            f"controller {r.controller!r} has no DNN identifier: its series has no e_hat "
            "(only dnn-ism, dnn-ism-bl and ism have one)"
        )
    t = s["t"]
    plt = _pyplot()
    if ax is not None and not isinstance(ax, (list, tuple, np.ndarray)):
        delta = np.sqrt(sum((s[kh] - s[k]) ** 2 for k, kh, _ in _COMPONENTS))
        ax.plot(t, delta, color=ESTIMATE_COLOUR, lw=0.9, label=f"|ê − e|, {label}")
        return _log_time_axes(ax, "|ê − e| [m, rad]", "Identification error")
    if ax is None:
        fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    else:
        axes = list(np.ravel(ax))
        if len(axes) != 3:
            raise ValueError(f"identifier() draws three components: got {len(axes)} axes")
        fig = axes[0].figure
    for i, (a, (k, kh, unit)) in enumerate(zip(axes, _COMPONENTS), start=1):
        a.plot(t, s[kh], color=ESTIMATE_COLOUR, lw=0.9, label=f"ê{i} (DNN)")
        a.plot(t, s[k], color=REAL_COLOUR, lw=1.2, linestyle=":", label=f"e{i} (real)")
        a.set_ylabel(f"e{i}, ê{i} [{unit}]")
        a.set_title(f"e{i} and its estimate ({label})")
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right")
    axes[-1].set_xlabel("t [s]")
    if ax is None:
        fig.tight_layout()
    return fig
