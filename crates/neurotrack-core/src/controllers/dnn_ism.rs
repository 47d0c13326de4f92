//! The paper's controller: DNN identifier (13)-(14) + integral sliding mode (17)-(21), with the
//! nominal feedback (19).
//!
//! One function per equation, each usable on its own:
//! - (17) [`phi1`] `= B_perp (B_perp)^+ W1 sigma1(e) e_hat` and
//!   [`phi2`] `= B^+ W1 sigma1(e) e_hat + W2 sigma2(e)`;
//! - (19) [`nominal_control`] `u0 = K e_hat` (and [`nominal_control_working`], `u0 = -K e`);
//! - (20) [`robust_control`] `u1 = -phi2 - rho (GB)^T s / ||(GB)^T s||`;
//! - (21) [`sliding_variable`] `s = G (e_hat(t) - e_hat(0)) - G xi(t)` with the integral state
//!   `xi = int_0^t (A0 e_hat + B u0 + phi1)`, whose rate is [`sliding_integrand`];
//! - (9) `tau = u0 + u1`, and the robot's inputs from `tau` by the inverse of eq. (6).
//!
//! `G = B^+` (Sec. IV-B), so `GB = I_2` and `(GB)^T s = s`. [`DnnIsm`] runs them in this order
//! once per sample ([`Controller::sample`]) and integrates `xi` with the identifier
//! ([`Controller::rate`]).
//!
//! [`Reading::AsPrinted`] implements these equations literally. [`Reading::Working`] builds `s` on
//! the measured `e` and uses `u0 = -K e`; docs/paper-notes.md explains why the printed reading
//! cannot track and why this one is the smallest change that does.

use super::{Context, Controller, Diagnostics, Fault};
use crate::error::virtual_inputs;
use crate::identifier::{Activations, DnnParams, DnnState, WeightMode};
use crate::math::cos;
use crate::ode::OdeState;
use crate::plant::Input;
use crate::sigmoid::DenominatorMonitor;
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};

/// Which reading of the paper's ISM to implement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reading {
    /// Eqs. (19)-(21) as printed: `s` on `e_hat`, `u0 = K e_hat`.
    AsPrinted,
    /// `s` on the measured `e`, `u0 = -K e`.
    Working,
}

/// The discontinuous part of `u1` (20).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SwitchLaw {
    /// The unit vector `s / |s|` of eq. (20) (0 at `s = 0`).
    Unit,
    /// A boundary layer `s / (|s| + eps)`: continuous, removes chattering.
    BoundaryLayer {
        /// Layer width `eps > 0`.
        eps: f64,
    },
}

/// The options that distinguish the readings, explicit so a configuration can mix them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DnnIsmOptions {
    /// Build the sliding variable (21) on the measured `e` instead of `e_hat`.
    pub surface_on_measured: bool,
    /// Feed back the measured `e` in (19) instead of `e_hat`.
    pub nominal_on_measured: bool,
    /// Sign of the nominal feedback: `u0 = sign K x` (`+1` as printed).
    pub nominal_sign: NominalSign,
    /// The switching law of (20).
    pub switch: SwitchLaw,
}

/// The sign of the nominal feedback (19): `u0 = K x` as printed, or `u0 = -K x` (the working
/// reading, [`nominal_control_working`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NominalSign {
    /// `u0 = K x`, eq. (19) as printed.
    Plus,
    /// `u0 = -K x`.
    Minus,
}

impl NominalSign {
    /// `u` with this sign (`-u` exactly for [`NominalSign::Minus`]).
    #[inline]
    pub fn apply(self, u: Vector2<f64>) -> Vector2<f64> {
        match self {
            NominalSign::Plus => u,
            NominalSign::Minus => -u,
        }
    }

    /// The sign as the number `+1` or `-1` (the TOML field `nominal_sign`).
    pub fn as_f64(self) -> f64 {
        match self {
            NominalSign::Plus => 1.0,
            NominalSign::Minus => -1.0,
        }
    }
}

impl SwitchLaw {
    /// The direction of the switching term of eq. (20), `(GB)^T s / ||(GB)^T s||` with `GB = I`:
    /// `s / ||s||` (0 at `s = 0`), or `s / (||s|| + eps)` for the boundary layer.
    #[inline]
    pub fn direction(self, s: &Vector2<f64>) -> Vector2<f64> {
        let n = s.norm();
        match self {
            SwitchLaw::Unit if n > 0.0 => s / n,
            SwitchLaw::Unit => Vector2::zeros(),
            SwitchLaw::BoundaryLayer { eps } => s / (n + eps),
        }
    }
}

