//! Figures of runs: the paper's Figs. 2-6, an inputs figure (Fig. 7), and overlays for
//! comparisons.
//!
//! One colour and line style per controller in every figure of every command
//! ([`controller_style`]): Fig. 6's caption sets DNN + ISMC solid red and controller (30) blue;
//! the reference is black dashed. Axis labels use Unicode math (Δ, ê, θ, ω) and carry units.

use crate::controllers::ControllerKind;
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

impl<'a> Drawn<'a> {
    /// A run drawn in its controller's style ([`controller_style`]).
    pub fn of(label: impl Into<String>, run: &'a RunResult) -> Self {
        Self {
            label: label.into(),
            style: run_style(&run.controller),
            run,
        }
    }
}

/// The style of the reference trajectory: black dashed.
pub const REFERENCE: Style = Style {
    color: colors::BLACK,
    line: LineStyle::Dashed,
};

/// The one style of a controller, the same in every figure and command: `dnn-ism` solid red and
/// `c30` solid blue (the paper's Fig. 6), the other controllers distinct solid colours.
pub fn controller_style(controller: ControllerKind) -> Style {
    let color = match controller {
        ControllerKind::DnnIsm => colors::RED,
        ControllerKind::C30 => colors::BLUE,
        ControllerKind::Ism => colors::ORANGE,
        ControllerKind::DnnIsmBl => colors::PURPLE,
        ControllerKind::SuperTwisting => colors::GREEN,
        ControllerKind::Kanayama => colors::BROWN,
        ControllerKind::Fosm => colors::MAGENTA,
        ControllerKind::ApproxLin => colors::TEAL,
        ControllerKind::Rpp => colors::GRAY,
        ControllerKind::Mpc => colors::BLACK,
    };
    Style {
        color,
        line: LineStyle::Solid,
    }
}

