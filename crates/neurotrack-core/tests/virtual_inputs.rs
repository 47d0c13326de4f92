//! Eq. (6) and its inverse: `inputs_from_virtual` realises exactly the virtual input it is given,
//! and `virtual_inputs` of those inputs gives it back (both directions of the bijection between
//! `(v, omega)` and `tau` at a fixed error and reference).

use nalgebra::{Vector2, Vector3};
use neurotrack_core::error::{inputs_from_virtual, virtual_inputs};
use neurotrack_core::reference::RefSample;
use neurotrack_core::Input;
use proptest::prelude::*;

fn refs(v_d: f64, omega_d: f64) -> RefSample {
    RefSample {
        v_d,
        omega_d,
        ..RefSample::default()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs() + b.abs())
}

proptest! {
    #[test]
    fn inverse_of_eq_6(e1 in -3.0f64..3.0, e2 in -2.0f64..2.0, e3 in -2.0f64..2.0,
                       v_d in 0.1f64..3.0, omega_d in -2.0f64..2.0,
                       t1 in -5.0f64..5.0, t2 in -5.0f64..5.0) {
        let e = Vector3::new(e1, e2, e3);
        let r = refs(v_d, omega_d);
        let u = inputs_from_virtual(&e, &r, &Vector2::new(t1, t2));
        // eq. (6) written out: tau1 = omega_d - omega, tau2 = v_d cos(e1) - v.
        prop_assert!(close(omega_d - u.omega, t1));
        prop_assert!(close(v_d * e1.cos() - u.v, t2));
        let back = virtual_inputs(&e, &r, &u);
        prop_assert!(close(back[0], t1) && close(back[1], t2), "{back:?} vs ({t1}, {t2})");

        let w = Input::new(t1, t2);
        let tau = virtual_inputs(&e, &r, &w);
        let again = inputs_from_virtual(&e, &r, &tau);
        prop_assert!(close(again.v, w.v) && close(again.omega, w.omega));
    }
}