/// Eq. (17), the unmatched part of the DNN: `phi1 = B_perp (B_perp)^+ W1 sigma1(e) e_hat`.
///
/// For the paper's `B = [I_2; 0]`, `B_perp (B_perp)^+` is the projector on the third coordinate
/// ([`unmatched_projector`](crate::identifier::unmatched_projector)), so `phi1 = (0, 0,
/// (W1 sigma1 e_hat)_3)`.
#[inline]
pub fn phi1(w1: &Matrix3<f64>, sigma1: &Matrix3<f64>, e_hat: &Vector3<f64>) -> Vector3<f64> {
    let w1s = w1 * (sigma1 * e_hat);
    Vector3::new(0.0, 0.0, w1s[2])
}

/// Eq. (17), the matched part of the DNN: `phi2 = B^+ W1 sigma1(e) e_hat + W2 sigma2(e)`, with
/// `B^+` the first two coordinates ([`b_pinv_apply`](crate::identifier::b_pinv_apply)).
#[inline]
pub fn phi2(
    w1: &Matrix3<f64>,
    w2: &Matrix2<f64>,
    sigma1: &Matrix3<f64>,
    sigma2: &Vector2<f64>,
    e_hat: &Vector3<f64>,
) -> Vector2<f64> {
    let w1s = w1 * (sigma1 * e_hat);
    Vector2::new(w1s[0], w1s[1]) + w2 * sigma2
}

/// Eq. (19), the nominal control `u0 = K e_hat`, as printed.
#[inline]
pub fn nominal_control(k: &Matrix2x3<f64>, e_hat: &Vector3<f64>) -> Vector2<f64> {
    k * e_hat
}

/// The working reading of eq. (19): `u0 = -K e` on the measured error `e`. With the paper's `K`,
/// `+K` gives the sliding dynamics of `(e1, e3)` a positive real root and `-K` makes them
/// Hurwitz for `v_d > 0` (docs/paper-notes.md, "The two readings of eqs. (19)-(21)").
#[inline]
pub fn nominal_control_working(k: &Matrix2x3<f64>, e: &Vector3<f64>) -> Vector2<f64> {
    -(k * e)
}

/// Eq. (20), the robust control `u1 = -phi2 - rho (GB)^T s / ||(GB)^T s||` with `G = B^+`
/// (`GB = I_2`); `switch` chooses the unit vector of (20) or a boundary layer.
#[inline]
pub fn robust_control(
    phi2: &Vector2<f64>,
    s: &Vector2<f64>,
    rho: f64,
    switch: SwitchLaw,
) -> Vector2<f64> {
    -phi2 - switch.direction(s) * rho
}

/// Eq. (21), the sliding variable `s = G (x(t) - x(0)) - G xi(t)`, `G = B^+`, where `x` is the
/// surface's error (`e_hat` as printed, the measured `e` in the working reading) and
/// `xi(t) = int_0^t (A0 x + B u0 + phi1)` the integral state (rate: [`sliding_integrand`]).
#[inline]
pub fn sliding_variable(x: &Vector3<f64>, x0: &Vector3<f64>, xi: &Vector3<f64>) -> Vector2<f64> {
    let xs = x - x0 - xi;
    Vector2::new(xs[0], xs[1])
}

/// Eq. (21), the integrand: `xi' = A0 x + B u0 + phi1`, with `B = [I_2; 0]` (eq. (8)) and
/// `phi1` from [`phi1`] (zero in its first two coordinates).
#[inline]
pub fn sliding_integrand(
    a0: &Matrix3<f64>,
    x: &Vector3<f64>,
    u0: &Vector2<f64>,
    phi1: &Vector3<f64>,
) -> Vector3<f64> {
    let mut xi = a0 * x;
    xi[0] += u0[0];
    xi[1] += u0[1];
    xi[2] += phi1[2];
    xi
}

impl Reading {
    /// The options of this reading (with the unit switching law of (20)).
    pub fn options(self) -> DnnIsmOptions {
        match self {
            Reading::AsPrinted => DnnIsmOptions {
                surface_on_measured: false,
                nominal_on_measured: false,
                nominal_sign: NominalSign::Plus,
                switch: SwitchLaw::Unit,
            },
            Reading::Working => DnnIsmOptions {
                surface_on_measured: true,
                nominal_on_measured: true,
                nominal_sign: NominalSign::Minus,
                switch: SwitchLaw::Unit,
            },
        }
    }
}

/// Continuous state of the DNN+ISM controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DnnIsmState {
    /// The identifier (13)-(14).
    pub id: DnnState,
    /// The integral of (21): `int_0^t (A0 x + B u0 + phi1)`, with `x` the surface's error.
    pub xi: Vector3<f64>,
}

