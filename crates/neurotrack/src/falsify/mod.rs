//! `neurotrack falsify`: the search for the disturbance (or any scalar of the scenario) inside a
//! box that gives a controller its smallest requirement margin, as S-TaLiRo and Breach do for
//! Simulink models. The falsify file ([`FalsifySpec`]) names the box; the search is
//! argmin's particle swarm; the outputs are `search.csv`, `falsify.json`, `worst.toml` (and
//! `worst_<controller>.toml` per controller), `report.html` and its figures.

mod report;
mod search;
mod spec;

pub use search::Evaluation;
pub use spec::{
    FalsifyCfg, FalsifyFile, FalsifySpec, MAX_FALSIFY_BUDGET, MAX_FALSIFY_PARAMS,
    MAX_FALSIFY_POPULATION,
};

use crate::controllers::ControllerKind;
use crate::error::Result;
use crate::output::{json_bytes, CancelToken, Command, OutputDir};
use crate::progress::Progress;
use crate::requirements::RequirementsJson;
use crate::scenario::{ScanCache, Scenario};
use serde::Serialize;
use std::path::Path;

/// Options of [`falsify`].
#[derive(Clone, Default)]
pub struct FalsifyOptions {
    /// Write into a folder that holds files not written by neurotrack (they are kept).
    pub force: bool,
    /// Stops the search and the write of the output set.
    pub cancel: Option<CancelToken>,
}

/// The search of one controller.
#[derive(Clone, Debug, Serialize)]
pub struct ControllerSearch {
    /// The controller.
    pub controller: ControllerKind,
    /// The runs made (`population x (iterations + 1)`, at most the budget).
    pub evaluations: usize,
    /// Whether some run broke a requirement.
    pub violated: bool,
    /// The index of the first run that broke one.
    pub first_violation: Option<usize>,
    /// The run with the smallest margin (the first among ties).
    pub worst: Option<Evaluation>,
    /// The smallest margin after each generation.
    pub progress: Vec<Option<f64>>,
    /// Every run, in order.
    #[serde(skip)]
    pub runs: Vec<Evaluation>,
}

/// The result of [`falsify`] (the content of `falsify.json`, with the runs of `search.csv`).
#[derive(Clone, Debug, Serialize)]
pub struct Falsification {
    /// The search's name.
    pub name: String,
    /// The parameter paths with their `[low, high]`.
    pub params: Vec<(String, [f64; 2])>,
    /// The requirements the margins are of.
    pub requirements: Vec<String>,
    /// Runs per controller asked for.
    pub budget: usize,
    /// Particles per generation.
    pub population: usize,
    /// The seed.
    pub seed: u64,
    /// The optimiser.
    pub optimiser: &'static str,
    /// The objective.
    pub objective: &'static str,
    /// One search per controller, in the file's order.
    pub controllers: Vec<ControllerSearch>,
    /// Whether any controller broke a requirement (the CLI's exit code 5).
    pub violated: bool,
}

const OPTIMISER: &str = "particle swarm (argmin 0.11 ParticleSwarm, default weights), over the box scaled to the unit cube";
const OBJECTIVE: &str =
    "the smallest requirement margin of a run (minimised); a run without margins counts as +inf";

struct Cancel<'a>(Option<&'a CancelToken>);

impl Progress for Cancel<'_> {
    fn cancelled(&self) -> bool {
        self.0.is_some_and(|c| c.is_cancelled())
    }
}

impl Falsification {
    /// The worst scenario of the search of `c` (its point in the box, `controller` set to `c`):
    /// `neurotrack run --config` on its TOML reproduces the margin bit for bit.
    pub fn worst_scenario(
        &self,
        spec: &FalsifySpec,
        c: ControllerKind,
    ) -> Result<Option<Scenario>> {
        let Some(w) = self
            .controllers
            .iter()
            .find(|s| s.controller == c)
            .and_then(|s| s.worst.as_ref())
        else {
            return Ok(None);
        };
        let mut scn = spec.sweep.scenario_with(&spec.values(&w.x))?;
        scn.controller = c;
        scn.name = format!("{}-worst-{c}", spec.file.name);
        scn.description = format!(
            "the smallest margin ({}) of `neurotrack falsify` `{}` for {c}",
            w.min_margin.map_or("none".into(), |m| format!("{m:e}")),
            spec.file.name
        );
        Ok(Some(scn))
    }

