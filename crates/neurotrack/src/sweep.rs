//! Parameter sweeps: a grid or Monte-Carlo draws over a base scenario, run in parallel, sharded
//! for clusters and merged back.
//!
//! # Sweep files
//!
//! ```toml
//! name = "paper-mc"
//! base = "paper"            # a preset; OR: scenario = "path/to/scenario.toml" (relative to this file)
//! controllers = ["dnn-ism", "c30"]
//! duration = 20.0           # optional override of the scenario's duration
//! # EITHER a grid (cartesian product of the lists) ...
//! [grid]
//! "disturbance.d1.sines.0.amp" = [0.1, 0.3, 0.5]
//! # ... OR Monte-Carlo draws
//! # [monte_carlo]
//! # samples = 1000
//! # seed = 7
//! # [monte_carlo.params]
//! # "initial_pose.x" = { normal = [1.01, 0.05] }
//! # "initial_pose.theta" = { uniform = [1.2, 1.8] }
//! # "controllers.dnn_ism.dnn.w_init_seed" = { choice = [1, 2, 3] }
//! ```
//!
//! A parameter path is a dotted path into the scenario's resolved TOML table (`base` merged in);
//! numeric components index arrays (`disturbance.d1.sines.0.amp`). Setting a value replaces it;
//! missing table keys are created, array indices out of range are an error. Every path is tried
//! on the base scenario when the sweep file is loaded, so a misspelt path is a configuration
//! error, not a thousand failed runs.
//!
//! # Samples
//!
//! Samples are numbered `0..n`. A grid's samples run through the cartesian product of the lists,
//! paths in sorted order, the last path varying fastest. A Monte-Carlo sample `i` draws its values
//! from its own ChaCha8 stream: seed `seed`, stream `i` ([`rand_chacha::ChaCha8Rng::set_stream`]),
//! one draw per parameter in sorted path order; so results depend neither on the thread count nor
//! on the shard split. Sample `i` runs every controller of the sweep; a sample whose scenario is
//! invalid (e.g. a drawn disturbance breaks Assumption 1) is recorded with status `invalid` and the
//! message, like `barrier_violated` or `diverged` runs; it never aborts the sweep. A rule broken
//! inside one controller's section (e.g. the DNN's initial barrier condition for a drawn initial
//! pose, or a gain of `controllers.c30`) makes only the runs of the controllers using it `invalid`;
//! the others run the sample.
//!
//! # Outputs
//!
//! * `runs.csv`: one row per run, sorted by (sample, controller order of the sweep file), columns
//!   [`runs_csv_header`]: `sample, controller, <one column per parameter path, sorted>, status,
//!   rms_e, max_e, iae, ise, itae, effort, tv_omega_per_s, final_e, message`. A missing metric (or
//!   message) is an empty cell. Numbers are printed with Rust's shortest round-trip formatting
//!   (`{:?}`: the digits of `{}`, but floats keep a `.` or an exponent), so the CSV reads back
//!   exactly and integers stay distinguishable from floats.
//! * `summary.json` and `summary.md`: per controller, see [`Summary`].
//! * `sweep.json`: the sweep definition, the resolved base scenario and the shard, see
//!   [`SweepMeta`]; [`merge`] uses it to check that shards belong together.
//!
//! The summary is computed from the rows alone ([`summarize`]), so a sharded sweep merged with
//! [`merge`] gives byte-identical `runs.csv`, `summary.json` and `summary.md` to an unsharded run.

use crate::error::{Error, Result};
use crate::output::{json_bytes, write_atomic};
use crate::runner::{run_checked, RunOptions};
use crate::scenario::{Scenario, CONTROLLERS};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The metrics of a run, in column order of `runs.csv`.
pub const METRICS: [&str; 8] = [
    "rms_e",
    "max_e",
    "iae",
    "ise",
    "itae",
    "effort",
    "tv_omega_per_s",
    "final_e",
];

/// Version of the `sweep.json` format.
pub const SWEEP_JSON_FORMAT: u32 = 1;

fn cfg_err(field: impl Into<String>, rule: impl Into<String>) -> Error {
    Error::config(field, rule)
}

/// A sweep file as written (TOML, unknown keys rejected).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Sweep name (reported in outputs).
    pub name: String,
    /// One-line description.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Base scenario: a preset name (exclusive with `scenario`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Base scenario: a scenario file, relative to the sweep file (exclusive with `base`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// Controllers run on every sample, in output order.
    pub controllers: Vec<String>,
    /// Override of the scenario's duration, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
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

/// A parameter value: an integer or a float, as given (draws are floats).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// A TOML integer.
    Int(i64),
    /// A TOML float.
    Float(f64),
}

impl ParamValue {
    fn from_toml(v: &toml::Value) -> Option<Self> {
        match v {
            toml::Value::Integer(i) => Some(ParamValue::Int(*i)),
            toml::Value::Float(x) if x.is_finite() => Some(ParamValue::Float(*x)),
            _ => None,
        }
    }

    /// The TOML value.
    pub fn to_toml(self) -> toml::Value {
        match self {
            ParamValue::Int(i) => toml::Value::Integer(i),
            ParamValue::Float(x) => toml::Value::Float(x),
        }
    }

    /// As a float.
    pub fn as_f64(self) -> f64 {
        match self {
            ParamValue::Int(i) => i as f64,
            ParamValue::Float(x) => x,
        }
    }

    /// The `runs.csv` cell: `{}` for integers, `{:?}` (shortest round trip, always with `.` or an
    /// exponent) for floats.
    pub fn cell(self) -> String {
        match self {
            ParamValue::Int(i) => format!("{i}"),
            ParamValue::Float(x) => format!("{x:?}"),
        }
    }

    /// Parse a `runs.csv` cell (inverse of [`Self::cell`]).
    pub fn parse_cell(s: &str) -> Option<Self> {
        if let Ok(i) = s.parse::<i64>() {
            return Some(ParamValue::Int(i));
        }
        s.parse::<f64>().ok().map(ParamValue::Float)
    }
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.cell())
    }
}

