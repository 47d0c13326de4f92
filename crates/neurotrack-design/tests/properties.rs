//! Property and serialisation tests through the public API only.

use nalgebra::{Matrix2x3, Matrix3};
use neurotrack_design::{
    check_gain, check_riccati, design_riccati, design_theorem2, linalg, paper, RiccatiSpec,
    Theorem2Spec,
};
use proptest::prelude::*;

/// A0 = -c I + N with |N_ij| < 0.2 c, so ||N||_2 <= ||N||_F < 0.6 c and
/// lambda_max(A0 + A0^T) < -0.8 c <= -1.6: then P = p I solves (15) for the ranges of
/// alpha, r, q below (p (-1.6 + alpha) + r p^2 + q <= 0 has a root), so the design
/// must succeed.
fn hurwitz_a0() -> impl Strategy<Value = Matrix3<f64>> {
    (2.0f64..10.0, prop::array::uniform9(-0.2f64..0.2)).prop_map(|(c, n)| {
        let n = Matrix3::from_row_slice(&n) * c;
        -Matrix3::identity() * c + n
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Whatever the (feasible) data, the designed P satisfies (15) by an independent
    /// evaluation, check_riccati agrees, and the returned P admits at least the spec's r.
    #[test]
    fn designed_p_satisfies_15(a0 in hurwitz_a0(), alpha in 0.01f64..0.5, r in 0.0f64..0.05, q in 0.0f64..2.0) {
        let spec = RiccatiSpec::new(a0, alpha, r, q);
        let d = design_riccati(&spec).expect("small alpha/r/q with a strongly stable A0 is feasible");
        let lhs = spec.lhs(&d.p);
        prop_assert!(linalg::max_sym_eig(&lhs) <= 0.0);
        prop_assert!(linalg::min_sym_eig(&d.p) > 0.0);
        let c = check_riccati(&spec, &d.p).unwrap();
        prop_assert!(c.feasible);
        prop_assert!(c.max_weight_bound >= r);
    }

    /// The designed gain makes every closed loop Hurwitz and Omega < 0.
    #[test]
    fn designed_gain_is_certified(a0 in hurwitz_a0(), shift in 0.0f64..2.0, mu in 0.0f64..1.0) {
        // Make the drift possibly unstable in the actuated directions.
        let a = a0 + Matrix3::new(shift, 0.0, 0.0, 0.0, shift, 0.0, 0.0, 0.0, 0.0) * 3.0;
        let spec = Theorem2Spec::new(a, paper::b(), Matrix3::identity() * 0.1, Matrix3::identity(), mu);
        if let Ok(d) = design_theorem2(&spec) {
            let acl = a + spec.b * d.k;
            prop_assert!(linalg::spectral_abscissa(&acl) < 0.0);
            prop_assert!(linalg::max_sym_eig(&spec.omega(&a, &d.p2, &d.k, mu)) < 0.0);
            // The same K, checked as a given gain, must be admissible at this mu.
            let c = check_gain(&spec, &d.k).unwrap();
            prop_assert!(c.admissible && c.max_mu.unwrap() >= mu * (1.0 - 1e-6));
        }
    }
}

#[test]
fn json_matrices_are_row_major() {
    let spec = RiccatiSpec::new(paper::a0(), 1.0, 0.001, 0.5);
    let v = serde_json::to_value(&spec).unwrap();
    assert_eq!(v["a0"][2], serde_json::json!([0.1833, 0.0, -10.0]));
    let k = Matrix2x3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    assert_eq!(
        linalg::rows(&k),
        vec![vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.0]]
    );
    let d = design_theorem2(&Theorem2Spec::new(
        paper::a0(),
        paper::b(),
        Matrix3::identity() * 0.1,
        Matrix3::identity(),
        1.0,
    ))
    .unwrap();
    let v = serde_json::to_value(&d).unwrap();
    assert_eq!(v["k"].as_array().unwrap().len(), 2);
    assert_eq!(v["k"][0].as_array().unwrap().len(), 3);
}
