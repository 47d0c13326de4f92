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

use super::lane::{
    exactly, g, gm, lanes_mask, scalar_fault, LaneContext, LaneControl, LaneController, LaneFaults,
    LaneState,
};
use super::{Context, Controller, Diagnostics, Fault};
use crate::error::{inputs_from_virtual_lanes, virtual_inputs_lanes};
use crate::identifier::{
    identifier_rate_lanes, Activations, DnnParams, DnnState, IdentifierGains, WeightMode,
};
use crate::math::{sin_cos, Mask, Real};
use crate::ode::OdeState;
use crate::plant::{Input, LaneInput};
use crate::sigmoid::{DenominatorMonitor, LaneSigmoids};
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
    pub fn apply<T: Real>(self, u: Vector2<T>) -> Vector2<T> {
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
    /// The direction that multiplies `rho` in (20): `s / |s|` (zero at `s = 0`), or
    /// `s / (|s| + eps)` ([`switch_direction`] with one lane).
    #[inline]
    pub fn direction(self, s: &Vector2<f64>) -> Vector2<f64> {
        switch_direction(s, self.boundary_layer())
    }

    /// `Some(eps)` for the boundary layer, `None` for the unit vector of (20).
    #[inline]
    pub fn boundary_layer(self) -> Option<f64> {
        match self {
            SwitchLaw::Unit => None,
            SwitchLaw::BoundaryLayer { eps } => Some(eps),
        }
    }
}

/// The direction of (20) per lane: `s / |s|` (zero at `s = 0`) without a boundary layer, or
/// `s / (|s| + eps)`: the one implementation. `|s|` is computed as nalgebra's `norm` of an
/// `f64` vector computes it (the square root of the dot product).
#[inline(always)]
pub fn switch_direction<T: Real>(s: &Vector2<T>, boundary_layer: Option<T>) -> Vector2<T> {
    let n = s.dot(s).sqrt();
    match boundary_layer {
        None => {
            let unit = s / n;
            let positive = n.gt(T::zero());
            Vector2::new(
                T::select(positive, unit[0], T::zero()),
                T::select(positive, unit[1], T::zero()),
            )
        }
        Some(eps) => s / (n + eps),
    }
}

/// Eq. (17), the unmatched part of the DNN: `phi1 = B_perp (B_perp)^+ W1 sigma1(e) e_hat`.
///
/// For the paper's `B = [I_2; 0]`, `B_perp (B_perp)^+` is the projector on the third coordinate
/// ([`unmatched_projector`](crate::identifier::unmatched_projector)), so `phi1 = (0, 0,
/// (W1 sigma1 e_hat)_3)`.
#[inline]
pub fn phi1<T: Real>(w1: &Matrix3<T>, sigma1: &Matrix3<T>, e_hat: &Vector3<T>) -> Vector3<T> {
    phi1_given(&(w1 * (sigma1 * e_hat)))
}

/// Eq. (17)'s `phi1 = (0, 0, (W1 sigma1 e_hat)_3)` given `W1 sigma1 e_hat` (the identifier (13)
/// uses the product too): the one implementation of `phi1`.
#[inline(always)]
pub fn phi1_given<T: Real>(w1s: &Vector3<T>) -> Vector3<T> {
    Vector3::new(T::zero(), T::zero(), w1s[2])
}

/// Eq. (17), the matched part of the DNN: `phi2 = B^+ W1 sigma1(e) e_hat + W2 sigma2(e)`, with
/// `B^+` the first two coordinates ([`b_pinv_apply`](crate::identifier::b_pinv_apply)).
#[inline]
pub fn phi2<T: Real>(
    w1: &Matrix3<T>,
    w2: &Matrix2<T>,
    sigma1: &Matrix3<T>,
    sigma2: &Vector2<T>,
    e_hat: &Vector3<T>,
) -> Vector2<T> {
    phi2_given(&(w1 * (sigma1 * e_hat)), w2, sigma2)
}