/// A Monte-Carlo distribution.
#[derive(Clone, Debug, PartialEq)]
pub enum Distribution {
    /// Uniform on `[lo, hi)`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal (Box-Muller from two uniforms).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        std: f64,
    },
    /// One of the values, each equally likely.
    Choice(Vec<ParamValue>),
}

/// The distribution kinds a sweep file may name.
pub const DISTRIBUTIONS: &[&str] = &["uniform", "normal", "choice"];

impl Distribution {
    fn parse(field: &str, v: &toml::Value) -> Result<Self> {
        let known = DISTRIBUTIONS.join(", ");
        let t = v.as_table().filter(|t| t.len() == 1).ok_or_else(|| {
            cfg_err(
                field,
                format!("must be a table with one distribution, e.g. {{ uniform = [0.0, 1.0] }}; known: {known}"),
            )
        })?;
        let (kind, arg) = t.iter().next().expect("one entry");
        let pair = |what: &str| -> Result<(f64, f64)> {
            let a = arg.as_array().filter(|a| a.len() == 2);
            let nums: Option<Vec<f64>> = a.map(|a| {
                a.iter()
                    .filter_map(|x| ParamValue::from_toml(x).map(ParamValue::as_f64))
                    .collect()
            });
            match nums {
                Some(n) if n.len() == 2 => Ok((n[0], n[1])),
                _ => Err(cfg_err(
                    field,
                    format!("{kind} needs [{what}]: two finite numbers"),
                )),
            }
        };
        match kind.as_str() {
            "uniform" => {
                let (lo, hi) = pair("lo, hi")?;
                if !(lo <= hi) {
                    return Err(cfg_err(field, "uniform needs [lo, hi] with lo <= hi"));
                }
                Ok(Distribution::Uniform { lo, hi })
            }
            "normal" => {
                let (mean, std) = pair("mean, std")?;
                if !(std >= 0.0) {
                    return Err(cfg_err(field, "normal needs [mean, std] with std >= 0"));
                }
                Ok(Distribution::Normal { mean, std })
            }
            "choice" => {
                let vals: Option<Vec<ParamValue>> = arg
                    .as_array()
                    .map(|a| a.iter().map(ParamValue::from_toml).collect())
                    .unwrap_or(None);
                match vals {
                    Some(v) if !v.is_empty() => Ok(Distribution::Choice(v)),
                    _ => Err(cfg_err(
                        field,
                        "choice needs a non-empty list of finite numbers",
                    )),
                }
            }
            other => Err(cfg_err(
                field,
                format!("unknown distribution `{other}`; known: {known}"),
            )),
        }
    }

    /// Draw one value.
    pub fn draw(&self, rng: &mut rand_chacha::ChaCha8Rng) -> ParamValue {
        use rand::Rng;
        match self {
            Distribution::Uniform { lo, hi } => {
                ParamValue::Float(lo + (hi - lo) * rng.random::<f64>())
            }
            Distribution::Normal { mean, std } => {
                // Box-Muller: u1 in (0, 1] so that ln(u1) is finite.
                let u1 = 1.0 - rng.random::<f64>();
                let u2 = rng.random::<f64>();
                let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                ParamValue::Float(mean + std * z)
            }
            Distribution::Choice(v) => v[rng.random_range(0..v.len())],
        }
    }

    /// Values that exercise the distribution's support, to try a path on the base scenario.
    fn probes(&self) -> Vec<ParamValue> {
        match self {
            Distribution::Uniform { lo, hi } => {
                vec![ParamValue::Float(*lo), ParamValue::Float(*hi)]
            }
            Distribution::Normal { mean, .. } => vec![ParamValue::Float(*mean)],
            Distribution::Choice(v) => v.clone(),
        }
    }
}

/// How the samples are made.
#[derive(Clone, Debug, PartialEq)]
pub enum Design {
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
    pub design: Design,
    /// The base scenario's resolved TOML table, with the `duration` override applied.
    pub base_table: toml::Table,
    what: String,
}

/// Set `path` (dotted, numeric components index arrays) in `table` to `value`. Missing table keys
/// are created; array indices must exist.
pub fn set_path(
    table: &mut toml::Table,
    path: &str,
    value: toml::Value,
) -> std::result::Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("`{path}` has an empty component"));
    }
    let mut cur: &mut toml::Value = match table.entry(parts[0]) {
        toml::map::Entry::Occupied(o) => o.into_mut(),
        toml::map::Entry::Vacant(v) if parts.len() > 1 => {
            v.insert(toml::Value::Table(toml::Table::new()))
        }
        toml::map::Entry::Vacant(v) => {
            v.insert(value);
            return Ok(());
        }
    };
    if parts.len() == 1 {
        *cur = value;
        return Ok(());
    }
    for (k, part) in parts.iter().enumerate().skip(1) {
        let last = k + 1 == parts.len();
        let prefix = parts[..k].join(".");
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(*part)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let len = a.len();
                let i: usize = part
                    .parse()
                    .map_err(|_| format!("`{prefix}` is an array: `{part}` must be an index"))?;
                let slot = a.get_mut(i).ok_or_else(|| {
                    format!("`{prefix}` has {len} entries: index {i} is out of range")
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => return Err(format!("`{prefix}` is a value, not a table or array")),
        };
    }
    unreachable!("the last component returns")
}

