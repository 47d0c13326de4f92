//! The comparison controllers' laws at one instant, against their printed formulas: controller
//! (30) of Maghenem et al. (standard and as printed) and Kanayama et al. (1990). Distinct gains and
//! errors with all three components non-zero make every product and quotient of the law visible,
//! so a swapped operator or a wrong factor changes the input.

use nalgebra::Vector3;
use neurotrack_core::prelude::*;
use proptest::prelude::*;

/// A context with error `e` and reference velocities `(v_d, omega_d)`.
fn ctx(e: Vector3<f64>, v_d: f64, omega_d: f64) -> Context {
    Context {
        t: 0.0,
        pose: Pose::default(),
        r: RefSample {
            x_d: 0.0,
            y_d: 0.0,
            theta_d: 0.0,
            v_d,
            omega_d,
        },
        e,
    }
}

fn input<C: Controller<State = ()>>(c: &mut C, cx: &Context) -> Input {
    c.init(cx).unwrap();
    c.sample(cx, &()).unwrap().0
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

fn errors() -> impl Strategy<Value = Vector3<f64>> {
    (-1.5f64..1.5, -2.0f64..2.0, -2.0f64..2.0)
        .prop_filter(
            "e1 away from 0 (sin(e1)/e1 evaluated directly)",
            |(a, _, _)| a.abs() > 1e-3,
        )
        .prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

proptest! {
    /// Eq. (30), standard form: `v = v_d cos(e1) + K_x e2`,
    /// `omega = omega_d + K_theta e1 + v_d K_y e3 sin(e1)/e1`.
    #[test]
    fn c30_standard_is_eq_30(e in errors(), v_d in 0.1f64..2.0, omega_d in -1.0f64..1.0,
                             kx in 0.5f64..9.0, ky in 0.5f64..9.0, kt in 0.5f64..9.0) {
        let mut c = Maghenem { kx, ky, ktheta: kt, as_printed: false };
        let u = input(&mut c, &ctx(e, v_d, omega_d));
        prop_assert!(close(u.v, v_d * e[0].cos() + kx * e[1]));
        let omega = omega_d + kt * e[0] + v_d * ky * e[2] * (e[0].sin() / e[0]);
        prop_assert!(close(u.omega, omega), "omega {} vs {}", u.omega, omega);
        prop_assert_eq!(c.law(&ctx(e, v_d, omega_d)), u);
    }

    /// Eq. (30) as printed: `omega = omega_d + K_theta e1 + v_d K_y e2 sin(e1) e1 / 4`.
    #[test]
    fn c30_as_printed_is_the_printed_law(e in errors(), v_d in 0.1f64..2.0, omega_d in -1.0f64..1.0,
                                         kx in 0.5f64..9.0, ky in 0.5f64..9.0, kt in 0.5f64..9.0) {
        let mut c = Maghenem { kx, ky, ktheta: kt, as_printed: true };
        let u = input(&mut c, &ctx(e, v_d, omega_d));
        prop_assert!(close(u.v, v_d * e[0].cos() + kx * e[1]));
        let omega = omega_d + kt * e[0] + v_d * ky * e[1] * e[0].sin() * e[0] / 4.0;
        prop_assert!(close(u.omega, omega), "omega {} vs {}", u.omega, omega);
    }

    /// Kanayama et al. (1990): `v = v_d cos(e1) + K_x e2`,
    /// `omega = omega_d + v_d (K_y e3 + K_theta sin(e1))`.
    #[test]
    fn kanayama_is_the_1990_law(e in errors(), v_d in 0.1f64..2.0, omega_d in -1.0f64..1.0,
                                kx in 0.5f64..9.0, ky in 0.5f64..30.0, kt in 0.5f64..9.0) {
        let mut c = Kanayama { kx, ky, ktheta: kt };
        let u = input(&mut c, &ctx(e, v_d, omega_d));
        prop_assert!(close(u.v, v_d * e[0].cos() + kx * e[1]));
        let omega = omega_d + v_d * (ky * e[2] + kt * e[0].sin());
        prop_assert!(close(u.omega, omega), "omega {} vs {}", u.omega, omega);
    }
}

/// At `e1 = 0` the standard law's `sin(e1)/e1` is its limit 1 (no 0/0).
#[test]
fn c30_standard_is_finite_at_zero_heading_error() {
    let mut c = Maghenem::paper();
    let u = input(&mut c, &ctx(Vector3::new(0.0, 0.3, -0.2), 0.5, 0.1));
    assert!(close(u.omega, 0.1 + 0.5 * 4.0 * -0.2), "omega {}", u.omega);
}

/// Both laws need positive gains; `validate` names the first gain that is not.
#[test]
fn validate_refuses_each_non_positive_gain() {
    assert!(Maghenem::paper().validate().is_ok());
    assert!(Kanayama::default().validate().is_ok());
    for (i, field) in ["kx", "ky", "ktheta"].into_iter().enumerate() {
        for bad in [0.0, -1.0, f64::NAN] {
            let mut g = [4.0, 4.0, 4.0];
            g[i] = bad;
            let c = Maghenem {
                kx: g[0],
                ky: g[1],
                ktheta: g[2],
                as_printed: false,
            };
            assert_eq!(
                c.validate().unwrap_err().field,
                field,
                "c30 {field} = {bad}"
            );
            let k = Kanayama {
                kx: g[0],
                ky: g[1],
                ktheta: g[2],
            };
            assert_eq!(
                k.validate().unwrap_err().field,
                field,
                "kanayama {field} = {bad}"
            );
        }
    }
}
