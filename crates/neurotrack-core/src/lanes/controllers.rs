//! The controllers over lanes: the scalar laws of [`crate::controllers`] written over
//! `T: Real`, the same operations in the same order, with the branches as masks.

use super::kinematics::{inputs_from_virtual, virtual_inputs, LaneContext, LaneInput};
use super::{Real, MAX_LANES};
use crate::controllers::{DnnIsm, Kanayama, Maghenem, NominalSign, SuperTwisting, SwitchLaw};
use crate::identifier::WeightMode;
use crate::math::{exp, sin_cos, Mask};
use crate::sim::BLOW_UP;
use nalgebra::{Matrix2, Matrix2x3, Matrix3, SMatrix, Vector2, Vector3};

/// The controller faults of one evaluation, per lane: the first one of each lane is kept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneFaults {
    /// Lanes whose barrier was reached (eq. (14): `Gamma <= 0`, or the sampled
    /// `Delta^T P Delta >= Delta^+`).
    pub barrier: u64,
    /// Lanes whose input became non-finite inside the controller.
    pub non_finite: u64,
    /// `(Delta^T P Delta, Delta^+)` of each lane in `barrier`.
    pub barrier_value: [(f64, f64); MAX_LANES],
}

impl Default for LaneFaults {
    fn default() -> Self {
        Self {
            barrier: 0,
            non_finite: 0,
            barrier_value: [(f64::NAN, f64::NAN); MAX_LANES],
        }
    }
}

impl LaneFaults {
    /// Lanes with any fault.
    #[inline(always)]
    pub fn any(&self) -> u64 {
        self.barrier | self.non_finite
    }

    /// Record a barrier fault in the lanes of `bits` that have none yet.
    #[inline(always)]
    pub fn barrier<T: Real>(&mut self, bits: u64, value: T, bound: T) {
        let new = bits & !self.any();
        if new != 0 {
            self.barrier |= new;
            for i in 0..T::LANES {
                if new & (1 << i) != 0 {
                    self.barrier_value[i] = (value.lane(i), bound.lane(i));
                }
            }
        }
    }

    /// Record a non-finite input in the lanes of `bits` that have no fault yet.
    #[inline(always)]
    pub fn non_finite(&mut self, bits: u64) {
        self.non_finite |= bits & !self.any();
    }
}

/// A continuous state over lanes (see [`OdeState`](crate::OdeState)).
pub trait LaneState<T: Real>: Copy {
    /// `self + h * k`.
    fn axpy(&self, h: T, k: &Self) -> Self;
    /// The lanes whose components are all finite.
    fn finite_bits(&self) -> u64;
    /// The lanes with a component larger than [`BLOW_UP`] in magnitude.
    fn blowup_bits(&self) -> u64;
}

impl<T: Real, const R: usize, const C: usize> LaneState<T> for SMatrix<T, R, C> {
    #[inline(always)]
    fn axpy(&self, h: T, k: &Self) -> Self {
        self + k * h
    }
    #[inline(always)]
    fn finite_bits(&self) -> u64 {
        self.iter().fold(u64::MAX, |m, x| m & x.finite_bits())
    }
    #[inline(always)]
    fn blowup_bits(&self) -> u64 {
        let big = T::splat(BLOW_UP);
        self.iter().fold(0, |m, x| m | x.abs().gt(big).bits())
    }
}

impl<T: Real> LaneState<T> for () {
    #[inline(always)]
    fn axpy(&self, _h: T, _k: &Self) -> Self {}
    #[inline(always)]
    fn finite_bits(&self) -> u64 {
        u64::MAX
    }
    #[inline(always)]
    fn blowup_bits(&self) -> u64 {
        0
    }
}

impl<T: Real, A: LaneState<T>, B: LaneState<T>> LaneState<T> for (A, B) {
    #[inline(always)]
    fn axpy(&self, h: T, k: &Self) -> Self {
        (self.0.axpy(h, &k.0), self.1.axpy(h, &k.1))
    }
    #[inline(always)]
    fn finite_bits(&self) -> u64 {
        self.0.finite_bits() & self.1.finite_bits()
    }
    #[inline(always)]
    fn blowup_bits(&self) -> u64 {
        self.0.blowup_bits() | self.1.blowup_bits()
    }
}