impl OdeState for DnnIsmState {
    #[inline(always)]
    fn axpy(&self, h: f64, k: &Self) -> Self {
        Self {
            id: self.id.axpy(h, &k.id),
            xi: self.xi + k.xi * h,
        }
    }
    fn all_finite(&self) -> bool {
        self.id.all_finite() && self.xi.all_finite()
    }
    fn max_abs(&self) -> f64 {
        self.id.max_abs().max(self.xi.max_abs())
    }
}

/// The DNN + ISM controller of the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DnnIsm {
    /// Identifier parameters.
    pub id: DnnParams,
    /// Nominal gain `K` (19).
    pub k: Matrix2x3<f64>,
    /// Switching gain `rho` (20).
    pub rho: f64,
    /// Reading options.
    pub opts: DnnIsmOptions,
    /// Initial weights `W1(0)`.
    pub w1_0: Matrix3<f64>,
    /// Initial weights `W2(0)`.
    pub w2_0: Matrix2<f64>,
    /// Initial identifier state `e_hat(0)`.
    pub e_hat_0: Vector3<f64>,
    surface_origin: Vector3<f64>,
    monitor: DenominatorMonitor,
    last_negative: Option<u16>,
    diag: Diagnostics,
    /// What the last sample computed from its `e` alone; RK4's first stage evaluates
    /// [`Controller::rate`] at that same `e` and reuses it (bit-identical: pure functions of `e`).
    sampled: Option<SampledAt>,
}

/// The `e`-only terms of the last sample.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SampledAt {
    e: Vector3<f64>,
    act: Activations,
    cos_e1: f64,
}

impl DnnIsm {
    /// A controller from its parts; `w1_0`, `w2_0` are ignored (zero) when the identifier's
    /// weights are [`WeightMode::Off`].
    pub fn new(
        id: DnnParams,
        k: Matrix2x3<f64>,
        rho: f64,
        opts: DnnIsmOptions,
        w1_0: Matrix3<f64>,
        w2_0: Matrix2<f64>,
    ) -> Self {
        let off = id.weights == WeightMode::Off;
        Self {
            id,
            k,
            rho,
            opts,
            w1_0: if off { Matrix3::zeros() } else { w1_0 },
            w2_0: if off { Matrix2::zeros() } else { w2_0 },
            e_hat_0: Vector3::zeros(),
            surface_origin: Vector3::zeros(),
            monitor: DenominatorMonitor::default(),
            last_negative: None,
            diag: Diagnostics::default(),
            sampled: None,
        }
    }

    /// A builder: the identifier `id` and the switching gain `rho` (20) are required; the rest
    /// defaults to the paper's `K` ([`crate::paper::k`]), the working reading and zero initial
    /// weights.
    ///
    /// ```
    /// use neurotrack_core::prelude::*;
    /// let ctl = DnnIsm::builder(DnnParams::paper(), 2.25)
    ///     .options(Reading::AsPrinted.options())
    ///     .build();
    /// assert_eq!(ctl.k, DnnIsm::paper_k());
    /// ```
    pub fn builder(id: DnnParams, rho: f64) -> DnnIsmBuilder {
        DnnIsmBuilder {
            id,
            k: Self::paper_k(),
            rho,
            opts: Reading::Working.options(),
            w1_0: Matrix3::zeros(),
            w2_0: Matrix2::zeros(),
        }
    }

    /// The paper's gain `K` (Sec. IV-B), [`crate::paper::k`].
    pub fn paper_k() -> Matrix2x3<f64> {
        crate::paper::k()
    }

    /// How close the sigmoids came to a pole so far.
    pub fn monitor(&self) -> DenominatorMonitor {
        self.monitor
    }

    /// The barrier is enforced while the learning laws (14), which divide by `Gamma`, run.
    #[inline]
    fn enforce_barrier(&self) -> bool {
        self.id.weights == WeightMode::Adaptive
    }

    #[inline]
    fn surface_error(&self, ctx: &Context, x: &DnnIsmState) -> Vector3<f64> {
        if self.opts.surface_on_measured {
            ctx.e
        } else {
            x.id.e_hat
        }
    }
}

/// Builds a [`DnnIsm`] (from [`DnnIsm::builder`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DnnIsmBuilder {
    id: DnnParams,
    k: Matrix2x3<f64>,
    rho: f64,
    opts: DnnIsmOptions,
    w1_0: Matrix3<f64>,
    w2_0: Matrix2<f64>,
}

impl DnnIsmBuilder {
    /// The nominal gain `K` of (19).
    pub fn gain(mut self, k: Matrix2x3<f64>) -> Self {
        self.k = k;
        self
    }

    /// The reading options.
    pub fn options(mut self, opts: DnnIsmOptions) -> Self {
        self.opts = opts;
        self
    }

