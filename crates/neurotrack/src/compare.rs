//! `neurotrack compare`: one scenario, several controllers, one table and overlay figures.

use crate::controllers::{ControllerId, ControllerKind, UserController, UserLaw};
use crate::error::Result;
use crate::figures::{self, Drawn};
use crate::output::{json_bytes, CancelToken, Command, OutputDir};
use crate::report::{metrics_markdown, render_figure, write_figure, RenderedFigure};
use crate::runner::{run_checked, RunOptions, RunResult};
use crate::scenario::Scenario;
use rayon::prelude::*;
use std::path::Path;

/// The controllers compared when none are named: all of them.
pub fn default_controllers() -> Vec<ControllerKind> {
    ControllerKind::ALL.to_vec()
}

/// Run `controllers` on `scn` (in parallel) and write `metrics.json`, `metrics.md` and the
/// figures `compare_xy`, `compare_error_norm`, `compare_inputs` (SVG and PNG) into `dir`.
pub fn compare(
    scn: &Scenario,
    controllers: &[ControllerKind],
    dir: &Path,
    force: bool,
) -> Result<Vec<RunResult>> {
    compare_with(scn, controllers, dir, force, None)
}

/// A controller of a comparison: a built-in kind, or your controller under its label
/// ([`ControllerId::user`](crate::ControllerId::user)).
pub enum CompareEntry {
    /// A built-in controller.
    Builtin(ControllerKind),
    /// A user controller and its label.
    User(String, Box<dyn UserController>),
}

impl CompareEntry {
    /// The name its run carries.
    fn id(&self) -> Result<ControllerId> {
        match self {
            CompareEntry::Builtin(k) => Ok((*k).into()),
            CompareEntry::User(label, _) => ControllerId::user(label),
        }
    }
}

/// [`compare`], with a token that stops the write of the output set (its temporaries are
/// removed and the folder keeps its previous set). A controller named twice is refused; the
/// scenario is validated before the folder is prepared (nothing is created for an invalid
/// request).
pub fn compare_with(
    scn: &Scenario,
    controllers: &[ControllerKind],
    dir: &Path,
    force: bool,
    cancel: Option<&CancelToken>,
) -> Result<Vec<RunResult>> {
    let entries = controllers
        .iter()
        .map(|k| CompareEntry::Builtin(*k))
        .collect();
    compare_all(scn, entries, dir, force, cancel)
}

/// [`compare_with`] over built-in and user controllers together: every run under its name (a
/// kind's, or the user label) in metrics.json, metrics.md and the figures. A label that is not
/// valid or that repeats a name is refused before anything runs.
pub fn compare_all(
    scn: &Scenario,
    entries: Vec<CompareEntry>,
    dir: &Path,
    force: bool,
    cancel: Option<&CancelToken>,
) -> Result<Vec<RunResult>> {
    let ids = entries
        .iter()
        .map(CompareEntry::id)
        .collect::<Result<Vec<_>>>()?;
    for (i, c) in ids.iter().enumerate() {
        if ids[..i].contains(c) {
            return Err(crate::Error::config(
                "controllers",
                format!("`{c}` is named twice"),
            ));
        }
    }
    let steps = crate::runner::check_steps(scn)?;
    // The series of every controller are held at once: their total is bounded.
    crate::limits::check_series_total(entries.len() as u64, steps.saturating_add(1))?;
    let checked = scn.check()?;
    let out = OutputDir::prepare(dir, Command::Compare, force)?;
    let mut set = out.set();
    if let Some(c) = cancel {
        set.cancel_on(c.clone());
    }
    let opts = RunOptions::default();
    let runs: Vec<RunResult> = entries
        .into_par_iter()
        .map(|e| match e {
            CompareEntry::Builtin(k) => run_checked(scn, &checked, k, opts),
            CompareEntry::User(label, mut ctl) => {
                let id = ControllerId::user(&label)?;
                ctl.reset(scn)
                    .map_err(|source| crate::Error::UserController {
                        label: label.clone(),
                        source,
                    })?;
                crate::runner::simulate(scn, id, UserLaw(ctl), opts)
            }
        })
        .collect::<Result<_>>()?;
    let drawn: Vec<Drawn> = runs
        .iter()
        .map(|r| Drawn::of(r.controller.to_string(), r))
        .collect();
    let title = format!("{}: ", scn.name);
    let figs = [
        (
            "compare_xy",
            figures::fig5_xy(&drawn, &format!("{title}X-Y plane")),
        ),
        (
            "compare_error_norm",
            figures::fig6_error_norm(&drawn, &format!("{title}norm of the tracking error")),
        ),
        (
            "compare_inputs",
            figures::fig7_inputs(&drawn, &format!("{title}applied inputs")),
        ),
    ];
    let rendered: Vec<RenderedFigure> = figs
        .par_iter()
        .map(|(stem, fig)| render_figure(stem, fig))
        .collect::<Result<_>>()?;
    for r in &rendered {
        write_figure(&mut set, r)?;
    }
    let labelled: Vec<(String, &RunResult)> =
        runs.iter().map(|r| (r.controller.to_string(), r)).collect();
    let mut md = format!(
        "# neurotrack compare: {}\n\n{}\n\nT = {} s, dt = {} s; rms_e and max_e over [{}, {}] s.\n\n",
        scn.name,
        scn.description,
        scn.duration,
        scn.dt,
        runs.first().map_or(0.0, |r| r.window[0]),
        runs.first().map_or(0.0, |r| r.window[1]),
    );
    md += &metrics_markdown(&labelled);
    set.write("metrics.md", md.as_bytes())?;
    let json = serde_json::json!({
        "scenario": scn.name,
        "runs": runs.iter().map(|r| (r.controller.to_string(), serde_json::to_value(r).unwrap_or_default())).collect::<serde_json::Map<_, _>>(),
    });
    set.write("metrics.json", &json_bytes(&json))?;
    set.commit()?;
    Ok(runs)
}