impl SweepSpec {
    /// Load a sweep file (`scenario` paths are relative to its folder).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Self::from_toml_str_named(&text, dir, &path.display().to_string())
    }

    /// Parse a sweep from TOML text; `base_dir` resolves a relative `scenario` path.
    pub fn from_toml_str(text: &str, base_dir: &Path) -> Result<Self> {
        Self::from_toml_str_named(text, base_dir, "sweep")
    }

    fn from_toml_str_named(text: &str, base_dir: &Path, what: &str) -> Result<Self> {
        let file: SweepFile = toml::from_str(text).map_err(|e| Error::Parse {
            what: what.to_string(),
            message: e.to_string(),
        })?;
        Self::from_sweep_file(file, base_dir)
    }

    /// Check a parsed sweep file and resolve its base scenario.
    pub fn from_sweep_file(file: SweepFile, base_dir: &Path) -> Result<Self> {
        let (text, what): (String, String) = match (&file.base, &file.scenario) {
            (Some(b), None) => (crate::scenario::preset_text(b)?.to_string(), b.clone()),
            (None, Some(s)) => {
                let p = base_dir.join(s);
                let t = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
                (t, p.display().to_string())
            }
            _ => {
                return Err(cfg_err(
                    "base/scenario",
                    "give exactly one of `base` (a preset) or `scenario` (a file)",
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
        Scenario::from_table(base_table.clone(), &what)?;
        if file.controllers.is_empty() {
            return Err(cfg_err("controllers", "must name at least one controller"));
        }
        let mut seen = BTreeSet::new();
        for c in &file.controllers {
            if !CONTROLLERS.iter().any(|(n, _)| n == c) {
                let names: Vec<_> = CONTROLLERS.iter().map(|(n, _)| *n).collect();
                return Err(cfg_err(
                    "controllers",
                    format!("unknown controller `{c}`; known: {}", names.join(", ")),
                ));
            }
            if !seen.insert(c.as_str()) {
                return Err(cfg_err("controllers", format!("`{c}` is named twice")));
            }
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
                (params, Design::Grid { values }, probes, "grid")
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
                let design = Design::MonteCarlo {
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
        if let Design::Grid { values } = &design {
            let n = values
                .iter()
                .try_fold(1usize, |acc, v| acc.checked_mul(v.len()));
            if n.is_none_or(|n| n > u32::MAX as usize) {
                return Err(cfg_err("grid", "the grid has too many points"));
            }
        }
        let spec = SweepSpec {
            file,
            params,
            design,
            base_table,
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

    /// The sweep's name.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The controllers, in output order.
    pub fn controllers(&self) -> &[String] {
        &self.file.controllers
    }

    /// `grid` or `monte_carlo`.
    pub fn kind(&self) -> &'static str {
        match self.design {
            Design::Grid { .. } => "grid",
            Design::MonteCarlo { .. } => "monte_carlo",
        }
    }

    /// Number of samples (grid points or draws).
    pub fn n_samples(&self) -> usize {
        match &self.design {
            Design::Grid { values } => values.iter().map(Vec::len).product(),
            Design::MonteCarlo { samples, .. } => *samples,
        }
    }

    /// The parameter values of sample `i`, in [`Self::params`] order.
    pub fn sample_params(&self, i: usize) -> Vec<ParamValue> {
        match &self.design {
            Design::Grid { values } => {
                let mut rest = i;
                let mut out = vec![ParamValue::Int(0); values.len()];
                for (k, v) in values.iter().enumerate().rev() {
                    out[k] = v[rest % v.len()];
                    rest /= v.len();
                }
                out
            }
            Design::MonteCarlo { seed, dists, .. } => {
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
            controllers: self.file.controllers.clone(),
            params: self.params.clone(),
            definition: serde_json::to_value(&self.file).expect("serialisable"),
            base_scenario: serde_json::to_value(&self.base_table).expect("serialisable"),
        }
    }
}

/// What identifies a sweep in `sweep.json`: shards of one sweep have equal metadata.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepMeta {
    /// [`SWEEP_JSON_FORMAT`].
    pub format: u32,
    /// Sweep name.
    pub name: String,
    /// `grid` or `monte_carlo`.
    pub kind: String,
    /// Number of samples of the whole sweep.
    pub samples_total: usize,
    /// Controllers, in output order.
    pub controllers: Vec<String>,
    /// Parameter paths, sorted.
    pub params: Vec<String>,
    /// The sweep file as parsed (JSON).
    pub definition: serde_json::Value,
    /// The resolved base scenario table, with the duration override (JSON).
    pub base_scenario: serde_json::Value,
}

/// Shard information in `sweep.json`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct ShardInfo {
    /// This shard's index `i` (runs the samples with `index % count == i`).
    pub index: usize,
    /// Number of shards `N`.
    pub count: usize,
}

/// The content of `sweep.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepJson {
    /// The sweep.
    #[serde(flatten)]
    pub meta: SweepMeta,
    /// The shard these outputs hold (`0/1` for an unsharded or merged sweep).
    pub shard: ShardInfo,
    /// Number of rows in `runs.csv`.
    pub runs: usize,
    /// For merged outputs: how many shards were merged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub merged_from_shards: Option<usize>,
}

/// One row of `runs.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRow {
    /// Sample index.
    pub sample: usize,
    /// Controller.
    pub controller: String,
    /// Parameter values, in [`SweepSpec::params`] order.
    pub params: Vec<ParamValue>,
    /// `ok`, `barrier_violated`, `diverged`, `invalid` (the sample's scenario is invalid) or
    /// `panicked` (a bug: the run panicked).
    pub status: String,
    /// The metrics, in [`METRICS`] order (`None` when not defined).
    pub metrics: [Option<f64>; 8],
    /// Diagnosis when status is not ok.
    pub message: Option<String>,
}

impl RunRow {
    /// The value of a metric by name.
    pub fn metric(&self, name: &str) -> Option<f64> {
        METRICS
            .iter()
            .position(|m| *m == name)
            .and_then(|k| self.metrics[k])
    }
}

/// The header of `runs.csv` for the given (sorted) parameter paths.
pub fn runs_csv_header(params: &[String]) -> Vec<String> {
    let mut h = vec!["sample".to_string(), "controller".to_string()];
    h.extend(params.iter().cloned());
    h.push("status".into());
    h.extend(METRICS.iter().map(|m| m.to_string()));
    h.push("message".into());
    h
}

/// The bytes of `runs.csv`.
pub fn runs_csv(params: &[String], rows: &[RunRow]) -> Result<Vec<u8>> {
    let e = |e: csv::Error| Error::io("runs.csv", e);
    let mut w = csv::Writer::from_writer(Vec::with_capacity(rows.len() * 160 + 200));
    w.write_record(runs_csv_header(params)).map_err(e)?;
    for r in rows {
        let mut rec = vec![r.sample.to_string(), r.controller.clone()];
        rec.extend(r.params.iter().map(|v| v.cell()));
        rec.push(r.status.clone());
        rec.extend(
            r.metrics
                .iter()
                .map(|m| m.map(|x| format!("{x:?}")).unwrap_or_default()),
        );
        rec.push(r.message.clone().unwrap_or_default());
        w.write_record(&rec).map_err(e)?;
    }
    w.into_inner().map_err(|err| Error::io("runs.csv", err))
}

/// Parse `runs.csv` bytes written by [`runs_csv`]; the header must match `params`.
pub fn parse_runs_csv(bytes: &[u8], params: &[String], what: &Path) -> Result<Vec<RunRow>> {
    let bad = |m: String| Error::io(what, m);
    let mut rd = csv::ReaderBuilder::new().from_reader(bytes);
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let want = runs_csv_header(params);
    if header != want {
        return Err(bad(format!(
            "header {header:?} does not match the sweep's {want:?}"
        )));
    }
    let np = params.len();
    let mut rows = Vec::new();
    for (line, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let row_err = |m: &str| bad(format!("row {}: {m}", line + 1));
        let sample = rec[0]
            .parse::<usize>()
            .map_err(|_| row_err("bad sample index"))?;
        let params = (0..np)
            .map(|k| ParamValue::parse_cell(&rec[2 + k]).ok_or_else(|| row_err("bad parameter")))
            .collect::<Result<Vec<_>>>()?;
        let mut metrics = [None; 8];
        for (k, m) in metrics.iter_mut().enumerate() {
            let cell = &rec[3 + np + k];
            if !cell.is_empty() {
                *m = Some(cell.parse::<f64>().map_err(|_| row_err("bad metric"))?);
            }
        }
        let message = &rec[3 + np + 8];
        rows.push(RunRow {
            sample,
            controller: rec[1].to_string(),
            params,
            status: rec[2 + np].to_string(),
            metrics,
            message: (!message.is_empty()).then(|| message.to_string()),
        });
    }
    Ok(rows)
}

/// Options of [`run_sweep`].
#[derive(Clone, Copy, Debug, Default)]
pub struct SweepOptions {
    /// Worker threads (default: the available parallelism).
    pub jobs: Option<usize>,
    /// `(i, N)`: run only the samples with `index % N == i`.
    pub shard: Option<(usize, usize)>,
    /// Show a progress bar with ETA over this shard's runs (only when stderr is a terminal).
    pub progress: bool,
}

/// Parse `i/N` (0-based, `i < N`).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        cfg_err(
            "shard",
            format!("`{s}` must be i/N with 0 <= i < N (0-based), e.g. 0/4"),
        )
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    check_shard((i, n)).map_err(|_| bad())
}

fn check_shard((i, n): (usize, usize)) -> Result<(usize, usize)> {
    if n == 0 || i >= n {
        return Err(cfg_err(
            "shard",
            format!("{i}/{n}: needs 0 <= i < N (0-based)"),
        ));
    }
    Ok((i, n))
}

/// The shard `(SLURM_ARRAY_TASK_ID, shards)` for `--shards N` in a Slurm job array
/// (`sbatch --array=0-{N-1}`); the task id must be in `0..N`.
pub fn shard_from_env(shards: usize) -> Result<(usize, usize)> {
    shard_from_task_id(shards, std::env::var("SLURM_ARRAY_TASK_ID").ok().as_deref())
}

fn shard_from_task_id(shards: usize, id: Option<&str>) -> Result<(usize, usize)> {
    if shards == 0 {
        return Err(cfg_err("shards", "must be >= 1"));
    }
    let id = id.ok_or_else(|| {
        cfg_err(
            "shards",
            "SLURM_ARRAY_TASK_ID is not set (run as a Slurm job array, or use --shard i/N)",
        )
    })?;
    let i: usize = id.trim().parse().map_err(|_| {
        cfg_err(
            "shards",
            format!("SLURM_ARRAY_TASK_ID = `{id}` is not an index"),
        )
    })?;
    if i >= shards {
        return Err(cfg_err(
            "shards",
            format!(
                "SLURM_ARRAY_TASK_ID = {i} but --shards {shards} needs 0..{shards} (use --array=0-{})",
                shards - 1
            ),
        ));
    }
    Ok((i, shards))
}

/// The result of a sweep (or of a merge): its metadata, rows and summaries.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// The sweep.
    pub meta: SweepMeta,
    /// The shard the rows cover (`(0, 1)` for the whole sweep).
    pub shard: (usize, usize),
    /// For merged outcomes: how many shards were merged.
    pub merged_from_shards: Option<usize>,
    /// The rows, sorted by (sample, controller order).
    pub rows: Vec<RunRow>,
    /// One summary per controller, in controller order.
    pub summaries: Vec<Summary>,
}