/// A controller over lanes (see [`Controller`](crate::controllers::Controller)); faults go to
/// a [`LaneFaults`] instead of an early return.
pub trait LaneController<T: Real> {
    /// Continuous internal state.
    type State: LaneState<T>;
    /// What is held between samples besides the input.
    type Hold: Copy;
    /// The initial state.
    fn init(&mut self, ctx: &LaneContext<T>, faults: &mut LaneFaults) -> Self::State;
    /// Sample at `ctx.t`: the input to hold over the coming period.
    fn sample(
        &mut self,
        ctx: &LaneContext<T>,
        x: &Self::State,
        faults: &mut LaneFaults,
    ) -> (LaneInput<T>, Self::Hold);
    /// The state's rate; `first_stage` is RK4's first stage, evaluated at the last sample's
    /// context (so what the sample computed from `e` can be reused, as the scalar controllers do).
    fn rate(
        &self,
        ctx: &LaneContext<T>,
        first_stage: bool,
        x: &Self::State,
        hold: &Self::Hold,
        input: &LaneInput<T>,
        faults: &mut LaneFaults,
    ) -> Self::State;
}

/// A controller without state over lanes (see
/// [`StatelessLaw`](crate::controllers::StatelessLaw)).
pub trait LaneStateless<T: Real> {
    /// The law at one instant.
    fn law(&self, ctx: &LaneContext<T>) -> LaneInput<T>;
}

/// The [`LaneController`] of a [`LaneStateless`] law: no state, nothing held.
macro_rules! stateless_lane_controller {
    ($($ty:ident),*) => {$(
        impl<T: Real> LaneController<T> for $ty<T> {
            type State = ();
            type Hold = ();
            #[inline(always)]
            fn init(&mut self, _: &LaneContext<T>, _: &mut LaneFaults) {}
            #[inline(always)]
            fn sample(
                &mut self,
                ctx: &LaneContext<T>,
                _: &(),
                _: &mut LaneFaults,
            ) -> (LaneInput<T>, ()) {
                (self.law(ctx), ())
            }
            #[inline(always)]
            fn rate(
                &self,
                _: &LaneContext<T>,
                _: bool,
                _: &(),
                _: &(),
                _: &LaneInput<T>,
                _: &mut LaneFaults,
            ) {
            }
        }
    )*};
}

stateless_lane_controller!(LaneMaghenem, LaneKanayama);

/// A scalar controller that has a lane form: `gather` packs `T::LANES` of them (one per lane)
/// when they share their structure (the same reading, switching law, weight mode, ...); their
/// numbers may differ.
pub trait LaneControl: Sized {
    /// The lane form.
    type Lanes<T: Real>: LaneController<T>;
    /// Pack `ctls` (exactly `T::LANES`), or `None` when their structure differs or their
    /// number is not `T::LANES`.
    fn gather<T: Real>(ctls: &[Self]) -> Option<Self::Lanes<T>>;
}

/// `Some(ctls)` when there are exactly `T::LANES` of them.
fn exactly<T: Real, C>(ctls: &[C]) -> Option<&[C]> {
    (ctls.len() == T::LANES).then_some(ctls)
}

/// Lane `i` of `T` is `f(&items[i])`.
#[inline]
fn g<T: Real, C>(items: &[C], f: impl Fn(&C) -> f64) -> T {
    T::from_fn(|i| f(&items[i]))
}

/// A matrix whose lane `i` is `f(&items[i])`.
fn gm<T: Real, C, const R: usize, const K: usize>(
    items: &[C],
    f: impl Fn(&C) -> SMatrix<f64, R, K>,
) -> SMatrix<T, R, K> {
    SMatrix::from_fn(|r, c| g(items, |x| f(x)[(r, c)]))
}

/// `sin(x)/x` with its limit at 0, as [`crate::sinc`], given `sin x`.
#[inline(always)]
fn sinc<T: Real>(x: T, sin_x: T) -> T {
    let near = x.abs().lt(T::splat(1e-6));
    T::select(near, T::one() - x * x / T::splat(6.0), sin_x / x)
}

/// Controller (30) over lanes.
#[derive(Clone, Copy, Debug)]
pub struct LaneMaghenem<T> {
    kx: T,
    ky: T,
    ktheta: T,
    as_printed: bool,
}

impl<T: Real> LaneStateless<T> for LaneMaghenem<T> {
    /// The law (30), as [`Maghenem`]'s.
    #[inline(always)]
    fn law(&self, ctx: &LaneContext<T>) -> LaneInput<T> {
        let e = &ctx.e;
        let (s, c) = sin_cos(e[0]);
        let v = ctx.v_d() * c + self.kx * e[1];
        let lateral = if self.as_printed {
            e[1] * s * e[0] / T::splat(4.0)
        } else {
            e[2] * sinc(e[0], s)
        };
        let omega = ctx.omega_d() + self.ktheta * e[0] + ctx.v_d() * self.ky * lateral;
        LaneInput { v, omega }
    }
}

