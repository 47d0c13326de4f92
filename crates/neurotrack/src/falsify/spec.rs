//! The falsify file and the loaded, checked search ([`FalsifySpec`]).

use crate::controllers::ControllerKind;
use crate::error::{Error, Result};
use crate::scenario::ScanCache;
use crate::sweep::{MonteCarloFile, ParamValue, SweepFile, SweepSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The most parameters a search varies (every corner of the box is checked: `2^10` scenarios).
pub const MAX_FALSIFY_PARAMS: usize = 10;
/// The largest budget of runs per controller.
pub const MAX_FALSIFY_BUDGET: usize = 100_000;
/// The largest population (particles) of the search.
pub const MAX_FALSIFY_POPULATION: usize = 1024;

/// A falsify file as written (TOML, unknown keys rejected): a sweep file's `name`, `base` or
/// `scenario`, `controllers`, `duration`, `robot` and `[requirements]`, and a `[falsify]` table
/// instead of `[grid]` / `[monte_carlo]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FalsifyFile {
    /// The search's name (reported in outputs).
    pub name: String,
    /// One-line description.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Base scenario: a preset name (exclusive with `scenario`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Base scenario: a scenario file, relative to the falsify file (exclusive with `base`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// Base scenario written out, a `[base_scenario]` table (as in a sweep file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_scenario: Option<toml::Table>,
    /// The controllers searched, each with its own budget, in output order.
    pub controllers: Vec<String>,
    /// Override of the scenario's duration, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// A robot preset under the base scenario's robot (as in a sweep file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// `[requirements]`: replaces the base scenario's; the search minimises the smallest margin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub requirements: Option<toml::Table>,
    /// The search.
    pub falsify: FalsifyCfg,
}

/// The `[falsify]` table.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FalsifyCfg {
    /// Runs per controller, at least two generations of the population.
    pub budget: usize,
    /// Seed of the search (and of the random-sampling baseline).
    #[serde(default)]
    pub seed: u64,
    /// Particles of the swarm, evaluated together as one generation (default 8: one batch of
    /// AVX-512 lanes, two of AVX2).
    #[serde(default = "default_population")]
    pub population: usize,
    /// Parameter path (sweep syntax) -> `[low, high]`.
    pub params: BTreeMap<String, [f64; 2]>,
}

fn default_population() -> usize {
    8
}

/// A loaded and checked falsify file: the box, the population and the sweep that evaluates its
/// points (its Monte-Carlo design, uniform over the box with the budget as samples, is the
/// random-sampling baseline).
#[derive(Clone, Debug)]
pub struct FalsifySpec {
    /// The file as written.
    pub file: FalsifyFile,
    /// The parameter paths, sorted, with their `[low, high]`.
    pub bounds: Vec<(String, [f64; 2])>,
    /// The generations after the first: `budget / population - 1`.
    pub iterations: u64,
    /// The sweep whose samples the searched points are.
    pub sweep: SweepSpec,
    controllers: Vec<ControllerKind>,
}

fn cfg_err(field: impl Into<String>, rule: impl Into<String>) -> Error {
    Error::config(field, rule)
}