fn run_one(
    scn: &Scenario,
    checked: &crate::scenario::Checked,
    controller: &str,
) -> (String, [Option<f64>; 8], Option<String>) {
    let res = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_checked(
            scn,
            checked,
            controller,
            RunOptions {
                keep_series: false,
                progress: false,
            },
        )
    }));
    match res {
        Ok(Ok(r)) => {
            let m = r.metrics;
            let metrics = [
                m.rms_e,
                m.max_e,
                m.iae,
                m.ise,
                m.itae,
                m.effort,
                m.tv_omega_per_s,
                m.final_e,
            ];
            (r.status, metrics, r.message.filter(|s| !s.is_empty()))
        }
        Ok(Err(e)) => ("invalid".into(), [None; 8], Some(e.to_string())),
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into());
            ("panicked".into(), [None; 8], Some(msg))
        }
    }
}

/// The controller names that use each `controllers.<section>` of a scenario.
const SECTIONS: &[(&str, &[&str])] = &[
    ("c30", &["c30"]),
    ("dnn_ism", &["dnn-ism", "dnn-ism-bl", "ism"]),
    ("kanayama", &["kanayama"]),
    ("super_twisting", &["super-twisting"]),
];

/// The validation of one sample's scenario, per controller.
struct Checks {
    /// The checks of everything but the failed controller sections.
    checked: crate::scenario::Checked,
    /// Failed sections: (section, message).
    failed: Vec<(&'static str, String)>,
}

impl Checks {
    fn for_controller(&self, name: &str) -> std::result::Result<&crate::scenario::Checked, &str> {
        for (section, msg) in &self.failed {
            let users = SECTIONS
                .iter()
                .find(|(s, _)| s == section)
                .map_or(&[][..], |s| s.1);
            if users.contains(&name) {
                return Err(msg);
            }
        }
        Ok(&self.checked)
    }
}

/// [`Scenario::check`], but a rule broken inside `controllers.<section>` (e.g. a non-positive
/// gain) invalidates only the controllers that use that section: the check is repeated with the
/// section replaced by its default, and the others run. Any other broken rule (e.g. Assumption 1)
/// invalidates the whole sample. (The DNN + ISM rules, e.g. its initial barrier condition, are
/// checked when the controller is built, so they make only that run `invalid`.)
fn check_per_controller(scn: &Scenario) -> Result<Checks> {
    let mut probe = scn.clone();
    let mut failed: Vec<(&'static str, String)> = Vec::new();
    loop {
        let e = match probe.check() {
            Ok(checked) => return Ok(Checks { checked, failed }),
            Err(e) => e,
        };
        let section = match &e {
            Error::Config { field, .. } => SECTIONS.iter().map(|(s, _)| *s).find(|s| {
                field
                    .strip_prefix("controllers.")
                    .and_then(|f| f.strip_prefix(s))
                    .is_some_and(|rest| rest.is_empty() || rest.starts_with('.'))
            }),
            _ => None,
        };
        let Some(section) = section.filter(|s| !failed.iter().any(|(f, _)| f == s)) else {
            return Err(e);
        };
        failed.push((section, e.to_string()));
        let c = &mut probe.controllers;
        match section {
            "c30" => c.c30 = Default::default(),
            "kanayama" => c.kanayama = Default::default(),
            "super_twisting" => c.super_twisting = Default::default(),
            _ => c.dnn_ism = Default::default(),
        }
    }
}

/// Run the samples of a sweep (or of one shard) in parallel: one run per (sample, controller),
/// no time series kept.
pub fn run_sweep(spec: &SweepSpec, opts: &SweepOptions) -> Result<SweepOutcome> {
    use rayon::prelude::*;
    let shard = check_shard(opts.shard.unwrap_or((0, 1)))?;
    let jobs = match opts.jobs {
        Some(0) => return Err(cfg_err("jobs", "must be >= 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::io("thread pool", e))?;
    let samples: Vec<usize> = (shard.0..spec.n_samples()).step_by(shard.1).collect();
    let controllers = spec.controllers();
    let pb = progress_bar(
        (samples.len() * controllers.len()) as u64,
        opts.progress,
        spec.name(),
    );
    let rows: Vec<RunRow> = pool.install(|| {
        samples
            .par_iter()
            .map(|&i| {
                let params = spec.sample_params(i);
                let built = spec
                    .scenario_with(&params)
                    .and_then(|s| check_per_controller(&s).map(|c| (s, c)));
                let row = |(status, metrics, message): (String, _, _), c: &String| RunRow {
                    sample: i,
                    controller: c.clone(),
                    params: params.clone(),
                    status,
                    metrics,
                    message,
                };
                let rows: Vec<RunRow> = match &built {
                    Ok((scn, checks)) => controllers
                        .par_iter()
                        .map(|c| {
                            let outcome = match checks.for_controller(c) {
                                Ok(checked) => run_one(scn, checked, c),
                                Err(msg) => ("invalid".into(), [None; 8], Some(msg.to_string())),
                            };
                            let r = row(outcome, c);
                            if let Some(pb) = &pb {
                                pb.inc(1);
                            }
                            r
                        })
                        .collect(),
                    Err(e) => {
                        if let Some(pb) = &pb {
                            pb.inc(controllers.len() as u64);
                        }
                        controllers
                            .iter()
                            .map(|c| row(("invalid".into(), [None; 8], Some(e.to_string())), c))
                            .collect()
                    }
                };
                rows
            })
            .flatten_iter()
            .collect()
    });
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    Ok(outcome_from_rows(spec.meta(), shard, rows))
}

fn progress_bar(n: u64, show: bool, name: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !show || !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = indicatif::ProgressBar::new(n);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} runs, {elapsed_precise} elapsed, eta {eta_precise}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.set_message(name.to_string());
    Some(pb)
}

/// Statistics of one metric over the ok runs of a controller.
///
/// Percentiles use linear interpolation between order statistics (numpy's default, "type 7"):
/// with the `n` values sorted ascending as `x[0..n]`, the `p`-quantile is at rank
/// `h = (n - 1) p`, `x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h])`. The median is
/// the 0.5-quantile by the same rule; the mean is the sum in sample order divided by `n`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Stats {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 5th percentile.
    pub p5: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// The `p`-quantile (`0 <= p <= 1`) of values sorted ascending, by linear interpolation (see
/// [`Stats`]); `None` for no values.
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

impl Stats {
    /// Statistics of the values (in the given order for the mean); `None` for no values.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut s = values.to_vec();
        s.sort_by(f64::total_cmp);
        let q = |p| quantile(&s, p).expect("non-empty");
        Some(Stats {
            n: s.len(),
            mean: values.iter().sum::<f64>() / values.len() as f64,
            median: q(0.5),
            p5: q(0.05),
            p95: q(0.95),
            min: s[0],
            max: s[s.len() - 1],
        })
    }
}

/// The worst run of a controller, with what is needed to re-run it alone
/// ([`SweepSpec::scenario_for`]`(sample)`).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct WorstCase {
    /// Why this run: `first failed run` or `largest rms_e`.
    pub reason: String,
    /// Sample index.
    pub sample: usize,
    /// Status of the run.
    pub status: String,
    /// Its `rms_e`, if defined.
    pub rms_e: Option<f64>,
    /// Its message, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// The parameter values of the sample (path -> value).
    pub params: BTreeMap<String, ParamValue>,
}

/// The summary of one controller over the rows of a sweep.
///
/// The worst case ([`Summary::worst`]) is the first failed run (smallest sample index with status
/// not `ok`) if any run failed; otherwise the ok run with the largest `rms_e` (the smallest sample
/// index among ties); `None` if there is neither. [`Summary::worst_ok`] is always the latter.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    /// Controller.
    pub controller: String,
    /// Number of runs.
    pub runs: usize,
    /// Number of runs with status `ok`.
    pub ok: usize,
    /// `ok / runs` (`None` without runs).
    pub success_rate: Option<f64>,
    /// Number of runs per status.
    pub statuses: BTreeMap<String, usize>,
    /// Statistics of each metric over the ok runs where it is defined (`None`: no value).
    pub metrics: BTreeMap<String, Option<Stats>>,
    /// The worst run: the first failed run if any failed, else the ok run with the largest
    /// `rms_e`.
    pub worst: Option<WorstCase>,
    /// The ok run with the largest `rms_e` (the smallest sample index among ties), whether or not
    /// other runs failed.
    pub worst_ok: Option<WorstCase>,
}

/// The per-controller summaries of `rows` (sorted by sample), in `controllers` order; `params`
/// names the parameter values of the rows.
pub fn summarize(controllers: &[String], params: &[String], rows: &[RunRow]) -> Vec<Summary> {
    controllers
        .iter()
        .map(|c| {
            let mine: Vec<&RunRow> = rows.iter().filter(|r| &r.controller == c).collect();
            let ok: Vec<&RunRow> = mine.iter().copied().filter(|r| r.status == "ok").collect();
            let mut statuses = BTreeMap::new();
            for r in &mine {
                *statuses.entry(r.status.clone()).or_insert(0) += 1;
            }
            let metrics = METRICS
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    let v: Vec<f64> = ok.iter().filter_map(|r| r.metrics[k]).collect();
                    (m.to_string(), Stats::of(&v))
                })
                .collect();
            let case = |r: &RunRow, reason: &str| WorstCase {
                reason: reason.into(),
                sample: r.sample,
                status: r.status.clone(),
                rms_e: r.metrics[0],
                message: r.message.clone(),
                params: params
                    .iter()
                    .cloned()
                    .zip(r.params.iter().copied())
                    .collect(),
            };
            let first_failed = mine
                .iter()
                .find(|r| r.status != "ok")
                .map(|r| case(r, "first failed run"));
            let mut largest: Option<(&RunRow, f64)> = None;
            for r in &ok {
                if let Some(e) = r.metrics[0] {
                    if largest.is_none_or(|(_, b)| e > b) {
                        largest = Some((r, e));
                    }
                }
            }
            let worst_ok = largest.map(|(r, _)| case(r, "largest rms_e"));
            Summary {
                controller: c.clone(),
                runs: mine.len(),
                ok: ok.len(),
                success_rate: (!mine.is_empty()).then(|| ok.len() as f64 / mine.len() as f64),
                statuses,
                metrics,
                worst: first_failed.or_else(|| worst_ok.clone()),
                worst_ok,
            }
        })
        .collect()
}