    /// The controller with the smallest margin overall (the first among ties).
    pub fn worst_controller(&self) -> Option<ControllerKind> {
        self.controllers
            .iter()
            .filter_map(|s| s.worst.as_ref().map(|w| (s.controller, w.objective())))
            .fold(
                None,
                |best: Option<(ControllerKind, f64)>, (c, m)| match best {
                    Some((_, b)) if b <= m => best,
                    _ => Some((c, m)),
                },
            )
            .map(|(c, _)| c)
    }
}

/// Search each controller of `spec` for its smallest margin and write the outputs into `dir` as
/// one set. Everything is checked (the box's corners too) before the folder is prepared.
pub fn falsify(spec: &FalsifySpec, dir: &Path, opts: &FalsifyOptions) -> Result<Falsification> {
    let out = OutputDir::prepare(dir, Command::Falsify, opts.force)?;
    let result = run_search(spec, opts.cancel.as_ref())?;
    let mut set = out.set();
    if let Some(c) = &opts.cancel {
        set.cancel_on(c.clone());
    }
    report::write(&mut set, spec, &result)?;
    set.commit()?;
    Ok(result)
}

/// The searches of every controller, without writing anything.
pub fn run_search(spec: &FalsifySpec, cancel: Option<&CancelToken>) -> Result<Falsification> {
    let cache = ScanCache::default();
    let progress = Cancel(cancel);
    let population = spec.file.falsify.population;
    let mut controllers = Vec::new();
    for &c in spec.controllers() {
        let runs = search::search(spec, c, &cache, &progress)?;
        let mut best = f64::INFINITY;
        let mut worst: Option<&Evaluation> = None;
        let mut progress_curve = Vec::new();
        for (k, e) in runs.iter().enumerate() {
            if worst.is_none() || e.objective() < best {
                best = e.objective();
                worst = Some(e);
            }
            if (k + 1) % population == 0 {
                progress_curve.push(best.is_finite().then_some(best));
            }
        }
        controllers.push(ControllerSearch {
            controller: c,
            evaluations: runs.len(),
            violated: runs.iter().any(|e| e.violated),
            first_violation: runs.iter().position(|e| e.violated),
            worst: worst.cloned(),
            progress: progress_curve,
            runs,
        });
    }
    Ok(Falsification {
        name: spec.file.name.clone(),
        params: spec.bounds.clone(),
        requirements: spec
            .sweep
            .requirements()
            .iter()
            .map(|r| r.name().to_string())
            .collect(),
        budget: spec.file.falsify.budget,
        population,
        seed: spec.file.falsify.seed,
        optimiser: OPTIMISER,
        objective: OBJECTIVE,
        violated: controllers.iter().any(|s| s.violated),
        controllers,
    })
}

/// The smallest margin of a Monte-Carlo sweep over the same box with the same budget and seed
/// (the random-sampling baseline), per controller in `spec`'s order, and whether a run broke a
/// requirement.
pub fn random_baseline(spec: &FalsifySpec) -> Result<Vec<(ControllerKind, Option<f64>, bool)>> {
    let o = crate::sweep::run_sweep(&spec.sweep, &Default::default())?;
    Ok(spec
        .controllers()
        .iter()
        .map(|c| {
            let mine: Vec<&RequirementsJson> = o
                .rows
                .iter()
                .filter(|r| r.controller == *c)
                .map(|r| &r.requirements)
                .collect();
            let m = mine
                .iter()
                .filter_map(|q| q.min_margin())
                .fold(f64::INFINITY, f64::min);
            let violated = mine.iter().any(|q| !q.is_empty() && !q.all_satisfied());
            (*c, m.is_finite().then_some(m), violated)
        })
        .collect())
}

/// `falsify.json`'s bytes.
pub(crate) fn falsify_json(f: &Falsification) -> Vec<u8> {
    json_bytes(f)
}
