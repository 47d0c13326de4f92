//! Eq. (5) and its LPV form (7)-(8) against the definition (4) of the tracking error.

use nalgebra::{Vector2, Vector3};
use neurotrack_core::error::{error_rate, lpv_rate, tracking_error, virtual_inputs};
use neurotrack_core::reference::{Circle, Lissajous, Path, RefSample};
use neurotrack_core::{unicycle_rate, Input, Pose};
use proptest::prelude::*;

/// The reference sample at `t + s` along eq. (3): position from the curve, `theta_d` advanced
/// linearly by `omega_d(t)` (only the tangent at `s = 0` matters for a derivative at `s = 0`).
fn ref_at<P: Path>(path: &P, t: f64, theta_d: f64, s: f64) -> RefSample {
    let c0 = path.eval(t);
    let c = path.eval(t + s);
    RefSample {
        x_d: c.p[0],
        y_d: c.p[1],
        theta_d: theta_d + s * c0.omega_d(),
        v_d: c.v_d(),
        omega_d: c.omega_d(),
    }
}

/// Central difference of e(s) = eq. (4)(pose + s pose', ref(t + s)) at s = 0.
fn fd_error_rate<P: Path>(
    path: &P,
    t: f64,
    theta_d: f64,
    pose: &Pose,
    u: &Input,
    d: &Vector2<f64>,
    h: f64,
) -> Vector3<f64> {
    let rate = unicycle_rate(pose, u, d);
    let at = |s: f64| {
        let p = Pose::new(
            pose.x + s * rate[0],
            pose.y + s * rate[1],
            pose.theta + s * rate[2],
        );
        tracking_error(&p, &ref_at(path, t, theta_d, s))
    };
    (at(h) - at(-h)) / (2.0 * h)
}

fn check_against_fd<P: Path>(
    path: &P,
    t: f64,
    wraps: i32,
    pose: Pose,
    u: Input,
    d: Vector2<f64>,
) -> Result<(), TestCaseError> {
    // theta_d is the tangent angle, up to any multiple of 2 pi (it is unwrapped in a run).
    let theta_d = path.eval(t).tangent_angle() + 2.0 * std::f64::consts::PI * wraps as f64;
    let r = ref_at(path, t, theta_d, 0.0);
    let e = tracking_error(&pose, &r);
    let analytic = error_rate(&e, &r, &u, &d);
    let fd = fd_error_rate(path, t, theta_d, &pose, &u, &d, 1e-5);
    let scale = 1.0 + analytic.amax();
    prop_assert!(
        (analytic - fd).amax() <= 1e-6 * scale,
        "eq. (5) {analytic:?} vs finite differences of eq. (4) {fd:?}"
    );
    Ok(())
}

fn disturbance() -> impl Strategy<Value = f64> {
    // Assumption 1: -1 < d <= d_max < 1.
    -0.99f64..0.99
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    // Eq. (5) is the time derivative of eq. (4) along the plant (1) and the reference (3) (lemniscate).
    #[test]
    fn error_rate_is_derivative_of_error_lemniscate(
        t in 0.0f64..60.0, wraps in -3i32..3,
        x in -3.0f64..3.0, y in -3.0f64..3.0, theta in -10.0f64..10.0,
        v in -2.0f64..2.0, omega in -3.0f64..3.0,
        d1 in disturbance(), d2 in disturbance(),
    ) {
        check_against_fd(&Lissajous::paper(), t, wraps, Pose::new(x, y, theta),
            Input::new(v, omega), Vector2::new(d1, d2))?;
    }

    // Same derivative fact on a clockwise circle (negative omega_d, other geometry).
    #[test]
    fn error_rate_is_derivative_of_error_circle(
        t in 0.0f64..60.0, wraps in -3i32..3,
        x in -3.0f64..3.0, y in -3.0f64..3.0, theta in -10.0f64..10.0,
        v in -2.0f64..2.0, omega in -3.0f64..3.0,
        d1 in disturbance(), d2 in disturbance(),
        radius in 0.3f64..3.0, rate in -1.5f64..-0.1, phase in -3.0f64..3.0,
    ) {
        let c = Circle { radius, rate, phase, center: Vector2::new(0.4, -0.2) };
        check_against_fd(&c, t, wraps, Pose::new(x, y, theta),
            Input::new(v, omega), Vector2::new(d1, d2))?;
    }

    // Eq. (7) with A(rho), B of (8) and the corrected F = diag(-omega, -v) equals eq. (5) exactly.
    #[test]
    fn lpv_form_equals_error_rate(
        e1 in -3.0f64..3.0, e2 in -3.0f64..3.0, e3 in -3.0f64..3.0,
        tiny in prop::bool::ANY,
        v_d in 0.01f64..2.0, omega_d in -2.0f64..2.0, theta_d in -5.0f64..5.0,
        v in -2.0f64..2.0, omega in -3.0f64..3.0,
        d1 in disturbance(), d2 in disturbance(),
    ) {
        // Also exercise the small-angle branch of sc(e1) = sin(e1)/e1.
        let e = Vector3::new(if tiny { e1 * 1e-7 } else { e1 }, e2, e3);
        let r = RefSample { x_d: 0.3, y_d: -0.1, theta_d, v_d, omega_d };
        let u = Input::new(v, omega);
        let d = Vector2::new(d1, d2);
        let a = error_rate(&e, &r, &u, &d);
        let b = lpv_rate(&e, &r, &u, &d);
        prop_assert!((a - b).amax() <= 1e-12 * (1.0 + a.amax()), "{a:?} vs {b:?}");
    }
}

// With d = 0, omega = omega_d and v = v_d cos(e1) (tau = 0), eq. (5) reduces to the nominal
// skew-symmetric rotation: e1' = 0, e2' = omega e3, e3' = -omega e2 + v_d sin(e1).
#[test]
fn error_rate_nominal_case() {
    let e = Vector3::new(0.4, -0.7, 1.1);
    let r = RefSample {
        x_d: 0.0,
        y_d: 0.0,
        theta_d: 0.0,
        v_d: 0.8,
        omega_d: 0.3,
    };
    let u = Input::new(0.8 * 0.4f64.cos(), 0.3);
    let tau = virtual_inputs(&e, &r, &u);
    assert!(tau.amax() < 1e-15);
    let de = error_rate(&e, &r, &u, &Vector2::zeros());
    let expect = Vector3::new(0.0, 0.3 * 1.1, -0.3 * -0.7 + 0.8 * 0.4f64.sin());
    assert!((de - expect).amax() < 1e-15, "{de:?} vs {expect:?}");
}