impl LaneControl for Maghenem {
    type Lanes<T: Real> = LaneMaghenem<T>;
    fn gather<T: Real>(c: &[Self]) -> Option<LaneMaghenem<T>> {
        let c = exactly::<T, _>(c)?;
        let same = c.iter().all(|x| x.as_printed == c[0].as_printed);
        same.then(|| LaneMaghenem {
            kx: g(c, |x| x.kx),
            ky: g(c, |x| x.ky),
            ktheta: g(c, |x| x.ktheta),
            as_printed: c[0].as_printed,
        })
    }
}

/// Kanayama's law over lanes.
#[derive(Clone, Copy, Debug)]
pub struct LaneKanayama<T> {
    kx: T,
    ky: T,
    ktheta: T,
}

impl<T: Real> LaneStateless<T> for LaneKanayama<T> {
    /// As [`Kanayama`]'s law.
    #[inline(always)]
    fn law(&self, ctx: &LaneContext<T>) -> LaneInput<T> {
        let e = &ctx.e;
        let (s, c) = sin_cos(e[0]);
        let v = ctx.v_d() * c + self.kx * e[1];
        let omega = ctx.omega_d() + ctx.v_d() * (self.ky * e[2] + self.ktheta * s);
        LaneInput { v, omega }
    }
}

impl LaneControl for Kanayama {
    type Lanes<T: Real> = LaneKanayama<T>;
    fn gather<T: Real>(c: &[Self]) -> Option<LaneKanayama<T>> {
        let c = exactly::<T, _>(c)?;
        Some(LaneKanayama {
            kx: g(c, |x| x.kx),
            ky: g(c, |x| x.ky),
            ktheta: g(c, |x| x.ktheta),
        })
    }
}

/// The super-twisting controller over lanes.
#[derive(Clone, Copy, Debug)]
pub struct LaneSuperTwisting<T> {
    k1: T,
    k2: T,
    k_lin: T,
    k3: T,
}

/// `sign(x)` (0 at 0 and for NaN), as the scalar controller's.
#[inline(always)]
fn sign<T: Real>(x: T) -> T {
    let z = T::zero();
    let neg = T::select(x.lt(z), -T::one(), z);
    T::select(x.gt(z), T::one(), neg)
}

impl<T: Real> LaneController<T> for LaneSuperTwisting<T> {
    type State = Vector2<T>;
    type Hold = Vector2<T>;

    fn init(&mut self, _: &LaneContext<T>, _: &mut LaneFaults) -> Vector2<T> {
        Vector2::zeros()
    }

    /// As [`SuperTwisting`]'s sample.
    #[inline(always)]
    fn sample(
        &mut self,
        ctx: &LaneContext<T>,
        z: &Vector2<T>,
        _: &mut LaneFaults,
    ) -> (LaneInput<T>, Vector2<T>) {
        let e = &ctx.e;
        let s = Vector2::new(e[1], e[0] + self.k3 * e[2]);
        let sg = Vector2::new(sign(s[0]), sign(s[1]));
        let ust = |i: usize| -self.k1 * s[i].abs().sqrt() * sg[i] - self.k_lin * s[i] + z[i];
        let (sin_e1, cos_e1) = sin_cos(e[0]);
        let tau2 = -ctx.omega_d() * e[2] + ust(0);
        let tau1 = self.k3 * (ctx.omega_d() * e[1] - ctx.v_d() * sin_e1) + ust(1);
        (
            inputs_from_virtual(ctx, cos_e1, &Vector2::new(tau1, tau2)),
            sg,
        )
    }

    #[inline(always)]
    fn rate(
        &self,
        _: &LaneContext<T>,
        _: bool,
        _: &Vector2<T>,
        sg: &Vector2<T>,
        _: &LaneInput<T>,
        _: &mut LaneFaults,
    ) -> Vector2<T> {
        -sg * self.k2
    }
}

impl LaneControl for SuperTwisting {
    type Lanes<T: Real> = LaneSuperTwisting<T>;
    fn gather<T: Real>(c: &[Self]) -> Option<LaneSuperTwisting<T>> {
        let c = exactly::<T, _>(c)?;
        Some(LaneSuperTwisting {
            k1: g(c, |x| x.k1),
            k2: g(c, |x| x.k2),
            k_lin: g(c, |x| x.k_lin),
            k3: g(c, |x| x.k3),
        })
    }
}

