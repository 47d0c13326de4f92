//! One simulation run of a scenario with a named controller: the loop, the recorded series, the
//! metrics and the per-controller reports (barrier, identification, sigmoid poles).

pub use crate::controllers::reporting::{Reporting, SigmoidReport};
use crate::controllers::{ControllerId, ControllerKind, UserController, UserLaw, WithController};
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::requirements::RequirementsJson;
use crate::scenario::{Checked, Scenario};
use crate::status::RunStatus;
use neurotrack_core::controllers::Controller;
use neurotrack_core::prelude::*;
use neurotrack_core::StepRecord;
use neurotrack_core::{Metrics, MetricsAccumulator, RequirementsAccumulator, N_METRICS};
use serde::Serialize;
use std::collections::TryReserveError;

/// One row of `timeseries.csv`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Row {
    /// Time, s.
    pub t: f64,
    /// Robot `x`, m.
    pub x: f64,
    /// Robot `y`, m.
    pub y: f64,
    /// Robot heading, rad.
    pub theta: f64,
    /// Reference `x_d`, m.
    pub x_d: f64,
    /// Reference `y_d`, m.
    pub y_d: f64,
    /// Reference heading, rad.
    pub theta_d: f64,
    /// Tracking error `e1`, rad.
    pub e1: f64,
    /// Tracking error `e2`, m.
    pub e2: f64,
    /// Tracking error `e3`, m.
    pub e3: f64,
    /// Applied `v`, m/s.
    pub v: f64,
    /// Applied `omega`, rad/s.
    pub omega: f64,
    /// `d1(t)`.
    pub d1: f64,
    /// `d2(t)`.
    pub d2: f64,
    /// Identifier `e_hat1` (NaN when not applicable).
    pub e_hat1: f64,
    /// Identifier `e_hat2`.
    pub e_hat2: f64,
    /// Identifier `e_hat3`.
    pub e_hat3: f64,
    /// `Delta^T P Delta`.
    pub barrier: f64,
    /// `|s|`.
    pub s_norm: f64,
    /// `||W1||_F`.
    pub w1_norm: f64,
    /// `||W2||_F`.
    pub w2_norm: f64,
}

impl Row {
    fn from_record(r: &StepRecord) -> Self {
        Self {
            t: r.t,
            x: r.pose.x,
            y: r.pose.y,
            theta: r.pose.theta,
            x_d: r.r.x_d,
            y_d: r.r.y_d,
            theta_d: r.r.theta_d,
            e1: r.e[0],
            e2: r.e[1],
            e3: r.e[2],
            v: r.input.v,
            omega: r.input.omega,
            d1: r.d[0],
            d2: r.d[1],
            e_hat1: r.diag.e_hat[0],
            e_hat2: r.diag.e_hat[1],
            e_hat3: r.diag.e_hat[2],
            barrier: r.diag.barrier,
            s_norm: r.diag.s_norm,
            w1_norm: r.diag.w1_norm,
            w2_norm: r.diag.w2_norm,
        }
    }

    /// `|e|`.
    pub fn e_norm(&self) -> f64 {
        (self.e1 * self.e1 + self.e2 * self.e2 + self.e3 * self.e3).sqrt()
    }

    /// `|e_hat - e|`.
    pub fn delta_norm(&self) -> f64 {
        let d = [
            self.e_hat1 - self.e1,
            self.e_hat2 - self.e2,
            self.e_hat3 - self.e3,
        ];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }
}

/// The barrier report of a DNN run (metrics.json key `barrier`).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct BarrierReport {
    /// `Delta(0)^T P Delta(0)`.
    pub initial: f64,
    /// Largest `Delta^T P Delta` sampled.
    pub max: f64,
    /// `Delta^+`.
    pub bound: f64,
    /// Time the barrier was reached, or null.
    pub violated_at: Option<f64>,
    /// Largest `Delta^T P Delta / Delta^+` after `t = 0.1 s`.
    pub max_ratio_after_0_1s: f64,
}

/// The identification report (metrics.json key `identification`).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct IdentificationReport {
    /// `[1, T]`.
    pub window: [f64; 2],
    /// RMS of `|e_hat - e|` over the window.
    pub rms_delta: f64,
    /// RMS of `|e|` over the window.
    pub rms_e: f64,
}

