//! Every call from the Python package into the `neurotrack` library and its core, in one place.
//!
//! Nothing here knows about Python: the PyO3 layer (`lib.rs`) converts arguments and results,
//! provides the [`Progress`] whose `cancelled()` reports Ctrl-C, and maps [`Error`] to exceptions.
//! Runs, designs, sweeps and the paper are the library's own functions; two things are still
//! written here because the library does not offer them, each marked `LIBRARY GAP`:
//! 1. a dotted-path setter on a scenario ([`set_paths`]), built on the sweep's `set_path`;
//! 2. a control loop over a controller chosen at run time ([`control_loop`]): the library's
//!    `controllers::build` visitor does not require `Send`, which a Python object needs, so the
//!    control loop validates through `build` (a visitor that builds nothing) and then matches on
//!    [`ControllerKind`] itself, exhaustively (a new kind does not compile until it has an arm).

use neurotrack::controllers::{Reporting, WithController};
use neurotrack::design::{GainSource, ScenarioDesign};
use neurotrack::scenario::{Checked, Scenario, PRESETS};
use neurotrack::sweep::{SweepOptions, SweepOutcome, SweepSpec};
use neurotrack::{ControllerKind, Error, Progress};
use neurotrack::{PaperOptions, PaperOutcome};
use neurotrack::{Row, RunOptions, RunResult, SeriesSink};
use neurotrack_core::controllers::{
    ApproxLin, Controller, Diagnostics, DnnIsm, Fosm, Kanayama, Maghenem, SuperTwisting,
};
use neurotrack_core::reference::{sample, Path as _, RefSample};
use neurotrack_core::{ControlLoop, LoopConfig, LoopError};
use neurotrack_core::{Input, Pose};
use std::path::Path;

/// The names of the embedded presets.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// The controllers, `(name, one-line description)`.
pub fn controller_table() -> Vec<(&'static str, &'static str)> {
    ControllerKind::ALL
        .iter()
        .map(|k| (k.as_str(), k.description()))
        .collect()
}

/// A controller by its public name, as `--controller` parses it (with a did-you-mean).
pub fn controller_kind(name: &str) -> Result<ControllerKind, Error> {
    name.parse()
}

/// The workspace version of the library.
pub fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// An embedded preset.
pub fn preset(name: &str) -> Result<Scenario, Error> {
    Scenario::preset(name)
}

/// A scenario from TOML text (`base` resolved), as `--config` reads it.
pub fn from_toml(text: &str) -> Result<Scenario, Error> {
    Scenario::from_toml_str(text, "scenario")
}

/// A scenario file, as `--config` reads it.
pub fn from_file(path: &Path) -> Result<Scenario, Error> {
    Scenario::from_file(path)
}

/// The scenario as TOML text (the same as `presets --show`).
pub fn to_toml(scn: &Scenario) -> String {
    scn.to_toml()
}

/// The CLI's validation of a scenario as `run` does it before simulating, in its order: the
/// step count (whole steps of `dt`, O(1)), the scenario's rules, then the rules of its own
/// controller, checked by building it with the library's `controllers::build` (so a controller
/// added to the library is validated here without a change).
pub fn check(scn: &Scenario) -> Result<Checked, Error> {
    neurotrack::check_steps(scn)?;
    let checked = scn.check()?;
    validate(scn.controller, scn, &checked)?;
    Ok(checked)
}

/// A visitor that only lets the controller be built (its parameters validated).
struct Validate;

impl WithController for Validate {
    type Output = ();
    fn with<C: Controller + Reporting + Clone>(self, _: ControllerKind, _: C) {}
}

/// The rules of controller `kind` in `scn` as the library's `controllers::build` applies them
/// before a run (the same fields and rules as the CLI); returns the validation warnings.
fn validate(
    kind: ControllerKind,
    scn: &Scenario,
    checked: &Checked,
) -> Result<Vec<neurotrack::Warning>, Error> {
    neurotrack::controllers::build(kind, scn, checked, Validate).map(|((), w)| w)
}

/// LIBRARY GAP 1: set fields by dotted path (numeric components index arrays), then parse and
/// validate the result exactly as a scenario file is (unknown keys, types, finiteness, then
/// [`check`]). On error `scn` is unchanged.
pub fn set_paths(scn: &mut Scenario, edits: Vec<(String, toml::Value)>) -> Result<(), Error> {
    let mut table: toml::Table =
        toml::from_str(&scn.to_toml()).map_err(|e| Error::parse("scenario", e))?;
    for (path, value) in edits {
        neurotrack::sweep::set_path(&mut table, &path, value)
            .map_err(|rule| Error::config(path.clone(), rule))?;
    }
    let new = Scenario::from_table(table, "scenario")?;
    check(&new)?;
    *scn = new;
    Ok(())
}