impl FalsifySpec {
    /// Load a falsify file (`scenario` paths are relative to its folder).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = crate::limits::read_input_text(
            path,
            crate::limits::MAX_CONFIG_BYTES,
            "a falsify file",
        )?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let file: FalsifyFile =
            toml::from_str(&text).map_err(|e| Error::parse(path.display().to_string(), e))?;
        Self::from_falsify_file(file, dir)
    }

    /// Parse falsify TOML text (`scenario` paths relative to `base_dir`).
    pub fn from_toml_str(text: &str, base_dir: &Path) -> Result<Self> {
        let file: FalsifyFile = toml::from_str(text).map_err(|e| Error::parse("falsify", e))?;
        Self::from_falsify_file(file, base_dir)
    }

    /// Check a parsed falsify file: its box, budget and population, and every corner of the box
    /// against the scenario's rules (Assumption 1 among them), before any run.
    pub fn from_falsify_file(file: FalsifyFile, base_dir: &Path) -> Result<Self> {
        let f = &file.falsify;
        if f.params.is_empty() {
            return Err(cfg_err(
                "falsify.params",
                "must give at least one parameter path with its [low, high]",
            ));
        }
        if f.params.len() > MAX_FALSIFY_PARAMS {
            return Err(cfg_err(
                "falsify.params",
                format!(
                    "at most {MAX_FALSIFY_PARAMS} parameters (every corner of the box is checked), not {}",
                    f.params.len()
                ),
            ));
        }
        for (path, [lo, hi]) in &f.params {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(cfg_err(
                    format!("falsify.params.\"{path}\""),
                    format!("must be [low, high] with finite low < high, not [{lo}, {hi}]"),
                ));
            }
        }
        if !(1..=MAX_FALSIFY_POPULATION).contains(&f.population) {
            return Err(cfg_err(
                "falsify.population",
                format!("must be in [1, {MAX_FALSIFY_POPULATION}]"),
            ));
        }
        if f.budget > MAX_FALSIFY_BUDGET {
            return Err(cfg_err(
                "falsify.budget",
                format!("must be <= {MAX_FALSIFY_BUDGET} runs per controller"),
            ));
        }
        if f.budget < 2 * f.population {
            return Err(cfg_err(
                "falsify.budget",
                format!(
                    "must be >= 2 x population = {} (two generations of the swarm)",
                    2 * f.population
                ),
            ));
        }
        let iterations = (f.budget / f.population - 1) as u64;
        let bounds: Vec<(String, [f64; 2])> =
            f.params.iter().map(|(p, b)| (p.clone(), *b)).collect();
        // The points are the samples of a Monte-Carlo sweep over the box: the sweep's machinery
        // (paths, base, duration, robot, requirements, lanes) evaluates them, and its design is
        // the random-sampling baseline.
        let params = bounds
            .iter()
            .map(|(p, [lo, hi])| {
                let mut t = toml::Table::new();
                t.insert(
                    "uniform".into(),
                    toml::Value::Array(vec![toml::Value::Float(*lo), toml::Value::Float(*hi)]),
                );
                (p.clone(), toml::Value::Table(t))
            })
            .collect();
        let sweep_file = SweepFile {
            name: file.name.clone(),
            description: file.description.clone(),
            base: file.base.clone(),
            scenario: file.scenario.clone(),
            base_scenario: file.base_scenario.clone(),
            controllers: file.controllers.clone(),
            duration: file.duration,
            robot: file.robot.clone(),
            requirements: file.requirements.clone(),
            grid: None,
            monte_carlo: Some(MonteCarloFile {
                samples: f.budget,
                seed: f.seed,
                params,
            }),
        };
        let sweep = SweepSpec::from_sweep_file(sweep_file, base_dir)?;
        let controllers = sweep.controllers().to_vec();
        let spec = FalsifySpec {
            file,
            bounds,
            iterations,
            sweep,
            controllers,
        };
        if spec.sweep.requirements().is_empty() {
            return Err(cfg_err(
                "requirements",
                "nothing to falsify: give a [requirements] table (here or in the base scenario)",
            ));
        }
        spec.check_corners()?;
        Ok(spec)
    }

    /// The controllers searched, in output order.
    pub fn controllers(&self) -> &[ControllerKind] {
        &self.controllers
    }

    /// The parameter values of a point of the box (`x` in `[low, high]` per path).
    pub fn values(&self, x: &[f64]) -> Vec<ParamValue> {
        x.iter().map(|v| ParamValue::Float(*v)).collect()
    }

    /// Every corner of the box must be a valid scenario: a bound that breaks Assumption 1 (or
    /// any other rule outside the controllers' sections) is refused before the search.
    fn check_corners(&self) -> Result<()> {
        let d = self.bounds.len();
        let cache = ScanCache::default();
        for mask in 0u32..(1 << d) {
            let x: Vec<f64> = self
                .bounds
                .iter()
                .enumerate()
                .map(|(k, (_, [lo, hi]))| if mask & (1 << k) != 0 { *hi } else { *lo })
                .collect();
            if let Err(e) = crate::sweep::check_point(&self.sweep, &self.values(&x), &cache) {
                let corner: Vec<String> = self
                    .bounds
                    .iter()
                    .zip(&x)
                    .map(|((p, _), v)| format!("{p} = {v}"))
                    .collect();
                let why = match e {
                    Error::Config { field, rule } => format!("`{field}`: {rule}"),
                    e => e.to_string(),
                };
                return Err(cfg_err(
                    "falsify.params",
                    format!(
                        "the box must hold only valid scenarios, but its corner ({}) is refused: {why}",
                        corner.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }
}
