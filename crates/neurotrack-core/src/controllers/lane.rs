//! The controllers over lanes of a [`Real`] (`f64` is one lane, [`F64x`](crate::math::F64x)
//! several): the traits that every law of [`crate::controllers`] is written once over, and the
//! context a law sees.
//!
//! Each controller's law is one generic implementation of [`LaneController`] in its own file;
//! the scalar [`Controller`](super::Controller) is that implementation with one `f64` lane, and
//! the batched lanes (feature `lanes`) are the same code over `F64x<N>`. Faults go to a
//! [`LaneFaults`] (per-lane bits) instead of an early return, so that a lane that stops does not
//! stop the others.

use super::{Context, Controller, Fault};
use super::{LaneApproxLin, LaneFosm, LaneKanayama, LaneMaghenem};
use crate::math::{Real, MAX_LANES};
use crate::ode::ScalarState;
use crate::plant::Pose;
use crate::plant::{LaneInput, LanePose};
use crate::reference::RefSample;
use nalgebra::SMatrix;

pub use crate::ode::LaneState;

/// What a lane controller sees at one instant (see [`Context`]): the reference's time-only part
/// is shared by the lanes, `theta_d` is a lane state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneContext<T> {
    /// Time, s.
    pub t: f64,
    /// The measured pose.
    pub pose: LanePose<T>,
    /// The reference's time-only part (its `theta_d` field is not used: see `theta_d`).
    pub r: RefSample,
    /// `theta_d` per lane.
    pub theta_d: T,
    /// The tracking error (4) from the measured pose.
    pub e: nalgebra::Vector3<T>,
}

impl<T: Real> LaneContext<T> {
    /// The context at `t`, with `(sin theta, cos theta)` of the measured pose given.
    #[inline(always)]
    pub fn new(t: f64, pose: LanePose<T>, sin_cos: (T, T), r: RefSample, theta_d: T) -> Self {
        Self {
            t,
            pose,
            r,
            theta_d,
            e: crate::error::tracking_error_lanes(&pose, sin_cos, &r, theta_d),
        }
    }

    /// `v_d` for every lane.
    #[inline(always)]
    pub fn v_d(&self) -> T {
        T::splat(self.r.v_d)
    }

    /// `omega_d` for every lane.
    #[inline(always)]
    pub fn omega_d(&self) -> T {
        T::splat(self.r.omega_d)
    }
}

impl From<&Context> for LaneContext<f64> {
    /// The one-lane context of a scalar [`Context`] (its `e` is kept as computed).
    #[inline(always)]
    fn from(ctx: &Context) -> Self {
        Self {
            t: ctx.t,
            pose: ctx.pose.into(),
            r: ctx.r,
            theta_d: ctx.r.theta_d,
            e: ctx.e,
        }
    }
}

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

    /// `(Delta^T P Delta, Delta^+)` at the last sample, for a controller with a barrier (the
    /// DNN controllers, eq. (14)'s barrier Lyapunov function); `None` without one.
    #[inline(always)]
    fn barrier(&self) -> Option<(T, T)> {
        None
    }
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

stateless_lane_controller!(LaneMaghenem, LaneKanayama, LaneFosm, LaneApproxLin);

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
pub(crate) fn exactly<T: Real, C>(ctls: &[C]) -> Option<&[C]> {
    (ctls.len() == T::LANES).then_some(ctls)
}

/// Lane `i` of `T` is `f(&items[i])`.
#[inline]
pub(crate) fn g<T: Real, C>(items: &[C], f: impl Fn(&C) -> f64) -> T {
    T::from_fn(|i| f(&items[i]))
}

/// A matrix whose lane `i` is `f(&items[i])`.
pub(crate) fn gm<T: Real, C, const R: usize, const K: usize>(
    items: &[C],
    f: impl Fn(&C) -> SMatrix<f64, R, K>,
) -> SMatrix<T, R, K> {
    SMatrix::from_fn(|r, c| g(items, |x| f(x)[(r, c)]))
}

