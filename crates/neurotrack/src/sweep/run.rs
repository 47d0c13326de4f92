//! Running a sweep: every (sample, controller) of a shard, in parallel.

use super::cfg_err;
use super::kernel::{LaneKernel, LaneMath};
use super::lanes::{run_batch, BatchRun, LaneWidth};
use super::outcome::Outcome;
use super::params::ParamValue;
use super::runs::RunRow;
use super::shard::check_shard;
use super::spec::SweepSpec;
use super::summary::{outcome_from_rows, SweepOutcome};
use crate::controllers::{ControllerId, ControllerKind, Section, UserController};
use crate::error::{Error, Result};
use crate::limits;
use crate::progress::Progress;
use crate::runner::{run_checked, RunOptions};
use crate::scenario::{Checked, ScanCache, Scenario};
use crate::status::RunStatus;

/// Options of [`run_sweep`].
#[derive(Clone, Copy)]
pub struct SweepOptions<'a> {
    /// Worker threads (default: the available parallelism), bounded by [`sweep_threads`].
    pub jobs: Option<usize>,
    /// `(i, N)`: run only the samples with `index % N == i`.
    pub shard: Option<(usize, usize)>,
    /// Progress over this shard's runs, and cancellation (also polled inside each run).
    pub progress: &'a dyn Progress,
    /// Runs stepped at once per thread ([`LaneWidth::Four`] by default; the results are the same
    /// bit for bit with [`LaneWidth::One`]).
    pub lanes: LaneWidth,
    /// Accepted and without effect: both [`LaneMath`] names give the same bits.
    pub lane_math: LaneMath,
    /// The lane kernel (`None`, the default: the widest this CPU runs, [`LaneKernel::detect`]);
    /// every kernel gives the same bits, so this only changes the speed.
    pub kernel: Option<LaneKernel>,
    /// User controllers run on every sample after the spec's controllers, one run at a time
    /// (no lane form), each made by its factory for the sample's scenario.
    pub users: &'a [SweepUser],
}

/// A user controller of a sweep: its label and a factory that makes one for a sample's
/// scenario (called from the worker threads).
pub struct SweepUser {
    /// The label in runs.csv, the summaries and sweep.json.
    pub label: String,
    /// Makes the controller of one run.
    pub factory: UserFactory,
}

/// Makes a user controller for a sample's scenario (called from the worker threads).
pub type UserFactory = Box<dyn Fn(&Scenario) -> Box<dyn UserController> + Send + Sync>;

impl std::fmt::Debug for SweepUser {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SweepUser")
            .field("label", &self.label)
            .finish()
    }
}

impl Default for SweepOptions<'_> {
    fn default() -> Self {
        Self {
            jobs: None,
            shard: None,
            progress: &crate::progress::NoProgress,
            lanes: LaneWidth::default(),
            lane_math: LaneMath::default(),
            kernel: None,
            users: &[],
        }
    }
}

impl std::fmt::Debug for SweepOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SweepOptions")
            .field("jobs", &self.jobs)
            .field("shard", &self.shard)
            .field("lanes", &self.lanes)
            .field("lane_math", &self.lane_math)
            .field("kernel", &self.kernel)
            .finish_non_exhaustive()
    }
}

/// Passes on only the cancellation of the sweep's progress to one run.
struct CancelOnly<'a>(&'a dyn Progress);

impl Progress for CancelOnly<'_> {
    fn cancelled(&self) -> bool {
        self.0.cancelled()
    }
}

fn run_one(
    scn: &Scenario,
    checked: &Checked,
    controller: ControllerKind,
    progress: &dyn Progress,
) -> Result<Outcome> {
    let cancel = CancelOnly(progress);
    let res = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_checked(
            scn,
            checked,
            controller,
            RunOptions {
                keep_series: false,
                progress: &cancel,
            },
        )
    }));
    Ok(match res {
        Ok(Ok(r)) => Outcome::of(r.status, &r.metrics, r.message, r.requirements),
        Ok(Err(Error::Cancelled)) => return Err(Error::Cancelled),
        Ok(Err(e)) => Outcome::failed(RunStatus::Invalid, e.to_string()),
        Err(p) => panicked(p.as_ref()),
    })
}