#[derive(Serialize)]
struct SummaryJson<'a> {
    sweep: &'a str,
    kind: &'a str,
    samples_total: usize,
    samples: usize,
    controllers: &'a [String],
    params: &'a [String],
    percentiles: &'static str,
    worst_case: &'static str,
    per_controller: &'a [Summary],
}

const PERCENTILE_RULE: &str =
    "linear interpolation between order statistics (numpy default): rank h = (n-1) p";
const WORST_RULE: &str =
    "worst: the first failed run (smallest sample index, status not ok) if any failed, else the ok run with the largest rms_e; worst_ok: the ok run with the largest rms_e";

impl SweepOutcome {
    /// The bytes of `runs.csv`.
    pub fn runs_csv(&self) -> Result<Vec<u8>> {
        runs_csv(&self.meta.params, &self.rows)
    }

    fn samples_run(&self) -> usize {
        self.rows
            .iter()
            .map(|r| r.sample)
            .collect::<BTreeSet<_>>()
            .len()
    }

    /// The bytes of `summary.json`.
    pub fn summary_json(&self) -> Vec<u8> {
        json_bytes(&SummaryJson {
            sweep: &self.meta.name,
            kind: &self.meta.kind,
            samples_total: self.meta.samples_total,
            samples: self.samples_run(),
            controllers: &self.meta.controllers,
            params: &self.meta.params,
            percentiles: PERCENTILE_RULE,
            worst_case: WORST_RULE,
            per_controller: &self.summaries,
        })
    }