/// The result of one run (everything in metrics.json, plus the optional series).
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    /// Scenario (preset) name.
    pub preset: String,
    /// Controller: a built-in kind or a user controller's label.
    pub controller: ControllerId,
    /// Configured horizon, s.
    pub duration_s: f64,
    /// Step, s.
    pub dt: f64,
    /// Metrics window `[t_w, T]`.
    pub window: [f64; 2],
    /// `ok`, `not_tracking`, `barrier_violated` or `diverged`.
    pub status: RunStatus,
    /// Metrics.
    #[serde(flatten)]
    pub metrics: MetricsJson,
    /// Time actually simulated, s.
    pub simulated_s: f64,
    /// Diagnosis when status is not ok.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// Last finite state `(x, y, theta)` when the run stopped early.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub last_state: Option<[f64; 3]>,
    /// Barrier report (DNN controllers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub barrier: Option<BarrierReport>,
    /// Identification report (DNN controllers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub identification: Option<IdentificationReport>,
    /// Sigmoid report (DNN controllers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigmoid: Option<SigmoidReport>,
    /// Switching gain used (ISM controllers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rho: Option<f64>,
    /// The QP solves (`mpc`): their number, the failed ones (the last command held) and their
    /// wall times.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mpc: Option<crate::controllers::MpcReport>,
    /// A user controller's own report ([`UserController::report`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub report: Option<serde_json::Value>,
    /// The margins of the scenario's `[requirements]` (absent without requirements).
    #[serde(skip_serializing_if = "RequirementsJson::is_empty")]
    pub requirements: RequirementsJson,
    /// Validation warnings (serialised in full; displayed short).
    pub warnings: Vec<crate::error::Warning>,
    /// The recorded series (not serialised into metrics.json).
    #[serde(skip)]
    pub series: Vec<Row>,
}

/// The metric keys of metrics.json (`null` for a metric that is not defined), in
/// [`Metrics::NAMES`] order.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct MetricsJson {
    /// See [`Metrics::rms_e`].
    pub rms_e: Option<f64>,
    /// See [`Metrics::max_e`].
    pub max_e: Option<f64>,
    /// See [`Metrics::iae`].
    pub iae: Option<f64>,
    /// See [`Metrics::ise`].
    pub ise: Option<f64>,
    /// See [`Metrics::itae`].
    pub itae: Option<f64>,
    /// See [`Metrics::effort`].
    pub effort: Option<f64>,
    /// See [`Metrics::tv_omega_per_s`].
    pub tv_omega_per_s: Option<f64>,
    /// See [`Metrics::final_e`].
    pub final_e: Option<f64>,
    /// See [`Metrics::rms_lateral`].
    pub rms_lateral: Option<f64>,
    /// See [`Metrics::max_lateral`].
    pub max_lateral: Option<f64>,
    /// See [`Metrics::rms_heading`].
    pub rms_heading: Option<f64>,
    /// See [`Metrics::max_heading`].
    pub max_heading: Option<f64>,
    /// See [`Metrics::saturation_fraction`].
    pub saturation_fraction: Option<f64>,
    /// See [`Metrics::isj_v`].
    pub isj_v: Option<f64>,
    /// See [`Metrics::isj_omega`].
    pub isj_omega: Option<f64>,
}

impl MetricsJson {
    /// The values in [`Metrics::NAMES`] order (the columns of a sweep's `runs.csv`).
    pub fn values(&self) -> [Option<f64>; N_METRICS] {
        [
            self.rms_e,
            self.max_e,
            self.iae,
            self.ise,
            self.itae,
            self.effort,
            self.tv_omega_per_s,
            self.final_e,
            self.rms_lateral,
            self.max_lateral,
            self.rms_heading,
            self.max_heading,
            self.saturation_fraction,
            self.isj_v,
            self.isj_omega,
        ]
    }

    /// The metrics from their values in [`Metrics::NAMES`] order (`None`: not defined).
    pub fn from_values(values: &[Option<f64>; N_METRICS]) -> Self {
        Metrics::from_values(values.map(|v| v.unwrap_or(f64::NAN))).into()
    }
}