/// Where `run`'s `design` comes from.
pub enum DesignSource<'a> {
    /// `--design auto` or `--design FILE`, as the library reads them.
    Gain(GainSource),
    /// A design JSON held in memory: its text and a name for messages.
    Json {
        /// The JSON text.
        text: &'a str,
        /// The name, for messages.
        what: &'a str,
    },
}

/// The overrides of a run, applied in the CLI's order: design, duration, dt, controller.
pub struct RunRequest<'a> {
    /// Keep the series (as `neurotrack run` does); without it only the metrics are computed.
    pub keep_series: bool,
    /// `--controller` (default: the scenario's).
    pub controller: Option<String>,
    /// `--duration`.
    pub duration: Option<f64>,
    /// `--dt`.
    pub dt: Option<f64>,
    /// `--design`.
    pub design: Option<DesignSource<'a>>,
}

/// `neurotrack run` with the series kept in memory: the same overrides, validation, numbers and
/// metrics.json as the CLI, and the series as columns (each empty if `req.keep_series` is false);
/// fails with [`Error::Cancelled`] when `progress` asks it to.
pub fn run(
    scn: &Scenario,
    req: RunRequest<'_>,
    progress: &dyn Progress,
) -> Result<(RunResult, Columns), Error> {
    let mut scn = scn.clone();
    match req.design {
        None => {}
        Some(DesignSource::Gain(g)) => {
            neurotrack::design::apply_gain_source(&mut scn, &g)?;
        }
        Some(DesignSource::Json { text, what }) => {
            let k = neurotrack::design::k_from_json(text, what)?;
            neurotrack::design::apply_k(&mut scn, &k);
        }
    }
    if let Some(d) = req.duration {
        scn.duration = d;
    }
    if let Some(d) = req.dt {
        scn.dt = d;
    }
    let kind = match req.controller {
        Some(name) => controller_kind(&name)?,
        None => scn.controller,
    };
    let mut cols = Columns::default();
    let result = if req.keep_series {
        neurotrack::run_into(&scn, kind, progress, &mut cols)?
    } else {
        let opts = RunOptions {
            keep_series: false,
            progress,
        };
        neurotrack::run(&scn, kind, opts)?
    };
    Ok((result, cols))
}

/// The metrics.json text of a run (byte for byte what `neurotrack run` writes).
pub fn metrics_json(result: &RunResult) -> String {
    String::from_utf8(neurotrack::output::json_bytes(result)).expect("JSON is UTF-8")
}

/// The columns of timeseries.csv, in order.
pub fn series_columns() -> &'static [&'static str] {
    neurotrack::output::CSV_HEADER
}

/// The number of columns of timeseries.csv (and of fields of [`Row`]).
pub const N_COLUMNS: usize = 21;
const _: () = assert!(neurotrack::output::CSV_HEADER.len() == N_COLUMNS);

/// Checks at compile time that [`Row`] is laid out as `[f64; N_COLUMNS]` with its fields in the
/// order of the CSV columns (the names are those of `CSV_HEADER`), so that rows can be read in
/// place as arrays ([`as_array`]).
macro_rules! row_is_csv_array {
    ($($field:ident),* $(,)?) => {
        const _: () = {
            let mut i = 0;
            $(
                assert!(std::mem::offset_of!(Row, $field) == i * 8);
                i += 1;
            )*
            assert!(i == N_COLUMNS);
            assert!(std::mem::size_of::<Row>() == N_COLUMNS * std::mem::size_of::<f64>());
            assert!(std::mem::align_of::<Row>() == std::mem::align_of::<f64>());
        };
    };
}

row_is_csv_array!(
    t, x, y, theta, x_d, y_d, theta_d, e1, e2, e3, v, omega, d1, d2, e_hat1, e_hat2, e_hat3,
    barrier, s_norm, w1_norm, w2_norm,
);

/// A row's values in CSV order, read in place.
fn as_array(row: &Row) -> &[f64; N_COLUMNS] {
    // SAFETY: `row_is_csv_array!` checks at compile time that `Row` has the size and alignment
    // of `[f64; N_COLUMNS]` and that its i-th CSV field (all `f64`) is at offset 8 i; every bit
    // pattern is a valid f64, and the lifetime is that of `row`.
    unsafe { &*std::ptr::from_ref(row).cast() }
}

