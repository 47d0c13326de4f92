//! `neurotrack paper`: the paper's scenario with the proposed controller (working reading),
//! controller (30), the as-printed reading, the W = 0 ablation, the identifier extension and its
//! W = 0 comparisons, and the DNN + ISMC runs over ten W(0) seeds; Figures 2-7, metrics and a
//! self-contained HTML report (no external URL).

use crate::controllers::ControllerKind;
use crate::error::Result;
use crate::figures::{self, Drawn};
use crate::output::{json_bytes, Command, OutputDir};
use crate::report::{
    html_escape, markdown_table_to_html, metrics_markdown, render_figure, write_figure,
    RenderedFigure, FIGURE_CHECK_SCRIPT, REPORT_STYLE,
};
use crate::runner::{run_checked, RunOptions, RunResult};
use crate::scenario::Scenario;
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// Options of the paper reproduction.
#[derive(Clone, Debug)]
pub struct PaperOptions {
    /// Override of the horizon, s (the paper: 60).
    pub duration: Option<f64>,
    /// A robot preset between every run's controller and plant (`paper --robot NAME`): the
    /// paper's controllers on that robot, not the paper's setting.
    pub robot: Option<String>,
    /// Write into a folder that holds files not written by neurotrack (they are kept).
    pub force: bool,
    /// Stops the runs (within 4096 steps) and the write of the output set (e.g. from a SIGINT
    /// handler); its temporaries are removed and the folder keeps its previous set.
    pub cancel: Option<crate::output::CancelToken>,
}

/// Cancels the checks and the runs once the options' token is cancelled (a run stops within
/// 4096 steps).
struct TokenProgress<'a>(Option<&'a crate::output::CancelToken>);

impl crate::progress::Progress for TokenProgress<'_> {
    fn cancelled(&self) -> bool {
        self.0.is_some_and(|c| c.is_cancelled())
    }
}

/// One labelled run of the reproduction.
#[derive(Serialize)]
pub struct LabelledRun {
    /// Label (`dnn-ism`, `c30`, `dnn-ism-as-printed`, `ism`).
    pub label: String,
    /// The run.
    #[serde(flatten)]
    pub run: RunResult,
}

/// What `neurotrack paper` computed.
pub struct PaperOutcome {
    /// The runs, in report order.
    pub runs: Vec<LabelledRun>,
    /// Findings about the paper, one sentence each.
    pub findings: Vec<String>,
}

/// The runs of the reproduction: `(label suffix, preset, controller)`; the label is
/// [`ControllerKind::label`] of the controller and the suffix (e.g. `dnn-ism-as-printed`).
pub const PAPER_RUNS: &[(Option<&str>, &str, ControllerKind)] = &[
    (None, "paper", ControllerKind::DnnIsm),
    (None, "paper", ControllerKind::C30),
    (
        Some("as-printed"),
        "paper-as-printed",
        ControllerKind::DnnIsm,
    ),
    (None, "paper", ControllerKind::Ism),
    (
        Some("identifier"),
        "paper-identifier",
        ControllerKind::DnnIsm,
    ),
    (
        Some("identifier-rho"),
        "paper-identifier",
        ControllerKind::Ism,
    ),
];

/// The W(0) seeds of the ensemble (the presets use seed 1).
pub const ENSEMBLE_SEEDS: std::ops::Range<u64> = 0..10;

/// Median and range of one metric over the W(0) seeds.
#[derive(Clone, Debug, Serialize)]
pub struct Spread {
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// The values, in seed order (`null` where the run gave none).
    pub values: Vec<Option<f64>>,
}

impl Spread {
    /// The spread of the finite values among `values`; `None` if there is none.
    pub fn of(values: Vec<Option<f64>>) -> Option<Self> {
        let mut v: Vec<f64> = values
            .iter()
            .flatten()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        Some(Self {
            median,
            min: v[0],
            max: v[n - 1],
            values,
        })
    }
}

