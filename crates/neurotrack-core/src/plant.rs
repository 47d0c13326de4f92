//! The perturbed unicycle, eq. (1).

use crate::math::{sin_cos, Mask, Real};
use nalgebra::{Vector2, Vector3};

/// Pose of the unicycle: position of the wheel-axle midpoint and heading (eq. (1)).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose {
    /// `x` position, m.
    pub x: f64,
    /// `y` position, m.
    pub y: f64,
    /// Heading `theta`, rad (not wrapped).
    pub theta: f64,
}

impl Pose {
    /// A pose from its three coordinates.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// The pose as the vector `(x, y, theta)`.
    pub fn to_vector(self) -> Vector3<f64> {
        Vector3::new(self.x, self.y, self.theta)
    }

    /// The pose from the vector `(x, y, theta)`.
    pub fn from_vector(v: &Vector3<f64>) -> Self {
        Self::new(v[0], v[1], v[2])
    }
}

/// Velocity inputs of the unicycle (the paper's control inputs `v`, `omega`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Input {
    /// Linear velocity `v`, m/s.
    pub v: f64,
    /// Angular velocity `omega`, rad/s.
    pub omega: f64,
}

impl Input {
    /// An input from `v` and `omega`.
    pub const fn new(v: f64, omega: f64) -> Self {
        Self { v, omega }
    }

    /// Clamp to `|v| <= v_max`, `|omega| <= omega_max` (infinite limits mean no saturation).
    pub fn saturate(self, v_max: f64, omega_max: f64) -> Self {
        LaneInput::from(self).saturate(v_max, omega_max).into()
    }
}

/// A pose per lane of a [`Real`] (`f64` is one lane; see [`Pose`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LanePose<T> {
    /// `x`, m.
    pub x: T,
    /// `y`, m.
    pub y: T,
    /// Heading `theta`, rad.
    pub theta: T,
}

impl From<Pose> for LanePose<f64> {
    #[inline(always)]
    fn from(p: Pose) -> Self {
        Self {
            x: p.x,
            y: p.y,
            theta: p.theta,
        }
    }
}

/// The inputs `(v, omega)` per lane of a [`Real`] (`f64` is one lane; see [`Input`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneInput<T> {
    /// Linear velocity `v`, m/s.
    pub v: T,
    /// Angular velocity `omega`, rad/s.
    pub omega: T,
}

impl<T: Real> LaneInput<T> {
    /// Clamp to `|v| <= v_max`, `|omega| <= omega_max` per lane (infinite limits mean no
    /// saturation; NaN stays NaN, as `f64::clamp`). [`Input::saturate`] is this with one lane.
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

    /// The lanes where `self` and `other` differ in `v` or `omega` (a limit that acted), as a
    /// bit mask (NaN compares as equal: a non-finite input is a fault, not a saturation).
    #[inline(always)]
    pub fn changed_bits(&self, other: &Self) -> u64 {
        let ne = |a: T, b: T| (a.lt(b) | a.gt(b)).bits();
        ne(self.v, other.v) | ne(self.omega, other.omega)
    }
}

impl From<Input> for LaneInput<f64> {
    #[inline(always)]
    fn from(u: Input) -> Self {
        Self {
            v: u.v,
            omega: u.omega,
        }
    }
}

impl From<LaneInput<f64>> for Input {
    #[inline(always)]
    fn from(u: LaneInput<f64>) -> Self {
        Self::new(u.v, u.omega)
    }
}

/// Eq. (1): the pose rate of the unicycle with multiplicative input disturbances
/// `d = (d1, d2)`, per lane:
/// `theta' = (1 + d1) omega`, `x' = (1 + d2) cos(theta) v`, `y' = (1 + d2) sin(theta) v`,
/// given `(sin theta, cos theta)` of the true heading (the tracking error (4) uses them too).
///
/// Returned as `(x', y', theta')`. The one implementation of eq. (1): [`unicycle_rate`] and the
/// lanes run it.
#[inline(always)]
pub fn unicycle_rate_lanes<T: Real>(
    (s, c): (T, T),
    input: &LaneInput<T>,
    d: &Vector2<T>,
) -> Vector3<T> {
    let gain_v = (T::one() + d[1]) * input.v;
    Vector3::new(gain_v * c, gain_v * s, (T::one() + d[0]) * input.omega)
}

/// Eq. (1) for one pose: [`unicycle_rate_lanes`] with one lane.
///
/// Returned as `(x', y', theta')`.
#[inline]
pub fn unicycle_rate(pose: &Pose, input: &Input, d: &Vector2<f64>) -> Vector3<f64> {
    unicycle_rate_lanes(sin_cos(pose.theta), &(*input).into(), d)
}
