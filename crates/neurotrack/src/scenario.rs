//! Scenario files (TOML): the schema, the embedded presets, validation against the paper's
//! assumptions, and construction of the core objects.
//!
//! A scenario may start with `base = "PRESET"`: the preset is loaded first and the file's tables
//! are merged over it (deep merge), so a variation states only what changes.

use crate::error::{Error, Result};
use crate::spline::{RefPath, WaypointSpline};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};
use neurotrack_core::disturbance::{Disturbance, PiecewiseNoise, Sine, SlipBursts, MAX_SINES};
use neurotrack_core::prelude::*;
use neurotrack_core::reference::{scan_velocities, Curve};
use neurotrack_core::sigmoid::{SigmoidEntry, Singularity};
use neurotrack_core::sim::MeasurementNoise;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The embedded presets: `(name, TOML text)`.
pub const PRESETS: &[(&str, &str)] = &[
    ("paper", include_str!("../presets/paper.toml")),
    (
        "paper-as-printed",
        include_str!("../presets/paper-as-printed.toml"),
    ),
    (
        "paper-identifier",
        include_str!("../presets/paper-identifier.toml"),
    ),
    ("circle", include_str!("../presets/circle.toml")),
    ("figure-eight", include_str!("../presets/figure-eight.toml")),
    ("line", include_str!("../presets/line.toml")),
    ("slip", include_str!("../presets/slip.toml")),
    ("noisy", include_str!("../presets/noisy.toml")),
    ("waypoints", include_str!("../presets/waypoints.toml")),
];

/// A complete scenario: reference, disturbances, initial pose, horizon and controllers.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Scenario name (reported in outputs).
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
    /// Horizon `T`, s.
    pub duration: f64,
    /// Integration step and control period, s.
    pub dt: f64,
    /// Start `t_w` of the metrics window `[t_w, T]`, s.
    #[serde(default = "default_window_start")]
    pub window_start: f64,
    /// The controller run when none is named on the command line.
    #[serde(default = "default_controller")]
    pub controller: String,
    /// Initial pose of the robot.
    pub initial_pose: PoseCfg,
    /// The reference trajectory.
    pub reference: ReferenceCfg,
    /// The disturbances `d1`, `d2` of eq. (1).
    #[serde(default)]
    pub disturbance: DisturbanceCfg,
    /// Optional input saturation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturation: Option<SaturationCfg>,
    /// Optional measurement noise on the pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseCfg>,
    /// Parameters of every controller.
    #[serde(default)]
    pub controllers: ControllersCfg,
    /// LMI design parameters (`neurotrack design`).
    #[serde(default)]
    pub design: DesignCfg,
}

/// Parameters of the LMI design: inequality (15) and Theorem 2.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignCfg {
    /// `W1^+` (bound of `||W1*||_F^2`).
    pub w1_bound: f64,
    /// `W2^+`.
    pub w2_bound: f64,
    /// `q = sigma1^+ + L_sigma2` of (15); computed from the sigmoids when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<f64>,
    /// `Q_e = qe I` (Theorem 2).
    pub qe: f64,
    /// `Q_Phi = q_phi I` (Theorem 2).
    pub q_phi: f64,
    /// Decay rate `mu` (Theorem 2).
    pub mu: f64,
    /// Bound on `||K||_2`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_max: Option<f64>,
    /// Which dynamics Theorem 2 is applied to.
    #[serde(default)]
    pub model: DesignModel,
}

impl Default for DesignCfg {
    fn default() -> Self {
        Self {
            w1_bound: 9.0,
            w2_bound: 4.0,
            q: None,
            qe: 0.1,
            q_phi: 1.0,
            mu: 1.0,
            k_max: Some(100.0),
            model: DesignModel::Sliding,
        }
    }
}

/// The dynamics Theorem 2 is applied to.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DesignModel {
    /// The sliding-surface dynamics of the working reading: rows 1-2 `A0`, row 3 the true
    /// `e3' = v_d e1 - (1 + d1) omega e2`, as a polytope over the reference's `v_d`, `omega_d`.
    #[default]
    Sliding,
    /// `A0` as printed in Theorem 2.
    A0,
}

fn default_window_start() -> f64 {
    10.0
}
fn default_controller() -> String {
    "dnn-ism".into()
}
fn one() -> f64 {
    1.0
}

/// Initial pose.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseCfg {
    /// `x(0)`, m.
    pub x: f64,
    /// `y(0)`, m.
    pub y: f64,
    /// `theta(0)`, rad.
    pub theta: f64,
}

/// The reference trajectory, eq. (3).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ReferenceCfg {
    /// `x = c_x + a_x cos(w0 t)`, `y = c_y + a_y sin(2 w0 t)` (the paper's, with `a = 1`).
    Lissajous {
        /// `w0`, rad/s.
        w0: f64,
        /// `a_x`, m.
        #[serde(default = "one")]
        a_x: f64,
        /// `a_y`, m.
        #[serde(default = "one")]
        a_y: f64,
        /// Centre, m.
        #[serde(default)]
        center: [f64; 2],
    },
    /// A circle.
    Circle {
        /// Radius, m.
        radius: f64,
        /// Angular rate along the circle, rad/s.
        rate: f64,
        /// Initial phase, rad.
        #[serde(default)]
        phase: f64,
        /// Centre, m.
        #[serde(default)]
        center: [f64; 2],
    },
    /// A straight line.
    Line {
        /// Start point, m.
        #[serde(default)]
        start: [f64; 2],
        /// Speed, m/s.
        speed: f64,
        /// Heading, rad.
        #[serde(default)]
        heading: f64,
    },
    /// A natural cubic spline (C2) through waypoints, travelled at `speed`.
    Waypoints {
        /// The waypoints `[x, y]`, m (at least 3).
        points: Vec<[f64; 2]>,
        /// Speed along the chord-length parameter, m/s.
        speed: f64,
    },
    /// `y = A sin(k x)` travelled at `x' = speed_x`.
    Sine {
        /// Amplitude `A`, m.
        amplitude: f64,
        /// Wave number `k`, rad/m.
        wavenumber: f64,
        /// Forward speed, m/s.
        speed_x: f64,
        /// Start point, m.
        #[serde(default)]
        start: [f64; 2],
    },
}