/// One sigmoid entry (11) over lanes: `a`, `b`, `c`.
#[derive(Clone, Copy, Debug)]
struct LaneEntry<T> {
    a: T,
    b: T,
    c: Vector3<T>,
}

/// The state of [`LaneDnnIsm`]: the identifier's `e_hat`, `W1`, `W2` and the ISM integral `xi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneDnnState<T> {
    e_hat: Vector3<T>,
    w1: Matrix3<T>,
    w2: Matrix2<T>,
    xi: Vector3<T>,
}

impl<T: Real> LaneState<T> for LaneDnnState<T> {
    #[inline(always)]
    fn axpy(&self, h: T, k: &Self) -> Self {
        Self {
            e_hat: self.e_hat.axpy(h, &k.e_hat),
            w1: self.w1.axpy(h, &k.w1),
            w2: self.w2.axpy(h, &k.w2),
            xi: self.xi.axpy(h, &k.xi),
        }
    }
    #[inline(always)]
    fn finite_bits(&self) -> u64 {
        self.e_hat.finite_bits()
            & self.w1.finite_bits()
            & self.w2.finite_bits()
            & self.xi.finite_bits()
    }
    #[inline(always)]
    fn blowup_bits(&self) -> u64 {
        self.e_hat.blowup_bits()
            | self.w1.blowup_bits()
            | self.w2.blowup_bits()
            | self.xi.blowup_bits()
    }
}

/// The paper's DNN + ISM over lanes: the identifier (13)-(14), the ISM (17)-(21) and eq. (9),
/// as [`DnnIsm`].
#[derive(Clone, Copy, Debug)]
pub struct LaneDnnIsm<T> {
    a0: Matrix3<T>,
    k1: Matrix3<T>,
    k2: Matrix2<T>,
    p: Matrix3<T>,
    alpha: T,
    delta_bar: T,
    injection: T,
    /// `sigma1`'s nine entries (row-major) then `sigma2`'s two.
    entries: [LaneEntry<T>; 11],
    /// Entry `k` reuses the previous entry's exponential (its `c` is the same in every lane),
    /// as the scalar [`ExpCache`](crate::ExpCache) does.
    reuse_exp: [bool; 11],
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
}

impl<T: Real> LaneDnnIsm<T> {
    /// `sigma1(e)`, `sigma2(e)` (eq. (11)), as [`DnnParams::activations`](crate::DnnParams).
    #[inline(always)]
    fn activations(&self, e: &Vector3<T>) -> (Matrix3<T>, Vector2<T>) {
        let mut x = T::zero();
        let mut vals = [T::zero(); 11];
        for (k, (entry, v)) in self.entries.iter().zip(vals.iter_mut()).enumerate() {
            if !self.reuse_exp[k] {
                x = exp(-entry.c.dot(e));
            }
            *v = T::one() / (entry.a + entry.b * x);
        }
        let s1 = Matrix3::from_fn(|i, j| vals[3 * i + j]);
        (s1, Vector2::new(vals[9], vals[10]))
    }

    #[inline(always)]
    fn enforce_barrier(&self) -> bool {
        self.weights == WeightMode::Adaptive
    }

    #[inline(always)]
    fn surface_error(&self, ctx: &LaneContext<T>, x: &LaneDnnState<T>) -> Vector3<T> {
        if self.surface_on_measured {
            ctx.e
        } else {
            x.e_hat
        }
    }

    /// `Delta^T P Delta` with `Delta = e_hat - e`.
    #[inline(always)]
    fn barrier_value(&self, e_hat: &Vector3<T>, e: &Vector3<T>) -> T {
        let delta = e_hat - e;
        delta.dot(&(self.p * delta))
    }

