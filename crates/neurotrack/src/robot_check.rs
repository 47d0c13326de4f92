//! `neurotrack robot-check`: will it run on my robot? Every controller on a scenario with a
//! robot's limits, at the control periods of real robots, with and without a delay of one
//! period, on the reference as it is and slowed down to fit the robot.
//!
//! The grid: the periods `dt` (the ideal, every integration step) and 10, 20 and 50 ms; a delay
//! of 0 or of one period; the reference as it is (its `time_scale`) and time-scaled by the
//! factor [`fit_time_scale`] chooses. The robot's own `control_period` and `delay` are replaced
//! by the grid's; its limits, wheels, quantum and `states` are kept. The duration and the
//! metrics window stay the scenario's.

use crate::controllers::ControllerKind;
use crate::error::{Error, Result};
use crate::figures::controller_style;
use crate::output::{json_bytes, CancelToken, Command, OutputDir};
use crate::report::{
    html_escape, markdown_table_to_html, render_figure, write_figure, FIGURE_CHECK_SCRIPT,
    REPORT_STYLE,
};
use crate::runner::{run_checked, RunOptions};
use crate::scenario::{RobotCfg, RobotSpec, ScanCache, Scenario};
use crate::status::RunStatus;
use neurotrack_core::reference::sample;
use neurotrack_plot::{Figure, Panel, Series};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// The control periods of the check after the ideal one (`dt`), s.
pub const PERIODS_S: [f64; 3] = [0.010, 0.020, 0.050];
/// The share of each of the robot's limits that the time-scaled reference may use: the rest is
/// left to the feedback.
pub const HEADROOM: f64 = 0.8;
/// The most reference samples scanned for its peaks.
const MAX_SCAN_SAMPLES: f64 = 20_000.0;

/// How the reference is timed in a verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Timing {
    /// The scenario's reference as it is.
    AsIs,
    /// Slowed down to fit the robot (see [`fit_time_scale`]).
    TimeScaled,
}

impl Timing {
    /// The word written in outputs.
    pub const fn as_str(self) -> &'static str {
        match self {
            Timing::AsIs => "as_is",
            Timing::TimeScaled => "time_scaled",
        }
    }
}

/// The slow-down that fits a reference to a robot, and the limit that sets it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeScale {
    /// The factor applied on top of the reference's own `time_scale` (>= 1, rounded up to
    /// 0.01): `v_d` and `omega_d` are divided by it, the accelerations by its square.
    pub factor: f64,
    /// The reference's `time_scale` that results.
    pub time_scale: f64,
    /// The robot's limit that sets the factor (`none` when the reference fits as it is).
    pub limit: String,
    /// The reference's peaks as it is: `v_d`, `omega_d` and their rates.
    pub peak_v_d: f64,
    /// Peak `|omega_d|`, rad/s.
    pub peak_omega_d: f64,
    /// Peak `|dv_d/dt|`, m/s^2.
    pub peak_a_d: f64,
    /// Peak `|d omega_d/dt|`, rad/s^2.
    pub peak_alpha_d: f64,
}