/// Eq. (17)'s `phi2 = B^+ (W1 sigma1 e_hat) + W2 sigma2` given `W1 sigma1 e_hat`: the one
/// implementation of `phi2`.
#[inline(always)]
pub fn phi2_given<T: Real>(w1s: &Vector3<T>, w2: &Matrix2<T>, sigma2: &Vector2<T>) -> Vector2<T> {
    Vector2::new(w1s[0], w1s[1]) + w2 * sigma2
}

/// Eq. (19), the nominal control `u0 = K e_hat`, as printed.
#[inline]
pub fn nominal_control<T: Real>(k: &Matrix2x3<T>, e_hat: &Vector3<T>) -> Vector2<T> {
    k * e_hat
}

/// The working reading of eq. (19): `u0 = -K e` on the measured error `e`. With the paper's `K`,
/// `+K` gives the sliding dynamics of `(e1, e3)` a positive real root and `-K` makes them
/// Hurwitz for `v_d > 0` (docs/paper-notes.md, "The two readings of eqs. (19)-(21)").
#[inline]
pub fn nominal_control_working<T: Real>(k: &Matrix2x3<T>, e: &Vector3<T>) -> Vector2<T> {
    NominalSign::Minus.apply(nominal_control(k, e))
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
    robust_control_lanes(phi2, s, rho, switch.boundary_layer())
}

/// Eq. (20) per lane, `u1 = -phi2 - rho d(s)` with the direction `d` of [`switch_direction`]:
/// the one implementation.
#[inline(always)]
pub fn robust_control_lanes<T: Real>(
    phi2: &Vector2<T>,
    s: &Vector2<T>,
    rho: T,
    boundary_layer: Option<T>,
) -> Vector2<T> {
    -phi2 - switch_direction(s, boundary_layer) * rho
}

/// Eq. (21), the sliding variable `s = G (x(t) - x(0)) - G xi(t)`, `G = B^+`, where `x` is the
/// surface's error (`e_hat` as printed, the measured `e` in the working reading) and
/// `xi(t) = int_0^t (A0 x + B u0 + phi1)` the integral state (rate: [`sliding_integrand`]).
#[inline]
pub fn sliding_variable<T: Real>(x: &Vector3<T>, x0: &Vector3<T>, xi: &Vector3<T>) -> Vector2<T> {
    let xs = x - x0 - xi;
    Vector2::new(xs[0], xs[1])
}

