//! The sweep file and the loaded, checked sweep ([`SweepSpec`]).

use super::cfg_err;
use super::meta::{SweepMeta, SWEEP_JSON_FORMAT};
use super::params::{short_path, Distribution, ParamValue};
use crate::controllers::ControllerKind;
use crate::error::{Error, Result};
use crate::scenario::paths::{check_path, set_path};
use crate::scenario::Scenario;
use neurotrack_core::Requirement;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// A sweep file as written (TOML, unknown keys rejected).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Sweep name (reported in outputs).
    pub name: String,
    /// One-line description.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Base scenario: a preset name (exclusive with `scenario` and `base_scenario`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Base scenario: a scenario file, relative to the sweep file (exclusive with `base` and
    /// `base_scenario`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// Base scenario: a scenario written out in the sweep file, a `[base_scenario]` table with the
    /// keys of a scenario file (`base = "preset"` among them; exclusive with `base` and
    /// `scenario`). Python's `SweepSpec.grid` and `SweepSpec.monte_carlo` write it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_scenario: Option<toml::Table>,
    /// Controllers run on every sample, in output order.
    pub controllers: Vec<String>,
    /// Override of the scenario's duration, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// A robot preset put under the base scenario's robot (as `run --robot`): `robot = "NAME"`,
    /// or the `preset` of the base's `[robot]` table, whose own fields still win.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// `[requirements]`: replaces the base scenario's requirements (see the scenario's
    /// `[requirements]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub requirements: Option<toml::Table>,
    /// Grid: parameter path -> list of values (cartesian product).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<BTreeMap<String, Vec<toml::Value>>>,
    /// Monte-Carlo draws.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<MonteCarloFile>,
}

/// The `[monte_carlo]` table.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloFile {
    /// Number of samples (> 0).
    pub samples: usize,
    /// Seed of the sample streams.
    #[serde(default)]
    pub seed: u64,
    /// Parameter path -> distribution (`{ uniform = [lo, hi] }`, `{ normal = [mean, std] }`,
    /// `{ choice = [v, ...] }`).
    pub params: BTreeMap<String, toml::Value>,
}

/// How the samples are made.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepDesign {
    /// Cartesian product; `values[k]` are the values of the `k`-th (sorted) path.
    Grid {
        /// Values per path.
        values: Vec<Vec<ParamValue>>,
    },
    /// Monte-Carlo draws; `dists[k]` is the distribution of the `k`-th (sorted) path.
    MonteCarlo {
        /// Number of samples.
        samples: usize,
        /// Seed.
        seed: u64,
        /// Distribution per path.
        dists: Vec<Distribution>,
    },
}

/// A loaded and checked sweep: the file, its base scenario table and its samples.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// The file as written.
    pub file: SweepFile,
    /// The parameter paths, sorted (the order of the `runs.csv` columns and of the draws).
    pub params: Vec<String>,
    /// How the samples are made.
    pub design: SweepDesign,
    /// The base scenario's resolved TOML table, with the `duration` override applied.
    pub base_table: toml::Table,
    controllers: Vec<ControllerKind>,
    /// The requirements whose margins the runs report: the base scenario's, and those a
    /// parameter path sets.
    requirements: Vec<Requirement>,
    what: String,
}

