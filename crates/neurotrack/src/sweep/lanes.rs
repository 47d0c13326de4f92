//! The runs of a sweep in batches of lanes ([`neurotrack_core::lanes`]): up to
//! [`LaneKernel::lanes`] scenarios of one controller stepped in lockstep on a [`LaneKernel`], each
//! lane the scalar run bit for bit.

use super::kernel::LaneKernel;
use super::outcome::Outcome;
use crate::controllers::ControllerKind;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::runner::{MetricsJson, RunGrid, MAX_BBOX_SAMPLES};
use crate::scenario::{Checked, Scenario};
use crate::status::RunStatus;
use neurotrack_core::controllers::DnnIsm;
use neurotrack_core::lanes::kernel::{BatchControllers, BatchEnd};
use neurotrack_core::lanes::{LaneOutcome, LaneRunner, MAX_LANES};
use neurotrack_core::SimConfig;

/// How many runs a sweep steps at once per thread.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LaneWidth {
    /// One run at a time (the scalar simulator).
    One,
    /// Runs of the same controller in lockstep, in lanes (four a batch, eight on the AVX-512
    /// kernel: [`LaneKernel::lanes`]); every built-in controller has a lane form, and runs that
    /// cannot share a batch run one at a time.
    /// The default: every lane is the scalar run bit for bit, so the results are the same as
    /// with [`LaneWidth::One`].
    #[default]
    Four,
}

impl LaneWidth {
    /// The number of runs `--lanes` names (`1` or `4`).
    pub const fn get(self) -> usize {
        match self {
            LaneWidth::One => 1,
            LaneWidth::Four => 4,
        }
    }

    /// The runs of one batch on `kernel`: 1, or the kernel's lanes.
    pub const fn batch(self, kernel: LaneKernel) -> usize {
        match self {
            LaneWidth::One => 1,
            LaneWidth::Four => kernel.lanes(),
        }
    }

    /// The width with `n` lanes: `1` or `4`, else a configuration error naming `field`.
    pub fn from_count(n: u64, field: &str) -> Result<Self> {
        match n {
            1 => Ok(LaneWidth::One),
            4 => Ok(LaneWidth::Four),
            _ => Err(Error::config(
                field,
                format!("must be 1 (one run at a time) or 4 (four runs in lockstep), not {n}"),
            )),
        }
    }
}

/// One run of a batch: its scenario, validated.
pub(super) type BatchRun<'a> = (&'a Scenario, &'a Checked);

/// Run `runs` (at most `kernel.lanes()`) of `kind` as one batch, a partial batch padded with copies of its last
/// run (whose results are dropped). `None` when they cannot share a batch (different references,
/// steps, windows or controller structure) or `kind` has no lane form (the one place that says
/// which controllers have one: every built-in one but `rpp` and `mpc`): the caller runs them one at a time. A run whose
/// controller cannot be built is `invalid`, as in a scalar run. Fails only when cancelled.
pub(super) fn run_batch(
    kind: ControllerKind,
    runs: &[BatchRun],
    kernel: LaneKernel,
    progress: &dyn Progress,
) -> Option<Result<Vec<Outcome>>> {
    use BatchControllers as B;
    let k = (kernel, progress);
    match kind {
        ControllerKind::C30 => batch(runs, k, |c| B::C30(c), |s, _| Ok(s.controllers.c30)),
        ControllerKind::Kanayama => batch(
            runs,
            k,
            |c| B::Kanayama(c),
            |s, _| Ok(s.controllers.kanayama),
        ),
        ControllerKind::SuperTwisting => batch(
            runs,
            k,
            |c| B::SuperTwisting(c),
            |s, _| Ok(s.controllers.super_twisting),
        ),
        ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => batch::<DnnIsm>(
            runs,
            k,
            |c| B::DnnIsm(c),
            |s, c| s.dnn_ism(kind, c).map(|(d, _)| d),
        ),
        ControllerKind::Fosm => batch(runs, k, |c| B::Fosm(c), |s, _| crate::controllers::fosm(s)),
        ControllerKind::ApproxLin => {
            batch(runs, k, |c| B::ApproxLin(c), crate::controllers::approx_lin)
        }
        // Their laws search the reference's path (rpp) or solve a QP (mpc) per lane: no lane
        // form.
        ControllerKind::Rpp | ControllerKind::Mpc => None,
    }
}