/// One configuration run over the W(0) seeds.
#[derive(Clone, Debug, Serialize)]
pub struct EnsembleRow {
    /// What varies besides the seed (`dnn-ism`, `dnn-ism, weights frozen`).
    pub label: String,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Status of each run.
    pub status: Vec<crate::RunStatus>,
    /// rms_e over the metrics window.
    pub rms_e: Option<Spread>,
    /// Total variation of omega per second.
    pub tv_omega_per_s: Option<Spread>,
}

/// A job of the reproduction: label, scenario, controller, whether its series is kept.
struct Job {
    label: String,
    scn: Scenario,
    controller: ControllerKind,
    keep_series: bool,
}

/// A job's scenario with the options' duration and robot.
fn configured(mut scn: Scenario, opts: &PaperOptions) -> Result<Scenario> {
    if let Some(d) = opts.duration {
        scn.duration = d;
    }
    if let Some(name) = &opts.robot {
        scn.set_robot(name)?;
    }
    Ok(scn)
}

/// Run the reproduction and write everything into `dir`. `design_html` is an HTML fragment with
/// the LMI design (from the caller, e.g. [`crate::report::design_html`]), included in the report.
pub fn reproduce(
    dir: &Path,
    opts: &PaperOptions,
    design_html: Option<String>,
) -> Result<PaperOutcome> {
    // Validate first (nothing is created for an invalid request), then prepare the folder.
    let mut jobs = Vec::new();
    for (suffix, preset, ctl) in PAPER_RUNS {
        jobs.push(Job {
            label: ctl.label(*suffix),
            scn: configured(Scenario::preset(preset)?, opts)?,
            controller: *ctl,
            keep_series: true,
        });
    }
    // The W = 0 ISM with a boundary layer (the comparison for the extension's headline).
    let mut bl = configured(Scenario::preset("paper")?, opts)?;
    bl.controllers.dnn_ism.switch = crate::scenario::SwitchCfg::BoundaryLayer;
    jobs.push(Job {
        label: ControllerKind::Ism.label(Some("bl")),
        scn: bl,
        controller: ControllerKind::Ism,
        keep_series: false,
    });
    // The W(0) ensemble, adaptive and frozen weights.
    for seed in ENSEMBLE_SEEDS {
        for (kind, weights) in [
            ("adaptive", crate::scenario::WeightsCfg::Adaptive),
            ("frozen", crate::scenario::WeightsCfg::Frozen),
        ] {
            let mut scn = configured(Scenario::preset("paper")?, opts)?;
            scn.controllers.dnn_ism.dnn.w_init_seed = seed;
            scn.controllers.dnn_ism.weights = weights;
            jobs.push(Job {
                label: format!("seed-{kind}-{seed}"),
                scn,
                controller: ControllerKind::DnnIsm,
                keep_series: false,
            });
        }
    }
    let stop = TokenProgress(opts.cancel.as_ref());
    let mut checked = Vec::with_capacity(jobs.len());
    for j in &jobs {
        // A check scans the reference over the horizon (0.4 s for 1000 s): cancellable between.
        if crate::progress::Progress::cancelled(&stop) {
            return Err(crate::Error::Cancelled);
        }
        crate::runner::check_steps(&j.scn)?;
        checked.push(j.scn.check()?);
    }
    let out = OutputDir::prepare(dir, Command::Paper, opts.force)?;
    let mut set = out.set();
    if let Some(c) = &opts.cancel {
        set.cancel_on(c.clone());
    }
    let results: Vec<Result<RunResult>> = jobs
        .par_iter()
        .zip(checked.par_iter())
        .map(|(j, c)| {
            let run_opts = RunOptions {
                keep_series: j.keep_series,
                progress: &stop,
            };
            run_checked(&j.scn, c, j.controller, run_opts)
        })
        .collect();
    let mut all = Vec::new();
    for (j, r) in jobs.iter().zip(results) {
        all.push(LabelledRun {
            label: j.label.clone(),
            run: r?,
        });
    }
    let mut extra = all.split_off(PAPER_RUNS.len());
    let runs = all;
    let ism_bl = extra.remove(0);
    let ensemble = ensemble_rows(&extra);
    let by = |k: ControllerKind, suffix: Option<&str>| {
        let l = k.label(suffix);
        &runs.iter().find(|r| r.label == l).expect("run exists").run
    };
    use ControllerKind::{DnnIsm, Ism, C30};
    let (dnn, c30, printed, ism) = (
        by(DnnIsm, None),
        by(C30, None),
        by(DnnIsm, Some("as-printed")),
        by(Ism, None),
    );
    let (ext, ext_ism) = (
        by(DnnIsm, Some("identifier")),
        by(Ism, Some("identifier-rho")),
    );
    let mut findings = findings(dnn, c30, printed, ism, &jobs[0].scn);
    findings.extend(ensemble_findings(&ensemble));
    findings.extend(extension_findings(ext, ext_ism, &ism_bl.run));

    // Figures: one style per controller (Fig. 6's colours), in the paper's order.
    let pair = [
        Drawn::of("DNN + ISMC", dnn),
        Drawn::of("controller (30)", c30),
    ];
    let bound = dnn.barrier.map_or(f64::NAN, |b| b.bound);
    let figs = vec![
        (
            "fig2_identification",
            "Fig. 2: tracking error e (dotted blue) and its DNN estimate ê (solid red), working reading",
            figures::fig2_identification(
                dnn,
                "Fig. 2: DNN tracking-error estimation (working reading)",
            ),
        ),
        (
            "fig3_barrier",
            "Fig. 3: identification error and the barrier, first 10 s",
            figures::fig3_barrier(dnn, bound, 10.0),
        ),
        (
            "fig4_states",
            "Fig. 4: states against the reference (black dashed), DNN + ISMC (red) and controller (30) (blue); right: deviation from the reference",
            figures::fig4_states(&pair),
        ),
        (
            "fig5_xy",
            "Fig. 5: X-Y plane: desired (black dashed), DNN + ISMC (red), controller (30) (blue)",
            figures::fig5_xy(&pair, "Fig. 5: X-Y plane"),
        ),
        (
            "fig6_error_norm",
            "Fig. 6: norm of the tracking error: DNN + ISMC (red), controller (30) (blue)",
            figures::fig6_error_norm(&pair, "Fig. 6: norm of the tracking error"),
        ),
        (
            "fig7_inputs",
            "Fig. 7 (not in the paper): the applied inputs v and ω; DNN + ISMC (red), controller (30) (blue)",
            figures::fig7_inputs(&pair, "Fig. 7 (not in the paper): applied inputs"),
        ),
        (
            "fig2b_identification_as_printed",
            "Fig. 2 for the as-printed reading: ê stays near 0 until the barrier is crossed (marked), where the run stops",
            figures::fig2_identification(printed, "Fig. 2, as printed: ê stays near 0 until the barrier is crossed"),
        ),
        (
            "fig2c_identifier_side_by_side",
            "Fig. 2 side by side: the paper's identifier (left) and the series-parallel extension of preset paper-identifier (right), same scale per row",
            figures::fig2_side_by_side(dnn, ext),
        ),
    ];
    let rendered: Vec<Result<RenderedFigure>> = figs
        .par_iter()
        .map(|(stem, _, fig)| render_figure(stem, fig))
        .collect();
    let mut svgs = Vec::new();
    for (r, (_, caption, _)) in rendered.into_iter().zip(&figs) {
        let r = r?;
        write_figure(&mut set, &r)?;
        svgs.push((r.stem.clone(), caption.to_string(), r.svg));
    }

    // Tables.
    let labelled: Vec<(String, &RunResult)> = runs
        .iter()
        .chain(std::iter::once(&ism_bl))
        .map(|r| (r.label.clone(), &r.run))
        .collect();
    let md = metrics_markdown(&labelled);
    let ens_md = ensemble_markdown(&ensemble);
    let mut md_doc = String::from("# neurotrack paper: metrics\n\n");
    md_doc += &format!(
        "Scenario `paper` (T = {} s, dt = {} s); rms_e and max_e over [{}, {}] s.\n\n",
        dnn.duration_s, dnn.dt, dnn.window[0], dnn.window[1]
    );
    if let Some(name) = &opts.robot {
        md_doc += &format!(
            "Every run on the robot `{name}` (its control period, delay and limits between the controller and the plant): not the paper's setting.\n\n"
        );
    }
    md_doc += &md;
    md_doc += "\n## W(0) ensemble\n\n";
    md_doc += &ens_md;
    md_doc += "\n## Findings\n\n";
    for f in &findings {
        md_doc += &format!("- {f}\n");
    }
    set.write("metrics.md", md_doc.as_bytes())?;
    let json = serde_json::json!({
        "scenario": "paper",
        "runs": runs.iter().chain(std::iter::once(&ism_bl)).map(|r| (r.label.clone(), serde_json::to_value(&r.run).unwrap_or_default())).collect::<serde_json::Map<_, _>>(),
        "ensemble": ensemble,
        "findings": findings,
    });
    set.write("metrics.json", &json_bytes(&json))?;
    let html = report_html(&ReportParts {
        scn: &jobs[0].scn,
        md: &md,
        ensemble: &ens_md,
        findings: &findings,
        svgs: &svgs,
        design: design_html.as_deref(),
    });
    set.write("report.html", html.as_bytes())?;
    set.commit()?;
    let mut runs = runs;
    runs.push(ism_bl);
    Ok(PaperOutcome { runs, findings })
}