impl SweepSpec {
    /// Load a sweep file (`scenario` paths are relative to its folder).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text =
            crate::limits::read_input_text(path, crate::limits::MAX_CONFIG_BYTES, "a sweep file")?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Self::from_toml_str_named(&text, dir, &path.display().to_string())
    }

    /// Load a sweep file with its `robot` set to `robot` when given (`sweep --robot NAME`).
    pub fn from_file_with_robot(path: &Path, robot: Option<&str>) -> Result<Self> {
        let text =
            crate::limits::read_input_text(path, crate::limits::MAX_CONFIG_BYTES, "a sweep file")?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let what = path.display().to_string();
        let mut file: SweepFile = toml::from_str(&text).map_err(|e| Error::parse(&what, e))?;
        if let Some(name) = robot {
            file.robot = Some(name.to_string());
        }
        Self::from_sweep_file(file, dir)
    }

    /// Parse a sweep from TOML text; `base_dir` resolves a relative `scenario` path.
    pub fn from_toml_str(text: &str, base_dir: &Path) -> Result<Self> {
        Self::from_toml_str_named(text, base_dir, "sweep")
    }

    fn from_toml_str_named(text: &str, base_dir: &Path, what: &str) -> Result<Self> {
        let file: SweepFile = toml::from_str(text).map_err(|e| Error::parse(what, e))?;
        Self::from_sweep_file(file, base_dir)
    }

    /// Check a parsed sweep file and resolve its base scenario.
    pub fn from_sweep_file(file: SweepFile, base_dir: &Path) -> Result<Self> {
        // The name makes the default output folder `out/<name>`: never a path.
        crate::output::validate_name("name", &file.name)?;
        // Every parameter path within the caps on its length and components, before the base
        // scenario is read and before any path is tried on it.
        let paths = [
            (
                "grid",
                file.grid.as_ref().map(|g| g.keys().collect::<Vec<_>>()),
            ),
            (
                "monte_carlo.params",
                file.monte_carlo.as_ref().map(|m| m.params.keys().collect()),
            ),
        ];
        for (section, keys) in paths {
            for path in keys.into_iter().flatten() {
                check_path(path)
                    .map_err(|m| cfg_err(format!("{section}.\"{}\"", short_path(path)), m))?;
            }
        }
        let (text, what): (String, String) = match (&file.base, &file.scenario, &file.base_scenario) {
            (Some(b), None, None) => (crate::scenario::preset_text(b)?.to_string(), b.clone()),
            (None, None, Some(t)) => (
                toml::to_string(t).map_err(|e| cfg_err("base_scenario", e.to_string()))?,
                "base_scenario".to_string(),
            ),
            (None, Some(s), None) => {
                let p = base_dir.join(s);
                let t = crate::limits::read_input_text(
                    &p,
                    crate::limits::MAX_CONFIG_BYTES,
                    "a scenario file",
                )?;
                (t, p.display().to_string())
            }
            _ => {
                return Err(cfg_err(
                    "base/scenario",
                    "give exactly one of `base` (a preset), `scenario` (a file) or `[base_scenario]` (a scenario table)",
                ))
            }
        };
        let mut base_table = Scenario::resolved_table(&text, &what)?;
        if let Some(d) = file.duration {
            if !(d > 0.0 && d.is_finite()) {
                return Err(cfg_err("duration", "must be a finite number > 0"));
            }
            base_table.insert("duration".into(), toml::Value::Float(d));
        }
        if let Some(name) = &file.robot {
            match base_table.get_mut("robot") {
                Some(toml::Value::Table(t)) => {
                    t.insert("preset".into(), toml::Value::String(name.clone()));
                }
                _ => {
                    base_table.insert("robot".into(), toml::Value::String(name.clone()));
                }
            }
        }
        if let Some(r) = &file.requirements {
            base_table.insert("requirements".into(), toml::Value::Table(r.clone()));
        }
        let base = Scenario::from_table(base_table.clone(), &what)?;
        // A robot preset's name is resolved now (an unknown one is refused before any sample).
        base.robot_cfg()?;
        // O(1): a base whose duration / dt is not a whole number of steps, or too many steps per
        // run, is refused before any sample is made.
        crate::runner::check_steps(&base)?;
        if file.controllers.is_empty() {
            return Err(cfg_err("controllers", "must name at least one controller"));
        }
        let mut seen = BTreeSet::new();
        let mut controllers = Vec::new();
        for c in &file.controllers {
            let kind = c.parse::<ControllerKind>().map_err(|e| match e {
                Error::Config { rule, .. } => cfg_err("controllers", rule),
                e => e,
            })?;
            if !seen.insert(kind) {
                return Err(cfg_err("controllers", format!("`{c}` is named twice")));
            }
            controllers.push(kind);
        }
        let (params, design, probes, section) = match (&file.grid, &file.monte_carlo) {
            (Some(g), None) => {
                if g.is_empty() {
                    return Err(cfg_err("grid", "must list at least one parameter path"));
                }
                let mut values = Vec::new();
                for (path, list) in g {
                    let field = format!("grid.\"{path}\"");
                    if list.is_empty() {
                        return Err(cfg_err(field, "must list at least one value"));
                    }
                    let v: Option<Vec<ParamValue>> =
                        list.iter().map(ParamValue::from_toml).collect();
                    let v = v.ok_or_else(|| {
                        cfg_err(&field, "values must be finite numbers (integer or float)")
                    })?;
                    values.push(v);
                }
                let params: Vec<String> = g.keys().cloned().collect();
                let probes = values.clone();
                (params, SweepDesign::Grid { values }, probes, "grid")
            }
            (None, Some(mc)) => {
                if mc.samples == 0 {
                    return Err(cfg_err("monte_carlo.samples", "must be > 0"));
                }
                if mc.params.is_empty() {
                    return Err(cfg_err(
                        "monte_carlo.params",
                        "must give at least one parameter path",
                    ));
                }
                let mut dists = Vec::new();
                for (path, v) in &mc.params {
                    dists.push(Distribution::parse(
                        &format!("monte_carlo.params.\"{path}\""),
                        v,
                    )?);
                }
                let params: Vec<String> = mc.params.keys().cloned().collect();
                let probes = dists.iter().map(Distribution::probes).collect();
                let design = SweepDesign::MonteCarlo {
                    samples: mc.samples,
                    seed: mc.seed,
                    dists,
                };
                (params, design, probes, "monte_carlo.params")
            }
            _ => {
                return Err(cfg_err(
                    "grid/monte_carlo",
                    "give exactly one of a [grid] table or a [monte_carlo] table",
                ))
            }
        };
        // Checked counts: the samples (a grid's product of axis sizes) times the controllers
        // must fit a 64-bit count (and an index); the cap per process is checked per shard by
        // [`SweepSpec::check_runs`].
        let n_samples = match &design {
            SweepDesign::Grid { values } => {
                let sizes: Vec<u64> = values.iter().map(|v| v.len() as u64).collect();
                crate::limits::checked_product("grid", &sizes)?
            }
            SweepDesign::MonteCarlo { samples, .. } => *samples as u64,
        };
        let field = if file.grid.is_some() {
            "grid"
        } else {
            "monte_carlo.samples"
        };
        let runs = crate::limits::run_count(field, n_samples, controllers.len() as u64)?;
        if usize::try_from(runs).is_err() {
            return Err(cfg_err(field, format!("{runs} runs do not fit an index")));
        }
        let requirements = Requirement::ALL
            .into_iter()
            .filter(|r| {
                let prefix = format!("requirements.{}", r.name());
                base.requirements.to_core().has(*r)
                    || params
                        .iter()
                        .any(|p| p == &prefix || p.starts_with(&format!("{prefix}.")))
            })
            .collect();
        let spec = SweepSpec {
            file,
            params,
            design,
            base_table,
            controllers,
            requirements,
            what,
        };
        spec.probe(&probes, section)?;
        Ok(spec)
    }

    /// Try every path with representative values on the base scenario: structural problems
    /// (missing array entries, unknown keys, wrong types) are configuration errors of the sweep.
    fn probe(&self, probes: &[Vec<ParamValue>], section: &str) -> Result<()> {
        let first: Vec<ParamValue> = probes.iter().map(|p| p[0]).collect();
        for (k, path) in self.params.iter().enumerate() {
            for v in &probes[k] {
                let mut vals = first.clone();
                vals[k] = *v;
                let table = self
                    .table_for(&vals)
                    .map_err(|(p, m)| cfg_err(format!("{section}.\"{p}\""), m))?;
                Scenario::from_table(table, &self.what).map_err(|e| {
                    cfg_err(
                        format!("{section}.\"{path}\""),
                        format!("setting it to {v} does not give a scenario: {e}"),
                    )
                })?;
            }
        }
        Ok(())
    }

    fn table_for(
        &self,
        values: &[ParamValue],
    ) -> std::result::Result<toml::Table, (String, String)> {
        let mut t = self.base_table.clone();
        for (path, v) in self.params.iter().zip(values) {
            set_path(&mut t, path, v.to_toml()).map_err(|m| (path.clone(), m))?;
        }
        Ok(t)
    }

    /// The runs shard `(i, n)` holds (`samples with index % n == i` times the controllers),
    /// checked against [`crate::limits::MAX_RUNS_PER_PROCESS`]: refused above it (naming the
    /// cap, the memory estimate and `--shard`), a warning above
    /// [`crate::limits::WARN_RUNS_PER_PROCESS`].
    pub fn check_runs(&self, shard: (usize, usize)) -> Result<Option<crate::limits::ManyRuns>> {
        let (i, n) = shard;
        let total = self.n_samples() as u64;
        let in_shard = if n == 0 || i as u64 >= total {
            0
        } else {
            (total - i as u64).div_ceil(n as u64)
        };
        let field = match self.design {
            SweepDesign::Grid { .. } => "grid",
            SweepDesign::MonteCarlo { .. } => "monte_carlo.samples",
        };
        let runs = crate::limits::run_count(field, in_shard, self.controllers.len() as u64)?;
        Ok(crate::limits::check_runs_per_process(field, runs)?)
    }

    /// The sweep's name.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The controllers, in output order.
    pub fn controllers(&self) -> &[ControllerKind] {
        &self.controllers
    }

    /// The requirements whose margins the runs report (the columns of runs.csv).
    pub fn requirements(&self) -> &[Requirement] {
        &self.requirements
    }

    /// `grid` or `monte_carlo`.
    pub fn kind(&self) -> &'static str {
        match self.design {
            SweepDesign::Grid { .. } => "grid",
            SweepDesign::MonteCarlo { .. } => "monte_carlo",
        }
    }

    /// Number of samples (grid points or draws).
    pub fn n_samples(&self) -> usize {
        match &self.design {
            SweepDesign::Grid { values } => values.iter().map(Vec::len).product(),
            SweepDesign::MonteCarlo { samples, .. } => *samples,
        }
    }

    /// The parameter values of sample `i`, in [`Self::params`] order.
    pub fn sample_params(&self, i: usize) -> Vec<ParamValue> {
        match &self.design {
            SweepDesign::Grid { values } => {
                let mut rest = i;
                let mut out = vec![ParamValue::Int(0); values.len()];
                for (k, v) in values.iter().enumerate().rev() {
                    out[k] = v[rest % v.len()];
                    rest /= v.len();
                }
                out
            }
            SweepDesign::MonteCarlo { seed, dists, .. } => {
                use rand::SeedableRng;
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(*seed);
                rng.set_stream(i as u64);
                dists.iter().map(|d| d.draw(&mut rng)).collect()
            }
        }
    }

    /// The scenario of sample `i` (not yet checked), e.g. to re-run a worst case alone.
    pub fn scenario_for(&self, i: usize) -> Result<Scenario> {
        self.scenario_with(&self.sample_params(i))
    }

    /// The scenario with the given parameter values (in [`Self::params`] order).
    pub fn scenario_with(&self, values: &[ParamValue]) -> Result<Scenario> {
        let table = self.table_for(values).map_err(|(p, m)| cfg_err(p, m))?;
        let mut scn = Scenario::from_table(table, &self.what)?;
        scn.name = format!("{}:{}", self.file.name, scn.name);
        Ok(scn)
    }

    /// The metadata written to `sweep.json` (without shard information).
    pub fn meta(&self) -> SweepMeta {
        SweepMeta {
            format: SWEEP_JSON_FORMAT,
            name: self.file.name.clone(),
            kind: self.kind().to_string(),
            samples_total: self.n_samples(),
            controllers: self.controllers.iter().map(|k| (*k).into()).collect(),
            params: self.params.clone(),
            requirements: self.requirements.iter().map(|r| r.name().into()).collect(),
            definition: serde_json::to_value(&self.file).expect("serialisable"),
            base_scenario: serde_json::to_value(&self.base_table).expect("serialisable"),
            lanes: None,
        }
    }
}