    /// The text of `summary.md`.
    pub fn summary_md(&self) -> String {
        let m = &self.meta;
        let mut s = String::new();
        let _ = writeln!(s, "# Sweep `{}`\n", m.name);
        let _ = writeln!(
            s,
            "{} with {} of {} samples; controllers: {}; parameters: {}.\n",
            m.kind.replace('_', "-"),
            self.samples_run(),
            m.samples_total,
            m.controllers.join(", "),
            m.params
                .iter()
                .map(|p| format!("`{p}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(
            s,
            "Statistics over the ok runs; percentiles by {PERCENTILE_RULE}.\n"
        );
        let _ = writeln!(s, "| controller | runs | ok | success rate | statuses |");
        let _ = writeln!(s, "|---|---:|---:|---:|---|");
        for c in &self.summaries {
            let st: Vec<String> = c
                .statuses
                .iter()
                .map(|(k, v)| format!("{k}: {v}"))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                c.controller,
                c.runs,
                c.ok,
                c.success_rate
                    .map(|r| format!("{:.1}%", 100.0 * r))
                    .unwrap_or_else(|| "-".into()),
                st.join(", ")
            );
        }
        for metric in METRICS {
            let _ = writeln!(s, "\n## {metric}\n");
            let _ = writeln!(
                s,
                "| controller | n | mean | median | p5 | p95 | min | max |"
            );
            let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
            for c in &self.summaries {
                match c.metrics.get(metric).copied().flatten() {
                    Some(st) => {
                        let _ = writeln!(
                            s,
                            "| {} | {} | {} | {} | {} | {} | {} | {} |",
                            c.controller,
                            st.n,
                            num(st.mean),
                            num(st.median),
                            num(st.p5),
                            num(st.p95),
                            num(st.min),
                            num(st.max)
                        );
                    }
                    None => {
                        let _ = writeln!(s, "| {} | 0 | - | - | - | - | - | - |", c.controller);
                    }
                }
            }
        }
        let _ = writeln!(s, "\n## Worst cases\n");
        let _ = writeln!(s, "{WORST_RULE}.\n");
        let _ = writeln!(
            s,
            "| controller | sample | why | status | rms_e | parameters | message |"
        );
        let _ = writeln!(s, "|---|---:|---|---|---:|---|---|");
        for c in &self.summaries {
            let cases = [c.worst.as_ref(), c.worst_ok.as_ref()];
            for (k, w) in cases.iter().enumerate() {
                let Some(w) = w else { continue };
                if k == 1 && c.worst.as_ref() == Some(w) {
                    continue;
                }
                let p: Vec<String> = w.params.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} |",
                    c.controller,
                    w.sample,
                    w.reason,
                    w.status,
                    w.rms_e.map(num).unwrap_or_else(|| "-".into()),
                    p.join(", "),
                    w.message
                        .as_deref()
                        .unwrap_or("")
                        .replace('|', "\\|")
                        .replace('\n', " ")
                );
            }
        }
        s
    }

    /// The content of `sweep.json`.
    pub fn sweep_json(&self) -> SweepJson {
        SweepJson {
            meta: self.meta.clone(),
            shard: ShardInfo {
                index: self.shard.0,
                count: self.shard.1,
            },
            runs: self.rows.len(),
            merged_from_shards: self.merged_from_shards,
        }
    }
}