fn ensemble_rows(extra: &[LabelledRun]) -> Vec<EnsembleRow> {
    let dnn = ControllerKind::DnnIsm.as_str();
    [
        ("adaptive", dnn.to_string()),
        ("frozen", format!("{dnn}, weights frozen at W(0)")),
    ]
    .iter()
    .map(|(kind, label)| {
        let runs: Vec<&LabelledRun> = extra
            .iter()
            .filter(|r| r.label.starts_with(&format!("seed-{kind}-")))
            .collect();
        EnsembleRow {
            label: label.to_string(),
            seeds: ENSEMBLE_SEEDS.collect(),
            status: runs.iter().map(|r| r.run.status).collect(),
            rms_e: Spread::of(runs.iter().map(|r| r.run.metrics.rms_e).collect()),
            tv_omega_per_s: Spread::of(runs.iter().map(|r| r.run.metrics.tv_omega_per_s).collect()),
        }
    })
    .collect()
}

fn spread_cell(s: &Option<Spread>) -> String {
    match s {
        Some(s) => format!("{:.4e} [{:.4e}, {:.4e}]", s.median, s.min, s.max),
        None => "-".into(),
    }
}

/// The ensemble table (Markdown): median [min, max] per metric.
fn ensemble_markdown(rows: &[EnsembleRow]) -> String {
    let mut s = String::from(
        "| configuration | seeds | rms_e median [min, max] | tv_omega_per_s median [min, max] | runs ok |\n|---|---|---|---|---|\n",
    );
    for r in rows {
        let ok = r.status.iter().filter(|s| s.is_ok()).count();
        s += &format!(
            "| {} | {}-{} | {} | {} | {ok}/{} |\n",
            r.label,
            r.seeds.first().copied().unwrap_or(0),
            r.seeds.last().copied().unwrap_or(0),
            spread_cell(&r.rms_e),
            spread_cell(&r.tv_omega_per_s),
            r.status.len()
        );
    }
    s
}