/// Eq. (21), the integrand: `xi' = A0 x + B u0 + phi1`, with `B = [I_2; 0]` (eq. (8)) and
/// `phi1` from [`phi1`] (zero in its first two coordinates).
#[inline(always)]
pub fn sliding_integrand<T: Real>(
    a0: &Matrix3<T>,
    x: &Vector3<T>,
    u0: &Vector2<T>,
    phi1: &Vector3<T>,
) -> Vector3<T> {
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
pub struct DnnIsmState<T = f64> {
    /// The identifier (13)-(14).
    pub id: DnnState<T>,
    /// The integral of (21): `int_0^t (A0 x + B u0 + phi1)`, with `x` the surface's error.
    pub xi: Vector3<T>,
}

impl<T: Real> LaneState<T> for DnnIsmState<T> {
    #[inline(always)]
    fn axpy(&self, h: T, k: &Self) -> Self {
        Self {
            id: DnnState {
                e_hat: self.id.e_hat.axpy(h, &k.id.e_hat),
                w1: self.id.w1.axpy(h, &k.id.w1),
                w2: self.id.w2.axpy(h, &k.id.w2),
            },
            xi: self.xi.axpy(h, &k.xi),
        }
    }
    #[inline(always)]
    fn finite_bits(&self) -> u64 {
        self.id.e_hat.finite_bits()
            & self.id.w1.finite_bits()
            & self.id.w2.finite_bits()
            & self.xi.finite_bits()
    }
    #[inline(always)]
    fn blowup_bits(&self) -> u64 {
        self.id.e_hat.blowup_bits()
            | self.id.w1.blowup_bits()
            | self.id.w2.blowup_bits()
            | self.xi.blowup_bits()
    }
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
    /// The law with one lane, built from the fields above by [`Controller::init`].
    lane: Option<LaneDnnIsm<f64>>,
    monitor: DenominatorMonitor,
    last_negative: Option<u16>,
    diag: Diagnostics,
    /// The `e` of the last sample; RK4's first stage evaluates [`Controller::rate`] at that same
    /// `e` and reuses what the sample computed from it (bit-identical: pure functions of `e`).
    sampled_e: Option<Vector3<f64>>,
}

impl DnnIsm {
    /// A controller from its parts ([`DnnIsm::builder`] is the public way); `w1_0`, `w2_0` are
    /// ignored (zero) when the identifier's weights are [`WeightMode::Off`].
    pub(crate) fn new(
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
            lane: None,
            monitor: DenominatorMonitor::default(),
            last_negative: None,
            diag: Diagnostics::default(),
            sampled_e: None,
        }
    }

    /// A builder: the identifier `id` and the switching gain `rho` (20) are required; the rest
    /// defaults to the paper's `K` ([`crate::paper::k`]), the working reading and zero initial
    /// weights, and `e_hat(0) = 0`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use neurotrack_core::prelude::*;
    /// let ctl = DnnIsm::builder(DnnParams::paper(), 2.25)
    ///     .options(Reading::AsPrinted.options())
    ///     .e_hat0(Vector3::new(0.01, 0.0, 0.0))
    ///     .build();
    /// assert_eq!(ctl.k, DnnIsm::paper_k());
    /// assert_eq!(ctl.e_hat_0.x, 0.01);
    /// ```
    pub fn builder(id: DnnParams, rho: f64) -> DnnIsmBuilder {
        DnnIsmBuilder {
            id,
            k: Self::paper_k(),
            rho,
            opts: Reading::Working.options(),
            w1_0: Matrix3::zeros(),
            w2_0: Matrix2::zeros(),
            e_hat_0: Vector3::zeros(),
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

    /// The law with one lane of this controller's current fields.
    fn one_lane(&self) -> LaneDnnIsm<f64> {
        LaneDnnIsm::of(core::slice::from_ref(self))
    }
}

/// Builds a [`DnnIsm`] (from [`DnnIsm::builder`]): every field of the controller's
/// configuration has a setter.
#[derive(Clone, Copy, Debug, PartialEq)]
#[must_use = "a builder does nothing until `.build()`"]
pub struct DnnIsmBuilder {
    id: DnnParams,
    k: Matrix2x3<f64>,
    rho: f64,
    opts: DnnIsmOptions,
    w1_0: Matrix3<f64>,
    w2_0: Matrix2<f64>,
    e_hat_0: Vector3<f64>,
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

    /// The identifier's initial state `e_hat(0)` of (13) (default zero).
    pub fn e_hat0(mut self, e_hat0: Vector3<f64>) -> Self {
        self.e_hat_0 = e_hat0;
        self
    }

    /// The identifier `id` of (13)-(14) (replacing the one given to [`DnnIsm::builder`]).
    pub fn identifier(mut self, id: DnnParams) -> Self {
        self.id = id;
        self
    }

    /// The switching gain `rho` of (20) (replacing the one given to [`DnnIsm::builder`]).
    pub fn rho(mut self, rho: f64) -> Self {
        self.rho = rho;
        self
    }

    /// The controller.
    #[must_use]
    pub fn build(self) -> DnnIsm {
        let mut ctl = DnnIsm::new(self.id, self.k, self.rho, self.opts, self.w1_0, self.w2_0);
        ctl.e_hat_0 = self.e_hat_0;
        ctl
    }
}

impl Controller for DnnIsm {
    type State = DnnIsmState;
    /// The nominal control `u0` held over the period (it drives `xi`).
    type Hold = Vector2<f64>;

    /// [`LaneDnnIsm`]'s initial state with one lane; the barrier must hold at `t = 0`.
    fn init(&mut self, ctx: &Context) -> Result<DnnIsmState, Fault> {
        let mut lane = self.one_lane();
        let mut faults = LaneFaults::default();
        let x = lane.init(&ctx.into(), &mut faults);
        self.lane = Some(lane);
        self.monitor = DenominatorMonitor::default();
        self.last_negative = None;
        self.sampled_e = None;
        scalar_fault(&faults)?;
        Ok(x)
    }

    /// [`LaneDnnIsm`]'s sample with one lane: (19), (20), (21), (9) and eq. (6) inverted, with
    /// the diagnostics and the pole monitor of the sigmoids.
    fn sample(&mut self, ctx: &Context, x: &DnnIsmState) -> Result<(Input, Vector2<f64>), Fault> {
        let mut faults = LaneFaults::default();
        let out = match &mut self.lane {
            Some(lane) => lane.sample_full(&ctx.into(), x, &mut faults),
            // Sampled without `init`: the law of the current fields.
            None => {
                let mut lane = self.one_lane();
                let out = lane.sample_full(&ctx.into(), x, &mut faults);
                self.lane = Some(lane);
                out
            }
        };
        let act = Activations::new(out.s1, out.s2, &out.dens);
        self.monitor.min_abs = self.monitor.min_abs.min(act.min_abs_den);
        if let Some(prev) = self.last_negative {
            self.monitor.sign_changes += u64::from((prev ^ act.negative).count_ones());
        }
        self.last_negative = Some(act.negative);
        self.sampled_e = Some(ctx.e);
        scalar_fault(&faults)?;
        self.diag = Diagnostics {
            e_hat: x.id.e_hat,
            barrier: out.barrier,
            s_norm: out.s.norm(),
            w1_norm: x.id.w1.norm(),
            w2_norm: x.id.w2.norm(),
            min_abs_den: act.min_abs_den,
        };
        Ok((out.input.into(), out.u0))
    }

    /// [`LaneDnnIsm`]'s rate with one lane: the identifier (13)-(14) and the integrand of (21).
    #[inline]
    fn rate(
        &self,
        ctx: &Context,
        x: &DnnIsmState,
        u0: &Vector2<f64>,
        input: &Input,
    ) -> Result<DnnIsmState, Fault> {
        let first_stage = self.sampled_e == Some(ctx.e);
        let mut faults = LaneFaults::default();
        let (ctx, input) = (ctx.into(), (*input).into());
        let rate = match &self.lane {
            Some(l) => l.rate(&ctx, first_stage, x, u0, &input, &mut faults),
            None => self
                .one_lane()
                .rate(&ctx, false, x, u0, &input, &mut faults),
        };
        scalar_fault(&faults)?;
        Ok(rate)
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}

/// What one sample of [`LaneDnnIsm`] computes.
#[derive(Clone, Copy, Debug)]
struct Sampled<T> {
    /// The inputs `(v, omega)`.
    input: LaneInput<T>,
    /// The nominal control `u0` (19).
    u0: Vector2<T>,
    /// `Delta^T P Delta`.
    barrier: T,
    /// The sliding variable `s` (21).
    s: Vector2<T>,
    /// `sigma1(e)`, `sigma2(e)` and their denominators (11).
    s1: Matrix3<T>,
    s2: Vector2<T>,
    dens: [T; 11],
}

/// The paper's DNN + ISM over lanes of a [`Real`]: the identifier (13)-(14), the ISM (17)-(21)
/// and eq. (9), written once ([`DnnIsm`] is it with one lane). Lane `i` has the numbers of the
/// `i`-th [`DnnIsm`]; the lanes share its structure (reading, switching law, weight mode).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneDnnIsm<T> {
    gains: IdentifierGains<T>,
    sigmoids: LaneSigmoids<T>,
    weights: WeightMode,
    k: Matrix2x3<T>,
    rho: T,
    surface_on_measured: bool,
    nominal_on_measured: bool,
    nominal_sign: NominalSign,
    /// `None`: the unit vector of (20); `Some(eps)`: the boundary layer.
    boundary_layer: Option<T>,
    w1_0: Matrix3<T>,
    w2_0: Matrix2<T>,
    e_hat_0: Vector3<T>,
    surface_origin: Vector3<T>,
    /// The sample's activations and `cos(e1)`, for RK4's first stage.
    sampled: Option<(Matrix3<T>, Vector2<T>, T)>,
    /// `Delta^T P Delta` at the last sample (`NaN` before the first).
    last_barrier: T,
}

impl<T: Real> LaneDnnIsm<T> {
    /// Lane `i` from `c[i]` (`c` has `T::LANES` items of `c[0]`'s structure).
    #[inline(always)]
    fn of(c: &[DnnIsm]) -> Self {
        let c0 = &c[0];
        Self {
            gains: IdentifierGains::from_fn(|i| &c[i].id),
            sigmoids: LaneSigmoids::from_fn(|i| (&c[i].id.sigma1, &c[i].id.sigma2)),
            weights: c0.id.weights,
            k: gm(c, |x| x.k),
            rho: g(c, |x| x.rho),
            surface_on_measured: c0.opts.surface_on_measured,
            nominal_on_measured: c0.opts.nominal_on_measured,
            nominal_sign: c0.opts.nominal_sign,
            boundary_layer: c0
                .opts
                .switch
                .boundary_layer()
                .map(|_| g(c, |x| x.opts.switch.boundary_layer().unwrap_or(f64::NAN))),
            w1_0: gm(c, |x| x.w1_0),
            w2_0: gm(c, |x| x.w2_0),
            e_hat_0: gm(c, |x| x.e_hat_0),
            surface_origin: Vector3::zeros(),
            sampled: None,
            last_barrier: T::splat(f64::NAN),
        }
    }

    /// The barrier is enforced while the learning laws (14), which divide by `Gamma`, run.
    #[inline(always)]
    fn enforce_barrier(&self) -> bool {
        self.weights == WeightMode::Adaptive
    }

    /// The surface's error: `e` in the working reading, `e_hat` as printed.
    #[inline(always)]
    fn surface_error(&self, ctx: &LaneContext<T>, x: &DnnIsmState<T>) -> Vector3<T> {
        if self.surface_on_measured {
            ctx.e
        } else {
            x.id.e_hat
        }
    }

    /// Record the lanes whose `value` has reached `Delta^+` (while the barrier is enforced).
    #[inline(always)]
    fn check_barrier(&self, value: T, faults: &mut LaneFaults) {
        if self.enforce_barrier() {
            let crossed = !value.lt(self.gains.delta_bar).bits() & lanes_mask::<T>();
            faults.barrier(crossed, value, self.gains.delta_bar);
        }
    }

    /// One sample: (11), (21), (19), (17), (20), (9) and eq. (6) inverted, in that order.
    #[inline(always)]
    fn sample_full(
        &mut self,
        ctx: &LaneContext<T>,
        x: &DnnIsmState<T>,
        faults: &mut LaneFaults,
    ) -> Sampled<T> {
        let (s1, s2, dens) = self.sigmoids.eval(&ctx.e);
        let barrier = self.gains.barrier_value(&x.id.e_hat, &ctx.e);
        self.check_barrier(barrier, faults);
        let s = sliding_variable(&self.surface_error(ctx, x), &self.surface_origin, &x.xi);
        let xn = if self.nominal_on_measured {
            ctx.e
        } else {
            x.id.e_hat
        };
        // (19) with the reading's sign (`+1` as printed, `-1` for `nominal_control_working`).
        let u0 = self.nominal_sign.apply(nominal_control(&self.k, &xn));
        let phi2 = phi2_given(&(x.id.w1 * (s1 * x.id.e_hat)), &x.id.w2, &s2);
        let u1 = robust_control_lanes(&phi2, &s, self.rho, self.boundary_layer);
        // (9)
        let tau = u0 + u1;
        let cos_e1 = sin_cos(ctx.e[0]).1;
        let input = inputs_from_virtual_lanes(&ctx.r, cos_e1, &tau);
        self.sampled = Some((s1, s2, cos_e1));
        self.last_barrier = barrier;
        faults.non_finite(!input.finite_bits() & lanes_mask::<T>());
        Sampled {
            input,
            u0,
            barrier,
            s,
            s1,
            s2,
            dens,
        }
    }
}

impl<T: Real> LaneController<T> for LaneDnnIsm<T> {
    type State = DnnIsmState<T>;
    type Hold = Vector2<T>;

    fn init(&mut self, ctx: &LaneContext<T>, faults: &mut LaneFaults) -> DnnIsmState<T> {
        let x = DnnIsmState {
            id: DnnState {
                e_hat: self.e_hat_0,
                w1: self.w1_0,
                w2: self.w2_0,
            },
            xi: Vector3::zeros(),
        };
        self.check_barrier(self.gains.barrier_value(&x.id.e_hat, &ctx.e), faults);
        self.surface_origin = self.surface_error(ctx, &x);
        self.sampled = None;
        x
    }

    #[inline(always)]
    fn sample(
        &mut self,
        ctx: &LaneContext<T>,
        x: &DnnIsmState<T>,
        faults: &mut LaneFaults,
    ) -> (LaneInput<T>, Vector2<T>) {
        let out = self.sample_full(ctx, x, faults);
        (out.input, out.u0)
    }

    #[inline(always)]
    fn barrier(&self) -> Option<(T, T)> {
        Some((self.last_barrier, self.gains.delta_bar))
    }

    /// The identifier (13)-(14) and the integrand of (21) while `input` and `u0` are held.
    #[inline(always)]
    fn rate(
        &self,
        ctx: &LaneContext<T>,
        first_stage: bool,
        x: &DnnIsmState<T>,
        u0: &Vector2<T>,
        input: &LaneInput<T>,
        faults: &mut LaneFaults,
    ) -> DnnIsmState<T> {
        let (s1, s2, cos_e1) = match (first_stage, self.sampled) {
            (true, Some(sampled)) => sampled,
            _ => {
                let (s1, s2, _) = self.sigmoids.eval(&ctx.e);
                (s1, s2, sin_cos(ctx.e[0]).1)
            }
        };
        let tau = virtual_inputs_lanes(&ctx.r, cos_e1, input);
        let s1e = s1 * x.id.e_hat;
        let w1s1e = x.id.w1 * s1e;
        let (id, value, gamma) = identifier_rate_lanes(
            &self.gains,
            self.weights,
            &ctx.e,
            &tau,
            &x.id,
            &s2,
            &w1s1e,
            &s1e,
        );
        if self.enforce_barrier() {
            let crossed = !gamma.gt(T::zero()).bits() & lanes_mask::<T>();
            faults.barrier(crossed, value, self.gains.delta_bar);
        }
        let phi1 = phi1_given(&w1s1e);
        let xi = sliding_integrand(&self.gains.a0, &self.surface_error(ctx, x), u0, &phi1);
        DnnIsmState { id, xi }
    }
}

impl LaneControl for DnnIsm {
    type Lanes<T: Real> = LaneDnnIsm<T>;

    fn gather<T: Real>(c: &[Self]) -> Option<LaneDnnIsm<T>> {
        let c = exactly::<T, _>(c)?;
        let c0 = &c[0];
        let bl = |x: &DnnIsm| x.opts.switch.boundary_layer().is_some();
        let same = c.iter().all(|x| {
            x.id.weights == c0.id.weights
                && x.opts.surface_on_measured == c0.opts.surface_on_measured
                && x.opts.nominal_on_measured == c0.opts.nominal_on_measured
                && x.opts.nominal_sign == c0.opts.nominal_sign
                && bl(x) == bl(c0)
        });
        same.then(|| LaneDnnIsm::of(c))
    }
}