    /// The identifier's vector field, eqs. (13)-(14), as [`DnnParams::rate`](crate::DnnParams).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn identifier_rate(
        &self,
        e: &Vector3<T>,
        tau: &Vector2<T>,
        x: &LaneDnnState<T>,
        s2: &Vector2<T>,
        w1s1e: &Vector3<T>,
        s1e: &Vector3<T>,
        faults: &mut LaneFaults,
    ) -> (Vector3<T>, Matrix3<T>, Matrix2<T>) {
        let delta = x.e_hat - e;
        let p_delta = self.p * delta;
        let value = delta.dot(&p_delta);
        let gamma = self.delta_bar - value;
        if self.weights == WeightMode::Adaptive {
            let crossed = !gamma.gt(T::zero()).bits() & lanes_mask::<T>();
            faults.barrier(crossed, value, self.delta_bar);
        }
        let matched = tau + x.w2 * s2;
        let mut e_hat_rate = self.a0 * x.e_hat + w1s1e - delta * self.injection;
        e_hat_rate[0] += matched[0];
        e_hat_rate[1] += matched[1];
        let (w1, w2) = match self.weights {
            WeightMode::Adaptive => {
                let inv = T::one() / gamma;
                let w1 = x.w1 * (-self.alpha) - self.k1 * (p_delta * s1e.transpose()) * inv;
                let bt_p_delta = Vector2::new(p_delta[0], p_delta[1]);
                let w2 = x.w2 * (-self.alpha) - self.k2 * (bt_p_delta * s2.transpose()) * inv;
                (w1, w2)
            }
            WeightMode::Frozen | WeightMode::Off => (Matrix3::zeros(), Matrix2::zeros()),
        };
        (e_hat_rate, w1, w2)
    }
}

/// The bits of the lanes of `T`.
#[inline(always)]
fn lanes_mask<T: Real>() -> u64 {
    (1u64 << T::LANES) - 1
}

impl<T: Real> LaneController<T> for LaneDnnIsm<T> {
    type State = LaneDnnState<T>;
    type Hold = Vector2<T>;

    fn init(&mut self, ctx: &LaneContext<T>, faults: &mut LaneFaults) -> LaneDnnState<T> {
        let x = LaneDnnState {
            e_hat: self.e_hat_0,
            w1: self.w1_0,
            w2: self.w2_0,
            xi: Vector3::zeros(),
        };
        if self.enforce_barrier() {
            let value = self.barrier_value(&x.e_hat, &ctx.e);
            let crossed = !value.lt(self.delta_bar).bits() & lanes_mask::<T>();
            faults.barrier(crossed, value, self.delta_bar);
        }
        self.surface_origin = self.surface_error(ctx, &x);
        self.sampled = None;
        x
    }

    /// As [`DnnIsm`]'s sample: (19), (20), (21), (9) and eq. (6) inverted.
    #[inline(always)]
    fn sample(
        &mut self,
        ctx: &LaneContext<T>,
        x: &LaneDnnState<T>,
        faults: &mut LaneFaults,
    ) -> (LaneInput<T>, Vector2<T>) {
        let (s1, s2) = self.activations(&ctx.e);
        if self.enforce_barrier() {
            let barrier = self.barrier_value(&x.e_hat, &ctx.e);
            let crossed = !barrier.lt(self.delta_bar).bits() & lanes_mask::<T>();
            faults.barrier(crossed, barrier, self.delta_bar);
        }
        let xs = self.surface_error(ctx, x) - self.surface_origin - x.xi;
        let s = Vector2::new(xs[0], xs[1]);
        let xn = if self.nominal_on_measured {
            ctx.e
        } else {
            x.e_hat
        };
        let u0 = self.k * xn;
        let u0 = match self.nominal_sign {
            NominalSign::Plus => u0,
            NominalSign::Minus => -u0,
        };
        let w1s = x.w1 * (s1 * x.e_hat);
        let phi2 = Vector2::new(w1s[0], w1s[1]) + x.w2 * s2;
        // |s|, as nalgebra's `norm` of an `f64` vector computes it (sqrt of 0 + the dot).
        let n = s.dot(&s).sqrt();
        let direction = match self.boundary_layer {
            None => {
                let unit = s / n;
                let positive = n.gt(T::zero());
                Vector2::new(
                    T::select(positive, unit[0], T::zero()),
                    T::select(positive, unit[1], T::zero()),
                )
            }
            Some(eps) => s / (n + eps),
        };
        let u1 = -phi2 - direction * self.rho;
        let tau = u0 + u1;
        let cos_e1 = sin_cos(ctx.e[0]).1;
        let input = inputs_from_virtual(ctx, cos_e1, &tau);
        self.sampled = Some((s1, s2, cos_e1));
        faults.non_finite(!input.finite_bits() & lanes_mask::<T>());
        (input, u0)
    }