fn ensemble_findings(rows: &[EnsembleRow]) -> Vec<String> {
    let mut f = Vec::new();
    if let [adaptive, frozen] = rows {
        if let (Some(a), Some(fz)) = (&adaptive.rms_e, &frozen.rms_e) {
            let bad: Vec<String> = frozen
                .seeds
                .iter()
                .zip(&fz.values)
                .filter(|(_, v)| v.is_none_or(|v| v > 2.0 * a.max))
                .map(|(s, _)| s.to_string())
                .collect();
            f.push(format!(
                "Over the W(0) seeds {}-{}: rms |e| of DNN + ISMC has median {:.4e} (range {:.4e} to {:.4e}); with the weights frozen at W(0) the median is {:.4e}, and the seeds where frozen weights fail (rms |e| more than twice the adaptive maximum) are: {}.",
                adaptive.seeds.first().copied().unwrap_or(0),
                adaptive.seeds.last().copied().unwrap_or(0),
                a.median, a.min, a.max, fz.median,
                if bad.is_empty() { "none".to_string() } else { bad.join(", ") }
            ));
        }
    }
    f
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? / b?)
}

/// What the runs say about the paper's claims, one sentence each.
fn findings(
    dnn: &RunResult,
    c30: &RunResult,
    printed: &RunResult,
    ism: &RunResult,
    scn: &Scenario,
) -> Vec<String> {
    let mut f = Vec::new();
    if let Some(b) = dnn.barrier {
        f.push(format!(
            "Initial barrier value Delta(0)^T P Delta(0) = {:.4} (the paper reports 14.3139) with P = {} and theta_d(0) = pi/2.",
            b.initial,
            match &scn.controllers.dnn_ism.dnn.p {
                crate::scenario::ScalarOrMatrix::Scalar(p) => format!("{p} I"),
                crate::scenario::ScalarOrMatrix::Rows(_) => "the configured matrix".into(),
            }
        ));
        f.push(format!(
            "Working reading: the barrier is {} (max Delta^T P Delta = {:.4} < Delta^+ = {}); largest ratio after 0.1 s: {:.3}.",
            if b.violated_at.is_none() { "never reached, as in Fig. 3" } else { "reached" },
            b.max,
            b.bound,
            b.max_ratio_after_0_1s
        ));
    }
    match printed.barrier.and_then(|b| b.violated_at) {
        Some(t) => f.push(format!(
            "As printed, eqs. (19)-(21) leave e_hat and s near 0 (u1 = -phi2 cancels the DNN terms), so only W2 sigma2(e), driven by the learning law with Delta = -e, acts on the robot, and the barrier is crossed at t = {t:.3} s: the printed controller cannot reproduce Figs. 2-6."
        )),
        None => f.push(format!("As printed: status {}.", printed.status)),
    }
    if let Some(r) = ratio(c30.metrics.rms_e, dnn.metrics.rms_e) {
        f.push(format!(
            "After training (t in [{}, {}] s) DNN + ISMC has rms |e| = {} vs {} for controller (30): {:.1}x smaller, as Fig. 6 claims; the price is chattering (total variation of omega {:.0} rad/s per s vs {:.2}).",
            dnn.window[0], dnn.window[1],
            dnn.metrics.rms_e.map_or("-".into(), |v| format!("{v:.3e}")),
            c30.metrics.rms_e.map_or("-".into(), |v| format!("{v:.3e}")),
            r,
            dnn.metrics.tv_omega_per_s.unwrap_or(f64::NAN),
            c30.metrics.tv_omega_per_s.unwrap_or(f64::NAN),
        ));
    }
    if let (Some(a), Some(b)) = (dnn.metrics.rms_e, ism.metrics.rms_e) {
        f.push(format!(
            "Ablation W = 0 (no DNN): rms |e| = {b:.4e} vs {a:.4e} with the DNN ({:+.2} %): the DNN's contribution to tracking is {}.",
            100.0 * (a - b) / b,
            if ((a - b) / b).abs() < 0.05 { "negligible" } else { "measurable" }
        ));
    }
    if let Some(id) = dnn.identification {
        let q = id.rms_delta / id.rms_e;
        f.push(format!(
            "Identification over [1, T]: rms |e_hat - e| = {:.3e} vs rms |e| = {:.3e} (ratio {q:.2}); Fig. 2's claim that e is \"estimated correctly after the training period\" {}.",
            id.rms_delta,
            id.rms_e,
            if q < 0.2 { "holds" } else { "does not hold" }
        ));
    }
    if let Some(s) = dnn.sigmoid {
        f.push(format!(
            "The printed sigmoid parameters have poles (a and b of opposite signs in 3 of sigma1's 9 entries); along the run the smallest |denominator| was {:.3e} with {} sign changes.",
            s.min_abs_denominator, s.sign_changes
        ));
    }
    f
}

