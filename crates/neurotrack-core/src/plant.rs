//! The perturbed unicycle, eq. (1).

use crate::math::{cos, sin};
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
        Self {
            v: self.v.clamp(-v_max, v_max),
            omega: self.omega.clamp(-omega_max, omega_max),
        }
    }
}

/// Eq. (1): the pose rate of the unicycle with multiplicative input disturbances
/// `d = (d1, d2)`:
/// `theta' = (1 + d1) omega`, `x' = (1 + d2) cos(theta) v`, `y' = (1 + d2) sin(theta) v`.
///
/// Returned as `(x', y', theta')`.
#[inline]
pub fn unicycle_rate(pose: &Pose, input: &Input, d: &Vector2<f64>) -> Vector3<f64> {
    let gain_v = (1.0 + d[1]) * input.v;
    Vector3::new(
        gain_v * cos(pose.theta),
        gain_v * sin(pose.theta),
        (1.0 + d[0]) * input.omega,
    )
}