impl From<Metrics> for MetricsJson {
    fn from(m: Metrics) -> Self {
        let [rms_e, max_e, iae, ise, itae, effort, tv_omega_per_s, final_e, rms_lateral, max_lateral, rms_heading, max_heading, saturation_fraction, isj_v, isj_omega] =
            m.available().map(|(_, v)| v);
        Self {
            rms_e,
            max_e,
            iae,
            ise,
            itae,
            effort,
            tv_omega_per_s,
            final_e,
            rms_lateral,
            max_lateral,
            rms_heading,
            max_heading,
            saturation_fraction,
            isj_v,
            isj_omega,
        }
    }
}

/// Options of a run.
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    /// Keep the whole time series (for CSV and figures); sweeps keep only metrics.
    pub keep_series: bool,
    /// Progress of the simulation steps, and cancellation.
    pub progress: &'a dyn Progress,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            keep_series: true,
            progress: &crate::progress::NoProgress,
        }
    }
}

impl std::fmt::Debug for RunOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("keep_series", &self.keep_series)
            .finish_non_exhaustive()
    }
}

/// Running statistics of the DNN diagnostics.
struct DiagAccumulator {
    initial: f64,
    max: f64,
    max_after: f64,
    n: u64,
    sum_delta_sq: f64,
    sum_e_sq: f64,
}

impl DiagAccumulator {
    fn new() -> Self {
        Self {
            initial: f64::NAN,
            max: f64::NAN,
            max_after: f64::NAN,
            n: 0,
            sum_delta_sq: 0.0,
            sum_e_sq: 0.0,
        }
    }

    fn push(&mut self, rec: &StepRecord) {
        let b = rec.diag.barrier;
        if !b.is_finite() {
            return;
        }
        if self.initial.is_nan() {
            self.initial = b;
        }
        self.max = if self.max.is_nan() {
            b
        } else {
            self.max.max(b)
        };
        if rec.t >= 0.1 - 1e-12 {
            self.max_after = if self.max_after.is_nan() {
                b
            } else {
                self.max_after.max(b)
            };
        }
        if rec.t >= 1.0 - 1e-12 {
            self.n += 1;
            self.sum_delta_sq += (rec.diag.e_hat - rec.e).norm_squared();
            self.sum_e_sq += rec.e.norm_squared();
        }
    }
}

/// The largest number of rows a run keeps in memory (about 3.4 GB); sweeps keep none.
pub const MAX_SERIES_ROWS: usize = 20_000_000;

/// The most simulation steps of one run, with or without its series (inside a sweep too):
/// `MAX_SERIES_ROWS - 1`, so that a run's series always fits.
pub const MAX_STEPS_PER_RUN: u64 = MAX_SERIES_ROWS as u64 - 1;

/// The most reference evaluations spent on the bounding box of the divergence rule (the box is
/// sampled every `max(dt, T / MAX_BBOX_SAMPLES)` s).
pub(crate) const MAX_BBOX_SAMPLES: f64 = 100_000.0;

/// The number of steps of a scenario, checked before any expensive work (O(1)): `duration / dt`
/// must be a whole number within 1e-9 (relative), at least 1 and at most [`MAX_STEPS_PER_RUN`]
/// (see [`crate::limits::steps`]).
pub fn check_steps(scn: &Scenario) -> Result<u64> {
    Ok(crate::limits::steps(
        scn.duration,
        scn.dt,
        MAX_STEPS_PER_RUN,
    )?)
}

/// Run a scenario with a controller.
pub fn run(scn: &Scenario, controller: ControllerKind, opts: RunOptions) -> Result<RunResult> {
    check_steps(scn)?;
    let checked = scn.check()?;
    run_checked(scn, &checked, controller, opts)
}

/// Where the rows of a run go as they are recorded, for a caller that stores the series in its
/// own layout (e.g. one contiguous column per CSV column) instead of [`RunResult::series`].
pub trait SeriesSink {
    /// Called once, before the first row, with the number of rows of a run that reaches its
    /// horizon (a stopped run records fewer), when [`Self::try_reserve`] is not overridden.
    fn reserve(&mut self, rows: usize);
    /// Called once, before the first row, with the number of rows of a run that reaches its
    /// horizon: reserve them, or fail (the run is then refused with a configuration error on
    /// `duration`, before any step). The default calls [`Self::reserve`]; a sink that reserves
    /// memory up front should override it with fallible allocation (`Vec::try_reserve_exact`),
    /// so that a reservation the system cannot give is an error, not an abort.
    fn try_reserve(&mut self, rows: usize) -> std::result::Result<(), TryReserveError> {
        self.reserve(rows);
        Ok(())
    }
    /// One recorded row, in time order.
    fn push(&mut self, row: &Row);
}

