//! Every call from the Python package into the `neurotrack` library and its core, in one place.
//!
//! Nothing here knows about Python: the PyO3 layer (`lib.rs`) converts arguments and results,
//! provides the [`Progress`] whose `cancelled()` reports Ctrl-C, and maps [`Error`] to exceptions.
//! Runs, designs, sweeps, the paper and the control loop ([`neurotrack::ScenarioLoop`]) are the
//! library's own functions.

use neurotrack::controllers::{Reporting, WithController};
use neurotrack::design::{GainSource, ScenarioDesign};
use neurotrack::scenario::{Checked, Scenario, PRESETS};
use neurotrack::sweep::{SweepOptions, SweepOutcome, SweepSpec};
use neurotrack::{ControllerKind, Error, Progress};
use neurotrack::{PaperOptions, PaperOutcome};
use neurotrack::{Row, RunOptions, RunResult, SeriesSink};
use neurotrack_core::controllers::Controller;
use neurotrack_core::reference::{Path as _, RefSample};
use neurotrack_core::LoopConfig;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// The bounds of a dotted path `Scenario.set` accepts: the library's.
pub use neurotrack::scenario::{MAX_PATH_BYTES, MAX_PATH_COMPONENTS};
/// The deepest nesting of lists and dicts in a value given to `Scenario.set` or `update` (a
/// scenario's own values nest at most 3 deep; a list that contains itself is infinitely deep).
pub const MAX_VALUE_DEPTH: usize = 32;
/// The largest value (or set of edits) given to `Scenario.set` or `update`, in units of one
/// per scalar, list, dict and character of a string or key: a scenario file is at most
/// [`neurotrack::limits::MAX_CONFIG_BYTES`] bytes, and no value larger than the file could hold
/// is accepted either.
pub const MAX_VALUE_UNITS: usize = neurotrack::limits::MAX_CONFIG_BYTES as usize;
/// The control loop of any controller: the library's [`neurotrack::ScenarioLoop`].
pub use neurotrack::ScenarioLoop as AnyLoop;
/// The most RK4 sub-steps one `ControlLoop.update` may take (an update holds the GIL, so its
/// work is bounded): the library's.
pub use neurotrack::MAX_SUBSTEPS_PER_UPDATE;
pub use neurotrack::{check_loop_config, loop_config};
/// Worker threads of a sweep per available core: `jobs` above this multiple of the available
/// parallelism (or above the number of runs) is lowered to it, with a warning.
pub const JOBS_PER_CORE: usize = 4;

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

/// TOML text given as a string, refused above the CLI's cap on a configuration file
/// ([`neurotrack::limits::MAX_CONFIG_BYTES`]) before it is parsed; `what` names it.
pub fn check_text_size(text: &str, what: &str) -> Result<(), Error> {
    let cap = neurotrack::limits::MAX_CONFIG_BYTES;
    if text.len() as u64 > cap {
        return Err(Error::config(
            "text",
            format!(
                "the TOML text has {} bytes, more than the {cap} bytes allowed for {what} (the cap on a file given to --config)",
                text.len()
            ),
        ));
    }
    Ok(())
}

/// A scenario from TOML text (`base` resolved), as `--config` reads it, with the same size cap.
pub fn from_toml(text: &str) -> Result<Scenario, Error> {
    check_text_size(text, "a scenario file")?;
    Scenario::from_toml_str(text, "scenario")
}

/// Refuse `path` unless it is a regular file (after symbolic links): opening a FIFO for reading
/// blocks until a writer appears, and a device may never end.
pub fn regular_file(path: &Path) -> Result<(), Error> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_file() {
        return Ok(());
    }
    let kind = if meta.is_dir() {
        "a directory"
    } else {
        "not a regular file (a FIFO, socket or device)"
    };
    Err(Error::io(
        path,
        format!("{kind}: only regular files are read"),
    ))
}

/// A scenario file, as `--config` reads it; only a regular file is read.
pub fn from_file(path: &Path) -> Result<Scenario, Error> {
    regular_file(path)?;
    Scenario::from_file(path)
}

