//! The DNN identifier (13) and the barrier learning laws (14).

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use neurotrack_core::{Activations, DnnParams, DnnState, WeightMode};
use neurotrack_core::{CMapping, Sigmoid1, Sigmoid2};
use proptest::prelude::*;

fn spd3(l: &[f64; 6], shift: f64) -> Matrix3<f64> {
    let m = Matrix3::new(l[0], 0.0, 0.0, l[1], l[2], 0.0, l[3], l[4], l[5]);
    m * m.transpose() + Matrix3::identity() * shift
}

fn spd2(l: &[f64; 3], shift: f64) -> Matrix2<f64> {
    let m = Matrix2::new(l[0], 0.0, l[1], l[2]);
    m * m.transpose() + Matrix2::identity() * shift
}

fn params(
    p: Matrix3<f64>,
    k1: Matrix3<f64>,
    k2: Matrix2<f64>,
    alpha: f64,
    delta_bar: f64,
) -> DnnParams {
    DnnParams {
        a0: Matrix3::new(-10.0, 0.0, 0.0, 0.0, -10.0, 0.0, 0.1833, 0.0, -10.0),
        k1,
        k2,
        p,
        alpha,
        delta_bar,
        sigma1: Sigmoid1::paper(CMapping::Row),
        sigma2: Sigmoid2::paper(),
        injection: 0.0,
        weights: WeightMode::Adaptive,
    }
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-1.0f64..1.0).prop_map(Vector3::from)
}

fn mat3() -> impl Strategy<Value = Matrix3<f64>> {
    prop::array::uniform9(-1.0f64..1.0).prop_map(|a| Matrix3::from_row_slice(&a))
}

fn mat2() -> impl Strategy<Value = Matrix2<f64>> {
    prop::array::uniform4(-1.0f64..1.0).prop_map(|a| Matrix2::from_row_slice(&a))
}

prop_compose! {
    /// A random identifier configuration with Delta^T P Delta = frac * Delta^+.
    fn setup(frac_lo: f64, frac_hi: f64)(
        pl in prop::array::uniform6(-1.0f64..1.0), k1l in prop::array::uniform6(-1.0f64..1.0),
        k2l in prop::array::uniform3(-1.0f64..1.0),
        alpha in 0.01f64..3.0, delta_bar in 0.5f64..20.0, frac in frac_lo..frac_hi,
        e in vec3(), dir in vec3(), w1 in mat3(), w2 in mat2(),
        s1 in mat3(), s2 in prop::array::uniform2(-1.0f64..1.0), tau in prop::array::uniform2(-2.0f64..2.0),
    ) -> (DnnParams, Vector3<f64>, Vector2<f64>, DnnState, Activations) {
        let p = spd3(&pl, 0.5) * 100.0;
        let mut id = params(p, spd3(&k1l, 0.2) * 10.0, spd2(&k2l, 0.2) * 10.0, alpha, delta_bar);
        id.weights = WeightMode::Adaptive;
        let dir = if dir.norm() < 1e-3 { Vector3::new(1.0, 0.0, 0.0) } else { dir };
        // Scale Delta so that Delta^T P Delta = frac * Delta^+.
        let q = dir.dot(&(p * dir));
        let delta = dir * (frac * delta_bar / q).sqrt();
        let x = DnnState { e_hat: e + delta, w1, w2 };
        let act = Activations { s1, s2: Vector2::from(s2), min_abs_den: 1.0, negative: 0 };
        (id, e, Vector2::from(tau), x, act)
    }
}