/// The factor by which the reference of `scn` is slowed down so that each of the robot's
/// limits is used to at most [`HEADROOM`] of itself by the reference alone: the largest of 1,
/// `peak |v_d| / (H v_max)`, `peak |omega_d| / (H omega_max)`, the wheel speed
/// `peak (|v_d| + |omega_d| b / 2) / r / (H wheel_speed_max)` and, for the rates, which scale
/// with the square, `sqrt(peak |dv_d/dt| / (H a_max))`, `sqrt(peak |d omega_d/dt| / (H alpha_max))`
/// (the peaks over the horizon, sampled at `max(dt, T / 20000)`), rounded up to 0.01.
pub fn fit_time_scale(scn: &Scenario, robot: &RobotCfg) -> Result<TimeScale> {
    let path = scn.path()?;
    let step = (scn.duration / MAX_SCAN_SAMPLES).max(scn.dt);
    let n = (scn.duration / step).ceil() as u64;
    let (mut pv, mut pw, mut pwheel, mut pa, mut palpha) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let half_track = robot.track_width.map(|b| 0.5 * b);
    let mut last: Option<(f64, f64)> = None;
    for k in 0..=n {
        let r = sample(&path, (k as f64 * step).min(scn.duration), 0.0);
        pv = pv.max(r.v_d.abs());
        pw = pw.max(r.omega_d.abs());
        if let (Some(hb), Some(rad)) = (half_track, robot.wheel_radius) {
            pwheel = pwheel.max((r.v_d.abs() + r.omega_d.abs() * hb) / rad);
        }
        if let Some((v0, w0)) = last {
            pa = pa.max((r.v_d - v0).abs() / step);
            palpha = palpha.max((r.omega_d - w0).abs() / step);
        }
        last = Some((r.v_d, r.omega_d));
    }
    let ratio = |peak: f64, limit: Option<f64>| limit.map_or(0.0, |l| peak / (HEADROOM * l));
    let candidates = [
        ("v_max", ratio(pv, robot.v_max)),
        ("omega_max", ratio(pw, robot.omega_max)),
        ("wheel_speed_max", ratio(pwheel, robot.wheel_speed_max)),
        ("a_max", ratio(pa, robot.a_max).sqrt()),
        ("alpha_max", ratio(palpha, robot.alpha_max).sqrt()),
    ];
    let (mut limit, mut factor) = ("none", 1.0);
    for (name, f) in candidates {
        if f > factor {
            (limit, factor) = (name, f);
        }
    }
    // Rounded up to 0.01, but not for the round-off of the sampled peaks (1e-6 of a step).
    let factor = (factor * 100.0 - 1e-6).ceil() / 100.0;
    Ok(TimeScale {
        factor,
        time_scale: scn.reference.time_scale() * factor,
        limit: limit.to_string(),
        peak_v_d: pv,
        peak_omega_d: pw,
        peak_a_d: pa,
        peak_alpha_d: palpha,
    })
}

/// One cell of the check: a controller at a period and delay on a timing of the reference.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// The controller.
    pub controller: ControllerKind,
    /// How the reference is timed.
    pub reference: Timing,
    /// The reference's `time_scale` in this run.
    pub time_scale: f64,
    /// The control period, s.
    pub control_period_s: f64,
    /// The command delay, s.
    pub delay_s: f64,
    /// How the run ended (`invalid`: the scenario or controller refused, see `message`).
    pub status: RunStatus,
    /// RMS of `|e|` over the window.
    pub rms_e: Option<f64>,
    /// Max of `|lateral error|` over the window, m.
    pub max_lateral: Option<f64>,
    /// The fraction of the run with a limit acting on the input.
    pub saturation_fraction: Option<f64>,
    /// Total variation of `omega` per second.
    pub tv_omega_per_s: Option<f64>,
    /// The diagnosis when the status is not `ok`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

/// What `robot-check` found.
#[derive(Clone, Debug, Serialize)]
pub struct RobotCheck {
    /// The scenario's name.
    pub scenario: String,
    /// The robot: its preset's name, or `custom` for a `[robot]` table without one.
    pub robot: String,
    /// The robot's limits as checked (the period and delay are the grid's).
    pub limits: RobotCfg,
    /// The slow-down of the time-scaled reference.
    pub time_scale: TimeScale,
    /// The control periods, s (the first is `dt`, the ideal).
    pub periods_s: Vec<f64>,
    /// Every cell, in the order controller, timing, period, delay.
    pub verdicts: Vec<Verdict>,
}

/// Options of [`robot_check`].
#[derive(Clone, Debug, Default)]
pub struct RobotCheckOptions {
    /// The controllers (default: all of them).
    pub controllers: Option<Vec<ControllerKind>>,
    /// Write into a folder that holds files not written by neurotrack (they are kept).
    pub force: bool,
    /// Stops the runs and the write of the output set.
    pub cancel: Option<CancelToken>,
}