/// The outcome of a run that panicked: status `panicked`, the panic's message.
fn panicked(p: &(dyn std::any::Any + Send)) -> Outcome {
    let msg = p
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "panic".into());
    Outcome::failed(RunStatus::Panicked, msg)
}

/// The validation of one sample's scenario, per controller.
struct Checks {
    /// The checks of everything but the failed controller sections.
    checked: Checked,
    /// Failed sections: (section, message).
    failed: Vec<(Section, String)>,
}

impl Checks {
    fn for_controller(&self, kind: ControllerKind) -> std::result::Result<&Checked, &str> {
        match self.failed.iter().find(|(s, _)| *s == kind.section()) {
            Some((_, msg)) => Err(msg),
            None => Ok(&self.checked),
        }
    }
}

/// [`Scenario::check`], but a rule broken inside `controllers.<section>` (e.g. a non-positive
/// gain) invalidates only the controllers that use that section: each section is validated on
/// its own ([`ControllersCfg::validate_section`](crate::scenario::ControllersCfg::validate_section)),
/// a failed one is replaced by its default, and the scenario is then checked as a whole. Any
/// other broken rule (e.g. Assumption 1) invalidates the whole sample. (The DNN + ISM rules,
/// e.g. its initial barrier condition, are checked when the controller is built, so they make
/// only that run `invalid`.)
fn check_per_controller(scn: &Scenario, cache: &ScanCache) -> Result<Checks> {
    // O(1) before the reference scan: a sample's duration / dt must be a whole number of steps
    // within the cap per run.
    crate::runner::check_steps(scn)?;
    let mut probe = scn.clone();
    let mut failed: Vec<(Section, String)> = Vec::new();
    for section in Section::ALL {
        if let Err(e) = probe.controllers.validate_section(section) {
            failed.push((section, e.to_string()));
            probe.controllers.reset_section(section);
        }
    }
    let checked = probe.check_with(cache)?;
    Ok(Checks { checked, failed })
}

/// A controller of a sweep: a built-in kind (in lanes where it can) or a user controller.
enum Sweeper<'a> {
    Builtin(ControllerKind),
    User(&'a SweepUser),
}

/// The outcomes of user controller `u` on the samples of one chunk, one run at a time: a
/// sample whose scenario is invalid is `invalid` (a rule of a built-in controller's section does
/// not concern it); a failed reset is `invalid` with its message; a panic is `panicked`.
fn user_outcomes(built: &[Built], u: &SweepUser, progress: &dyn Progress) -> Result<Vec<Outcome>> {
    built
        .iter()
        .map(|(_, _, b)| {
            let scn = match b {
                Ok((scn, _)) => scn,
                Err(e) => return Ok(Outcome::failed(RunStatus::Invalid, e.to_string())),
            };
            let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let id = ControllerId::user(&u.label)?;
                let mut ctl = (u.factory)(scn);
                ctl.reset(scn).map_err(|source| Error::UserController {
                    label: u.label.clone(),
                    source,
                })?;
                // The run's own steps are not the sweep's units: only its cancellation passes.
                let cancel = CancelOnly(progress);
                let opts = RunOptions {
                    keep_series: false,
                    progress: &cancel,
                };
                crate::runner::simulate(scn, id, crate::controllers::UserLaw(ctl), opts)
            }));
            match run {
                Ok(Ok(r)) => Ok(Outcome::of(r.status, &r.metrics, r.message, r.requirements)),
                Ok(Err(Error::Cancelled)) => Err(Error::Cancelled),
                Ok(Err(e)) => Ok(Outcome::failed(RunStatus::Invalid, e.to_string())),
                Err(p) => Ok(panicked(p.as_ref())),
            }
        })
        .collect()
}

/// A sample's index, parameters, and its scenario with its checks (or why it is invalid).
type Built = (usize, Vec<ParamValue>, Result<(Scenario, Checks)>);