/// The scenario as TOML text (the same as `presets --show`).
pub fn to_toml(scn: &Scenario) -> String {
    scn.to_toml()
}

/// The value at a dotted path of the complete scenario (numeric components index arrays), as
/// JSON text; the whole scenario for the empty path. An unknown path is a configuration error
/// naming it and the keys known where it stops.
pub fn get_json(scn: &Scenario, path: &str) -> Result<String, Error> {
    let full: toml::Table =
        toml::from_str(&scn.to_toml()).map_err(|e| Error::parse("scenario", e))?;
    let mut v = toml::Value::Table(full);
    if !path.is_empty() {
        check_path(path)?;
        for part in path.split('.') {
            let next = match &v {
                toml::Value::Table(t) => t.get(part).cloned().ok_or_else(|| {
                    let known: Vec<&str> = t.keys().map(String::as_str).collect();
                    Error::config(
                        path,
                        format!("no field `{part}` here; known: {}", known.join(", ")),
                    )
                })?,
                toml::Value::Array(a) => part
                    .parse::<usize>()
                    .ok()
                    .and_then(|i| a.get(i).cloned())
                    .ok_or_else(|| {
                        Error::config(
                            path,
                            format!("`{part}` is not an index of this list of {}", a.len()),
                        )
                    })?,
                _ => {
                    return Err(Error::config(
                        path,
                        format!("`{part}`: the value before it has no fields"),
                    ))
                }
            };
            v = next;
        }
    }
    serde_json::to_string(&v).map_err(|e| Error::Json {
        what: path.to_string(),
        source: e,
    })
}

/// A scenario from JSON text of a complete or partial scenario table (as `to_dict` gives it,
/// `base` allowed), validated as a TOML file is; refused above the cap of a file.
pub fn from_json(text: &str) -> Result<Scenario, Error> {
    check_text_size(text, "a scenario dict")?;
    let v: toml::Value = serde_json::from_str(text).map_err(|e| Error::Json {
        what: "the scenario dict".into(),
        source: e,
    })?;
    let toml::Value::Table(t) = v else {
        return Err(Error::config(
            "scenario",
            "a scenario is a dict of its fields",
        ));
    };
    let text = toml::to_string(&t).map_err(|e| Error::config("scenario", e.to_string()))?;
    from_toml(&text)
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

/// Refuse a dotted path longer than [`MAX_PATH_BYTES`] or with more than
/// [`MAX_PATH_COMPONENTS`] components, in O(1) of its contents beyond the caps.
pub fn check_path(path: &str) -> Result<(), Error> {
    let shown = || {
        let mut end = path.len().min(60);
        while !path.is_char_boundary(end) {
            end -= 1;
        }
        if end < path.len() {
            format!("{}...", &path[..end])
        } else {
            path.to_string()
        }
    };
    if path.len() > MAX_PATH_BYTES {
        return Err(Error::config(
            shown(),
            format!(
                "the path has {} bytes, more than the {MAX_PATH_BYTES} allowed",
                path.len()
            ),
        ));
    }
    let parts = path.split('.').count();
    if parts > MAX_PATH_COMPONENTS {
        return Err(Error::config(
            shown(),
            format!("the path has {parts} components, more than the {MAX_PATH_COMPONENTS} allowed"),
        ));
    }
    Ok(())
}

/// Set fields by dotted path with the library's [`Scenario::set_paths`] (parsed and validated
/// as a scenario file is), each path first bounded by [`check_path`], then the result checked
/// as `run` checks it ([`check`]: the step count and the scenario's controller). On error `scn`
/// is unchanged. The values must be bounded by the caller (at most [`MAX_VALUE_DEPTH`] deep,
/// [`MAX_VALUE_UNITS`] in all).
pub fn set_paths(scn: &mut Scenario, edits: Vec<(String, toml::Value)>) -> Result<(), Error> {
    for (path, _) in &edits {
        check_path(path)?;
    }
    let mut new = scn.clone();
    new.set_paths(edits)?;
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
            if let GainSource::File(p) = &g {
                regular_file(p)?;
            }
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
        let failed = AtomicBool::new(false);
        let mut sink = Fallible {
            cols: &mut cols,
            failed: &failed,
            rows: 0,
        };
        let stop = StopOnFailure {
            inner: progress,
            failed: &failed,
        };
        let out = neurotrack::run_into(&scn, kind, &stop, &mut sink);
        let rows = sink.rows;
        if failed.load(Ordering::Relaxed) {
            return Err(series_too_large(rows));
        }
        out?
    } else {
        let opts = RunOptions {
            keep_series: false,
            progress,
        };
        neurotrack::run(&scn, kind, opts)?
    };
    Ok((result, cols))
}