struct Progress<'a>(Option<&'a CancelToken>);

impl crate::progress::Progress for Progress<'_> {
    fn cancelled(&self) -> bool {
        self.0.is_some_and(|c| c.is_cancelled())
    }
}

/// The robot of `scn` as a table, and its name; refused when `scn` has none.
fn robot_of(scn: &Scenario) -> Result<(RobotCfg, String)> {
    let cfg = scn.robot_cfg()?.ok_or_else(|| {
        Error::config(
            "robot",
            "robot-check needs a robot: give --robot NAME or a [robot] table in the scenario",
        )
    })?;
    let name = match &scn.robot {
        Some(RobotSpec::Preset(n)) => n.clone(),
        Some(RobotSpec::Table(t)) => t.preset.clone().unwrap_or_else(|| "custom".into()),
        None => "custom".into(),
    };
    Ok((
        RobotCfg {
            preset: None,
            ..cfg
        },
        name,
    ))
}

/// Run the check of `scn` (which must have a robot) and write `verdicts.json`, `verdicts.md`,
/// `robot_check_rms_e.svg`/`.png` and `report.html` into `dir`. Every cell's scenario is
/// validated before the folder is prepared; a cell that its controller refuses is `invalid`.
pub fn robot_check(scn: &Scenario, dir: &Path, opts: &RobotCheckOptions) -> Result<RobotCheck> {
    let (limits, robot) = robot_of(scn)?;
    crate::runner::check_steps(scn)?;
    let scale = fit_time_scale(scn, &limits)?;
    let controllers = opts
        .controllers
        .clone()
        .unwrap_or_else(|| ControllerKind::ALL.to_vec());
    if controllers.is_empty() {
        return Err(Error::config("controllers", "must name at least one"));
    }
    let mut periods = vec![scn.dt];
    periods.extend(PERIODS_S.iter().copied().filter(|p| *p > scn.dt));
    // Every cell's scenario, validated (the period and delay against dt) before any run.
    let mut cells = Vec::new();
    let cache = ScanCache::default();
    for timing in [Timing::AsIs, Timing::TimeScaled] {
        for &period in &periods {
            for delay in [0.0, period] {
                let mut s = scn.clone();
                if timing == Timing::TimeScaled {
                    *s.reference.time_scale_mut() = scale.time_scale;
                }
                s.robot = Some(RobotSpec::Table(RobotCfg {
                    control_period: Some(period),
                    delay: Some(delay),
                    ..limits.clone()
                }));
                let checked = s.check_with(&cache)?;
                cells.push((timing, period, delay, s, checked));
            }
        }
    }
    let out = OutputDir::prepare(dir, Command::RobotCheck, opts.force)?;
    let mut set = out.set();
    if let Some(c) = &opts.cancel {
        set.cancel_on(c.clone());
    }
    let stop = Progress(opts.cancel.as_ref());
    let run_opts = RunOptions {
        keep_series: false,
        progress: &stop,
    };
    let jobs: Vec<(ControllerKind, usize)> = controllers
        .iter()
        .flat_map(|c| (0..cells.len()).map(move |i| (*c, i)))
        .collect();
    let verdicts: Vec<Verdict> = jobs
        .par_iter()
        .map(|&(c, i)| {
            let (timing, period, delay, s, checked) = &cells[i];
            let cell = |status, m: Option<&crate::MetricsJson>, message| Verdict {
                controller: c,
                reference: *timing,
                time_scale: s.reference.time_scale(),
                control_period_s: *period,
                delay_s: *delay,
                status,
                rms_e: m.and_then(|m| m.rms_e),
                max_lateral: m.and_then(|m| m.max_lateral),
                saturation_fraction: m.and_then(|m| m.saturation_fraction),
                tv_omega_per_s: m.and_then(|m| m.tv_omega_per_s),
                message,
            };
            match run_checked(s, checked, c, run_opts) {
                Ok(r) => Ok(cell(r.status, Some(&r.metrics), r.message.clone())),
                Err(Error::Cancelled) => Err(Error::Cancelled),
                Err(e) => Ok(cell(RunStatus::Invalid, None, Some(e.to_string()))),
            }
        })
        .collect::<Result<_>>()?;
    let check = RobotCheck {
        scenario: scn.name.clone(),
        robot,
        limits,
        time_scale: scale,
        periods_s: periods,
        verdicts,
    };
    let md = verdicts_markdown(&check);
    let fig = render_figure("robot_check_rms_e", &rms_figure(&check))?;
    write_figure(&mut set, &fig)?;
    set.write("verdicts.json", &json_bytes(&check))?;
    set.write("verdicts.md", md.as_bytes())?;
    set.write("report.html", report_html(&check, &md, &fig.svg).as_bytes())?;
    set.commit()?;
    Ok(check)
}

