//! The search for the smallest margin: argmin's particle swarm (Kennedy & Eberhart 1995, with
//! argmin's default inertia `1 / (2 ln 2)` and pulls `1/2 + ln 2`) over the box scaled to the unit
//! cube, each generation evaluated as one batch of runs (in lanes, the batches in parallel).

use super::spec::FalsifySpec;
use crate::controllers::ControllerKind;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::requirements::RequirementsJson;
use crate::scenario::ScanCache;
use crate::status::RunStatus;
use argmin::core::{CostFunction, Executor, SyncAlias};
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use serde::Serialize;
use std::sync::Mutex;

/// One run of the search.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Evaluation {
    /// Its index in the controller's search, from 0.
    pub index: usize,
    /// The swarm's generation (0: the initial population).
    pub generation: usize,
    /// The point: one value per parameter path, in the box.
    pub x: Vec<f64>,
    /// The run's status.
    pub status: RunStatus,
    /// The smallest margin over the requirements (`None`: the run has no margin, e.g. invalid).
    pub min_margin: Option<f64>,
    /// Some requirement does not hold.
    pub violated: bool,
    /// The margins.
    pub requirements: RequirementsJson,
    /// Diagnosis when the status is not ok.
    pub message: Option<String>,
}

impl Evaluation {
    /// The search's objective: the smallest margin, `+inf` without one (not a counterexample).
    pub fn objective(&self) -> f64 {
        self.min_margin.unwrap_or(f64::INFINITY)
    }
}

/// The objective over the unit cube, recording every evaluation.
struct Objective<'a> {
    spec: &'a FalsifySpec,
    kind: ControllerKind,
    cache: &'a ScanCache,
    progress: &'a dyn Progress,
    evals: &'a Mutex<Vec<Evaluation>>,
}

impl Objective<'_> {
    /// The point of the box at `u` in the unit cube.
    fn point(&self, u: &[f64]) -> Vec<f64> {
        self.spec
            .bounds
            .iter()
            .zip(u)
            .map(|((_, [lo, hi]), u)| (lo + u * (hi - lo)).clamp(*lo, *hi))
            .collect()
    }

    fn evaluate(&self, us: &[&Vec<f64>]) -> Result<Vec<f64>> {
        if self.progress.cancelled() {
            return Err(Error::Cancelled);
        }
        let xs: Vec<Vec<f64>> = us.iter().map(|u| self.point(u)).collect();
        let points: Vec<_> = xs.iter().map(|x| self.spec.values(x)).collect();
        let outcomes = crate::sweep::evaluate_points(
            &self.spec.sweep,
            self.kind,
            &points,
            self.cache,
            self.progress,
        )?;
        let mut evals = self.evals.lock().unwrap_or_else(|p| p.into_inner());
        let generation = evals.len() / self.spec.file.falsify.population;
        let mut costs = Vec::with_capacity(xs.len());
        for (x, o) in xs.into_iter().zip(outcomes) {
            let e = Evaluation {
                index: evals.len(),
                generation,
                x,
                status: o.status,
                min_margin: o.requirements.min_margin(),
                violated: !o.requirements.is_empty() && !o.requirements.all_satisfied(),
                requirements: o.requirements,
                message: o.message,
            };
            costs.push(e.objective());
            evals.push(e);
        }
        self.progress.inc(costs.len() as u64);
        Ok(costs)
    }
}

/// Carries the application's error (a cancellation) through argmin's error type.
#[derive(Debug)]
struct Stop(Error);

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for Stop {}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.bulk_cost(std::slice::from_ref(u))?[0])
    }

    /// A generation at once: its runs in lanes, the batches in parallel.
    fn bulk_cost<P>(&self, params: &[P]) -> std::result::Result<Vec<f64>, argmin::core::Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + SyncAlias,
        f64: argmin::core::SendAlias,
        Self: SyncAlias,
    {
        let us: Vec<&Vec<f64>> = params.iter().map(|p| p.borrow()).collect();
        self.evaluate(&us).map_err(|e| Stop(e).into())
    }
}

/// Search the box for the run of `kind` with the smallest margin: `population` particles over
/// `iterations + 1` generations, seeded by the file's seed. Every evaluation, in order.
pub(crate) fn search(
    spec: &FalsifySpec,
    kind: ControllerKind,
    cache: &ScanCache,
    progress: &dyn Progress,
) -> Result<Vec<Evaluation>> {
    let d = spec.bounds.len();
    let f = &spec.file.falsify;
    let evals = Mutex::new(Vec::with_capacity(f.budget));
    let objective = Objective {
        spec,
        kind,
        cache,
        progress,
        evals: &evals,
    };
    let rng = rand_chacha::ChaCha8Rng::seed_from_u64(f.seed);
    let solver =
        ParticleSwarm::new((vec![0.0; d], vec![1.0; d]), f.population).with_rng_generator(rng);
    let iterations = spec.iterations;
    let run = Executor::new(objective, solver)
        .configure(|s| s.max_iters(iterations))
        .run();
    if let Err(e) = run {
        return Err(match e.downcast::<Stop>() {
            Ok(Stop(inner)) => inner,
            Err(e) => Error::config("falsify", format!("the search failed: {e}")),
        });
    }
    Ok(evals.into_inner().unwrap_or_else(|p| p.into_inner()))
}