/// The outcomes of controller `c` on the samples of one chunk, in their order: a batch of lanes
/// where `lanes` applies to `c` and the runs can share one, else one run at a time.
fn chunk_outcomes(
    built: &[Built],
    c: ControllerKind,
    lanes: LaneWidth,
    kernel: LaneKernel,
    progress: &dyn Progress,
) -> Result<Vec<Outcome>> {
    let mut outcomes: Vec<Option<Outcome>> = vec![None; built.len()];
    let mut runnable: Vec<(usize, BatchRun)> = Vec::with_capacity(built.len());
    for (j, (_, _, b)) in built.iter().enumerate() {
        match b {
            Ok((scn, checks)) => match checks.for_controller(c) {
                Ok(checked) => runnable.push((j, (scn, checked))),
                Err(msg) => {
                    outcomes[j] = Some(Outcome::failed(RunStatus::Invalid, msg.to_string()))
                }
            },
            Err(e) => outcomes[j] = Some(Outcome::failed(RunStatus::Invalid, e.to_string())),
        }
    }
    let runs: Vec<BatchRun> = runnable.iter().map(|(_, r)| *r).collect();
    let batched = match lanes == LaneWidth::Four && !runs.is_empty() {
        // A panic in a batch makes each of its runs `panicked`, as in a run of its own.
        true => std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_batch(c, &runs, kernel, progress).transpose()
        }))
        .unwrap_or_else(|p| Ok(Some(vec![panicked(p.as_ref()); runs.len()])))?,
        false => None,
    };
    match batched {
        Some(done) => {
            for ((j, (scn, _)), mut o) in runnable.iter().zip(done) {
                // The not-tracking rule of a scalar run, on the lane's metrics.
                (o.status, o.message) =
                    crate::runner::with_tracking_rule(o.status, &o.metrics, o.message, scn);
                outcomes[*j] = Some(o);
            }
        }
        None => {
            // One at a time, the runs of the chunk in parallel (as before chunks existed).
            use rayon::prelude::*;
            let done: Vec<Outcome> = runnable
                .par_iter()
                .map(|(_, (scn, checked))| {
                    if progress.cancelled() {
                        return Err(Error::Cancelled);
                    }
                    run_one(scn, checked, c, progress)
                })
                .collect::<Result<_>>()?;
            for ((j, _), o) in runnable.iter().zip(done) {
                outcomes[*j] = Some(o);
            }
        }
    }
    Ok(outcomes
        .into_iter()
        .map(|o| o.expect("every sample has an outcome"))
        .collect())
}

/// Whether the scenario at `values` passes the checks of a sweep's sample (Assumption 1 and
/// every other rule outside the controllers' sections): the error if not.
pub(crate) fn check_point(
    spec: &SweepSpec,
    values: &[ParamValue],
    cache: &ScanCache,
) -> Result<()> {
    let s = spec.scenario_with(values)?;
    check_per_controller(&s, cache).map(|_| ())
}

/// The outcomes of controller `c` on the scenarios of `points` (parameter values in
/// `spec.params` order), as a sweep's runs: the points in batches of lanes on the widest kernel,
/// the batches in parallel on the current rayon pool (the falsifier's evaluations).
pub(crate) fn evaluate_points(
    spec: &SweepSpec,
    c: ControllerKind,
    points: &[Vec<ParamValue>],
    cache: &ScanCache,
    progress: &dyn Progress,
) -> Result<Vec<Outcome>> {
    use rayon::prelude::*;
    let kernel = LaneKernel::detect();
    let lanes = LaneWidth::default();
    let done: Vec<Vec<Outcome>> = points
        .par_chunks(lanes.batch(kernel))
        .map(|chunk| {
            let built: Vec<Built> = chunk
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let b = spec
                        .scenario_with(p)
                        .and_then(|s| check_per_controller(&s, cache).map(|c| (s, c)));
                    (i, p.clone(), b)
                })
                .collect();
            chunk_outcomes(&built, c, lanes, kernel, progress)
        })
        .collect::<Result<_>>()?;
    Ok(done.into_iter().flatten().collect())
}