/// One sinusoid of a disturbance.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SineCfg {
    /// Amplitude.
    pub amp: f64,
    /// Angular frequency, rad/s.
    pub freq: f64,
    /// Phase, rad.
    #[serde(default)]
    pub phase: f64,
}

/// A bounded random piecewise-constant component.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoiseComponentCfg {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Hold interval, s.
    pub hold: f64,
    /// Seed.
    #[serde(default)]
    pub seed: u64,
}

/// Slip bursts.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BurstsCfg {
    /// First burst start, s.
    #[serde(default)]
    pub start: f64,
    /// Period, s.
    pub period: f64,
    /// Duration of each burst, s.
    pub duration: f64,
    /// Loss of effectiveness during a burst.
    pub depth: f64,
}

/// One disturbance channel: offset + sinusoids + optional noise + optional bursts.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ChannelCfg {
    /// Constant offset.
    #[serde(default)]
    pub offset: f64,
    /// Sinusoids (at most 8).
    #[serde(default)]
    pub sines: Vec<SineCfg>,
    /// Random piecewise-constant component.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseComponentCfg>,
    /// Slip bursts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bursts: Option<BurstsCfg>,
    /// Band-limited noise: expanded into random sinusoids added to `sines`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_limited: Option<BandLimitedCfg>,
}

/// Band-limited random noise: `n` sinusoids of amplitude `amplitude / n` with frequencies
/// uniform in `(0, max_freq]` and phases uniform in `[0, 2 pi)`, drawn from `seed`. Its bound is
/// `amplitude`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BandLimitedCfg {
    /// Bound of the noise.
    pub amplitude: f64,
    /// Highest angular frequency, rad/s.
    pub max_freq: f64,
    /// Number of sinusoids (together with `sines`, at most 8).
    #[serde(default = "default_band_n")]
    pub n: usize,
    /// Seed.
    #[serde(default)]
    pub seed: u64,
}

fn default_band_n() -> usize {
    4
}

/// The two disturbance channels.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceCfg {
    /// `d_max` of Assumption 1 (eq. (2)); if absent, the upper bound of each channel must be < 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d_max: Option<f64>,
    /// `d1`, on `omega`.
    #[serde(default)]
    pub d1: ChannelCfg,
    /// `d2`, on `v`.
    #[serde(default)]
    pub d2: ChannelCfg,
}

/// Input saturation.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SaturationCfg {
    /// `|v| <= v_max`, m/s.
    pub v_max: f64,
    /// `|omega| <= omega_max`, rad/s.
    pub omega_max: f64,
}

/// Gaussian measurement noise.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoiseCfg {
    /// Standard deviations of `(x, y, theta)`.
    pub std: [f64; 3],
    /// Seed.
    #[serde(default)]
    pub seed: u64,
}

/// Parameters of all controllers.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ControllersCfg {
    /// Controller (30).
    #[serde(default)]
    pub c30: C30Cfg,
    /// The DNN + ISM controller (and its variants `ism`, `dnn-ism-bl`).
    #[serde(default)]
    pub dnn_ism: DnnIsmCfg,
    /// Kanayama's law.
    #[serde(default)]
    pub kanayama: KanayamaCfg,
    /// Super-twisting.
    #[serde(default)]
    pub super_twisting: SuperTwistingCfg,
}

/// Gains of controller (30).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct C30Cfg {
    /// `K_x`.
    pub kx: f64,
    /// `K_y`.
    pub ky: f64,
    /// `K_theta`.
    pub ktheta: f64,
    /// Use the law as printed (with its typos).
    #[serde(default)]
    pub as_printed: bool,
}

impl Default for C30Cfg {
    fn default() -> Self {
        let m = Maghenem::paper();
        Self {
            kx: m.kx,
            ky: m.ky,
            ktheta: m.ktheta,
            as_printed: false,
        }
    }
}

/// Gains of Kanayama's law.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KanayamaCfg {
    /// `K_x`.
    pub kx: f64,
    /// `K_y`.
    pub ky: f64,
    /// `K_theta`.
    pub ktheta: f64,
}

impl Default for KanayamaCfg {
    fn default() -> Self {
        let k = Kanayama::default();
        Self {
            kx: k.kx,
            ky: k.ky,
            ktheta: k.ktheta,
        }
    }
}

/// Gains of the super-twisting controller.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SuperTwistingCfg {
    /// `k1`.
    pub k1: f64,
    /// `k2`.
    pub k2: f64,
    /// `k_lin`.
    pub k_lin: f64,
    /// `k3`.
    pub k3: f64,
}

impl Default for SuperTwistingCfg {
    fn default() -> Self {
        let s = SuperTwisting::default();
        Self {
            k1: s.k1,
            k2: s.k2,
            k_lin: s.k_lin,
            k3: s.k3,
        }
    }
}

