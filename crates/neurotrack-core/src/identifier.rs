//! The DNN identifier of the tracking error, eq. (13), with the barrier learning laws, eq. (14).

use crate::ode::OdeState;
use crate::paper;
use crate::sigmoid::{ExpCache, Sigmoid1, Sigmoid2};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

/// Parameters of the identifier (13)-(14).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DnnParams {
    /// Hurwitz matrix `A0` (eq. (10)).
    pub a0: Matrix3<f64>,
    /// Learning gain `K1` (3x3, positive definite), eq. (14).
    pub k1: Matrix3<f64>,
    /// Learning gain `K2` (2x2, positive definite), eq. (14).
    pub k2: Matrix2<f64>,
    /// Weight matrix `P` of the barrier `Delta^T P Delta` (eq. (14), from (15)).
    pub p: Matrix3<f64>,
    /// Leakage `alpha > 0` of the learning laws (14).
    pub alpha: f64,
    /// Barrier bound `Delta^+` (eq. (14)).
    pub delta_bar: f64,
    /// Activation `sigma1` (eq. (11)).
    pub sigma1: Sigmoid1,
    /// Activation `sigma2` (eq. (11)).
    pub sigma2: Sigmoid2,
    /// Output-injection gain `l >= 0` (extension, not in the paper: `0` reproduces (13)); adds
    /// `-l Delta` to `e_hat'`, turning the parallel identifier (13) into a series-parallel one.
    pub injection: f64,
    /// How the weights evolve (the paper: [`WeightMode::Adaptive`]).
    pub weights: WeightMode,
}

/// Ablation switch for the weights of the identifier.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WeightMode {
    /// The learning laws (14).
    #[default]
    Adaptive,
    /// Weights frozen at their initial values.
    Frozen,
    /// No DNN: `W1 = W2 = 0` for all time.
    Off,
}

/// State of the identifier: `e_hat` and the weights `W1`, `W2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DnnState {
    /// The estimate `e_hat` of the tracking error.
    pub e_hat: Vector3<f64>,
    /// Weights `W1` (3x3).
    pub w1: Matrix3<f64>,
    /// Weights `W2` (2x2).
    pub w2: Matrix2<f64>,
}

impl OdeState for DnnState {
    #[inline(always)]
    fn axpy(&self, h: f64, k: &Self) -> Self {
        Self {
            e_hat: self.e_hat + k.e_hat * h,
            w1: self.w1 + k.w1 * h,
            w2: self.w2 + k.w2 * h,
        }
    }
    fn all_finite(&self) -> bool {
        self.e_hat.all_finite() && self.w1.all_finite() && self.w2.all_finite()
    }
    fn max_abs(&self) -> f64 {
        self.e_hat
            .max_abs()
            .max(self.w1.max_abs())
            .max(self.w2.max_abs())
    }
}

/// The barrier was reached: `Gamma = Delta^+ - Delta^T P Delta <= 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarrierCrossed {
    /// `Delta^T P Delta` at the crossing.
    pub value: f64,
    /// `Delta^+`.
    pub bound: f64,
}

/// The activations and derived quantities at one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Activations {
    /// `sigma1(e)`.
    pub s1: Matrix3<f64>,
    /// `sigma2(e)`.
    pub s2: Vector2<f64>,
    /// Smallest `|denominator|` of the entries.
    pub min_abs_den: f64,
    /// Bit mask of entries with a negative denominator (sigma1 bits 0..9, sigma2 bits 9..11).
    pub negative: u16,
}

impl DnnParams {
    /// The paper's identifier (Sec. IV-A), as in preset `paper`, from [`crate::paper`]: `A0` as
    /// printed, `K1 = 10.5 I`, `K2 = 10.7 I`, `P = 2800 I` ([`paper::p`]; printed 280 I,
    /// [`paper::p_printed`]; docs/paper-notes.md, eq. (14)), `alpha = 1` (not given),
    /// `Delta^+ = 15`, the printed sigmoids with the row mapping.
    pub fn paper() -> Self {
        Self {
            a0: paper::a0(),
            k1: paper::k1(),
            k2: paper::k2(),
            p: paper::p(),
            alpha: paper::ALPHA,
            delta_bar: paper::DELTA_BAR,
            sigma1: Sigmoid1::paper(crate::sigmoid::CMapping::Row),
            sigma2: Sigmoid2::paper(),
            injection: 0.0,
            weights: WeightMode::Adaptive,
        }
    }