fn ms(s: f64) -> String {
    let v = s * 1e3;
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round())
    } else {
        format!("{v}")
    }
}

fn num(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v:.3e}"))
}

/// The cell of the summary matrix: `rms_e` when ok, `rms_e (not_tracking)` for a run that
/// reached the horizon without tracking, else the status.
fn cell_text(v: &Verdict) -> String {
    match v.status {
        RunStatus::Ok => num(v.rms_e),
        RunStatus::NotTracking => format!("{} (not_tracking)", num(v.rms_e)),
        s => s.to_string(),
    }
}

/// A run that reached the horizon (`ok` or `not_tracking`): its rms_e is over the whole window.
fn reached_horizon(v: &Verdict) -> bool {
    matches!(v.status, RunStatus::Ok | RunStatus::NotTracking)
}

/// `verdicts.md`: the rms_e matrices (controller and delay by period, one per timing), then
/// every cell.
pub fn verdicts_markdown(c: &RobotCheck) -> String {
    let ts = &c.time_scale;
    let mut md = format!(
        "# neurotrack robot-check: `{}` on `{}`\n\nControl periods {} ms (the first is dt, the ideal), each with no delay and with a delay of one period. \
The time-scaled reference is slowed down by {} (time_scale {}), set by `{}`: peaks v_d {:.3} m/s, omega_d {:.3} rad/s, dv_d/dt {:.3} m/s^2, domega_d/dt {:.3} rad/s^2, each brought to at most {} of the robot's limit.\n\n",
        c.scenario,
        c.robot,
        c.periods_s.iter().map(|p| ms(*p)).collect::<Vec<_>>().join(", "),
        ts.factor,
        ts.time_scale,
        ts.limit,
        ts.peak_v_d,
        ts.peak_omega_d,
        ts.peak_a_d,
        ts.peak_alpha_d,
        HEADROOM,
    );
    for timing in [Timing::AsIs, Timing::TimeScaled] {
        md += &format!(
            "## rms_e, reference {}\n\n| controller | delay |",
            timing.as_str()
        );
        for p in &c.periods_s {
            md += &format!(" {} ms |", ms(*p));
        }
        md += "\n|---|---|";
        md += &"---|".repeat(c.periods_s.len());
        md += "\n";
        let mut kinds: Vec<ControllerKind> = c.verdicts.iter().map(|v| v.controller).collect();
        kinds.dedup();
        for k in kinds {
            for one_period in [false, true] {
                md += &format!("| {k} | {} |", if one_period { "one period" } else { "0" });
                for p in &c.periods_s {
                    let v = c.verdicts.iter().find(|v| {
                        v.controller == k
                            && v.reference == timing
                            && v.control_period_s == *p
                            && (v.delay_s > 0.0) == one_period
                    });
                    md += &format!(" {} |", v.map_or("-".into(), cell_text));
                }
                md += "\n";
            }
        }
        md += "\n";
    }
    md += "## Every cell\n\n| controller | reference | time_scale | period ms | delay ms | status | rms_e | max_lateral | saturation_fraction | tv_omega_per_s |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for v in &c.verdicts {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            v.controller,
            v.reference.as_str(),
            v.time_scale,
            ms(v.control_period_s),
            ms(v.delay_s),
            v.status,
            num(v.rms_e),
            num(v.max_lateral),
            v.saturation_fraction
                .map_or_else(|| "-".into(), |f| format!("{f:.3}")),
            num(v.tv_omega_per_s),
        );
    }
    md
}

