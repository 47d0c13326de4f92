//! The DNN + ISM controller's configuration (`[controllers.dnn_ism]`): the TOML shape differs from
//! the law's parameters (the reading, a derived `rho`, `P` as a scalar or a matrix, the sigmoids
//! as printed, the `W(0)` seed), so this one application type holds it and builds the core's
//! [`DnnIsm`].

use crate::error::Result;
use crate::scenario::rules::{one, ScalarOrMatrix};
use nalgebra::{Matrix2, Matrix3};
use neurotrack_core::{SigmoidEntry, Singularity};
use serde::{Deserialize, Serialize};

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
    /// The paper preset's `[controllers.dnn_ism]`.
    fn default() -> Self {
        let text = crate::scenario::presets::preset_text("paper").expect("the paper preset");
        let mut table: toml::Table = toml::from_str(text).expect("the paper preset parses");
        table
            .remove("controllers")
            .and_then(|c| c.as_table().and_then(|c| c.get("dnn_ism")).cloned())
            .expect("the paper preset has [controllers.dnn_ism]")
            .try_into()
            .expect("the paper preset's [controllers.dnn_ism] parses")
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

/// See [`neurotrack_core::CMapping`].
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CMappingCfg {
    /// Entry `(i, j)` uses row `i`.
    Row,
    /// Entry `(i, j)` uses row `j`.
    Column,
}

/// The initial weights: uniform in `w_init_range` from a ChaCha8 stream seeded by `w_init_seed`,
/// `W1` row-major first, then `W2`.
pub(crate) fn initial_weights(d: &DnnCfg) -> (Matrix3<f64>, Matrix2<f64>) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(d.w_init_seed);
    let [lo, hi] = d.w_init_range;
    let mut draw = || lo + (hi - lo) * rng.random::<f64>();
    let w1 = Matrix3::from_row_iterator((0..9).map(|_| draw()));
    let w2 = Matrix2::from_row_iterator((0..4).map(|_| draw()));
    (w1, w2)
}

pub(crate) fn describe_singularity(e: &SigmoidEntry) -> Option<String> {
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

/// The overflow bounds of the identifier: every entry of `k1`, `k2`, `p` at most
/// [`crate::limits::MAX_PARAMETER_MAGNITUDE`], `w_init_range` within
/// `±`[`crate::limits::MAX_INITIAL_WEIGHT`].
pub(crate) fn check_identifier_bounds(d: &DnnCfg) -> Result<()> {
    use crate::scenario::rules::check_magnitude;
    let fd = "controllers.dnn_ism.dnn";
    let entries = |m: &ScalarOrMatrix| -> Vec<f64> {
        match m {
            ScalarOrMatrix::Scalar(c) => vec![*c],
            ScalarOrMatrix::Rows(r) => r.iter().flatten().copied().collect(),
        }
    };
    for (f, m) in [("k1", &d.k1), ("k2", &d.k2), ("p", &d.p)] {
        check_magnitude(
            &format!("{fd}.{f}"),
            entries(m),
            crate::limits::MAX_PARAMETER_MAGNITUDE,
        )?;
    }
    check_magnitude(
        &format!("{fd}.w_init_range"),
        d.w_init_range,
        crate::limits::MAX_INITIAL_WEIGHT,
    )
}