/// The library's own layout: one [`Row`] per step, reserved exactly once.
impl SeriesSink for Vec<Row> {
    fn reserve(&mut self, rows: usize) {
        self.reserve_exact(rows);
    }
    fn try_reserve(&mut self, rows: usize) -> std::result::Result<(), TryReserveError> {
        self.try_reserve_exact(rows)
    }
    fn push(&mut self, row: &Row) {
        Vec::push(self, *row);
    }
}

/// [`run`] with the series kept, its rows handed to `sink` instead of [`RunResult::series`]
/// (which stays empty): the same validation, numbers and metrics.
pub fn run_into(
    scn: &Scenario,
    controller: ControllerKind,
    progress: &dyn Progress,
    sink: &mut dyn SeriesSink,
) -> Result<RunResult> {
    check_steps(scn)?;
    let checked = scn.check()?;
    build_and_simulate(scn, &checked, controller, progress, Some(sink))
}

/// The controller of `controller` built for `scn`, then the closed loop; the build's warnings are
/// added to the result.
fn build_and_simulate(
    scn: &Scenario,
    checked: &Checked,
    controller: ControllerKind,
    progress: &dyn Progress,
    sink: Option<&mut dyn SeriesSink>,
) -> Result<RunResult> {
    check_steps(scn)?;
    let sim = Simulate {
        scn,
        progress,
        sink,
    };
    let (r, warnings) = crate::controllers::build(controller, scn, checked, sim)?;
    let mut r = r?;
    r.warnings.extend(warnings);
    Ok(r)
}

struct Simulate<'a, 's> {
    scn: &'a Scenario,
    progress: &'a dyn Progress,
    sink: Option<&'s mut dyn SeriesSink>,
}

impl WithController for Simulate<'_, '_> {
    type Output = Result<RunResult>;
    fn with<C: Controller + Reporting + Clone>(
        self,
        kind: ControllerKind,
        ctl: C,
    ) -> Result<RunResult> {
        simulate_into(self.scn, kind.into(), ctl, self.progress, self.sink)
    }
}

/// Run a scenario already validated by [`Scenario::check`].
pub fn run_checked(
    scn: &Scenario,
    checked: &Checked,
    controller: ControllerKind,
    opts: RunOptions,
) -> Result<RunResult> {
    keeping_rows(opts.keep_series, |sink| {
        build_and_simulate(scn, checked, controller, opts.progress, sink)
    })
}

/// `run(sink)` with a `Vec<Row>` as its sink if `keep`, the rows moved into the result's series.
fn keeping_rows(
    keep: bool,
    run: impl FnOnce(Option<&mut dyn SeriesSink>) -> Result<RunResult>,
) -> Result<RunResult> {
    let mut rows = Vec::new();
    let mut r = run(keep.then_some(&mut rows as &mut dyn SeriesSink))?;
    r.series = rows;
    Ok(r)
}

/// The closed loop for one controller type (monomorphised: no dynamic dispatch per step).
///
/// Fails only with [`Error::Cancelled`] when `opts.progress` asks it to stop.
pub fn simulate<C: Controller + Reporting>(
    scn: &Scenario,
    id: impl Into<ControllerId>,
    ctl: C,
    opts: RunOptions,
) -> Result<RunResult> {
    let id = id.into();
    keeping_rows(opts.keep_series, |sink| {
        simulate_into(scn, id, ctl, opts.progress, sink)
    })
}

/// Run your controller on `scn` under `label` (checked by [`ControllerId::user`]), validated
/// as [`run`] validates a scenario, with the same metrics and outputs as a built-in: its
/// [`UserController::reset`] first, then [`simulate`] with it.
pub fn run_user<U: UserController>(
    scn: &Scenario,
    label: &str,
    mut ctl: U,
    opts: RunOptions,
) -> Result<RunResult> {
    let id = ControllerId::user(label)?;
    check_steps(scn)?;
    scn.check()?;
    ctl.reset(scn).map_err(|source| Error::UserController {
        label: label.to_string(),
        source,
    })?;
    simulate(scn, id, UserLaw(ctl), opts)
}