/// A user controller's run ([`neurotrack::run_user`]) under `label`, with the request's
/// duration and step overrides, and its series as columns when kept.
pub fn run_user(
    scn: &Scenario,
    label: &str,
    ctl: impl neurotrack::UserController,
    keep_series: bool,
    duration: Option<f64>,
    dt: Option<f64>,
) -> Result<(RunResult, Columns), Error> {
    let mut scn = scn.clone();
    if let Some(d) = duration {
        scn.duration = d;
    }
    if let Some(d) = dt {
        scn.dt = d;
    }
    let opts = RunOptions {
        keep_series,
        progress: &neurotrack::NoProgress,
    };
    let mut r = neurotrack::run_user(&scn, label, ctl, opts)?;
    let mut cols = Columns::default();
    cols.reserve(r.series.len());
    for row in &r.series {
        cols.push(row);
    }
    r.series = Vec::new();
    Ok((r, cols))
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

/// The series of `rows` rows cannot be allocated: the error, with the memory it needed.
fn series_too_large(rows: usize) -> Error {
    let bytes = (rows as f64) * (N_COLUMNS * std::mem::size_of::<f64>()) as f64;
    Error::config(
        "duration",
        format!(
            "the series of {rows} rows ({N_COLUMNS} columns, about {:.2} GB) cannot be allocated; shorten the duration, raise dt, or pass series=False",
            bytes / 1e9
        ),
    )
}

/// [`Columns`] reserved without aborting: if the reservation fails, `failed` is set (the run
/// then stops at its next poll of [`StopOnFailure`]) and no row is stored.
struct Fallible<'a> {
    cols: &'a mut Columns,
    failed: &'a AtomicBool,
    /// The rows asked for.
    rows: usize,
}

impl SeriesSink for Fallible<'_> {
    fn reserve(&mut self, rows: usize) {
        self.rows = rows;
        let ok = rows
            .checked_mul(N_COLUMNS * std::mem::size_of::<f64>())
            .is_some_and(|b| b <= isize::MAX as usize)
            && self
                .cols
                .0
                .iter_mut()
                .all(|c| c.try_reserve_exact(rows).is_ok());
        if !ok {
            // Give back what was reserved before the failure.
            *self.cols = Columns::default();
            self.failed.store(true, Ordering::Relaxed);
        }
    }
    fn push(&mut self, row: &Row) {
        if !self.failed.load(Ordering::Relaxed) {
            self.cols.push(row);
        }
    }
}

/// `inner`, cancelled also once the series could not be reserved.
struct StopOnFailure<'a> {
    inner: &'a dyn Progress,
    failed: &'a AtomicBool,
}

impl Progress for StopOnFailure<'_> {
    fn start(&self, total: u64, label: &str) {
        self.inner.start(total, label)
    }
    fn inc(&self, n: u64) {
        self.inner.inc(n)
    }
    fn finish(&self) {
        self.inner.finish()
    }
    fn cancelled(&self) -> bool {
        self.failed.load(Ordering::Relaxed) || self.inner.cancelled()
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
    check_text_size(text, "a sweep file")?;
    SweepSpec::from_toml_str(text, base_dir)
}