/// The worker threads [`run_sweep`] starts for shard `shard` of `spec` when `jobs` are asked
/// for (`None`: one per CPU): [`limits::worker_threads`] bounds them by the shard's runs and by
/// [`limits::MAX_JOBS_PER_CPU`] per CPU. A caller tells the user when the request was lowered
/// ([`limits::WorkerThreads::lowered`]; its `Display` says why). `jobs = 0` is refused.
pub fn sweep_threads(
    spec: &SweepSpec,
    shard: (usize, usize),
    jobs: Option<usize>,
) -> Result<limits::WorkerThreads> {
    let (i, n) = check_shard(shard)?;
    if jobs == Some(0) {
        return Err(cfg_err("jobs", "must be >= 1"));
    }
    let samples = spec.n_samples().saturating_sub(i).div_ceil(n);
    let runs = (samples as u64).saturating_mul(spec.controllers().len() as u64);
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    Ok(limits::worker_threads(jobs, runs, cpus))
}

/// Run the samples of a sweep (or of one shard) in parallel: one run per (sample, controller),
/// no time series kept. Fails with [`Error::Cancelled`] when `opts.progress` asks it to stop.
pub fn run_sweep(spec: &SweepSpec, opts: &SweepOptions) -> Result<SweepOutcome> {
    use rayon::prelude::*;
    let shard = check_shard(opts.shard.unwrap_or((0, 1)))?;
    let jobs = sweep_threads(spec, shard, opts.jobs)?.threads;
    spec.check_runs(shard)?;
    let kernel = match opts.kernel {
        Some(k) if !k.available() => {
            return Err(cfg_err(
                "kernel",
                format!("the `{}` lane kernel needs a CPU that has it", k.name()),
            ))
        }
        Some(k) => k,
        None => LaneKernel::detect(),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .stack_size(limits::WORKER_STACK_BYTES)
        .build()?;
    let samples: Vec<usize> = (shard.0..spec.n_samples()).step_by(shard.1).collect();
    let mut ids: Vec<ControllerId> = spec.controllers().iter().map(|k| (*k).into()).collect();
    for u in opts.users {
        let id = ControllerId::user(&u.label)?;
        if ids.contains(&id) {
            return Err(cfg_err("controllers", format!("`{id}` is named twice")));
        }
        ids.push(id);
    }
    let controllers: Vec<Sweeper> = spec
        .controllers()
        .iter()
        .map(|k| Sweeper::Builtin(*k))
        .chain(opts.users.iter().map(Sweeper::User))
        .collect();
    let progress = opts.progress;
    progress.start((samples.len() * controllers.len()) as u64, spec.name());
    let cache = ScanCache::default();
    let width = opts.lanes.batch(kernel);
    let rows: Result<Vec<Vec<RunRow>>> = pool.install(|| {
        samples
            .par_chunks(width)
            .map(|chunk| -> Result<Vec<RunRow>> {
                // Every sample of the chunk: its parameters, scenario and checks.
                let built: Vec<_> = chunk
                    .iter()
                    .map(|&i| {
                        let params = spec.sample_params(i);
                        let built = spec
                            .scenario_with(&params)
                            .and_then(|s| check_per_controller(&s, &cache).map(|c| (s, c)));
                        (i, params, built)
                    })
                    .collect();
                // Per controller, the outcome of every sample of the chunk.
                let by_controller: Vec<Vec<Outcome>> = controllers
                    .par_iter()
                    .map(|c| {
                        if progress.cancelled() {
                            return Err(Error::Cancelled);
                        }
                        let outcomes = match c {
                            Sweeper::Builtin(k) => {
                                chunk_outcomes(&built, *k, opts.lanes, kernel, progress)?
                            }
                            Sweeper::User(u) => user_outcomes(&built, u, progress)?,
                        };
                        progress.inc(outcomes.len() as u64);
                        Ok(outcomes)
                    })
                    .collect::<Result<_>>()?;
                let mut rows = Vec::with_capacity(built.len() * controllers.len());
                for (j, (i, params, _)) in built.iter().enumerate() {
                    for (k, c) in ids.iter().enumerate() {
                        let o = by_controller[k][j].clone();
                        rows.push(RunRow {
                            sample: *i,
                            controller: c.clone(),
                            params: params.clone(),
                            status: o.status,
                            metrics: o.metrics,
                            message: o.message,
                            requirements: o.requirements,
                        });
                    }
                }
                Ok(rows)
            })
            .collect()
    });
    progress.finish();
    let rows = rows?.into_iter().flatten().collect();
    let mut meta = spec.meta();
    meta.controllers = ids;
    Ok(outcome_from_rows(meta, shard, rows))
}
