//! The super-twisting controller at one instant, against the formulas of its module docs:
//! `s = (e2, e1 + k3 e3)`, `u_st(s, z) = -k1 |s|^{1/2} sign(s) - k_lin s + z`, `z' = -k2 sign(s)`,
//! `tau2 = -omega_d e3 + u_st(s1, z1)`, `tau1 = k3 (omega_d e2 - v_d sin e1) + u_st(s2, z2)`, and the
//! robot inputs through eq. (6), `tau1 = omega_d - omega`, `tau2 = v_d cos(e1) - v`. Distinct
//! gains, non-zero integrators and errors make every term of the law visible.

use nalgebra::{Vector2, Vector3};
use neurotrack_core::prelude::*;
use proptest::prelude::*;

fn ctx(e: Vector3<f64>, v_d: f64, omega_d: f64) -> Context {
    let r = RefSample {
        v_d,
        omega_d,
        ..RefSample::default()
    };
    Context {
        e,
        r,
        ..Context::default()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

/// `sign` as the module docs define it: 0 at 0.
fn sign(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.signum()
    }
}

fn u_st(st: &SuperTwisting, s: f64, z: f64) -> f64 {
    -st.k1 * s.abs().sqrt() * sign(s) - st.k_lin * s + z
}

fn gains() -> impl Strategy<Value = SuperTwisting> {
    (0.3f64..5.0, 0.3f64..5.0, 0.3f64..5.0, 0.3f64..5.0)
        .prop_map(|(k1, k2, k_lin, k3)| SuperTwisting { k1, k2, k_lin, k3 })
}

proptest! {
    /// The inputs realise the virtual inputs of the law, the hold is `sign(s)` and the
    /// integrators' rate is `-k2 sign(s)`.
    #[test]
    fn law_is_the_documented_super_twisting(st in gains(),
            e1 in -1.5f64..1.5, e2 in -2.0f64..2.0, e3 in -2.0f64..2.0,
            z1 in -1.0f64..1.0, z2 in -1.0f64..1.0,
            v_d in 0.1f64..2.0, omega_d in -1.0f64..1.0) {
        let mut c = st;
        let e = Vector3::new(e1, e2, e3);
        let cx = ctx(e, v_d, omega_d);
        let z = Vector2::new(z1, z2);
        let (s1, s2) = (e2, e1 + st.k3 * e3);
        prop_assert_eq!(c.surface(&cx), Vector2::new(s1, s2));

        let (u, hold) = c.sample(&cx, &z).unwrap();
        let tau2 = -omega_d * e3 + u_st(&st, s1, z1);
        let tau1 = st.k3 * (omega_d * e2 - v_d * e1.sin()) + u_st(&st, s2, z2);
        prop_assert!(close(omega_d - u.omega, tau1), "tau1 {} vs {tau1}", omega_d - u.omega);
        prop_assert!(close(v_d * e1.cos() - u.v, tau2), "tau2 {} vs {tau2}", v_d * e1.cos() - u.v);
        prop_assert_eq!(hold, Vector2::new(sign(s1), sign(s2)));

        let rate = c.rate(&cx, &z, &hold, &u).unwrap();
        prop_assert_eq!(rate, Vector2::new(-st.k2 * sign(s1), -st.k2 * sign(s2)));
    }
}

/// On the surface (`s = 0` exactly) the sign is 0: no switching term and no integration.
#[test]
fn sign_is_zero_on_the_surface() {
    let mut c = SuperTwisting {
        k1: 1.5,
        k2: 2.5,
        k_lin: 0.5,
        k3: 2.0,
    };
    // s1 = e2 = 0, s2 = e1 + 2 e3 = -0.5 + 0.5 = 0 (exact in binary).
    let cx = ctx(Vector3::new(-0.5, 0.0, 0.25), 1.0, 0.3);
    let z = Vector2::new(0.1, -0.2);
    let (u, hold) = c.sample(&cx, &z).unwrap();
    assert_eq!(hold, Vector2::zeros());
    // u_st(0, z) = z: the inputs are finite and realise tau = (k3 (omega_d e2 - v_d sin e1) + z2,
    // -omega_d e3 + z1).
    let tau1 = 2.0 * (0.3 * 0.0 - 1.0 * (-0.5f64).sin()) + z[1];
    let tau2 = -0.3 * 0.25 + z[0];
    assert!(
        close(0.3 - u.omega, tau1),
        "tau1 {} vs {tau1}",
        0.3 - u.omega
    );
    assert!(
        close((-0.5f64).cos() - u.v, tau2),
        "tau2 {} vs {tau2}",
        (-0.5f64).cos() - u.v
    );
    let u = Input { v: 1.0, omega: 0.3 };
    assert_eq!(c.rate(&cx, &z, &hold, &u).unwrap(), Vector2::zeros());
    // Off the surface on each side, the sign is +1 or -1.
    for (e2, want) in [(1e-300, 1.0), (-1e-300, -1.0)] {
        let cx = ctx(Vector3::new(-0.5, e2, 0.25), 1.0, 0.3);
        assert_eq!(c.sample(&cx, &z).unwrap().1, Vector2::new(want, 0.0));
    }
}

/// `k1, k2, k3 > 0` and `k_lin >= 0`; each rule names its field, NaN is refused.
#[test]
fn validate_refuses_each_bad_gain() {
    let good = SuperTwisting::default();
    assert!(good.validate().is_ok());
    assert!(SuperTwisting { k_lin: 0.0, ..good }.validate().is_ok());
    for bad in [0.0, -1.0, f64::NAN] {
        for (field, st) in [
            ("k1", SuperTwisting { k1: bad, ..good }),
            ("k2", SuperTwisting { k2: bad, ..good }),
            ("k3", SuperTwisting { k3: bad, ..good }),
        ] {
            assert_eq!(st.validate().unwrap_err().field, field, "{field} = {bad}");
        }
    }
    for bad in [-1.0, -1e-12, f64::NAN] {
        let err = SuperTwisting { k_lin: bad, ..good }.validate().unwrap_err();
        assert_eq!(err.field, "k_lin", "k_lin = {bad}");
    }
}