/// The series as it is recorded: one contiguous `Vec` per CSV column, in order, each allocated
/// once with the run's row count, so that NumPy can own them without a copy or a transposition.
#[derive(Default)]
pub struct Columns(pub [Vec<f64>; N_COLUMNS]);

impl SeriesSink for Columns {
    fn reserve(&mut self, rows: usize) {
        for col in &mut self.0 {
            col.reserve_exact(rows);
        }
    }
    fn try_reserve(&mut self, rows: usize) -> Result<(), std::collections::TryReserveError> {
        for col in &mut self.0 {
            col.try_reserve_exact(rows)?;
        }
        Ok(())
    }
    fn push(&mut self, row: &Row) {
        for (col, v) in self.0.iter_mut().zip(as_array(row)) {
            col.push(*v);
        }
    }
}

/// `neurotrack design --json`: the JSON text, and the failure (as the library's error) if a
/// stage is infeasible or failed.
pub fn design(scn: &Scenario) -> Result<(String, Option<Error>), Error> {
    let d: ScenarioDesign = neurotrack::design::design(scn)?;
    let text = serde_json::to_string(&d.json).unwrap_or_default();
    Ok((text, d.failure.map(|f| f.to_error())))
}

/// A sweep spec from TOML text; a relative `scenario` path is resolved against `base_dir`.
pub fn sweep_from_toml(text: &str, base_dir: &Path) -> Result<SweepSpec, Error> {
    SweepSpec::from_toml_str(text, base_dir)
}

/// A sweep file.
pub fn sweep_from_file(path: &Path) -> Result<SweepSpec, Error> {
    SweepSpec::from_file(path)
}

/// `--shard i/N` parsed as the CLI does.
pub fn parse_shard(s: &str) -> Result<(usize, usize), Error> {
    neurotrack::sweep::parse_shard(s)
}

/// `neurotrack sweep` (without writing); fails with [`Error::Cancelled`] when `progress` asks.
pub fn sweep(
    spec: &SweepSpec,
    jobs: Option<usize>,
    shard: Option<(usize, usize)>,
    lanes: u64,
    lane_math: &str,
    progress: &dyn Progress,
) -> Result<SweepOutcome, Error> {
    let opts = SweepOptions {
        jobs,
        shard,
        progress,
        lanes: neurotrack::sweep::LaneWidth::from_count(lanes, "lanes")?,
        lane_math: neurotrack::sweep::LaneMath::from_name(lane_math, "lane_math")?,
    };
    neurotrack::sweep::run_sweep(spec, &opts)
}

/// The summary.json text of a sweep outcome.
pub fn summary_json(outcome: &SweepOutcome) -> String {
    String::from_utf8(outcome.summary_json()).expect("JSON is UTF-8")
}

/// The summary.md text of a sweep outcome.
pub fn summary_md(outcome: &SweepOutcome) -> String {
    outcome.summary_md()
}

/// The metric names of a sweep's runs, in the order of [`neurotrack::sweep::RunRow::metrics`].
pub fn sweep_metrics() -> &'static [&'static str] {
    &neurotrack::sweep::METRICS
}

/// `neurotrack paper`: the library's design + reproduction under its output-folder rules.
pub fn paper(out: &Path, duration: Option<f64>, force: bool) -> Result<PaperOutcome, Error> {
    neurotrack::design::paper_with_design(
        out,
        &PaperOptions {
            duration,
            force,
            cancel: None,
        },
    )
}

/// A control loop over any controller.
pub enum AnyLoop {
    /// DNN + ISM family.
    DnnIsm(Box<ControlLoop<DnnIsm>>),
    /// (30).
    C30(ControlLoop<Maghenem>),
    /// Kanayama.
    Kanayama(ControlLoop<Kanayama>),
    /// Super-twisting.
    SuperTwisting(ControlLoop<SuperTwisting>),
    /// First-order sliding mode (FOSM).
    Fosm(ControlLoop<Fosm>),
    /// Approximate linearisation.
    ApproxLin(ControlLoop<ApproxLin>),
}

macro_rules! each_loop {
    ($self:expr, $l:ident => $e:expr) => {
        match $self {
            AnyLoop::DnnIsm($l) => $e,
            AnyLoop::C30($l) => $e,
            AnyLoop::Kanayama($l) => $e,
            AnyLoop::SuperTwisting($l) => $e,
            AnyLoop::Fosm($l) => $e,
            AnyLoop::ApproxLin($l) => $e,
        }
    };
}

/// How a control loop is configured: the core's [`LoopConfig`] fields.
pub use neurotrack_core::MeasurementHold;