/// Which reading of eqs. (19)-(21).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ReadingCfg {
    /// As printed.
    AsPrinted,
    /// The working reading.
    #[default]
    Working,
}

/// Switching law of (20).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SwitchCfg {
    /// `s/|s|`.
    #[default]
    Unit,
    /// `s/(|s| + eps)`.
    BoundaryLayer,
}

/// Weight ablation.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WeightsCfg {
    /// Learning laws (14).
    #[default]
    Adaptive,
    /// Frozen at `W(0)`.
    Frozen,
    /// `W = 0`.
    Off,
}

/// A matrix given either as a scalar `c` (meaning `c I`) or in full (rows).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ScalarOrMatrix {
    /// `c I`.
    Scalar(f64),
    /// Rows of the matrix.
    Rows(Vec<Vec<f64>>),
}

/// The DNN + ISM controller.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DnnIsmCfg {
    /// Reading of eqs. (19)-(21).
    #[serde(default)]
    pub reading: ReadingCfg,
    /// Override: sliding variable on the measured `e`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface_on_measured: Option<bool>,
    /// Override: nominal feedback on the measured `e`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_on_measured: Option<bool>,
    /// Override: sign of the nominal feedback (`1` or `-1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_sign: Option<f64>,
    /// Nominal gain `K` (19), rows.
    pub k: [[f64; 3]; 2],
    /// `gamma > 0` of Theorem 2 (`rho = bound + gamma`).
    pub gamma: f64,
    /// Switching gain `rho`; derived when absent (docs/paper-notes.md, eq. (20)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rho: Option<f64>,
    /// Switching law.
    #[serde(default)]
    pub switch: SwitchCfg,
    /// Boundary-layer width (for `switch = "boundary-layer"` and controller `dnn-ism-bl`).
    #[serde(default = "default_eps")]
    pub eps: f64,
    /// Weight ablation.
    #[serde(default)]
    pub weights: WeightsCfg,
    /// The identifier.
    pub dnn: DnnCfg,
}

fn default_eps() -> f64 {
    0.05
}

impl Default for DnnIsmCfg {
    fn default() -> Self {
        Scenario::preset("paper")
            .expect("the paper preset parses")
            .controllers
            .dnn_ism
    }
}

/// The DNN identifier (13)-(14).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DnnCfg {
    /// Hurwitz `A0`, rows.
    pub a0: [[f64; 3]; 3],
    /// `K1` (scalar or 3x3).
    pub k1: ScalarOrMatrix,
    /// `K2` (scalar or 2x2).
    pub k2: ScalarOrMatrix,
    /// `P` (scalar or 3x3).
    pub p: ScalarOrMatrix,
    /// Leakage `alpha > 0`.
    pub alpha: f64,
    /// Barrier bound `Delta^+`.
    pub delta_bar: f64,
    /// Range of the uniform initial weights.
    #[serde(default = "default_w_range")]
    pub w_init_range: [f64; 2],
    /// Seed of the initial weights.
    #[serde(default)]
    pub w_init_seed: u64,
    /// Initial estimate `e_hat(0)`: a vector, or `"measured"` for `e_hat(0) = e(0)`.
    #[serde(default)]
    pub e_hat0: EHat0Cfg,
    /// Accept sigmoids with poles (a warning instead of an error).
    #[serde(default)]
    pub allow_sigmoid_poles: bool,
    /// Output-injection gain (extension; 0 = the paper's identifier).
    #[serde(default)]
    pub injection: f64,
    /// `sigma1`.
    pub sigma1: SigmoidCfg,
    /// `sigma2`.
    pub sigma2: SigmoidCfg,
}

/// The identifier's initial state.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum EHat0Cfg {
    /// An explicit vector (the paper: 0).
    Vector([f64; 3]),
    /// `"measured"`: start at the measured error, `Delta(0) = 0`.
    Named(EHat0Named),
}

/// Named initial states of the identifier.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum EHat0Named {
    /// `e_hat(0) = e(0)`.
    Measured,
}

impl Default for EHat0Cfg {
    fn default() -> Self {
        EHat0Cfg::Vector([0.0; 3])
    }
}

fn default_w_range() -> [f64; 2] {
    [0.0, 1.0]
}

/// Sigmoid parameters (eq. (11)) as printed: scale times vector.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SigmoidCfg {
    /// Scale of `a`.
    #[serde(default = "one")]
    pub a_scale: f64,
    /// `a~` (9 entries for sigma1, 2 for sigma2).
    pub a: Vec<f64>,
    /// Scale of `b`.
    #[serde(default = "one")]
    pub b_scale: f64,
    /// `b~`.
    pub b: Vec<f64>,
    /// Scale of `c`.
    #[serde(default = "one")]
    pub c_scale: f64,
    /// Rows of `c` (3 for sigma1, 2 for sigma2).
    pub c: Vec<[f64; 3]>,
    /// How sigma1's 9 entries take the 3 rows of `c` (sigma1 only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_mapping: Option<CMappingCfg>,
}

/// See [`CMapping`].
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CMappingCfg {
    /// Entry `(i, j)` uses row `i`.
    Row,
    /// Entry `(i, j)` uses row `j`.
    Column,
}