    /// `sigma1(e)`, `sigma2(e)` with the pole monitor data.
    #[inline]
    pub fn activations(&self, e: &Vector3<f64>) -> Activations {
        // One exp per distinct c vector across both activations (bit-identical results).
        let mut cache = ExpCache::new();
        let (s1, m1, n1) = self.sigma1.eval_with(e, &mut cache);
        let (s2, m2, n2) = self.sigma2.eval_with(e, &mut cache);
        Activations {
            s1,
            s2,
            min_abs_den: m1.min(m2),
            negative: n1 | (n2 << 9),
        }
    }

    /// `Delta^T P Delta` with `Delta = e_hat - e`.
    #[inline]
    pub fn barrier_value(&self, e_hat: &Vector3<f64>, e: &Vector3<f64>) -> f64 {
        let delta = e_hat - e;
        delta.dot(&(self.p * delta))
    }

    /// The identifier's vector field: eq. (13) for `e_hat'` and eq. (14) for `W1'`, `W2'`,
    /// evaluated at the measured error `e` and virtual input `tau`:
    ///
    /// `e_hat' = (A0 + W1 sigma1(e)) e_hat + B (tau + W2 sigma2(e)) - l Delta`,
    /// `W1' = -alpha W1 - K1 P Delta e_hat^T sigma1^T(e) / Gamma`,
    /// `W2' = -alpha W2 - K2 B^T P Delta sigma2^T(e) / Gamma`,
    /// `Gamma = Delta^+ - Delta^T P Delta`, `Delta = e_hat - e`.
    ///
    /// Never divides by a non-positive `Gamma`: with adaptive weights it returns
    /// [`BarrierCrossed`] instead. With frozen or no weights `Gamma` is not used (nor enforced).
    #[inline]
    pub fn rate(
        &self,
        e: &Vector3<f64>,
        tau: &Vector2<f64>,
        x: &DnnState,
        act: &Activations,
    ) -> Result<DnnState, BarrierCrossed> {
        let delta = x.e_hat - e;
        let p_delta = self.p * delta;
        let value = delta.dot(&p_delta);
        let gamma = self.delta_bar - value;
        // The barrier constrains the learning laws; without learning nothing divides by Gamma.
        if self.weights == WeightMode::Adaptive && !(gamma > 0.0) {
            return Err(BarrierCrossed {
                value,
                bound: self.delta_bar,
            });
        }
        let s1e = act.s1 * x.e_hat;
        let matched = tau + x.w2 * act.s2;
        let mut e_hat_rate = self.a0 * x.e_hat + x.w1 * s1e - delta * self.injection;
        e_hat_rate[0] += matched[0];
        e_hat_rate[1] += matched[1];
        let (w1, w2) = match self.weights {
            WeightMode::Adaptive => {
                let inv = 1.0 / gamma;
                // P Delta e_hat^T sigma1^T = (P Delta) (sigma1 e_hat)^T.
                let w1 = -self.alpha * x.w1 - self.k1 * (p_delta * s1e.transpose()) * inv;
                let bt_p_delta = Vector2::new(p_delta[0], p_delta[1]);
                let w2 = -self.alpha * x.w2 - self.k2 * (bt_p_delta * act.s2.transpose()) * inv;
                (w1, w2)
            }
            WeightMode::Frozen | WeightMode::Off => (Matrix3::zeros(), Matrix2::zeros()),
        };
        Ok(DnnState {
            e_hat: e_hat_rate,
            w1,
            w2,
        })
    }
}

/// `B^+ = (B^T B)^{-1} B^T` for the paper's `B` (eq. (8)): the first two rows of `I_3`.
pub fn b_pinv_apply(v: &Vector3<f64>) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}

/// `B_perp (B_perp)^+` for the paper's `B`: the projector on the third coordinate.
pub fn unmatched_projector() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}