fn num(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e5) {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

/// Write `runs.csv`, `summary.json`, `summary.md` and `sweep.json` into `dir` (each atomically).
pub fn write_outputs(dir: &Path, outcome: &SweepOutcome) -> Result<()> {
    write_atomic(&dir.join("runs.csv"), &outcome.runs_csv()?)?;
    write_atomic(&dir.join("summary.json"), &outcome.summary_json())?;
    write_atomic(&dir.join("summary.md"), outcome.summary_md().as_bytes())?;
    write_atomic(&dir.join("sweep.json"), &json_bytes(&outcome.sweep_json()))
}

/// Sort rows by (sample, controller order).
fn sort_rows(rows: &mut [RunRow], controllers: &[String]) {
    let pos = |c: &str| {
        controllers
            .iter()
            .position(|x| x == c)
            .unwrap_or(usize::MAX)
    };
    rows.sort_by_key(|a| (a.sample, pos(&a.controller)));
}

/// Build an outcome from rows (sorts them and computes the summaries).
pub fn outcome_from_rows(
    meta: SweepMeta,
    shard: (usize, usize),
    mut rows: Vec<RunRow>,
) -> SweepOutcome {
    sort_rows(&mut rows, &meta.controllers);
    let summaries = summarize(&meta.controllers, &meta.params, &rows);
    SweepOutcome {
        meta,
        shard,
        merged_from_shards: None,
        rows,
        summaries,
    }
}

/// Merge shard output folders into `out`: their `sweep.json` must describe the same sweep with
/// distinct shards `0..N` (all `N` present), and their rows must cover every (sample,
/// controller) once. Writes the same `runs.csv`, `summary.json` and `summary.md` as an
/// unsharded run (byte for byte), and a `sweep.json` with shard `0/1` and `merged_from_shards`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<SweepOutcome> {
    if dirs.is_empty() {
        return Err(cfg_err("merge", "give at least one shard folder"));
    }
    let mut metas: Vec<(PathBuf, SweepJson)> = Vec::new();
    for d in dirs {
        let p = d.join("sweep.json");
        let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
        let j: SweepJson = serde_json::from_str(&text).map_err(|e| Error::io(&p, e))?;
        if j.meta.format != SWEEP_JSON_FORMAT {
            return Err(Error::io(
                &p,
                format!(
                    "format {} (this build reads {SWEEP_JSON_FORMAT})",
                    j.meta.format
                ),
            ));
        }
        metas.push((p, j));
    }
    let (p0, first) = &metas[0];
    let n = first.shard.count;
    let mut seen = vec![None::<&Path>; n];
    for (p, j) in &metas {
        if j.meta != first.meta {
            return Err(cfg_err(
                "merge",
                format!(
                    "{} and {} are not the same sweep (definition, base scenario or version differ)",
                    p0.display(),
                    p.display()
                ),
            ));
        }
        if j.shard.count != n {
            return Err(cfg_err(
                "merge",
                format!(
                    "{} is shard {}/{} but {} is one of {n}",
                    p.display(),
                    j.shard.index,
                    j.shard.count,
                    p0.display()
                ),
            ));
        }
        let i = j.shard.index;
        if i >= n {
            return Err(cfg_err(
                "merge",
                format!("{}: bad shard {i}/{n}", p.display()),
            ));
        }
        if let Some(prev) = seen[i] {
            return Err(cfg_err(
                "merge",
                format!(
                    "shard {i}/{n} given twice: {} and {}",
                    prev.display(),
                    p.display()
                ),
            ));
        }
        seen[i] = Some(p);
    }
    let missing: Vec<String> = (0..n)
        .filter(|i| seen[*i].is_none())
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(cfg_err(
            "merge",
            format!("missing shards: {}", missing.join(", ")),
        ));
    }
    let meta = first.meta.clone();
    let mut rows = Vec::new();
    for (d, (_, j)) in dirs.iter().zip(&metas) {
        let p = d.join("runs.csv");
        let bytes = std::fs::read(&p).map_err(|e| Error::io(&p, e))?;
        let shard_rows = parse_runs_csv(&bytes, &meta.params, &p)?;
        if shard_rows.len() != j.runs {
            return Err(Error::io(
                &p,
                format!("{} rows but sweep.json says {}", shard_rows.len(), j.runs),
            ));
        }
        if let Some(r) = shard_rows.iter().find(|r| r.sample % n != j.shard.index) {
            return Err(Error::io(
                &p,
                format!(
                    "sample {} does not belong to shard {}/{n}",
                    r.sample, j.shard.index
                ),
            ));
        }
        rows.extend(shard_rows);
    }
    let mut outcome = outcome_from_rows(meta, (0, 1), rows);
    let nc = outcome.meta.controllers.len();
    let expected = outcome.meta.samples_total * nc;
    let complete =
        outcome.rows.len() == expected
            && outcome.rows.iter().enumerate().all(|(k, r)| {
                r.sample == k / nc && r.controller == outcome.meta.controllers[k % nc]
            });
    if !complete {
        return Err(cfg_err(
            "merge",
            format!(
                "the shards hold {} runs but the sweep has {expected} ({} samples x {nc} controllers), each once",
                outcome.rows.len(),
                outcome.meta.samples_total
            ),
        ));
    }
    outcome.merged_from_shards = Some(n);
    write_outputs(out, &outcome)?;
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_by_linear_interpolation() {
        let v = [4.0, 1.0, 3.0, 2.0, 5.0];
        let s = Stats::of(&v).unwrap();
        assert_eq!(s.n, 5);
        assert_eq!(s.mean, 3.0);
        assert_eq!(s.median, 3.0);
        // h = 4 * 0.05 = 0.2 -> 1 + 0.2 * (2 - 1); h = 3.8 -> 4 + 0.8 * (5 - 4).
        assert!((s.p5 - 1.2).abs() < 1e-12, "{}", s.p5);
        assert!((s.p95 - 4.8).abs() < 1e-12, "{}", s.p95);
        assert_eq!((s.min, s.max), (1.0, 5.0));
        let even = Stats::of(&[10.0, 0.0, 30.0, 20.0]).unwrap();
        assert_eq!(even.median, 15.0);
        assert_eq!(even.mean, 15.0);
        assert!((even.p95 - 28.5).abs() < 1e-12, "{}", even.p95);
        let one = Stats::of(&[7.0]).unwrap();
        assert_eq!((one.median, one.p5, one.p95), (7.0, 7.0, 7.0));
        assert!(Stats::of(&[]).is_none());
        assert_eq!(quantile(&[1.0, 2.0], 0.0), Some(1.0));
        assert_eq!(quantile(&[1.0, 2.0], 1.0), Some(2.0));
    }

    #[test]
    fn worst_case_rules() {
        let row = |sample, status: &str, rms: Option<f64>| RunRow {
            sample,
            controller: "c30".into(),
            params: vec![ParamValue::Float(sample as f64 / 10.0)],
            status: status.into(),
            metrics: [rms, None, None, None, None, None, None, None],
            message: None,
        };
        let c = vec!["c30".to_string()];
        let p = vec!["initial_pose.x".to_string()];
        let meta = |rows| {
            outcome_from_rows(
                SweepMeta {
                    format: 1,
                    name: "t".into(),
                    kind: "grid".into(),
                    samples_total: 4,
                    controllers: c.clone(),
                    params: p.clone(),
                    definition: serde_json::Value::Null,
                    base_scenario: serde_json::Value::Null,
                },
                (0, 1),
                rows,
            )
        };
        let o = meta(vec![
            row(0, "ok", Some(1.0)),
            row(1, "ok", Some(3.0)),
            row(2, "ok", Some(3.0)),
        ]);
        let w = o.summaries[0].worst.as_ref().unwrap();
        assert_eq!((w.sample, w.reason.as_str()), (1, "largest rms_e"));
        assert_eq!(w.params["initial_pose.x"], ParamValue::Float(0.1));
        let o = meta(vec![
            row(3, "diverged", None),
            row(0, "ok", Some(9.0)),
            row(2, "invalid", None),
        ]);
        let s = &o.summaries[0];
        let w = s.worst.as_ref().unwrap();
        assert_eq!((w.sample, w.reason.as_str()), (2, "first failed run"));
        let w = s.worst_ok.as_ref().unwrap();
        assert_eq!(
            (w.sample, w.reason.as_str(), w.rms_e),
            (0, "largest rms_e", Some(9.0))
        );
        assert_eq!(s.success_rate, Some(1.0 / 3.0));
        assert_eq!(s.statuses["diverged"], 1);
        assert_eq!(s.metrics["rms_e"].unwrap().n, 1);
        assert!(s.metrics["max_e"].is_none());
    }

    #[test]
    fn set_path_rules() {
        let mut t: toml::Table = "a = 1\nb = [{ c = 2.0 }]\n".parse().unwrap();
        set_path(&mut t, "b.0.c", toml::Value::Float(3.5)).unwrap();
        set_path(&mut t, "x.y.z", toml::Value::Integer(4)).unwrap();
        set_path(&mut t, "a", toml::Value::Float(0.5)).unwrap();
        assert_eq!(t["b"][0]["c"].as_float(), Some(3.5));
        assert_eq!(t["x"]["y"]["z"].as_integer(), Some(4));
        assert_eq!(t["a"].as_float(), Some(0.5));
        assert!(set_path(&mut t, "b.1.c", toml::Value::Float(1.0))
            .unwrap_err()
            .contains("out of range"));
        assert!(set_path(&mut t, "b.k", toml::Value::Float(1.0))
            .unwrap_err()
            .contains("index"));
        assert!(set_path(&mut t, "a.q", toml::Value::Float(1.0)).is_err());
        assert!(set_path(&mut t, "a..q", toml::Value::Float(1.0)).is_err());
    }

    #[test]
    fn cells_round_trip() {
        for v in [
            ParamValue::Float(1.0),
            ParamValue::Float(0.1 + 0.2),
            ParamValue::Float(-1e-300),
            ParamValue::Float(1e300),
            ParamValue::Int(-3),
        ] {
            assert_eq!(ParamValue::parse_cell(&v.cell()), Some(v), "{}", v.cell());
        }
        assert_eq!(ParamValue::Float(1.0).cell(), "1.0");
    }

    #[test]
    fn shards_from_task_id() {
        assert_eq!(shard_from_task_id(4, Some("3")).unwrap(), (3, 4));
        assert!(shard_from_task_id(4, Some("4")).is_err());
        assert!(shard_from_task_id(4, None).is_err());
        assert!(shard_from_task_id(0, Some("0")).is_err());
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        assert!(parse_shard("3/3").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("1").is_err());
    }
}