/// The controllers neurotrack knows, by their public names.
pub const CONTROLLERS: &[(&str, &str)] = &[
    (
        "dnn-ism",
        "the paper's DNN identifier + integral sliding mode (eqs. (13)-(21))",
    ),
    (
        "dnn-ism-bl",
        "dnn-ism with a boundary layer s/(|s|+eps) instead of s/|s|",
    ),
    (
        "ism",
        "the integral sliding mode without DNN (W = 0 ablation of dnn-ism)",
    ),
    ("c30", "Maghenem-Loria-Panteley, eq. (30) of the paper"),
    ("kanayama", "Kanayama et al. 1990"),
    (
        "super-twisting",
        "super-twisting sliding mode after Rochel et al. 2022",
    ),
];

fn err(field: &str, rule: impl Into<String>) -> Error {
    Error::config(field, rule)
}

fn matrix3(rows: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| rows[i][j])
}

fn scalar_or_matrix<const N: usize>(
    field: &str,
    v: &ScalarOrMatrix,
) -> Result<nalgebra::SMatrix<f64, N, N>> {
    match v {
        ScalarOrMatrix::Scalar(c) => Ok(nalgebra::SMatrix::<f64, N, N>::identity() * *c),
        ScalarOrMatrix::Rows(rows) => {
            if rows.len() != N || rows.iter().any(|r| r.len() != N) {
                return Err(err(field, format!("must be a scalar or a {N}x{N} matrix")));
            }
            Ok(nalgebra::SMatrix::<f64, N, N>::from_fn(|i, j| rows[i][j]))
        }
    }
}

fn require_spd<const N: usize>(field: &str, m: &nalgebra::SMatrix<f64, N, N>) -> Result<()> {
    if (m - m.transpose()).abs().max() > 1e-12 * m.abs().max().max(1.0) {
        return Err(err(field, "must be symmetric"));
    }
    let min = nalgebra::DMatrix::from_fn(N, N, |i, j| m[(i, j)])
        .symmetric_eigenvalues()
        .min();
    if !(min > 0.0) {
        return Err(err(
            field,
            format!("must be positive definite (smallest eigenvalue {min:.4e})"),
        ));
    }
    Ok(())
}

/// Largest real part of the eigenvalues of a 3x3 matrix.
pub fn max_real_eigenvalue(a: &Matrix3<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Deep-merge `over` into `base` (tables merge key by key; other values replace).
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            // A table that changes its `kind` (e.g. the reference) is replaced, not merged.
            (Some(toml::Value::Table(b)), toml::Value::Table(o))
                if o.get("kind").is_none() || o.get("kind") == b.get("kind") =>
            {
                merge(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn parse_table(text: &str, what: &str) -> Result<toml::Table> {
    text.parse::<toml::Table>().map_err(|e| Error::Parse {
        what: what.to_string(),
        message: e.to_string(),
    })
}

fn resolve(mut table: toml::Table, depth: usize) -> Result<toml::Table> {
    let Some(base) = table.remove("base") else {
        return Ok(table);
    };
    let name = base
        .as_str()
        .ok_or_else(|| err("base", "must be the name of a preset (a string)"))?;
    if depth > 8 {
        return Err(err("base", "presets inherit too deeply (a cycle?)"));
    }
    let text = preset_text(name)?;
    let mut resolved = resolve(parse_table(text, name)?, depth + 1)?;
    merge(&mut resolved, table);
    Ok(resolved)
}

/// The TOML text of a preset.
pub fn preset_text(name: &str) -> Result<&'static str> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            let names: Vec<_> = PRESETS.iter().map(|(n, _)| *n).collect();
            err(
                "preset",
                format!("unknown preset `{name}`; known: {}", names.join(", ")),
            )
        })
}