/// Vdot(W) = (2 P Delta / Gamma)^T e_hat'(W): the time derivative of V = ln(Delta^+ / Gamma)
/// along the identifier with e held fixed (only e_hat' depends on W).
fn vdot(
    id: &DnnParams,
    e: &Vector3<f64>,
    tau: &Vector2<f64>,
    x: &DnnState,
    act: &Activations,
) -> f64 {
    let delta = x.e_hat - e;
    let pd = id.p * delta;
    let gamma = id.delta_bar - delta.dot(&pd);
    let r = id.rate(e, tau, x, act).unwrap();
    (pd * (2.0 / gamma)).dot(&r.e_hat)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    // Eq. (14) is the leaky gradient law W' = -alpha W - K/2 dVdot/dW of the barrier Lyapunov
    // function V = ln(Delta^+/Gamma); dVdot/dW is taken by central differences over every entry.
    #[test]
    fn learning_law_is_barrier_gradient((id, e, tau, x, act) in setup(0.01, 0.95)) {
        let r = id.rate(&e, &tau, &x, &act).unwrap();
        let h = 1e-4;
        let mut g1 = Matrix3::zeros();
        for i in 0..3 {
            for j in 0..3 {
                let (mut xp, mut xm) = (x, x);
                xp.w1[(i, j)] += h;
                xm.w1[(i, j)] -= h;
                g1[(i, j)] = (vdot(&id, &e, &tau, &xp, &act) - vdot(&id, &e, &tau, &xm, &act)) / (2.0 * h);
            }
        }
        let mut g2 = Matrix2::zeros();
        for i in 0..2 {
            for j in 0..2 {
                let (mut xp, mut xm) = (x, x);
                xp.w2[(i, j)] += h;
                xm.w2[(i, j)] -= h;
                g2[(i, j)] = (vdot(&id, &e, &tau, &xp, &act) - vdot(&id, &e, &tau, &xm, &act)) / (2.0 * h);
            }
        }
        let w1_expect = -x.w1 * id.alpha - id.k1 * g1 * 0.5;
        let w2_expect = -x.w2 * id.alpha - id.k2 * g2 * 0.5;
        let s1 = 1.0 + w1_expect.amax();
        let s2 = 1.0 + w2_expect.amax();
        prop_assert!((r.w1 - w1_expect).amax() <= 1e-6 * s1, "W1' {} vs {}", r.w1, w1_expect);
        prop_assert!((r.w2 - w2_expect).amax() <= 1e-6 * s2, "W2' {} vs {}", r.w2, w2_expect);
    }

    // Eq. (13) with injection l: e_hat' = (A0 + W1 sigma1) e_hat + B (tau + W2 sigma2) - l Delta.
    #[test]
    fn identifier_rate_is_eq13((mut id, e, tau, x, act) in setup(0.01, 0.95), l in 0.0f64..5.0) {
        id.injection = l;
        let r = id.rate(&e, &tau, &x, &act).unwrap();
        let b = nalgebra::Matrix3x2::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        let expect = (id.a0 + x.w1 * act.s1) * x.e_hat + b * (tau + x.w2 * act.s2) - (x.e_hat - e) * l;
        prop_assert!((r.e_hat - expect).amax() <= 1e-12 * (1.0 + expect.amax()));
    }

    // Inside the barrier (Gamma > 0) every rate is finite, even with Gamma tiny (frac -> 1).
    #[test]
    fn rates_finite_inside_barrier((id, e, tau, x, act) in setup(0.0, 0.999_999)) {
        let r = id.rate(&e, &tau, &x, &act);
        prop_assert!(r.is_ok());
        let r = r.unwrap();
        prop_assert!(r.e_hat.iter().chain(r.w1.iter()).chain(r.w2.iter()).all(|v| v.is_finite()));
    }

    // Outside or on the barrier (Delta^T P Delta >= Delta^+, Gamma <= 0) rate() refuses.
    #[test]
    fn rate_refuses_outside_barrier((id, e, tau, x, act) in setup(1.000_001, 50.0)) {
        let r = id.rate(&e, &tau, &x, &act);
        let err = r.expect_err("Gamma <= 0 must be refused");
        prop_assert!((err.value - id.barrier_value(&x.e_hat, &e)).abs() <= 1e-12 * err.value);
        prop_assert_eq!(err.bound, id.delta_bar);
        prop_assert!(err.value >= err.bound);
    }

    // Exactly on the barrier, Gamma = 0: refused (never a division by zero).
    #[test]
    fn rate_refuses_on_barrier((mut id, e, tau, x, act) in setup(0.1, 0.9)) {
        id.delta_bar = id.barrier_value(&x.e_hat, &e);
        prop_assert!(id.rate(&e, &tau, &x, &act).is_err());
    }

    // WeightMode::Frozen / Off: the weights do not move (W' = 0), e_hat' is unchanged.
    #[test]
    fn frozen_weights_do_not_move((mut id, e, tau, x, act) in setup(0.01, 0.95)) {
        let adaptive = id.rate(&e, &tau, &x, &act).unwrap();
        for mode in [WeightMode::Frozen, WeightMode::Off] {
            id.weights = mode;
            let r = id.rate(&e, &tau, &x, &act).unwrap();
            prop_assert_eq!(r.w1, Matrix3::zeros());
            prop_assert_eq!(r.w2, Matrix2::zeros());
            prop_assert_eq!(r.e_hat, adaptive.e_hat);
        }
    }
}

// The barrier value is the quadratic form Delta^T P Delta with Delta = e_hat - e.
#[test]
fn barrier_value_is_quadratic_form() {
    let id = params(
        Matrix3::identity() * 2800.0,
        Matrix3::identity(),
        Matrix2::identity(),
        1.0,
        15.0,
    );
    let e = Vector3::new(0.1, -0.2, 0.3);
    let e_hat = Vector3::new(0.0, 0.0, 0.5);
    let v = id.barrier_value(&e_hat, &e);
    assert!((v - 2800.0 * (0.01 + 0.04 + 0.04)).abs() < 1e-9, "{v}");
}
