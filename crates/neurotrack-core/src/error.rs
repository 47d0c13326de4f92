//! Tracking error (4), its dynamics (5), the virtual inputs (6) and the LPV form (7)-(8).

use crate::math::{cos, sin, sin_cos, sinc, Real, TOINT};
use crate::plant::{Input, LaneInput, LanePose, Pose};
use crate::reference::RefSample;
use nalgebra::{Matrix2, Matrix3, Matrix3x2, Vector2, Vector3};

/// Eq. (4): the tracking error in the robot frame, per lane,
/// `e1 = theta_d - theta`, `e2 = c(theta)(x_d - x) + s(theta)(y_d - y)`,
/// `e3 = c(theta)(y_d - y) - s(theta)(x_d - x)`, with `(sin theta, cos theta)` given (the plant
/// rate (1) uses them too) and `theta_d` per lane (the reference's position is shared).
///
/// The one implementation of eq. (4): [`tracking_error`] and the lanes run it.
#[inline(always)]
pub fn tracking_error_lanes<T: Real>(
    pose: &LanePose<T>,
    (s, c): (T, T),
    r: &RefSample,
    theta_d: T,
) -> Vector3<T> {
    let (ex, ey) = (T::splat(r.x_d) - pose.x, T::splat(r.y_d) - pose.y);
    Vector3::new(theta_d - pose.theta, c * ex + s * ey, c * ey - s * ex)
}

/// Eq. (4) for one pose: [`tracking_error_lanes`] with one lane.
#[inline]
pub fn tracking_error(pose: &Pose, r: &RefSample) -> Vector3<f64> {
    tracking_error_lanes(&(*pose).into(), sin_cos(pose.theta), r, r.theta_d)
}

/// The errors of the path-tracking field in the reference's frame, per lane: the lateral
/// (cross-track) error `e_lat = c(theta_d)(y - y_d) - s(theta_d)(x - x_d)` (m, positive with the
/// robot left of the reference) and the heading error `e_theta = theta - theta_d` wrapped to
/// `[-pi, pi]` (`e_theta - 2 pi round(e_theta / 2 pi)`). They are the metrics' definitions, not a
/// law of the paper; eq. (4)'s `e3` is the lateral error in the robot's frame instead.
#[inline(always)]
pub fn path_errors_lanes<T: Real>(pose: &LanePose<T>, r: &RefSample, theta_d: T) -> (T, T) {
    let (s, c) = sin_cos(theta_d);
    let (dx, dy) = (pose.x - T::splat(r.x_d), pose.y - T::splat(r.y_d));
    let lateral = c * dy - s * dx;
    let two_pi = T::splat(core::f64::consts::TAU);
    let h = pose.theta - theta_d;
    let turns = (h / two_pi + T::splat(TOINT)) - T::splat(TOINT);
    (lateral, h - turns * two_pi)
}

/// Eq. (6) per lane, with `cos(e1)` given: the virtual inputs `tau1 = omega_d - omega`,
/// `tau2 = v_d cos(e1) - v`. The one implementation of eq. (6).
#[inline(always)]
pub fn virtual_inputs_lanes<T: Real>(r: &RefSample, cos_e1: T, u: &LaneInput<T>) -> Vector2<T> {
    Vector2::new(
        T::splat(r.omega_d) - u.omega,
        T::splat(r.v_d) * cos_e1 - u.v,
    )
}

/// Eq. (6) for one pose: [`virtual_inputs_lanes`] with one lane.
#[inline]
pub fn virtual_inputs(e: &Vector3<f64>, r: &RefSample, u: &Input) -> Vector2<f64> {
    virtual_inputs_lanes(r, cos(e[0]), &(*u).into())
}

/// The inverse of eq. (6) per lane, with `cos(e1)` given: the robot inputs `(v, omega)` that
/// realise the virtual input `tau`, `omega = omega_d - tau1`, `v = v_d cos(e1) - tau2`.
#[inline(always)]
pub fn inputs_from_virtual_lanes<T: Real>(
    r: &RefSample,
    cos_e1: T,
    tau: &Vector2<T>,
) -> LaneInput<T> {
    LaneInput {
        v: T::splat(r.v_d) * cos_e1 - tau[1],
        omega: T::splat(r.omega_d) - tau[0],
    }
}

/// The inverse of eq. (6) for one pose: [`inputs_from_virtual_lanes`] with one lane.
#[inline]
pub fn inputs_from_virtual(e: &Vector3<f64>, r: &RefSample, tau: &Vector2<f64>) -> Input {
    inputs_from_virtual_lanes(r, cos(e[0]), tau).into()
}

/// Eq. (5): the tracking-error dynamics
/// `e1' = -omega d1 + tau1`, `e2' = (1 + d1) omega e3 - v d2 + tau2`,
/// `e3' = -(1 + d1) omega e2 + v_d s(e1)`.
#[inline]
pub fn error_rate(e: &Vector3<f64>, r: &RefSample, u: &Input, d: &Vector2<f64>) -> Vector3<f64> {
    let tau = virtual_inputs(e, r, u);
    let w = (1.0 + d[0]) * u.omega;
    Vector3::new(
        -u.omega * d[0] + tau[0],
        w * e[2] - u.v * d[1] + tau[1],
        -w * e[1] + r.v_d * sin(e[0]),
    )
}

/// The input matrix `B` of eq. (8).
pub fn b_matrix() -> Matrix3x2<f64> {
    Matrix3x2::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
}

/// `A(rho)` of eq. (8) with `rho = (v_d sc(e1), (1 + d1) omega)`.
pub fn lpv_a(e: &Vector3<f64>, r: &RefSample, u: &Input, d: &Vector2<f64>) -> Matrix3<f64> {
    let w = (1.0 + d[0]) * u.omega;
    let vs = r.v_d * sinc(e[0]);
    Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, w, vs, -w, 0.0)
}

/// `F(rho)` of eq. (7), **corrected**: `diag(-omega, -v)`, so that `F d = (-omega d1, -v d2)` as
/// eq. (5) requires. The paper prints the anti-diagonal `[[0, -omega], [-v, 0]]`, which would give
/// `(-omega d2, -v d1)` (see docs/paper-notes.md, eq. (8)).
pub fn lpv_f(u: &Input) -> Matrix2<f64> {
    Matrix2::new(-u.omega, 0.0, 0.0, -u.v)
}

/// Eq. (7): `e' = A(rho) e + B (tau + F(rho) d)`, the LPV form of eq. (5).
pub fn lpv_rate(e: &Vector3<f64>, r: &RefSample, u: &Input, d: &Vector2<f64>) -> Vector3<f64> {
    let tau = virtual_inputs(e, r, u);
    lpv_a(e, r, u, d) * e + b_matrix() * (tau + lpv_f(u) * d)
}