    /// The initial weights `W1(0)`, `W2(0)` (ignored when the weights are [`WeightMode::Off`]).
    pub fn initial_weights(mut self, w1: Matrix3<f64>, w2: Matrix2<f64>) -> Self {
        self.w1_0 = w1;
        self.w2_0 = w2;
        self
    }

    /// The controller, as [`DnnIsm::new`] builds it.
    pub fn build(self) -> DnnIsm {
        DnnIsm::new(self.id, self.k, self.rho, self.opts, self.w1_0, self.w2_0)
    }
}

impl Controller for DnnIsm {
    type State = DnnIsmState;
    /// The nominal control `u0` of the sample, used in the integral of (21).
    type Hold = Vector2<f64>;

    fn init(&mut self, ctx: &Context) -> Result<DnnIsmState, Fault> {
        let id = DnnState {
            e_hat: self.e_hat_0,
            w1: self.w1_0,
            w2: self.w2_0,
        };
        let value = self.id.barrier_value(&id.e_hat, &ctx.e);
        if self.enforce_barrier() && !(value < self.id.delta_bar) {
            return Err(Fault::BarrierViolated(crate::identifier::BarrierCrossed {
                value,
                bound: self.id.delta_bar,
            }));
        }
        let x = DnnIsmState {
            id,
            xi: Vector3::zeros(),
        };
        self.surface_origin = self.surface_error(ctx, &x);
        self.monitor = DenominatorMonitor::default();
        self.last_negative = None;
        self.sampled = None;
        Ok(x)
    }

    fn sample(&mut self, ctx: &Context, x: &DnnIsmState) -> Result<(Input, Vector2<f64>), Fault> {
        let act = self.id.activations(&ctx.e);
        self.monitor.min_abs = self.monitor.min_abs.min(act.min_abs_den);
        if let Some(prev) = self.last_negative {
            self.monitor.sign_changes += u64::from((prev ^ act.negative).count_ones());
        }
        self.last_negative = Some(act.negative);

        let barrier = self.id.barrier_value(&x.id.e_hat, &ctx.e);
        if self.enforce_barrier() && !(barrier < self.id.delta_bar) {
            return Err(Fault::BarrierViolated(crate::identifier::BarrierCrossed {
                value: barrier,
                bound: self.id.delta_bar,
            }));
        }
        let s = sliding_variable(&self.surface_error(ctx, x), &self.surface_origin, &x.xi);
        let xn = if self.opts.nominal_on_measured {
            ctx.e
        } else {
            x.id.e_hat
        };
        // (19) with the reading's sign (`+1` as printed, `-1` for `nominal_control_working`).
        let u0 = self.opts.nominal_sign.apply(nominal_control(&self.k, &xn));
        let phi2 = phi2(&x.id.w1, &x.id.w2, &act.s1, &act.s2, &x.id.e_hat);
        let u1 = robust_control(&phi2, &s, self.rho, self.opts.switch);
        // (9)
        let tau = u0 + u1;
        // eq. (6) inverted, as `inputs_from_virtual`, keeping cos(e1) for the first RK4 stage.
        let cos_e1 = cos(ctx.e[0]);
        let input = Input::new(ctx.r.v_d * cos_e1 - tau[1], ctx.r.omega_d - tau[0]);
        self.sampled = Some(SampledAt {
            e: ctx.e,
            act,
            cos_e1,
        });
        if !(input.v.is_finite() && input.omega.is_finite()) {
            return Err(Fault::NonFinite);
        }
        self.diag = Diagnostics {
            e_hat: x.id.e_hat,
            barrier,
            s_norm: s.norm(),
            w1_norm: x.id.w1.norm(),
            w2_norm: x.id.w2.norm(),
            min_abs_den: act.min_abs_den,
        };
        Ok((input, u0))
    }

    #[inline]
    fn rate(
        &self,
        ctx: &Context,
        x: &DnnIsmState,
        u0: &Vector2<f64>,
        input: &Input,
    ) -> Result<DnnIsmState, Fault> {
        let (tau, act) = match &self.sampled {
            // The first RK4 stage: the sample's e (eq. (6) written out as `virtual_inputs`).
            Some(p) if p.e == ctx.e => (
                Vector2::new(ctx.r.omega_d - input.omega, ctx.r.v_d * p.cos_e1 - input.v),
                p.act,
            ),
            _ => (
                virtual_inputs(&ctx.e, &ctx.r, input),
                self.id.activations(&ctx.e),
            ),
        };
        let id = self
            .id
            .rate(&ctx.e, &tau, &x.id, &act)
            .map_err(Fault::BarrierViolated)?;
        let phi1 = phi1(&x.id.w1, &act.s1, &x.id.e_hat);
        let xi = sliding_integrand(&self.id.a0, &self.surface_error(ctx, x), u0, &phi1);
        Ok(DnnIsmState { id, xi })
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}
