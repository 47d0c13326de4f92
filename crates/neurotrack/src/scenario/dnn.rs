//! The DNN + ISM controller of a scenario: its section (`[controllers.dnn_ism]`, the types of
//! `controllers/dnn_ism.rs`) checked against the paper's rules and built into the core's
//! [`DnnIsm`](neurotrack_core::controllers::DnnIsm), with the derived `rho` of eq. (20).

use super::rules::{err, matrix3, require_spd, scalar_or_matrix, Checked};
use super::Scenario;
use crate::controllers::dnn_ism::{
    check_identifier_bounds, describe_singularity, initial_weights, CMappingCfg, EHat0Cfg,
    EHat0Named, ReadingCfg, SwitchCfg, WeightsCfg,
};
use crate::controllers::kind::ControllerKind;
use crate::error::Result;
use nalgebra::{Matrix2x3, Matrix3, Vector3};
use neurotrack_core::prelude::*;
use neurotrack_core::SigmoidEntry;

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

    /// In the working reading without an explicit `nominal_sign` (its default `u0 = -K e`), a `K`
    /// for which `-K` leaves the nominal loop of Theorem 2 unstable (`max Re eig(A + B (-K)) >=
    /// 0` over the design model's vertices) while `+K` stabilises it is a `K` designed for
    /// `u0 = +K e` (`neurotrack design`'s): refused, naming `nominal_sign`, rather than run into
    /// its barrier. An explicit `nominal_sign` (and the as-printed reading) is taken as given.
    fn check_nominal_sign(&self, checked: &Checked) -> Result<()> {
        let c = &self.controllers.dnn_ism;
        if c.nominal_sign.is_some() || c.reading != ReadingCfg::Working {
            return Ok(());
        }
        let k = Matrix2x3::from_fn(|i, j| c.k[i][j]);
        let minus = crate::design::nominal_closed_loop_max_re(self, checked, &-k);
        let plus = crate::design::nominal_closed_loop_max_re(self, checked, &k);
        if minus >= 0.0 && plus < 0.0 {
            return Err(err(
                "controllers.dnn_ism.nominal_sign",
                format!(
                    "not set, so u0 = -K e (the working reading's default); with this K that leaves the nominal loop unstable (max Re eig(A - B K) = {minus:.4} over the design model's vertices) while u0 = +K e stabilises it ({plus:.4}): a K from `neurotrack design` needs nominal_sign = 1 (set it with K, or use `--design` / Scenario.apply_design)"
                ),
            ));
        }
        Ok(())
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
        self.check_nominal_sign(checked)?;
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
        let ctl = DnnIsm::builder(id, self.rho(checked))
            .gain(k)
            .options(opts)
            .initial_weights(w1, w2)
            .e_hat0(self.e_hat0())
            .build();
        Ok((ctl, warnings))
    }
}