/// The bits of the lanes of `T`.
#[inline(always)]
pub(crate) fn lanes_mask<T: Real>() -> u64 {
    (1u64 << T::LANES) - 1
}

/// A scalar [`Controller`] as a one-lane [`LaneController`]: how the
/// [`Simulator`](crate::Simulator) runs any controller, built-in or the user's, in the one closed
/// loop of [`LaneSimulator`](crate::lanes::LaneSimulator). A controller's `Err` becomes the lane's
/// fault; once the lane has a fault, the controller is not called again (as the scalar loop
/// stops at the first failure).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scalar<C>(pub C);

impl From<&LaneContext<f64>> for Context {
    /// The scalar context of a one-lane [`LaneContext`] (`theta_d` goes into the sample).
    #[inline(always)]
    fn from(ctx: &LaneContext<f64>) -> Self {
        let p = &ctx.pose;
        Self {
            t: ctx.t,
            pose: Pose::new(p.x, p.y, p.theta),
            r: RefSample {
                theta_d: ctx.theta_d,
                ..ctx.r
            },
            e: ctx.e,
        }
    }
}

/// Record a scalar controller's fault in the one lane of `faults`.
#[inline]
fn record(fault: Fault, faults: &mut LaneFaults) {
    match fault {
        Fault::BarrierViolated(b) => faults.barrier(1, b.value, b.bound),
        Fault::NonFinite => faults.non_finite(1),
    }
}

impl<C: Controller> LaneController<f64> for Scalar<C> {
    type State = ScalarState<C::State>;
    type Hold = Option<C::Hold>;

    fn init(&mut self, ctx: &LaneContext<f64>, faults: &mut LaneFaults) -> Self::State {
        if faults.any() != 0 {
            return ScalarState(None);
        }
        match self.0.init(&ctx.into()) {
            Ok(x) => ScalarState(Some(x)),
            Err(f) => {
                record(f, faults);
                ScalarState(None)
            }
        }
    }

    #[inline(always)]
    fn sample(
        &mut self,
        ctx: &LaneContext<f64>,
        x: &Self::State,
        faults: &mut LaneFaults,
    ) -> (LaneInput<f64>, Option<C::Hold>) {
        let none = LaneInput {
            v: f64::NAN,
            omega: f64::NAN,
        };
        match &x.0 {
            Some(x) if faults.any() == 0 => match self.0.sample(&ctx.into(), x) {
                Ok((u, hold)) => (u.into(), Some(hold)),
                Err(f) => {
                    record(f, faults);
                    (none, None)
                }
            },
            _ => (none, None),
        }
    }

    #[inline(always)]
    fn rate(
        &self,
        ctx: &LaneContext<f64>,
        _first_stage: bool,
        x: &Self::State,
        hold: &Option<C::Hold>,
        input: &LaneInput<f64>,
        faults: &mut LaneFaults,
    ) -> Self::State {
        match (&x.0, hold) {
            (Some(x), Some(hold)) if faults.any() == 0 => {
                match self.0.rate(&ctx.into(), x, hold, &(*input).into()) {
                    Ok(k) => ScalarState(Some(k)),
                    Err(f) => {
                        record(f, faults);
                        ScalarState(None)
                    }
                }
            }
            _ => ScalarState(None),
        }
    }
}

/// One lane's faults as the scalar [`Fault`](super::Fault): the barrier first, as the scalar
/// laws check it first.
#[inline]
pub(crate) fn scalar_fault(f: &LaneFaults) -> Result<(), super::Fault> {
    if f.barrier & 1 != 0 {
        let (value, bound) = f.barrier_value[0];
        Err(super::Fault::BarrierViolated(
            crate::identifier::BarrierCrossed { value, bound },
        ))
    } else if f.non_finite & 1 != 0 {
        Err(super::Fault::NonFinite)
    } else {
        Ok(())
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
