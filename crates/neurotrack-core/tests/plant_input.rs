//! The unicycle's inputs and pose rate, eq. (1), against their definitions: saturation is the
//! projection onto the box `|v| <= v_max`, `|omega| <= omega_max`, and the rate is the
//! multiplicatively perturbed kinematics.

use nalgebra::Vector2;
use neurotrack_core::prelude::*;
use neurotrack_core::unicycle_rate;
use proptest::prelude::*;

proptest! {
    /// `Input::saturate` is the projection onto the box: inside it the input is unchanged, outside
    /// it each component is moved to the nearest bound with its sign kept, and projecting twice is
    /// projecting once.
    #[test]
    fn saturate_is_the_projection_onto_the_box(
        v in -10.0f64..10.0,
        omega in -10.0f64..10.0,
        v_max in 0.01f64..5.0,
        omega_max in 0.01f64..5.0,
    ) {
        let s = Input::new(v, omega).saturate(v_max, omega_max);
        prop_assert!(s.v.abs() <= v_max && s.omega.abs() <= omega_max);
        let expect = |z: f64, m: f64| if z.abs() <= m { z } else { m * z.signum() };
        prop_assert_eq!(s.v, expect(v, v_max));
        prop_assert_eq!(s.omega, expect(omega, omega_max));
        prop_assert_eq!(s.saturate(v_max, omega_max), s);
    }
}

/// Infinite limits mean no saturation.
#[test]
fn infinite_limits_leave_the_input_unchanged() {
    let u = Input::new(-123.5, 7.25e3);
    assert_eq!(u.saturate(f64::INFINITY, f64::INFINITY), u);
}

/// Eq. (1) at a pose where every term is distinct: `x' = (1 + d2) cos(theta) v`,
/// `y' = (1 + d2) sin(theta) v`, `theta' = (1 + d1) omega`.
#[test]
fn unicycle_rate_is_eq_1() {
    let (theta, v, omega, d1, d2) = (0.7_f64, 1.3, -0.4, 0.25, -0.15);
    let r = unicycle_rate(
        &Pose::new(2.0, -1.0, theta),
        &Input::new(v, omega),
        &Vector2::new(d1, d2),
    );
    let tol = 1e-15;
    assert!((r[0] - (1.0 + d2) * theta.cos() * v).abs() < tol);
    assert!((r[1] - (1.0 + d2) * theta.sin() * v).abs() < tol);
    assert!((r[2] - (1.0 + d1) * omega).abs() < tol);
}

proptest! {
    /// `Pose::from_vector` inverts `Pose::to_vector`, coordinate by coordinate.
    #[test]
    fn pose_vector_round_trip(x in -1e3f64..1e3, y in -1e3f64..1e3, theta in -10.0f64..10.0) {
        let p = Pose::new(x, y, theta);
        let v = p.to_vector();
        prop_assert_eq!((v[0], v[1], v[2]), (x, y, theta));
        prop_assert_eq!(Pose::from_vector(&v), p);
    }
}