/// rms_e by controller and period, one panel per timing and delay (log scale; a run that
/// stopped before the horizon has no point).
fn rms_figure(c: &RobotCheck) -> Figure {
    let mut fig = Figure::new(
        format!("{} on {}: rms_e by control period", c.scenario, c.robot),
        1200,
        900,
    )
    .grid(2, 2);
    let mut kinds: Vec<ControllerKind> = c.verdicts.iter().map(|v| v.controller).collect();
    kinds.dedup();
    for timing in [Timing::AsIs, Timing::TimeScaled] {
        for one_period in [false, true] {
            let mut panel = Panel::new(format!(
                "reference {}, delay {}",
                timing.as_str(),
                if one_period { "one period" } else { "0" }
            ))
            .labels("control period [ms]", "rms_e")
            .log_y();
            for k in &kinds {
                let pts: Vec<(f64, f64)> = c
                    .verdicts
                    .iter()
                    .filter(|v| {
                        v.controller == *k
                            && v.reference == timing
                            && (v.delay_s > 0.0) == one_period
                    })
                    .map(|v| {
                        let y = match reached_horizon(v) {
                            true => v.rms_e.unwrap_or(f64::NAN),
                            false => f64::NAN,
                        };
                        (v.control_period_s * 1e3, y)
                    })
                    .collect();
                let style = controller_style(*k);
                panel = panel.series(
                    Series::new(
                        k.to_string(),
                        pts.iter().map(|p| p.0).collect(),
                        pts.iter().map(|p| p.1).collect(),
                    )
                    .color(style.color)
                    .style(style.line),
                );
            }
            fig = fig.panel(panel);
        }
    }
    fig
}

fn report_html(c: &RobotCheck, md: &str, svg: &str) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>neurotrack: robot-check</title>\n<style>{REPORT_STYLE}</style></head><body>\n<h1>Will it run on <code>{}</code>? Scenario <code>{}</code></h1>\n<p>Generated by neurotrack {}. Every controller with the robot's limits, at each control period, with no delay and with a delay of one period, on the reference as it is and slowed down to fit the robot.</p>\n",
        html_escape(&c.robot),
        html_escape(&c.scenario),
        env!("CARGO_PKG_VERSION"),
    );
    let body = md.split_once("\n\n").map_or(md, |(_, rest)| rest);
    for block in body.split("\n## ") {
        let block = block.trim_start_matches("## ");
        let (title, rest) = block.split_once("\n\n").unwrap_or((block, ""));
        if rest.trim_start().starts_with('|') {
            h += &format!("<h2>{}</h2>\n", html_escape(title));
            h += &markdown_table_to_html(rest);
        } else {
            h += &format!("<p>{}</p>\n", html_escape(block));
        }
    }
    h += &format!(
        "<h2 id=\"figure\">Figure</h2>\n<figure id=\"robot_check_rms_e\">{}<figcaption>rms_e by controller and control period; a run that stopped before the horizon (barrier, divergence) has no point.</figcaption></figure>\n",
        neurotrack_plot::svg_for_inline(svg)
    );
    h += "<h2>The robot's limits</h2>\n<pre>";
    h += &html_escape(&toml::to_string(&c.limits).unwrap_or_default());
    h += "</pre>\n";
    h += FIGURE_CHECK_SCRIPT;
    h += "</body></html>\n";
    h
}