/// Check every float of a TOML value is finite; report the first offender's dotted path.
fn check_finite(v: &toml::Value, path: &str) -> Result<()> {
    match v {
        toml::Value::Float(x) if !x.is_finite() => Err(err(path, "must be a finite number")),
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                check_finite(v, &p)?;
            }
            Ok(())
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                check_finite(v, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

/// The longest horizon accepted, s (about 11.6 days of robot time).
pub const MAX_DURATION: f64 = 1e6;

/// The shortest horizon over which the reference's `v_max` and `omega_max` are scanned for the
/// derived `rho` and the LMI design, s.
pub const BOUNDS_HORIZON: f64 = 120.0;

/// Everything derived from a validated scenario that a run needs, plus warnings.
#[derive(Clone, Debug)]
pub struct Checked {
    /// `(lo, hi)` bounds of `d1` and `d2`.
    pub d_bounds: [(f64, f64); 2],
    /// `(v_min, v_max, omega_max)` of the reference over the horizon.
    pub ref_bounds: (f64, f64, f64),
}

impl Scenario {
    /// Parse a scenario from TOML text (`what` names the source in messages), resolving `base`.
    pub fn from_toml_str(text: &str, what: &str) -> Result<Self> {
        Self::from_table(Self::resolved_table(text, what)?, what)
    }

    /// Parse TOML text into a table with `base` resolved (presets merged in), not yet checked.
    /// Sweeps edit this table before turning it into a scenario with [`Self::from_table`].
    pub fn resolved_table(text: &str, what: &str) -> Result<toml::Table> {
        resolve(parse_table(text, what)?, 0)
    }

    /// A scenario from a resolved TOML table (no `base` key).
    pub fn from_table(table: toml::Table, what: &str) -> Result<Self> {
        let value = toml::Value::Table(table);
        check_finite(&value, "")?;
        value.try_into().map_err(|e: toml::de::Error| Error::Parse {
            what: what.to_string(),
            message: e.to_string(),
        })
    }

    /// Load an embedded preset.
    pub fn preset(name: &str) -> Result<Self> {
        Self::from_toml_str(preset_text(name)?, name)
    }

    /// Load a scenario file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The scenario as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// The reference.
    pub fn path(&self) -> Result<RefPath> {
        let curve = match &self.reference {
            ReferenceCfg::Waypoints { points, speed } => {
                return Ok(RefPath::Spline(Arc::new(WaypointSpline::new(
                    points, *speed,
                )?)));
            }
            ReferenceCfg::Lissajous {
                w0,
                a_x,
                a_y,
                center,
            } => Curve::Lissajous(Lissajous {
                w0: *w0,
                a_x: *a_x,
                a_y: *a_y,
                center: Vector2::from(*center),
            }),
            ReferenceCfg::Circle {
                radius,
                rate,
                phase,
                center,
            } => Curve::Circle(Circle {
                radius: *radius,
                rate: *rate,
                phase: *phase,
                center: Vector2::from(*center),
            }),
            ReferenceCfg::Line {
                start,
                speed,
                heading,
            } => Curve::Line(Line {
                start: Vector2::from(*start),
                speed: *speed,
                heading: *heading,
            }),
            ReferenceCfg::Sine {
                amplitude,
                wavenumber,
                speed_x,
                start,
            } => Curve::Sine(SinePath {
                amplitude: *amplitude,
                wavenumber: *wavenumber,
                speed_x: *speed_x,
                start: Vector2::from(*start),
            }),
        };
        Ok(RefPath::Curve(curve))
    }

    fn channel(cfg: &ChannelCfg, field: &str) -> Result<Disturbance> {
        let mut d = Disturbance::constant(cfg.offset);
        if cfg.sines.len() > MAX_SINES {
            return Err(err(
                &format!("{field}.sines"),
                format!("at most {MAX_SINES} sinusoids"),
            ));
        }
        for s in &cfg.sines {
            d.push_sine(Sine {
                amp: s.amp,
                freq: s.freq,
                phase: s.phase,
            });
        }
        if let Some(bl) = cfg.band_limited {
            use rand::{Rng, SeedableRng};
            if bl.n == 0 || cfg.sines.len() + bl.n > MAX_SINES {
                return Err(err(
                    &format!("{field}.band_limited.n"),
                    format!("must be >= 1, and sines + n at most {MAX_SINES}"),
                ));
            }
            if !(bl.max_freq > 0.0) || !(bl.amplitude >= 0.0) {
                return Err(err(
                    &format!("{field}.band_limited"),
                    "needs max_freq > 0 and amplitude >= 0",
                ));
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(bl.seed);
            for _ in 0..bl.n {
                let freq = bl.max_freq * (1.0 - rng.random::<f64>());
                let phase = 2.0 * std::f64::consts::PI * rng.random::<f64>();
                d.push_sine(Sine {
                    amp: bl.amplitude / bl.n as f64,
                    freq,
                    phase,
                });
            }
        }
        if let Some(n) = cfg.noise {
            if !(n.hold > 0.0) {
                return Err(err(&format!("{field}.noise.hold"), "must be > 0"));
            }
            if n.lo > n.hi {
                return Err(err(&format!("{field}.noise"), "lo must be <= hi"));
            }
            d.noise = Some(PiecewiseNoise {
                lo: n.lo,
                hi: n.hi,
                hold: n.hold,
                seed: n.seed,
            });
        }
        if let Some(b) = cfg.bursts {
            if !(b.period > 0.0) {
                return Err(err(&format!("{field}.bursts.period"), "must be > 0"));
            }
            if !(b.duration >= 0.0 && b.duration <= b.period) {
                return Err(err(
                    &format!("{field}.bursts.duration"),
                    "must be in [0, period]",
                ));
            }
            d.bursts = Some(SlipBursts {
                start: b.start,
                period: b.period,
                duration: b.duration,
                depth: b.depth,
            });
        }
        Ok(d)
    }

    /// The core simulation configuration (without validation of the paper's assumptions).
    pub fn sim_config(&self) -> Result<SimConfig> {
        Ok(SimConfig {
            dt: self.dt,
            pose0: Pose::new(
                self.initial_pose.x,
                self.initial_pose.y,
                self.initial_pose.theta,
            ),
            d1: Self::channel(&self.disturbance.d1, "disturbance.d1")?,
            d2: Self::channel(&self.disturbance.d2, "disturbance.d2")?,
            saturation: self.saturation.map(|s| (s.v_max, s.omega_max)),
            noise: self.noise.map(|n| MeasurementNoise {
                std: Vector3::from(n.std),
                seed: n.seed,
            }),
        })
    }

    /// Validate against the paper's assumptions and the simulator's rules; every violation names
    /// its field and rule. The DNN + ISM parameters are validated when that controller is built
    /// ([`Self::dnn_ism`]), so that a run of another controller does not depend on them.
    pub fn check(&self) -> Result<Checked> {
        if !(self.duration > 0.0) {
            return Err(err("duration", "must be > 0"));
        }
        if !(self.dt > 0.0) {
            return Err(err("dt", "must be > 0"));
        }
        if self.duration > MAX_DURATION {
            return Err(err(
                "duration",
                format!("must be <= {MAX_DURATION} s (the reference is checked on a 10 ms grid)"),
            ));
        }
        if self.dt > self.duration {
            return Err(err(
                "dt",
                format!("must be <= duration ({})", self.duration),
            ));
        }
        if self.duration / self.dt > 1e9 {
            return Err(err(
                "dt",
                "more than 1e9 steps: increase dt or shorten duration",
            ));
        }
        if !(self.window_start >= 0.0) {
            return Err(err("window_start", "must be >= 0"));
        }
        if !CONTROLLERS.iter().any(|(n, _)| *n == self.controller) {
            return Err(unknown_controller(&self.controller));
        }
        let cfg = self.sim_config()?;
        let mut d_bounds = [(0.0, 0.0); 2];
        for (i, (d, field)) in [(&cfg.d1, "disturbance.d1"), (&cfg.d2, "disturbance.d2")]
            .into_iter()
            .enumerate()
        {
            let (_, hi) = d.bounds();
            let d_max = match self.disturbance.d_max {
                Some(m) => m,
                None if hi < 1.0 => hi,
                None => {
                    return Err(err(
                        field,
                        format!("it can reach {hi:.4} but Assumption 1 (eq. (2)) requires d(t) <= d_max < 1"),
                    ))
                }
            };
            d_bounds[i] = d
                .check_assumption1(d_max)
                .map_err(|v| err(field, format!("{v} (Assumption 1, eq. (2))")))?;
        }
        // Assumption 2: 0 < v_min <= v_d(t) over the horizon.
        let path = self.path()?;
        if let RefPath::Spline(sp) = &path {
            if sp.end_time() < self.duration {
                return Err(err(
                    "reference.points",
                    format!(
                        "the waypoint path ends at t = {:.3} s (length {:.3} m at {} m/s), before duration = {} s",
                        sp.end_time(),
                        sp.length(),
                        self.reference_speed(),
                        self.duration
                    ),
                ));
            }
        }
        let (vmin, tmin, vmax, wmax) = self.reference_scan(&path);
        if !(vmin > 1e-9) {
            return Err(err(
                "reference",
                format!(
                    "v_d(t) = {vmin:.3e} at t = {tmin:.3} s but Assumption 2 requires 0 < v_min <= v_d(t) (the reference stops or reverses)"
                ),
            ));
        }
        if let Some(s) = self.saturation {
            if !(s.v_max > 0.0) {
                return Err(err("saturation.v_max", "must be > 0"));
            }
            if !(s.omega_max > 0.0) {
                return Err(err("saturation.omega_max", "must be > 0"));
            }
        }
        if let Some(n) = self.noise {
            if n.std.iter().any(|s| !(*s >= 0.0)) {
                return Err(err("noise.std", "standard deviations must be >= 0"));
            }
        }
        let c = &self.controllers;
        for (f, v) in [
            ("controllers.c30.kx", c.c30.kx),
            ("controllers.c30.ky", c.c30.ky),
            ("controllers.c30.ktheta", c.c30.ktheta),
            ("controllers.kanayama.kx", c.kanayama.kx),
            ("controllers.kanayama.ky", c.kanayama.ky),
            ("controllers.kanayama.ktheta", c.kanayama.ktheta),
            ("controllers.super_twisting.k1", c.super_twisting.k1),
            ("controllers.super_twisting.k2", c.super_twisting.k2),
            ("controllers.super_twisting.k3", c.super_twisting.k3),
        ] {
            if !(v > 0.0) {
                return Err(err(f, "must be > 0"));
            }
        }
        if !(c.super_twisting.k_lin >= 0.0) {
            return Err(err("controllers.super_twisting.k_lin", "must be >= 0"));
        }
        Ok(Checked {
            d_bounds,
            ref_bounds: (vmin, vmax, wmax),
        })
    }

    fn check_dnn_ism(&self, name: &str, warnings: &mut Vec<String>) -> Result<()> {
        let c = &self.controllers.dnn_ism;
        let f = "controllers.dnn_ism";
        if !(c.gamma > 0.0) {
            return Err(err(&format!("{f}.gamma"), "must be > 0 (Theorem 2)"));
        }
        if let Some(rho) = c.rho {
            if !(rho > 0.0) {
                return Err(err(&format!("{f}.rho"), "must be > 0 (eq. (20))"));
            }
        }
        if !(c.eps > 0.0) {
            return Err(err(&format!("{f}.eps"), "must be > 0"));
        }
        if let Some(s) = c.nominal_sign {
            if s != 1.0 && s != -1.0 {
                return Err(err(&format!("{f}.nominal_sign"), "must be 1 or -1"));
            }
        }
        let d = &c.dnn;
        let fd = "controllers.dnn_ism.dnn";
        let a0 = matrix3(&d.a0);
        let re = max_real_eigenvalue(&a0);
        if !(re < 0.0) {
            return Err(err(
                &format!("{fd}.a0"),
                format!("must be Hurwitz (eq. (10)); its eigenvalues reach real part {re:.4}"),
            ));
        }
        require_spd(
            &format!("{fd}.k1"),
            &scalar_or_matrix::<3>(&format!("{fd}.k1"), &d.k1)?,
        )?;
        require_spd(
            &format!("{fd}.k2"),
            &scalar_or_matrix::<2>(&format!("{fd}.k2"), &d.k2)?,
        )?;
        require_spd(
            &format!("{fd}.p"),
            &scalar_or_matrix::<3>(&format!("{fd}.p"), &d.p)?,
        )?;
        if !(d.alpha > 0.0) {
            return Err(err(&format!("{fd}.alpha"), "must be > 0 (eqs. (14)-(15))"));
        }
        if !(d.delta_bar > 0.0) {
            return Err(err(&format!("{fd}.delta_bar"), "must be > 0 (eq. (14))"));
        }
        if !(d.injection >= 0.0) {
            return Err(err(&format!("{fd}.injection"), "must be >= 0"));
        }
        if d.w_init_range[0] > d.w_init_range[1] {
            return Err(err(
                &format!("{fd}.w_init_range"),
                "must be [lo, hi] with lo <= hi",
            ));
        }
        let (s1, s2) = self.sigmoids()?;
        let mut poles = Vec::new();
        for (k, e) in s1.entries.iter().enumerate() {
            if let Some(p) = describe_singularity(e) {
                poles.push(format!("sigma1[{}][{}] {p}", k / 3, k % 3));
            }
        }
        for (k, e) in s2.entries.iter().enumerate() {
            if let Some(p) = describe_singularity(e) {
                poles.push(format!("sigma2[{k}] {p}"));
            }
        }
        if !poles.is_empty() {
            let msg = format!(
                "singular sigmoids (eq. (11) needs a, b of the same sign and a != 0): {}",
                poles.join("; ")
            );
            if d.allow_sigmoid_poles {
                warnings.push(format!("{fd}.sigma: {msg}"));
            } else {
                return Err(err(
                    &format!("{fd}.sigma1/sigma2"),
                    format!("{msg}; set allow_sigmoid_poles = true to run anyway"),
                ));
            }
        }
        // Initial barrier: Delta(0)^T P Delta(0) < Delta^+.
        let p = scalar_or_matrix::<3>("p", &d.p)?;
        let e0 = self.initial_error();
        let delta0 = self.e_hat0() - e0;
        let v0 = delta0.dot(&(p * delta0));
        let learning = self.controllers.dnn_ism.weights == WeightsCfg::Adaptive && name != "ism";
        if learning && !(v0 < d.delta_bar) {
            return Err(err(
                &format!("{fd}.delta_bar"),
                format!(
                    "the barrier starts violated: Delta(0)^T P Delta(0) = {v0:.4} >= Delta^+ = {} (eq. (14) needs Delta^+ > the initial value)",
                    d.delta_bar
                ),
            ));
        }
        Ok(())
    }

    /// `(v_min, t_at_v_min)` over `[0, T]` (Assumption 2) and `(v_max, omega_max)` over
    /// `[0, max(T, BOUNDS_HORIZON)]` (for rho and the design, so they do not depend on the run
    /// length). The scans cost up to ~10^5 reference evaluations; sweeps check thousands of
    /// scenarios that share a reference, so results are memoised by (reference, T, dt).
    fn reference_scan(&self, path: &RefPath) -> (f64, f64, f64, f64) {
        use std::collections::HashMap;
        use std::sync::{Mutex, OnceLock};
        type Key = (String, u64, u64);
        type Scan = (f64, f64, f64, f64);
        static CACHE: OnceLock<Mutex<HashMap<Key, Scan>>> = OnceLock::new();
        let key = (
            format!("{:?}", self.reference),
            self.duration.to_bits(),
            self.dt.to_bits(),
        );
        let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
        if let Some(v) = cache.lock().ok().and_then(|c| c.get(&key).copied()) {
            return v;
        }
        let scan_step = self.dt.min(0.01);
        let (vmin, tmin, _, _) = scan_velocities(path, self.duration, scan_step);
        let (_, _, vmax, wmax) = if matches!(path, RefPath::Spline(_)) {
            scan_velocities(path, self.duration, scan_step)
        } else {
            scan_velocities(path, self.duration.max(BOUNDS_HORIZON), scan_step.max(1e-3))
        };
        let v = (vmin, tmin, vmax, wmax);
        if let Ok(mut c) = cache.lock() {
            if c.len() > 4096 {
                c.clear();
            }
            c.insert(key, v);
        }
        v
    }

    fn reference_speed(&self) -> f64 {
        match &self.reference {
            ReferenceCfg::Waypoints { speed, .. } => *speed,
            _ => f64::NAN,
        }
    }

    /// The identifier's initial state `e_hat(0)`.
    pub fn e_hat0(&self) -> Vector3<f64> {
        match &self.controllers.dnn_ism.dnn.e_hat0 {
            EHat0Cfg::Vector(v) => Vector3::from(*v),
            EHat0Cfg::Named(EHat0Named::Measured) => self.initial_error(),
        }
    }

    /// The tracking error (4) at `t = 0`.
    pub fn initial_error(&self) -> Vector3<f64> {
        let Ok(path) = self.path() else {
            return Vector3::repeat(f64::NAN);
        };
        let r = neurotrack_core::reference::sample(&path, 0.0, path.theta_d0());
        let p = &self.initial_pose;
        neurotrack_core::error::tracking_error(&Pose::new(p.x, p.y, p.theta), &r)
    }

    /// The sigmoids of the DNN (eq. (11)).
    pub fn sigmoids(&self) -> Result<(Sigmoid1, Sigmoid2)> {
        let d = &self.controllers.dnn_ism.dnn;
        let fd = "controllers.dnn_ism.dnn";
        let s = &d.sigma1;
        if s.a.len() != 9 || s.b.len() != 9 || s.c.len() != 3 {
            return Err(err(
                &format!("{fd}.sigma1"),
                "needs 9 entries in a and b and 3 rows in c",
            ));
        }
        let a: [f64; 9] = core::array::from_fn(|k| s.a_scale * s.a[k]);
        let b: [f64; 9] = core::array::from_fn(|k| s.b_scale * s.b[k]);
        let c = Matrix3::from_fn(|i, j| s.c_scale * s.c[i][j]);
        let map = match s.c_mapping.unwrap_or(CMappingCfg::Row) {
            CMappingCfg::Row => CMapping::Row,
            CMappingCfg::Column => CMapping::Column,
        };
        let s1 = Sigmoid1::from_printed(&a, &b, &c, map);
        let s = &d.sigma2;
        if s.a.len() != 2 || s.b.len() != 2 || s.c.len() != 2 {
            return Err(err(
                &format!("{fd}.sigma2"),
                "needs 2 entries in a and b and 2 rows in c",
            ));
        }
        if s.c_mapping.is_some() {
            return Err(err(
                &format!("{fd}.sigma2.c_mapping"),
                "applies to sigma1 only",
            ));
        }
        let s2 = Sigmoid2 {
            entries: core::array::from_fn(|k| SigmoidEntry {
                a: s.a_scale * s.a[k],
                b: s.b_scale * s.b[k],
                c: Vector3::from(s.c[k]) * s.c_scale,
            }),
        };
        Ok((s1, s2))
    }

    /// The switching gain `rho` of (20): the configured one, or the derived
    /// `rho = (|d|_max sqrt(omega_max^2 + v_max^2) + gamma) / (1 + d_min)`
    /// (docs/paper-notes.md, eq. (20)).
    pub fn rho(&self, checked: &Checked) -> f64 {
        let c = &self.controllers.dnn_ism;
        if let Some(r) = c.rho {
            return r;
        }
        let [(l1, h1), (l2, h2)] = checked.d_bounds;
        let dabs = l1.abs().max(h1.abs()).max(l2.abs()).max(h2.abs());
        let dmin = l1.min(l2).min(0.0);
        let (_, vmax, wmax) = checked.ref_bounds;
        (dabs * (wmax * wmax + vmax * vmax).sqrt() + c.gamma) / (1.0 + dmin)
    }

    /// Validate and build the DNN + ISM controller for one of its names (`dnn-ism`,
    /// `dnn-ism-bl`, `ism`); returns it with the validation warnings.
    pub fn dnn_ism(&self, name: &str, checked: &Checked) -> Result<(DnnIsm, Vec<String>)> {
        let mut warnings = Vec::new();
        self.check_dnn_ism(name, &mut warnings)?;
        let c = &self.controllers.dnn_ism;
        let d = &c.dnn;
        let (sigma1, sigma2) = self.sigmoids()?;
        let mut weights = match c.weights {
            WeightsCfg::Adaptive => WeightMode::Adaptive,
            WeightsCfg::Frozen => WeightMode::Frozen,
            WeightsCfg::Off => WeightMode::Off,
        };
        let mut opts = match c.reading {
            ReadingCfg::AsPrinted => Reading::AsPrinted,
            ReadingCfg::Working => Reading::Working,
        }
        .options();
        if let Some(v) = c.surface_on_measured {
            opts.surface_on_measured = v;
        }
        if let Some(v) = c.nominal_on_measured {
            opts.nominal_on_measured = v;
        }
        if let Some(v) = c.nominal_sign {
            opts.nominal_sign = v;
        }
        if c.switch == SwitchCfg::BoundaryLayer || name == "dnn-ism-bl" {
            opts.switch = SwitchLaw::BoundaryLayer { eps: c.eps };
        }
        if name == "ism" {
            weights = WeightMode::Off;
        }
        let id = DnnParams {
            a0: matrix3(&d.a0),
            k1: scalar_or_matrix::<3>("k1", &d.k1)?,
            k2: scalar_or_matrix::<2>("k2", &d.k2)?,
            p: scalar_or_matrix::<3>("p", &d.p)?,
            alpha: d.alpha,
            delta_bar: d.delta_bar,
            sigma1,
            sigma2,
            injection: d.injection,
            weights,
        };
        let (w1, w2) = initial_weights(d);
        let k = Matrix2x3::from_fn(|i, j| c.k[i][j]);
        let mut ctl = DnnIsm::new(id, k, self.rho(checked), opts, w1, w2);
        ctl.e_hat_0 = self.e_hat0();
        Ok((ctl, warnings))
    }
}

/// The initial weights: uniform in `w_init_range` from a ChaCha8 stream seeded by `w_init_seed`,
/// `W1` row-major first, then `W2`.
pub fn initial_weights(d: &DnnCfg) -> (Matrix3<f64>, Matrix2<f64>) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(d.w_init_seed);
    let [lo, hi] = d.w_init_range;
    let mut draw = || lo + (hi - lo) * rng.random::<f64>();
    let w1 = Matrix3::from_row_iterator((0..9).map(|_| draw()));
    let w2 = Matrix2::from_row_iterator((0..4).map(|_| draw()));
    (w1, w2)
}

fn describe_singularity(e: &SigmoidEntry) -> Option<String> {
    match e.pole() {
        Singularity::None => None,
        Singularity::Pole { level } => Some(format!(
            "(a = {}, b = {}) has a pole at c^T e = {level:.4}",
            e.a, e.b
        )),
        Singularity::Unbounded => Some(format!("(a = 0, b = {}) is unbounded", e.b)),
        Singularity::Degenerate => Some("is identically infinite".to_string()),
    }
}

/// The error for an unknown controller name, listing the known ones.
pub fn unknown_controller(name: &str) -> Error {
    let names: Vec<_> = CONTROLLERS.iter().map(|(n, _)| *n).collect();
    err(
        "controller",
        format!("unknown controller `{name}`; known: {}", names.join(", ")),
    )
}