/// What the extension (preset `paper-identifier`) shows, and where its headline comes from.
fn extension_findings(ext: &RunResult, ext_ism: &RunResult, ism_bl: &RunResult) -> Vec<String> {
    let mut f = Vec::new();
    if let (Some(id), Some(b)) = (ext.identification, ext.barrier) {
        f.push(format!(
            "Extension (preset paper-identifier, series-parallel identifier): rms |e_hat - e| / rms |e| = {:.3} over [1, T] ({}), barrier {} with largest ratio {:.3} after 0.1 s.",
            id.rms_delta / id.rms_e,
            if id.rms_delta / id.rms_e < 0.2 { "it identifies" } else { "it does not identify" },
            if b.violated_at.is_none() { "respected" } else { "crossed" },
            b.max_ratio_after_0_1s
        ));
    }
    if let (Some(a), Some(b), Some(rho)) = (ext.metrics.rms_e, ext_ism.metrics.rms_e, ext.rho) {
        f.push(format!(
            "At rho = {rho} the extension tracks with rms |e| = {a:.3e} and the W = 0 ablation with {b:.3e} ({:.1}x worse). This ratio says where the gain comes from: at rho = {rho} the W = 0 ISM is below the switching gain it needs (about 0.5), and W2 sigma2 makes up the gap; at rho >= 0.75 the DNN's gain is a few per cent (docs/paper-notes.md, the rho sweep).",
            b / a
        ));
    }
    if let (Some(a), Some(c)) = (ext.metrics.rms_e, ism_bl.metrics.rms_e) {
        f.push(format!(
            "A W = 0 ISM with a boundary layer (preset paper, switch = \"boundary-layer\", eps = 0.05, rho = {:.4}) tracks with rms |e| = {c:.3e}, {:+.0} % from the extension's {a:.3e}, with total variation of omega {:.2} rad/s per s against {:.0}.",
            ism_bl.rho.unwrap_or(f64::NAN),
            100.0 * (c - a) / a,
            ism_bl.metrics.tv_omega_per_s.unwrap_or(f64::NAN),
            ext.metrics.tv_omega_per_s.unwrap_or(f64::NAN),
        ));
    }
    f
}