fn batch<C: Clone>(
    runs: &[BatchRun],
    (kernel, progress): (LaneKernel, &dyn Progress),
    wrap: impl Fn(&[C]) -> BatchControllers<'_>,
    build: impl Fn(&Scenario, &Checked) -> Result<C>,
) -> Option<Result<Vec<Outcome>>> {
    let (scn0, _) = runs.first()?;
    let shape = |s: &Scenario| {
        let g = RunGrid::of(s);
        (
            g.n_steps,
            s.dt.to_bits(),
            g.window_start.to_bits(),
            format!("{:?}", s.requirements),
        )
    };
    // The references compared bit for bit (`0.0 == -0.0` would let a lane run on another
    // lane's reference): through their `Debug` text, which keeps the sign of zero.
    let reference = |s: &Scenario| format!("{:?}", s.reference);
    let (r0, shape0) = (reference(scn0), shape(scn0));
    let same = runs.len() <= kernel.lanes()
        && runs
            .iter()
            .all(|(s, _)| reference(s) == r0 && shape(s) == shape0);
    if !same {
        return None;
    }
    let mut outcomes: Vec<Option<Outcome>> = vec![None; runs.len()];
    let mut lanes: Vec<(usize, C, SimConfig)> = Vec::with_capacity(kernel.lanes());
    for (j, (scn, checked)) in runs.iter().enumerate() {
        match build(scn, checked) {
            Ok(ctl) => lanes.push((j, ctl, scn.sim_config().expect("validated by check()"))),
            Err(e) => outcomes[j] = Some(Outcome::failed(RunStatus::Invalid, e.to_string())),
        }
    }
    if let Some(last) = lanes.last().cloned() {
        let live = lanes.len();
        while lanes.len() < kernel.lanes() {
            lanes.push(last.clone());
        }
        let ctls: Vec<C> = lanes.iter().map(|(_, c, _)| c.clone()).collect();
        let cfgs: Vec<SimConfig> = lanes.iter().map(|(_, _, c)| *c).collect();
        let scn = runs[0].0;
        let ended = match simulate(scn, wrap(&ctls), &cfgs, kernel, progress)? {
            Ok(o) => o,
            Err(e) => return Some(Err(e)),
        };
        for ((j, _, _), o) in lanes.iter().zip(ended).take(live) {
            outcomes[*j] = Some(lane_outcome(&o));
        }
    }
    Some(Ok(outcomes
        .into_iter()
        .map(|o| o.expect("every run has an outcome"))
        .collect()))
}

/// The closed loop of a batch of lanes, as `runner::simulate_into` runs one (the same step count,
/// metrics window and divergence rule), on `kernel`; `None` when the controllers or
/// configurations cannot share lanes.
fn simulate(
    scn: &Scenario,
    ctls: BatchControllers<'_>,
    cfgs: &[SimConfig],
    kernel: LaneKernel,
    progress: &dyn Progress,
) -> Option<Result<[LaneOutcome; MAX_LANES]>> {
    let RunGrid {
        n_steps,
        t_end,
        window_start,
    } = RunGrid::of(scn);
    let path = scn.path().expect("validated by check()");
    let bbox_step = (t_end / MAX_BBOX_SAMPLES).max(scn.dt);
    let bbox_diagonal = neurotrack_core::reference_bbox_diagonal(&path, t_end, bbox_step);
    let runner = LaneRunner {
        n_steps,
        window_start,
        bbox_diagonal,
        requirements: scn.requirements.to_core(),
    };
    let poll = |_| !progress.cancelled();
    let end =
        neurotrack_core::lanes::kernel::run_batch(kernel.isa(), ctls, cfgs, &path, runner, poll);
    match end {
        BatchEnd::Done(o) => Some(Ok(o)),
        BatchEnd::Incompatible => None,
        BatchEnd::Cancelled => Some(Err(Error::Cancelled)),
    }
}

/// A lane's end as a sweep row's status, metrics and message (as a scalar run's).
fn lane_outcome(o: &LaneOutcome) -> Outcome {
    let status = o.fault.as_ref().map_or(RunStatus::Ok, RunStatus::from);
    let message = o.fault.map(|f| f.to_string());
    Outcome::of(
        status,
        &MetricsJson::from(o.metrics),
        message,
        (&o.requirements).into(),
    )
}