/// The time grid of a validated scenario's run: its steps, horizon and metrics window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RunGrid {
    /// `duration / dt`, rounded (a whole number within 1e-9, by [`check_steps`]).
    pub n_steps: u64,
    /// `n_steps dt`.
    pub t_end: f64,
    /// The start of the metrics window: the scenario's, or 0 when it is not before `t_end`.
    pub window_start: f64,
}

impl RunGrid {
    pub(crate) fn of(scn: &Scenario) -> Self {
        let n_steps = (scn.duration / scn.dt).round() as u64;
        let t_end = n_steps as f64 * scn.dt;
        let window_start = if scn.window_start < t_end {
            scn.window_start
        } else {
            0.0
        };
        Self {
            n_steps,
            t_end,
            window_start,
        }
    }
}

/// The diagnosis of a [`RunStatus::NotTracking`] run: its errors against the rule.
pub(crate) fn not_tracking_message(m: &MetricsJson, scn: &Scenario) -> String {
    format!(
        "the error never came down: rms_e = {:.4} over the window is at least max(|e(0)| = {:.4}, {}) (README, Statuses)",
        m.rms_e.unwrap_or(f64::NAN),
        scn.initial_error().norm(),
        RunStatus::TRACKING_FLOOR
    )
}

/// The not-tracking rule of [`simulate`] applied to a run stepped elsewhere (a sweep's lanes):
/// its status and message from its metrics in `sweep::METRICS` order, as a scalar run's.
pub(crate) fn with_tracking_rule(
    status: RunStatus,
    metrics: &[Option<f64>; N_METRICS],
    message: Option<String>,
    scn: &Scenario,
) -> (RunStatus, Option<String>) {
    let m = MetricsJson::from_values(metrics);
    let e0 = scn.initial_error().norm();
    match status.tracking_rule(m.rms_e, e0) {
        RunStatus::NotTracking => (RunStatus::NotTracking, Some(not_tracking_message(&m, scn))),
        s => (s, message),
    }
}

/// Reserve the `n_steps + 1` rows of a run in `sink`, fallibly: a reservation the system refuses
/// (e.g. under `ulimit -v`) is a configuration error on `duration` naming the rows and the
/// memory, not an abort.
fn reserve_series(sink: &mut dyn SeriesSink, n_steps: u64) -> Result<()> {
    let rows = n_steps.saturating_add(1);
    let gb = rows as f64 * std::mem::size_of::<Row>() as f64 / 1e9;
    let refuse = |why: String| {
        Error::config(
            "duration",
            format!("the series of {rows} rows (about {gb:.2} GB) cannot be kept in memory: {why}; shorten the duration or raise dt"),
        )
    };
    let n = usize::try_from(rows).map_err(|_| refuse("the count does not fit an index".into()))?;
    sink.try_reserve(n).map_err(|e| refuse(e.to_string()))
}

