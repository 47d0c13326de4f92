//! Figures of runs: the paper's Figs. 2-6, an inputs figure, and overlays for comparisons.

use crate::runner::{Row, RunResult};
use neurotrack_plot::{colors, Figure, LineStyle, Panel, Rgb, Series};

/// How one run is drawn.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Line colour.
    pub color: Rgb,
    /// Line style.
    pub line: LineStyle,
}

/// A run with its legend label and style.
pub struct Drawn<'a> {
    /// Legend label.
    pub label: String,
    /// The run (with its series).
    pub run: &'a RunResult,
    /// Style.
    pub style: Style,
}

/// A distinct style for the `i`-th controller of an overlay.
pub fn palette(i: usize) -> Style {
    let c = colors::PALETTE[i % colors::PALETTE.len()];
    Style {
        color: c,
        line: LineStyle::Solid,
    }
}

/// A column of the series.
type Column = fn(&Row) -> f64;

fn col(rows: &[Row], f: impl Fn(&Row) -> f64) -> Vec<f64> {
    rows.iter().map(f).collect()
}

fn series(d: &Drawn, name: &str, f: impl Fn(&Row) -> f64) -> Series {
    Series::new(name, col(&d.run.series, |r| r.t), col(&d.run.series, f))
        .color(d.style.color)
        .style(d.style.line)
}

fn reference_series(run: &RunResult, name: &str, f: impl Fn(&Row) -> f64) -> Series {
    Series::new(name, col(&run.series, |r| r.t), col(&run.series, f))
        .color(colors::RED)
        .style(LineStyle::Dashed)
}

/// The components of Fig. 2: unit, `e_i`, `e_hat_i`.
const FIG2_COMPONENTS: [(&str, Column, Column); 3] = [
    ("rad", |r| r.e1, |r| r.e_hat1),
    ("m", |r| r.e2, |r| r.e_hat2),
    ("m", |r| r.e3, |r| r.e_hat3),
];

/// One panel of Fig. 2: `e_i` (dotted blue) and `e_hat_i` (solid red) of `run`.
fn fig2_panel(run: &RunResult, i: usize, title: String, names: [String; 2]) -> Panel {
    let (unit, e, eh) = FIG2_COMPONENTS[i];
    let t = col(&run.series, |r| r.t);
    let [n_e, n_eh] = names;
    Panel::new(title)
        .labels("t [s]", format!("e{} [{unit}]", i + 1))
        .series(
            Series::new(n_e, t.clone(), col(&run.series, e))
                .color(colors::BLUE)
                .dotted(),
        )
        .series(Series::new(n_eh, t, col(&run.series, eh)).color(colors::RED))
}

/// Fig. 2: `e_i` (dotted blue) against `e_hat_i` (solid red).
pub fn fig2_identification(run: &RunResult, title: &str) -> Figure {
    (0..3).fold(Figure::new(title, 1200, 900).grid(3, 1), |fig, i| {
        let k = i + 1;
        fig.panel(fig2_panel(
            run,
            i,
            format!("e{k} and its estimate"),
            [format!("e{k} (real)"), format!("e_hat{k} (DNN)")],
        ))
    })
}

/// Fig. 2 for two runs side by side (left `a`, right `b`).
pub fn fig2_side_by_side(a: &RunResult, b: &RunResult) -> Figure {
    let mut fig = Figure::new(
        "Fig. 2 side by side: paper's identifier (left), series-parallel extension (right)",
        1600,
        1000,
    )
    .grid(3, 2);
    for i in 0..3 {
        let k = i + 1;
        for run in [a, b] {
            let title = format!("{}: e{k}", run.preset);
            fig = fig.panel(fig2_panel(
                run,
                i,
                title,
                [format!("e{k}"), format!("e_hat{k}")],
            ));
        }
    }
    fig
}