/// A sweep file and its text; only a regular file is read, at most
/// [`neurotrack::limits::MAX_CONFIG_BYTES`] bytes.
pub fn sweep_from_file(path: &Path) -> Result<(SweepSpec, String), Error> {
    regular_file(path)?;
    let spec = SweepSpec::from_file(path)?;
    let text = neurotrack::limits::read_input_text(
        path,
        neurotrack::limits::MAX_CONFIG_BYTES,
        "a sweep file",
    )?;
    Ok((spec, text))
}

/// The most worker threads a sweep of `runs` runs uses: the number of runs (at least 1) and
/// [`JOBS_PER_CORE`] times the available parallelism.
pub fn jobs_cap(runs: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    runs.max(1).min(JOBS_PER_CORE.saturating_mul(cores))
}

/// The runs of shard `(i, n)` of `spec` (all of them without a shard); 0 for an invalid shard
/// (which the sweep refuses).
pub fn shard_runs(spec: &SweepSpec, shard: Option<(usize, usize)>) -> usize {
    let (i, n) = shard.unwrap_or((0, 1));
    let samples = spec.n_samples();
    let in_shard = if n == 0 || i >= samples {
        0
    } else {
        (samples - i).div_ceil(n)
    };
    in_shard.saturating_mul(spec.controllers().len())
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
    users: &[neurotrack::sweep::SweepUser],
    progress: &dyn Progress,
) -> Result<SweepOutcome, Error> {
    let opts = SweepOptions {
        jobs,
        shard,
        progress,
        lanes: neurotrack::sweep::LaneWidth::from_count(lanes, "lanes")?,
        lane_math: neurotrack::sweep::LaneMath::from_name(lane_math, "lane_math")?,
        kernel: None,
        users,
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

/// `neurotrack paper`: the library's design + reproduction under its output-folder rules. The
/// work runs on a thread of its own while the calling thread polls `progress` every 10 ms; when
/// `progress` asks to stop, the library's cancel token is set (the runs stop within 4096 steps,
/// the output set is not committed) and this fails with [`Error::Cancelled`].
pub fn paper(
    out: &Path,
    duration: Option<f64>,
    force: bool,
    robot: Option<String>,
    progress: &dyn Progress,
) -> Result<PaperOutcome, Error> {
    let token = neurotrack::output::CancelToken::new();
    let opts = PaperOptions {
        duration,
        force,
        robot,
        cancel: Some(token.clone()),
    };
    cancellable(&token, progress, || {
        neurotrack::design::paper_with_design(out, &opts)
    })
}

/// `neurotrack robot-check`: the check's JSON (verdicts.json's text).
pub fn robot_check(
    scn: &Scenario,
    out: &Path,
    controllers: Option<Vec<String>>,
    force: bool,
    progress: &dyn Progress,
) -> Result<String, Error> {
    let controllers = controllers
        .map(|names| {
            names
                .iter()
                .map(|n| n.parse())
                .collect::<Result<Vec<_>, _>>()
        })
        .transpose()?;
    let token = neurotrack::output::CancelToken::new();
    let opts = neurotrack::RobotCheckOptions {
        controllers,
        force,
        cancel: Some(token.clone()),
    };
    let check = cancellable(&token, progress, || {
        neurotrack::robot_check(scn, out, &opts)
    })?;
    serde_json::to_string(&check).map_err(|e| Error::Json {
        what: "verdicts".into(),
        source: e,
    })
}

/// `neurotrack falsify`: the falsify file at `path`, or its content as JSON text (`json`,
/// paths relative to `base_dir`), searched and written into `out`; falsify.json's text.
pub fn falsify(
    spec: FalsifySource,
    out: &Path,
    force: bool,
    progress: &dyn Progress,
) -> Result<String, Error> {
    use neurotrack::falsify::{FalsifyFile, FalsifyOptions, FalsifySpec};
    let spec = match spec {
        FalsifySource::File(p) => FalsifySpec::from_file(&p)?,
        FalsifySource::Json { text, base_dir } => {
            if text.len() > neurotrack::limits::MAX_CONFIG_BYTES as usize {
                return Err(Error::config(
                    "spec",
                    format!(
                        "a falsify spec of {} bytes is larger than the {} accepted",
                        text.len(),
                        neurotrack::limits::MAX_CONFIG_BYTES
                    ),
                ));
            }
            let file: FalsifyFile = serde_json::from_str(&text).map_err(|e| Error::Json {
                what: "the falsify spec".into(),
                source: e,
            })?;
            FalsifySpec::from_falsify_file(file, &base_dir)?
        }
    };
    let token = neurotrack::output::CancelToken::new();
    let opts = FalsifyOptions {
        force,
        cancel: Some(token.clone()),
    };
    let f = cancellable(&token, progress, || {
        neurotrack::falsify::falsify(&spec, out, &opts)
    })?;
    serde_json::to_string(&f).map_err(|e| Error::Json {
        what: "falsify".into(),
        source: e,
    })
}

/// Where a falsify spec comes from.
pub enum FalsifySource {
    /// A falsify TOML file.
    File(std::path::PathBuf),
    /// The file's content as JSON (a Python dict), with the folder its paths are relative to.
    Json {
        /// The JSON text.
        text: String,
        /// The folder of relative `scenario` paths.
        base_dir: std::path::PathBuf,
    },
}

/// `work` on a worker thread, `token` cancelled as soon as `progress` asks (checked every
/// 10 ms); a panic of the worker is resumed on this thread.
fn cancellable<T: Send>(
    token: &neurotrack::output::CancelToken,
    progress: &dyn Progress,
    work: impl FnOnce() -> Result<T, Error> + Send,
) -> Result<T, Error> {
    std::thread::scope(|s| {
        let worker = s.spawn(work);
        while !worker.is_finished() {
            if progress.cancelled() {
                token.cancel();
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        let out = worker
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        match out {
            Err(_) if token.is_cancelled() => Err(Error::Cancelled),
            other => other,
        }
    })
}

/// How a control loop is configured: the core's [`LoopConfig`] fields.
pub use neurotrack_core::MeasurementHold;

/// A control loop for the named controller (default: the scenario's) of a scenario, run every
/// `dt` seconds ([`neurotrack::scenario_loop`]), with the validation warnings in full.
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
    let (lp, warnings) = neurotrack::scenario_loop(scn, kind, dt, cfg)?;
    Ok((
        lp,
        kind,
        warnings.iter().map(neurotrack::Warning::full).collect(),
    ))
}

/// The reference sample of a scenario at `t` with the given `theta_d` (default: the tangent
/// angle at `t`, in `(-pi, pi]`).
pub fn reference_sample(scn: &Scenario, t: f64, theta_d: Option<f64>) -> Result<RefSample, Error> {
    neurotrack::reference_sample(scn, t, theta_d)
}

/// `theta_d(0)` of a scenario's reference (the simulator's initial `theta_d`).
pub fn theta_d0(scn: &Scenario) -> Result<f64, Error> {
    Ok(scn.path()?.theta_d0())
}

/// `s` with the five HTML special characters escaped.
pub fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A scenario as an HTML table for Jupyter: one row per top-level field, its value (a table
/// as its inline TOML, cut at 120 characters) and its documentation line.
pub fn scenario_html(scn: &Scenario) -> String {
    const CUT: usize = 120;
    let table: toml::Table = toml::from_str(&scn.to_toml()).unwrap_or_default();
    let mut rows = String::new();
    for (key, value) in &table {
        let mut text = value.to_string();
        if text.chars().count() > CUT {
            text = text.chars().take(CUT).collect::<String>() + " ...";
        }
        let doc = neurotrack::scenario::field_doc(key).unwrap_or("");
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td><code>{}</code></td><td>{}</td></tr>",
            html_escape(key),
            html_escape(&text),
            html_escape(doc)
        ));
    }
    format!(
        "<div><b>Scenario</b> <code>{}</code>: {}<table><thead><tr><th>field</th><th>value</th><th>unit and rule</th></tr></thead><tbody>{rows}</tbody></table></div>",
        html_escape(&scn.name),
        html_escape(&scn.description)
    )
}