/// The parts of the HTML report.
struct ReportParts<'a> {
    scn: &'a Scenario,
    md: &'a str,
    ensemble: &'a str,
    findings: &'a [String],
    /// `(stem, caption, svg)` in report order.
    svgs: &'a [(String, String, String)],
    design: Option<&'a str>,
}

fn report_html(p: &ReportParts) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>neurotrack: paper reproduction</title>\n<style>{REPORT_STYLE}</style></head><body>\n",
    );
    h += "<h1>Constrained neuro-identifier for the unicycle: reproduction</h1>\n";
    h += &format!(
        "<p>Generated by neurotrack {}. Scenario <code>{}</code>: {}.</p>\n",
        env!("CARGO_PKG_VERSION"),
        html_escape(&p.scn.name),
        html_escape(&p.scn.description)
    );
    if let Ok(Some(_)) = p.scn.robot_cfg() {
        h += "<p><strong>Every run with a robot between the controller and the plant</strong> (its control period, delay and limits; the scenario's <code>robot</code> below): not the paper's setting.</p>\n";
    }
    let mut toc = vec![
        (
            "findings",
            "What the paper gets right and wrong".to_string(),
        ),
        ("metrics", "Metrics".to_string()),
        ("ensemble", "W(0) ensemble".to_string()),
    ];
    if p.design.is_some() {
        toc.push(("design", "LMI design".to_string()));
    }
    toc.push(("figures", "Figures".to_string()));
    h += "<nav><h2>Contents</h2>\n<ol>\n";
    for (id, title) in &toc {
        h += &format!("<li><a href=\"#{id}\">{}</a>", html_escape(title));
        if *id == "figures" {
            h += "<ol>";
            for (stem, caption, _) in p.svgs {
                let short = caption.split(':').next().unwrap_or(caption);
                h += &format!("<li><a href=\"#{stem}\">{}</a></li>", html_escape(short));
            }
            h += "</ol>";
        }
        h += "</li>\n";
    }
    h += "<li><a href=\"#scenario\">Scenario</a></li>\n</ol></nav>\n";
    h += "<h2 id=\"findings\">What the paper gets right and wrong</h2>\n<ul>\n";
    for f in p.findings {
        h += &format!("<li>{}</li>\n", html_escape(f));
    }
    h += "</ul>\n<h2 id=\"metrics\">Metrics</h2>\n";
    h += &markdown_table_to_html(p.md);
    h += "<h2 id=\"ensemble\">W(0) ensemble</h2>\n<p>The paper draws W(0) \"arbitrarily with values between 0 and 1\"; the presets use seed 1. The same runs over seeds 0-9:</p>\n";
    h += &markdown_table_to_html(p.ensemble);
    if let Some(d) = p.design {
        h += "<h2 id=\"design\">LMI design</h2>\n";
        h += d;
    }
    h += "<h2 id=\"figures\">Figures</h2>\n";
    for (stem, caption, svg) in p.svgs {
        h += &format!(
            "<figure id=\"{stem}\">{}<figcaption>{}</figcaption></figure>\n",
            neurotrack_plot::svg_for_inline(svg),
            html_escape(caption)
        );
    }
    h += "<h2 id=\"scenario\">Scenario</h2>\n<details><summary>The scenario <code>";
    h += &html_escape(&p.scn.name);
    h += "</code> as TOML (runnable with <code>neurotrack run --config FILE</code>)</summary>\n<pre>";
    h += &html_escape(&compact_toml(&p.scn.to_toml()));
    h += "</pre></details>\n";
    h += FIGURE_CHECK_SCRIPT;
    h += "</body></html>\n";
    h
}