/// The style of a run's controller: a built-in's [`controller_style`]; a user controller's
/// dashed, in a palette colour chosen by its label (the same label, the same colour).
pub fn run_style(id: &crate::ControllerId) -> Style {
    match id {
        crate::ControllerId::Builtin(k) => controller_style(*k),
        crate::ControllerId::User(label) => {
            let h = label
                .bytes()
                .fold(0usize, |h, b| h.wrapping_mul(31).wrapping_add(b as usize));
            Style {
                color: colors::PALETTE[h % colors::PALETTE.len()],
                line: LineStyle::Dashed,
            }
        }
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
        .color(REFERENCE.color)
        .style(REFERENCE.line)
}

/// The time at which a run stopped early (barrier crossed, fault), if it did.
fn stop_marker(run: &RunResult) -> Option<(f64, String)> {
    if run.status.is_ok() {
        return None;
    }
    let what = match run.status {
        crate::RunStatus::BarrierViolated => "barrier crossed".to_string(),
        other => other.to_string(),
    };
    Some((
        run.simulated_s,
        format!("{what} at t = {:.3} s", run.simulated_s),
    ))
}

/// The components of Fig. 2: y-axis label, `e_i`, `e_hat_i`.
const FIG2_COMPONENTS: [(&str, &str, Column, Column); 3] = [
    ("e₁, ê₁ [rad]", "₁", |r| r.e1, |r| r.e_hat1),
    ("e₂, ê₂ [m]", "₂", |r| r.e2, |r| r.e_hat2),
    ("e₃, ê₃ [m]", "₃", |r| r.e3, |r| r.e_hat3),
];

/// The y-range that holds both runs' `e_i` and `e_hat_i` (for a shared scale).
fn fig2_range(runs: &[&RunResult], i: usize) -> Option<(f64, f64)> {
    let (_, _, e, eh) = FIG2_COMPONENTS[i];
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for r in runs {
        for row in &r.series {
            for v in [e(row), eh(row)] {
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
    }
    (lo < hi).then(|| {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    })
}

/// One panel of Fig. 2: `ê_i` (solid red) under `e_i` (dotted blue, drawn on top so that the
/// estimate never hides the real error).
fn fig2_panel(run: &RunResult, i: usize, title: String) -> Panel {
    let (label, k, e, eh) = FIG2_COMPONENTS[i];
    let t = col(&run.series, |r| r.t);
    let mut p = Panel::new(title)
        .labels("t [s]", label)
        .series(
            Series::new(format!("ê{k} (DNN)"), t.clone(), col(&run.series, eh)).color(colors::RED),
        )
        .series(
            Series::new(format!("e{k} (real)"), t, col(&run.series, e))
                .color(colors::BLUE)
                .dotted(),
        );
    if let Some((at, what)) = stop_marker(run) {
        p = p.vline(at, what, colors::BLACK);
    }
    p
}

/// Fig. 2: `e_i` (dotted blue) against `ê_i` (solid red).
pub fn fig2_identification(run: &RunResult, title: &str) -> Figure {
    (0..3).fold(Figure::new(title, 1200, 900).grid(3, 1), |fig, i| {
        let k = i + 1;
        fig.panel(fig2_panel(run, i, format!("e{k} and its estimate")))
    })
}

/// Fig. 2 for two runs side by side (left `a`, right `b`), with the same y-scale in each row.
pub fn fig2_side_by_side(a: &RunResult, b: &RunResult) -> Figure {
    let mut fig = Figure::new(
        "Fig. 2 side by side: the paper's identifier (left), series-parallel extension (right)",
        1600,
        1050,
    )
    .grid(3, 2);
    for i in 0..3 {
        let k = i + 1;
        let range = fig2_range(&[a, b], i);
        for run in [a, b] {
            let mut p = fig2_panel(run, i, format!("{}: e{k}", run.preset));
            if let Some((lo, hi)) = range {
                p = p.y_range(lo, hi);
            }
            fig = fig.panel(p);
        }
    }
    fig
}

/// Fig. 3: `|Δ|` and `Δᵀ P Δ` against the bound `Δ⁺`, first `t_max` seconds.
pub fn fig3_barrier(run: &RunResult, bound: f64, t_max: f64) -> Figure {
    let t = col(&run.series, |r| r.t);
    let t_hi = t_max.min(t.last().copied().unwrap_or(t_max)).max(1e-3);
    Figure::new("Fig. 3: identification error and barrier", 1200, 800)
        .grid(2, 1)
        .panel(
            Panel::new("Norm of the identification error Δ = ê − e")
                .labels("t [s]", "|Δ| [m, rad]")
                .x_range(0.0, t_hi)
                .series(
                    Series::new("|Δ|", t.clone(), col(&run.series, Row::delta_norm))
                        .color(colors::RED),
                ),
        )
        .panel(
            Panel::new("Barrier: ΔᵀPΔ must stay below Δ⁺")
                .labels("t [s]", "ΔᵀPΔ [1]")
                .x_range(0.0, t_hi)
                .hline(bound, format!("Δ⁺ = {bound}"), colors::BLACK)
                .series(Series::new("ΔᵀPΔ", t, col(&run.series, |r| r.barrier)).color(colors::RED)),
        )
}

/// Fig. 4: `x`, `y`, `θ` of each run against the reference (left), and their deviation from the
/// reference (right), which shows at a readable scale what the left column cannot.
pub fn fig4_states(runs: &[Drawn]) -> Figure {
    let mut fig = Figure::new("Fig. 4: states against the reference", 1400, 1000).grid(3, 2);
    let comps: [(&str, &str, &str, Column, Column); 3] = [
        ("x", "x [m]", "x − x_d [m]", |r| r.x, |r| r.x_d),
        ("y", "y [m]", "y − y_d [m]", |r| r.y, |r| r.y_d),
        ("θ", "θ [rad]", "θ − θ_d [rad]", |r| r.theta, |r| r.theta_d),
    ];
    for (name, label, dlabel, f, fr) in comps {
        let mut p = Panel::new(format!("{name} against the reference")).labels("t [s]", label);
        let mut d = Panel::new(format!("deviation {dlabel}")).labels("t [s]", dlabel);
        for r in runs {
            p = p.series(series(r, &format!("{name}, {}", r.label), f));
            d = d.series(series(r, &r.label, move |row| f(row) - fr(row)));
        }
        // The reference last, on top: its dashes leave the runs visible in their gaps, while
        // drawn first it would be hidden under runs that track it closely.
        if let Some(first) = runs.first() {
            p = p.series(reference_series(
                first.run,
                &format!("{name}_d (reference)"),
                fr,
            ));
        }
        fig = fig.panel(p).panel(d);
    }
    fig
}

/// Fig. 5: the X-Y plane, the reference drawn last (on top, dashed) so that it stays visible.
/// 1200 px wide like Figs. 2, 3, 6 and 7, so its text has their size.
pub fn fig5_xy(runs: &[Drawn], title: &str) -> Figure {
    let mut p = Panel::new("").labels("x [m]", "y [m]").equal_aspect();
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
    if let Some(first) = runs.first() {
        p = p.series(
            Series::new(
                "desired",
                col(&first.run.series, |r| r.x_d),
                col(&first.run.series, |r| r.y_d),
            )
            .color(REFERENCE.color)
            .style(REFERENCE.line),
        );
    }
    Figure::new(title, 1200, 1080).panel(p)
}

/// Fig. 6: `|e|` of each run, linear and log scale.
pub fn fig6_error_norm(runs: &[Drawn], title: &str) -> Figure {
    let mut lin =
        Panel::new("Euclidean norm of the tracking error").labels("t [s]", "|e| [m, rad]");
    let mut log = Panel::new("Same, logarithmic scale")
        .labels("t [s]", "|e| [m, rad]")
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

/// Fig. 7 (not in the paper): the applied inputs `v` and `ω` of each run; it shows the cost.
pub fn fig7_inputs(runs: &[Drawn], title: &str) -> Figure {
    let mut v = Panel::new("Linear velocity").labels("t [s]", "v [m/s]");
    let mut w = Panel::new("Angular velocity").labels("t [s]", "ω [rad/s]");
    for d in runs {
        v = v.series(series(d, &d.label, |r| r.v));
        w = w.series(series(d, &d.label, |r| r.omega));
    }
    Figure::new(title, 1200, 900).grid(2, 1).panel(v).panel(w)
}