/// LIBRARY GAP 2: a control loop for the named controller (default: the scenario's) of a
/// validated scenario, run every `dt` seconds, with the validation warnings of the controller's
/// build. The controller is validated first by the library's `controllers::build`, as `run`
/// does (the same fields and rules), with the loop's period `dt` in place of the scenario's
/// (FOSM's `(k / beta) dt < 2` is a rule on the control period).
pub fn control_loop(
    scn: &Scenario,
    controller: Option<&str>,
    dt: f64,
    cfg: LoopConfig,
) -> Result<(AnyLoop, ControllerKind, Vec<String>), Error> {
    let kind = match controller {
        Some(name) => controller_kind(name)?,
        None => scn.controller,
    };
    let checked = scn.check()?;
    let at_dt = Scenario { dt, ..scn.clone() };
    let warnings = validate(kind, &at_dt, &checked)?
        .iter()
        .map(neurotrack::Warning::full)
        .collect();
    let bad = |e: LoopError| {
        Error::config(
            "control_loop",
            format!(
                "{e} (max_dt = {}, max_substep = {})",
                cfg.max_dt, cfg.max_substep
            ),
        )
    };
    fn make<C: Controller>(
        c: C,
        cfg: LoopConfig,
        bad: impl Fn(LoopError) -> Error,
    ) -> Result<ControlLoop<C>, Error> {
        ControlLoop::new(c, cfg).map_err(bad)
    }
    let c = &scn.controllers;
    // The same parameters as `neurotrack::controllers::build` gives the simulator; exhaustive,
    // so a kind added to the library does not compile without its arm here.
    let lp = match kind {
        ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => {
            let (ctl, _) = scn.dnn_ism(kind, &checked)?;
            AnyLoop::DnnIsm(Box::new(make(ctl, cfg, bad)?))
        }
        ControllerKind::C30 => AnyLoop::C30(make(c.c30, cfg, bad)?),
        ControllerKind::Kanayama => AnyLoop::Kanayama(make(c.kanayama, cfg, bad)?),
        ControllerKind::SuperTwisting => AnyLoop::SuperTwisting(make(c.super_twisting, cfg, bad)?),
        ControllerKind::Fosm => AnyLoop::Fosm(make(c.fosm, cfg, bad)?),
        ControllerKind::ApproxLin => AnyLoop::ApproxLin(make(c.approx_lin, cfg, bad)?),
    };
    Ok((lp, kind, warnings))
}

impl AnyLoop {
    /// [`ControlLoop::update`].
    pub fn update(&mut self, t: f64, pose: Pose, r: RefSample) -> Result<Input, LoopError> {
        each_loop!(self, l => l.update(t, pose, r))
    }
    /// [`ControlLoop::reset`].
    pub fn reset(&mut self) {
        each_loop!(self, l => l.reset())
    }
    /// [`ControlLoop::resume_at`].
    pub fn resume_at(&mut self, t: f64) {
        each_loop!(self, l => l.resume_at(t))
    }
    /// [`ControlLoop::last_time`].
    pub fn last_time(&self) -> Option<f64> {
        each_loop!(self, l => l.last_time())
    }
    /// [`ControlLoop::last_input`].
    pub fn last_input(&self) -> Option<Input> {
        each_loop!(self, l => l.last_input())
    }
    /// [`ControlLoop::config`].
    pub fn config(&self) -> LoopConfig {
        each_loop!(self, l => *l.config())
    }
    /// The controller's diagnostics of its last sample.
    pub fn diagnostics(&self) -> Diagnostics {
        each_loop!(self, l => l.controller().diagnostics())
    }
}

/// The default loop configuration for period `dt` ([`LoopConfig::new`]), with the scenario's
/// saturation.
pub fn loop_config(scn: &Scenario, dt: f64) -> LoopConfig {
    LoopConfig {
        saturation: scn.saturation.map(|s| (s.v_max, s.omega_max)),
        ..LoopConfig::new(dt)
    }
}

/// The reference sample of a scenario at `t` with the given `theta_d` (default: the tangent
/// angle at `t`, in `(-pi, pi]`).
pub fn reference_sample(scn: &Scenario, t: f64, theta_d: Option<f64>) -> Result<RefSample, Error> {
    let path = scn.path()?;
    let th = theta_d.unwrap_or_else(|| path.eval(t).tangent_angle());
    Ok(sample(&path, t, th))
}

/// `theta_d(0)` of a scenario's reference (the simulator's initial `theta_d`).
pub fn theta_d0(scn: &Scenario) -> Result<f64, Error> {
    Ok(scn.path()?.theta_d0())
}
