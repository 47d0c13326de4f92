//! The DNN + ISM controller's configuration (`[controllers.dnn_ism]`): the TOML shape differs from
//! the law's parameters (the reading, a derived `rho`, `P` as a scalar or a matrix, the sigmoids
//! as printed, the `W(0)` seed), so this one application type holds it and builds the core's
//! [`DnnIsm`].

use crate::controllers::ControllerKind;
use crate::error::Result;
use crate::scenario::schema::one;
use crate::scenario::validate::{err, matrix3, require_spd, scalar_or_matrix};
use crate::scenario::{Checked, Scenario};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector3};
use neurotrack_core::prelude::*;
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

impl Scenario {
    fn check_dnn_ism(
        &self,
        kind: ControllerKind,
        warnings: &mut Vec<crate::error::Warning>,
    ) -> Result<()> {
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
        neurotrack_design::linalg::check_hurwitz(&a0)
            .map_err(|rule| err(&format!("{fd}.a0"), format!("{rule} (eq. (10))")))?;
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
        check_identifier_bounds(d)?;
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
                warnings.push(crate::error::Warning {
                    field: format!("{fd}.sigma"),
                    summary: format!(
                        "{} singular sigmoid entries, accepted by allow_sigmoid_poles",
                        poles.len()
                    ),
                    detail: msg,
                });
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
        let learning =
            self.controllers.dnn_ism.weights == WeightsCfg::Adaptive && kind != ControllerKind::Ism;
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

    /// The identifier's initial state `e_hat(0)`.
    pub fn e_hat0(&self) -> Vector3<f64> {
        match &self.controllers.dnn_ism.dnn.e_hat0 {
            EHat0Cfg::Vector(v) => Vector3::from(*v),
            EHat0Cfg::Named(EHat0Named::Measured) => self.initial_error(),
        }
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
        let [(l1, h1), (l2, h2)] = checked.d_bounds();
        let dabs = l1.abs().max(h1.abs()).max(l2.abs()).max(h2.abs());
        let dmin = l1.min(l2).min(0.0);
        let (_, vmax, wmax) = checked.ref_bounds();
        (dabs * (wmax * wmax + vmax * vmax).sqrt() + c.gamma) / (1.0 + dmin)
    }

    /// Validate and build the DNN + ISM controller for one of its kinds (`dnn-ism`,
    /// `dnn-ism-bl`, `ism`); returns it with the validation warnings.
    pub fn dnn_ism(
        &self,
        kind: ControllerKind,
        checked: &Checked,
    ) -> Result<(DnnIsm, Vec<crate::error::Warning>)> {
        let mut warnings = Vec::new();
        self.check_dnn_ism(kind, &mut warnings)?;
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
            // Checked above: 1 or -1.
            opts.nominal_sign = if v > 0.0 {
                NominalSign::Plus
            } else {
                NominalSign::Minus
            };
        }
        if c.switch == SwitchCfg::BoundaryLayer || kind == ControllerKind::DnnIsmBl {
            opts.switch = SwitchLaw::BoundaryLayer { eps: c.eps };
        }
        if kind == ControllerKind::Ism {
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
        let mut ctl = DnnIsm::builder(id, self.rho(checked))
            .gain(k)
            .options(opts)
            .initial_weights(w1, w2)
            .build();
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

/// The overflow bounds of the identifier: every entry of `k1`, `k2`, `p` at most
/// [`crate::limits::MAX_PARAMETER_MAGNITUDE`], `w_init_range` within
/// `±`[`crate::limits::MAX_INITIAL_WEIGHT`].
fn check_identifier_bounds(d: &DnnCfg) -> Result<()> {
    use crate::scenario::validate::check_magnitude;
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
