//! The unicycle (1), the tracking error (4) and the virtual inputs (6) over lanes.

use super::Real;
use crate::reference::RefSample;
use nalgebra::{Vector2, Vector3};

/// A pose per lane (see [`Pose`](crate::Pose)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LanePose<T> {
    /// `x`, m.
    pub x: T,
    /// `y`, m.
    pub y: T,
    /// Heading `theta`, rad.
    pub theta: T,
}

/// The inputs `(v, omega)` per lane (see [`Input`](crate::Input)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneInput<T> {
    /// Linear velocity `v`, m/s.
    pub v: T,
    /// Angular velocity `omega`, rad/s.
    pub omega: T,
}

impl<T: Real> LaneInput<T> {
    /// [`Input::saturate`](crate::Input::saturate) per lane: `clamp` keeps NaN, as `f64::clamp`.
    #[inline(always)]
    pub fn saturate(self, v_max: T, omega_max: T) -> Self {
        let clamp = |x: T, m: T| {
            let lo = -m;
            let x = T::select(x.lt(lo), lo, x);
            T::select(x.gt(m), m, x)
        };
        Self {
            v: clamp(self.v, v_max),
            omega: clamp(self.omega, omega_max),
        }
    }

    /// The lanes whose `v` and `omega` are both finite, as a bit mask.
    #[inline(always)]
    pub fn finite_bits(&self) -> u64 {
        self.v.finite_bits() & self.omega.finite_bits()
    }
}

/// What a lane controller sees at one instant (see [`Context`](crate::controllers::Context)):
/// the reference's time-only part is shared by the lanes, `theta_d` is a lane state.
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
    pub e: Vector3<T>,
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
            e: tracking_error(&pose, sin_cos, &r, theta_d),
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

/// Eq. (4) per lane, the same expression as [`crate::error::tracking_error`], with
/// `(sin theta, cos theta)` computed once by the caller (the plant rate (1) uses them too).
#[inline(always)]
pub fn tracking_error<T: Real>(
    pose: &LanePose<T>,
    (s, c): (T, T),
    r: &RefSample,
    theta_d: T,
) -> Vector3<T> {
    let (ex, ey) = (T::splat(r.x_d) - pose.x, T::splat(r.y_d) - pose.y);
    Vector3::new(theta_d - pose.theta, c * ex + s * ey, c * ey - s * ex)
}

/// Eq. (1) per lane, the same expression as [`crate::unicycle_rate`]: `(x', y', theta')` with
/// `d = (d1, d2)` and `(sin theta, cos theta)` of the true heading.
#[inline(always)]
pub fn unicycle_rate<T: Real>((s, c): (T, T), input: &LaneInput<T>, d: &Vector2<T>) -> Vector3<T> {
    let gain_v = (T::one() + d[1]) * input.v;
    Vector3::new(gain_v * c, gain_v * s, (T::one() + d[0]) * input.omega)
}

/// Eq. (6) per lane, as [`crate::error::virtual_inputs`], with `cos(e1)` given:
/// `tau1 = omega_d - omega`, `tau2 = v_d cos(e1) - v`.
#[inline(always)]
pub fn virtual_inputs<T: Real>(ctx: &LaneContext<T>, cos_e1: T, u: &LaneInput<T>) -> Vector2<T> {
    Vector2::new(ctx.omega_d() - u.omega, ctx.v_d() * cos_e1 - u.v)
}

/// The inverse of eq. (6) per lane, as [`crate::error::inputs_from_virtual`], with `cos(e1)`
/// given: `omega = omega_d - tau1`, `v = v_d cos(e1) - tau2`.
#[inline(always)]
pub fn inputs_from_virtual<T: Real>(
    ctx: &LaneContext<T>,
    cos_e1: T,
    tau: &Vector2<T>,
) -> LaneInput<T> {
    LaneInput {
        v: ctx.v_d() * cos_e1 - tau[1],
        omega: ctx.omega_d() - tau[0],
    }
}