/// Fig. 3: `|Delta|` and `Delta^T P Delta` against the bound `Delta^+`, first `t_max` seconds.
pub fn fig3_barrier(run: &RunResult, bound: f64, t_max: f64) -> Figure {
    let t = col(&run.series, |r| r.t);
    let t_hi = t_max.min(t.last().copied().unwrap_or(t_max)).max(1e-3);
    Figure::new("Fig. 3: identification error and barrier", 1200, 800)
        .grid(2, 1)
        .panel(
            Panel::new("Norm of the identification error")
                .labels("t [s]", "|Delta| = |e_hat - e|")
                .x_range(0.0, t_hi)
                .series(
                    Series::new("|Delta|", t.clone(), col(&run.series, Row::delta_norm))
                        .color(colors::RED),
                ),
        )
        .panel(
            Panel::new("Barrier: Delta^T P Delta must stay below Delta^+")
                .labels("t [s]", "Delta^T P Delta")
                .x_range(0.0, t_hi)
                .hline(bound, format!("Delta^+ = {bound}"), colors::BLACK)
                .series(
                    Series::new("Delta^T P Delta", t, col(&run.series, |r| r.barrier))
                        .color(colors::RED),
                ),
        )
}

/// Fig. 4: `x`, `y`, `theta` of each run against the reference.
pub fn fig4_states(runs: &[Drawn]) -> Figure {
    let mut fig = Figure::new("Fig. 4: states against the reference", 1200, 1000).grid(3, 1);
    let comps: [(&str, &str, Column, Column); 3] = [
        ("x", "x [m]", |r| r.x, |r| r.x_d),
        ("y", "y [m]", |r| r.y, |r| r.y_d),
        ("theta", "theta [rad]", |r| r.theta, |r| r.theta_d),
    ];
    for (name, label, f, fr) in comps {
        let mut p = Panel::new(name).labels("t [s]", label);
        if let Some(first) = runs.first() {
            p = p.series(reference_series(
                first.run,
                &format!("{name}_d (reference)"),
                fr,
            ));
        }
        for d in runs {
            p = p.series(series(d, &format!("{name} {}", d.label), f));
        }
        fig = fig.panel(p);
    }
    fig
}

/// Fig. 5: the X-Y plane.
pub fn fig5_xy(runs: &[Drawn], title: &str) -> Figure {
    let mut p = Panel::new("X-Y plane")
        .labels("x [m]", "y [m]")
        .equal_aspect();
    if let Some(first) = runs.first() {
        p = p.series(
            Series::new(
                "desired",
                col(&first.run.series, |r| r.x_d),
                col(&first.run.series, |r| r.y_d),
            )
            .color(colors::RED),
        );
    }
    for d in runs {
        p = p.series(
            Series::new(
                d.label.clone(),
                col(&d.run.series, |r| r.x),
                col(&d.run.series, |r| r.y),
            )
            .color(d.style.color)
            .style(d.style.line),
        );
    }
    Figure::new(title, 1000, 900).panel(p)
}

/// Fig. 6: `|e|` of each run, linear and log scale.
pub fn fig6_error_norm(runs: &[Drawn], title: &str) -> Figure {
    let mut lin = Panel::new("Euclidean norm of the tracking error").labels("t [s]", "|e|");
    let mut log = Panel::new("Same, logarithmic scale")
        .labels("t [s]", "|e|")
        .log_y();
    for d in runs {
        lin = lin.series(series(d, &d.label, Row::e_norm));
        log = log.series(series(d, &d.label, Row::e_norm));
    }
    Figure::new(title, 1200, 900)
        .grid(2, 1)
        .panel(lin)
        .panel(log)
}

/// The applied inputs `v` and `omega` of each run (not in the paper: it shows the cost).
pub fn fig7_inputs(runs: &[Drawn], title: &str) -> Figure {
    let mut v = Panel::new("Linear velocity").labels("t [s]", "v [m/s]");
    let mut w = Panel::new("Angular velocity").labels("t [s]", "omega [rad/s]");
    for d in runs {
        v = v.series(series(d, &d.label, |r| r.v));
        w = w.series(series(d, &d.label, |r| r.omega));
    }
    Figure::new(title, 1200, 900).grid(2, 1).panel(v).panel(w)
}
