//! `OdeState` for fixed-size matrices and pairs, against its definitions: `all_finite` is false
//! exactly when one component is NaN or infinite, `max_abs` is the infinity norm, and `axpy` is
//! `y + h k` component by component.

use nalgebra::{Matrix2x3, Vector3};
use neurotrack_core::OdeState;
use proptest::prelude::*;

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    (-1e6f64..1e6, -1e6f64..1e6, -1e6f64..1e6).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

proptest! {
    #[test]
    fn max_abs_is_the_infinity_norm(y in vec3(), w in vec3()) {
        prop_assert_eq!(y.max_abs(), y[0].abs().max(y[1].abs()).max(y[2].abs()));
        prop_assert_eq!(y.max_abs(), y.amax());
        prop_assert_eq!((y, w).max_abs(), y.amax().max(w.amax()));
    }

    #[test]
    fn all_finite_fails_on_any_non_finite_component(
        y in vec3(), i in 0usize..3, bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ) {
        prop_assert!(y.all_finite());
        let mut z = y;
        z[i] = bad;
        prop_assert!(!z.all_finite());
        prop_assert!(!(y, z).all_finite() && !(z, y).all_finite() && (y, y).all_finite());
    }

    #[test]
    fn axpy_is_y_plus_h_k(y in vec3(), k in vec3(), h in -10.0f64..10.0) {
        let z = y.axpy(h, &k);
        for i in 0..3 {
            prop_assert_eq!(z[i], y[i] + k[i] * h);
        }
    }
}

/// Matrices are states as well (the identifier's weights): every entry counts.
#[test]
fn matrices_count_every_entry() {
    let mut m = Matrix2x3::<f64>::zeros();
    m[(1, 2)] = -7.5;
    assert_eq!(m.max_abs(), 7.5);
    m[(0, 1)] = f64::NAN;
    assert!(!m.all_finite());
}

/// The empty state (controllers without state) is finite and has norm 0, so a pair with it is
/// its other half.
#[test]
fn the_empty_state_is_neutral() {
    assert!(().all_finite());
    assert_eq!(().max_abs(), 0.0);
    let y = Vector3::new(-0.25, 0.125, 0.0);
    assert_eq!((y, ()).max_abs(), 0.25);
    assert_eq!(((), y).max_abs(), 0.25);
}