/// The TOML with every multi-line array joined onto one line.
pub(crate) fn compact_toml(toml: &str) -> String {
    let mut out = String::new();
    let mut pending = String::new();
    let mut depth = 0i32;
    for line in toml.lines() {
        let t = if depth > 0 { line.trim() } else { line };
        let mut in_str = false;
        for c in t.chars() {
            match c {
                '"' => in_str = !in_str,
                '[' if !in_str => depth += 1,
                ']' if !in_str => depth -= 1,
                '#' if !in_str => break,
                _ => {}
            }
        }
        if !pending.is_empty() && !pending.ends_with('[') && !t.starts_with(']') {
            pending.push(' ');
        }
        pending += t;
        if depth <= 0 {
            depth = 0;
            out += pending.replace(", ]", "]").replace(",]", "]").as_str();
            out.push('\n');
            pending.clear();
        }
    }
    out += &pending;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    // The compact TOML of the report is the same scenario, with no array spread over lines.
    #[test]
    fn compact_toml_is_the_same_scenario() {
        for preset in ["paper", "paper-identifier", "waypoints"] {
            let scn = crate::Scenario::preset(preset).unwrap();
            let full = scn.to_toml();
            let compact = compact_toml(&full);
            assert!(
                compact.lines().count() < full.lines().count(),
                "{preset}: not compact"
            );
            for line in compact.lines() {
                let opens = line.matches('[').count();
                let closes = line.matches(']').count();
                assert_eq!(opens, closes, "{preset}: unbalanced line {line:?}");
            }
            let a: toml::Value = toml::from_str(&full).unwrap();
            let b: toml::Value = toml::from_str(&compact).unwrap();
            assert_eq!(a, b, "{preset}: compacting changed the scenario");
        }
    }
}