/// [`simulate`] with the rows, if kept, going to `sink` (one dynamic call per row).
fn simulate_into<C: Controller + Reporting>(
    scn: &Scenario,
    kind: ControllerId,
    ctl: C,
    progress: &dyn Progress,
    mut sink: Option<&mut dyn SeriesSink>,
) -> Result<RunResult> {
    let cfg = scn.sim_config().expect("validated by check()");
    let RunGrid {
        n_steps,
        t_end,
        window_start,
    } = RunGrid::of(scn);
    let mut result = RunResult {
        preset: scn.name.clone(),
        controller: kind.clone(),
        duration_s: scn.duration,
        dt: scn.dt,
        window: [window_start, t_end],
        status: RunStatus::Ok,
        metrics: Metrics::default().into(),
        simulated_s: 0.0,
        message: None,
        last_state: None,
        barrier: None,
        identification: None,
        sigmoid: None,
        rho: ctl.rho(),
        mpc: None,
        report: None,
        requirements: RequirementsJson::default(),
        warnings: Vec::new(),
        series: Vec::new(),
    };
    let bound = ctl.barrier_bound();
    let mut req = RequirementsAccumulator::new(scn.requirements.to_core(), bound.is_some());
    let path = scn.path().expect("validated by check()");
    let mut sim = match Simulator::new(path, ctl, cfg) {
        Ok(s) => s,
        Err(f) => {
            result.requirements = (&req.finish(Some(&f))).into();
            result.status = RunStatus::from(&f);
            result.message = Some(f.to_string());
            return Ok(result);
        }
    };
    // The divergence rule: |e| > 5 (diagonal of the reference's bounding box + |e(0)|); the
    // bound is set once |e(0)| is known (the first sample cannot exceed it).
    if let Some(sink) = sink.as_deref_mut() {
        reserve_series(sink, n_steps)?;
    }
    let bbox_step = (t_end / MAX_BBOX_SAMPLES).max(scn.dt);
    let bbox = neurotrack_core::reference_bbox_diagonal(sim.path(), t_end, bbox_step);
    let period = sim.config().robot.map_or(1, |r| r.period);
    let mut acc = MetricsAccumulator::new(window_start).with_control_period(period);
    let mut diag = DiagAccumulator::new();
    progress.start(n_steps, &format!("{} / {kind}", scn.name));
    let mut fault = None;
    let mut e_bound = f64::INFINITY;
    for k in 0..=n_steps {
        let rec = match sim.sample() {
            Ok(r) => r,
            Err(f) => {
                fault = Some(f);
                break;
            }
        };
        let e_norm = rec.e.norm();
        if k == 0 {
            e_bound = neurotrack_core::divergence_bound(bbox, e_norm);
            sim.set_divergence_bound(e_bound);
        }
        let (lateral, heading) =
            neurotrack_core::error::path_errors_lanes(&rec.pose.into(), &rec.r, rec.r.theta_d);
        acc.push_errors(rec.t, e_norm, lateral, heading);
        if req.is_active() {
            req.push_errors(rec.t, e_norm, lateral, e_bound);
            if let Some(b) = bound {
                req.push_barrier(rec.t, rec.diag.barrier, b);
            }
            if k < n_steps {
                req.push_command(rec.t, rec.commanded.v, rec.commanded.omega);
            }
        }
        diag.push(&rec);
        if let Some(sink) = sink.as_deref_mut() {
            sink.push(&Row::from_record(&rec));
        }
        if k == n_steps {
            break;
        }
        acc.push_applied(rec.input.v, rec.input.omega, scn.dt, rec.saturated);
        if let Err(f) = sim.advance() {
            fault = Some(f);
            break;
        }
        if k % 4096 == 4095 {
            progress.inc(4096);
            if progress.cancelled() {
                progress.finish();
                return Err(Error::Cancelled);
            }
        }
    }
    progress.finish();
    result.simulated_s = sim.time();
    result.mpc = sim.controller().mpc_report();
    result.report = sim.controller().user_report();
    if let Some(f) = fault {
        result.status = RunStatus::from(&f);
        result.message = Some(f.to_string());
        let p = sim.pose();
        result.last_state = Some([p.x, p.y, p.theta]);
    }
    result.metrics = acc.finish().into();
    result.requirements = (&req.finish(fault.as_ref())).into();
    result.status = result
        .status
        .tracking_rule(result.metrics.rms_e, scn.initial_error().norm());
    if result.status == RunStatus::NotTracking {
        result.message = Some(not_tracking_message(&result.metrics, scn));
    }
    if let Some(bound) = bound {
        let violated_at = match fault.map(|f| f.reason) {
            Some(neurotrack_core::StopReason::Controller(Fault::BarrierViolated(_))) => {
                fault.map(|f| f.t)
            }
            _ => None,
        };
        result.barrier = Some(BarrierReport {
            initial: diag.initial,
            max: diag.max,
            bound,
            violated_at,
            max_ratio_after_0_1s: diag.max_after / bound,
        });
        let rms = |s: f64| (diag.n > 0).then(|| (s / diag.n as f64).sqrt());
        result.identification = Some(IdentificationReport {
            window: [1.0, t_end],
            rms_delta: rms(diag.sum_delta_sq).unwrap_or(f64::NAN),
            rms_e: rms(diag.sum_e_sq).unwrap_or(f64::NAN),
        });
        result.sigmoid = sim.controller().sigmoid_report();
    }
    Ok(result)
}