    #[inline(always)]
    fn rate(
        &self,
        ctx: &LaneContext<T>,
        first_stage: bool,
        x: &LaneDnnState<T>,
        u0: &Vector2<T>,
        input: &LaneInput<T>,
        faults: &mut LaneFaults,
    ) -> LaneDnnState<T> {
        let (s1, s2, cos_e1) = match (first_stage, self.sampled) {
            (true, Some(sampled)) => sampled,
            _ => {
                let (s1, s2) = self.activations(&ctx.e);
                (s1, s2, sin_cos(ctx.e[0]).1)
            }
        };
        let tau = virtual_inputs(ctx, cos_e1, input);
        let s1e = s1 * x.e_hat;
        let w1s1e = x.w1 * s1e;
        let (e_hat, w1, w2) = self.identifier_rate(&ctx.e, &tau, x, &s2, &w1s1e, &s1e, faults);
        // (21): xi' = A0 x + B u0 + phi1, phi1 = (0, 0, (W1 sigma1 e_hat)_3) (17).
        let mut xi = self.a0 * self.surface_error(ctx, x);
        xi[0] += u0[0];
        xi[1] += u0[1];
        xi[2] += w1s1e[2];
        LaneDnnState { e_hat, w1, w2, xi }
    }
}

impl LaneControl for DnnIsm {
    type Lanes<T: Real> = LaneDnnIsm<T>;

    fn gather<T: Real>(c: &[Self]) -> Option<LaneDnnIsm<T>> {
        let c = exactly::<T, _>(c)?;
        let c0 = &c[0];
        let bl = |x: &DnnIsm| match x.opts.switch {
            SwitchLaw::Unit => None,
            SwitchLaw::BoundaryLayer { eps } => Some(eps),
        };
        let same = c.iter().all(|x| {
            x.id.weights == c0.id.weights
                && x.opts.surface_on_measured == c0.opts.surface_on_measured
                && x.opts.nominal_on_measured == c0.opts.nominal_on_measured
                && x.opts.nominal_sign == c0.opts.nominal_sign
                && bl(x).is_some() == bl(c0).is_some()
        });
        if !same {
            return None;
        }
        let entry = |k: usize| {
            move |x: &DnnIsm| {
                if k < 9 {
                    x.id.sigma1.entries[k]
                } else {
                    x.id.sigma2.entries[k - 9]
                }
            }
        };
        let entries = core::array::from_fn(|k| {
            let f = entry(k);
            LaneEntry {
                a: g(c, |x| f(x).a),
                b: g(c, |x| f(x).b),
                c: Vector3::from_fn(|r, _| g(c, |x| f(x).c[r])),
            }
        });
        let reuse_exp =
            core::array::from_fn(|k| k > 0 && c.iter().all(|x| entry(k)(x).c == entry(k - 1)(x).c));
        Some(LaneDnnIsm {
            a0: gm(c, |x| x.id.a0),
            k1: gm(c, |x| x.id.k1),
            k2: gm(c, |x| x.id.k2),
            p: gm(c, |x| x.id.p),
            alpha: g(c, |x| x.id.alpha),
            delta_bar: g(c, |x| x.id.delta_bar),
            injection: g(c, |x| x.id.injection),
            entries,
            reuse_exp,
            weights: c0.id.weights,
            k: gm(c, |x| x.k),
            rho: g(c, |x| x.rho),
            surface_on_measured: c0.opts.surface_on_measured,
            nominal_on_measured: c0.opts.nominal_on_measured,
            nominal_sign: c0.opts.nominal_sign,
            boundary_layer: bl(c0).map(|_| g(c, |x| bl(x).unwrap_or(f64::NAN))),
            w1_0: gm(c, |x| x.w1_0),
            w2_0: gm(c, |x| x.w2_0),
            e_hat_0: gm(c, |x| x.e_hat_0),
            surface_origin: Vector3::zeros(),
            sampled: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::F64x;

    #[test]
    fn the_first_fault_of_a_lane_is_kept() {
        let mut f = LaneFaults::default();
        let v = |x: f64| F64x::<4>::from_fn(|i| x + i as f64);
        f.barrier(0b0001, v(16.0), F64x::<4>::splat(15.0));
        // A later stage of the same step: lane 0 keeps its first value, lane 2 is new.
        f.barrier(0b0101, v(20.0), F64x::<4>::splat(15.0));
        f.non_finite(0b0011);
        assert_eq!(f.barrier, 0b0101);
        assert_eq!(f.non_finite, 0b0010);
        assert_eq!(f.barrier_value[0], (16.0, 15.0));
        assert_eq!(f.barrier_value[2], (22.0, 15.0));
        assert_eq!(f.any(), 0b0111);
    }
}
