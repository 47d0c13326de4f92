//! Sigmoid activations (11): pole detection and the bounds of (12).

use nalgebra::Vector3;
use neurotrack_core::{CMapping, Sigmoid1, Sigmoid2, SigmoidEntry, Singularity};
use proptest::prelude::*;

fn entry(a: f64, b: f64, c: [f64; 3]) -> SigmoidEntry {
    SigmoidEntry {
        a,
        b,
        c: Vector3::from(c),
    }
}

// Same signs of a and b: a + b exp(-z) never vanishes -> no pole.
#[test]
fn same_sign_has_no_pole() {
    assert_eq!(entry(2.0, 3.0, [1.0, -2.0, 0.5]).pole(), Singularity::None);
    assert_eq!(
        entry(-2.0, -0.1, [1.0, -2.0, 0.5]).pole(),
        Singularity::None
    );
}

// Opposite signs: a + b exp(-z) = 0 at z = c^T e = -ln(-a/b); the denominator vanishes there.
#[test]
fn opposite_signs_pole_level() {
    for (a, b) in [(-30.0, 24.0), (105.0, -24.0), (0.5, -7.0), (-2.0, 0.3)] {
        let s = entry(a, b, [0.6, -1.2, 2.0]);
        let Singularity::Pole { level } = s.pole() else {
            panic!("({a}, {b}) must have a pole, got {:?}", s.pole());
        };
        assert!((level + (-a / b).ln()).abs() < 1e-12);
        // A point e with c^T e = level: e = c level / |c|^2.
        let e = s.c * (level / s.c.norm_squared());
        let (_, den) = s.eval(&e);
        assert!(
            den.abs() < 1e-12 * a.abs().max(b.abs()),
            "den {den} at the pole of ({a}, {b})"
        );
        // The denominator changes sign across the pole.
        let (_, lo) = s.eval(&(e - s.c * 1e-3));
        let (_, hi) = s.eval(&(e + s.c * 1e-3));
        assert!(lo * hi < 0.0);
    }
}

// a = 0: sigma = exp(c^T e)/b grows without bound.
#[test]
fn zero_a_is_unbounded() {
    assert_eq!(
        entry(0.0, 2.0, [1.0, 0.0, 0.0]).pole(),
        Singularity::Unbounded
    );
    assert_eq!(
        entry(0.0, -2.0, [0.0, 1.0, 0.0]).pole(),
        Singularity::Unbounded
    );
}

// Identically infinite entries: a = b = 0, or c = 0 with a + b = 0.
#[test]
fn degenerate_entries() {
    assert_eq!(
        entry(0.0, 0.0, [1.0, 2.0, 3.0]).pole(),
        Singularity::Degenerate
    );
    assert_eq!(
        entry(2.0, -2.0, [0.0, 0.0, 0.0]).pole(),
        Singularity::Degenerate
    );
}

// A constant entry (c = 0, a + b != 0) is bounded by 1/|a + b| and has Lipschitz constant 0.
#[test]
fn constant_entries_bounds() {
    let s = entry(1.0, -3.0, [0.0; 3]);
    assert_eq!(s.pole(), Singularity::None);
    assert!((s.sup_abs().unwrap() - 0.5).abs() < 1e-15);
    assert_eq!(s.lipschitz(), Some(0.0));
    let s = entry(4.0, 0.0, [1.0, 1.0, 1.0]);
    assert!((s.sup_abs().unwrap() - 0.25).abs() < 1e-15);
    assert_eq!(s.lipschitz(), Some(0.0));
}

// c = 0 and a = 0, b != 0 is the constant 1/b: its Lipschitz constant is 0, not 0/0.
#[test]
fn constant_entry_with_zero_a_has_zero_lipschitz() {
    let s = entry(0.0, 2.0, [0.0; 3]);
    assert_eq!(s.pole(), Singularity::None);
    assert_eq!(s.sup_abs(), Some(0.5));
    assert_eq!(s.lipschitz(), Some(0.0));
}

// The paper's sigma1 (row mapping) has opposite-sign (a, b) exactly at (0,2), (1,2), (2,0);
// its sigma2 has none.
#[test]
fn paper_sigma1_poles() {
    let s1 = Sigmoid1::paper(CMapping::Row);
    let poles: Vec<(usize, usize)> = s1
        .entries
        .iter()
        .enumerate()
        .filter(|(_, e)| matches!(e.pole(), Singularity::Pole { .. }))
        .map(|(k, _)| (k / 3, k % 3))
        .collect();
    assert_eq!(poles, vec![(0, 2), (1, 2), (2, 0)]);
    assert!(s1
        .entries
        .iter()
        .all(|e| !matches!(e.pole(), Singularity::Unbounded | Singularity::Degenerate)));
    assert!(s1.sup_norm_sq().is_none() && s1.lipschitz_sq().is_none());
    // The printed values: a = 150 a~, b = 20 b~, c = 20 C with row i for entry (i, j).
    assert_eq!(s1.entries[5].a, 150.0 * 0.7);
    assert_eq!(s1.entries[5].b, 20.0 * -1.2);
    assert!((s1.entries[5].c - Vector3::new(0.2963, 0.6868, 0.6256) * 20.0).amax() < 1e-12);
    assert!(
        (s1.entries[8].a - 30.0).abs() < 1e-12,
        "a~ printed 02 read as 0.2"
    );
    let s2 = Sigmoid2::paper();
    assert!(s2.entries.iter().all(|e| e.pole() == Singularity::None));
    let sup = s2.sup_norm_sq().unwrap();
    assert!((sup - (1.0 / 7.5f64).powi(2) - (1.0 / 10.5f64).powi(2)).abs() < 1e-15);
    let c: Vector3<f64> = Vector3::new(0.5470, 0.1890, 0.3685) * 5.0;
    let l: f64 = s2.lipschitz_sq().unwrap();
    let expect = (c.norm() / 30.0).powi(2) + (c.norm() / 42.0).powi(2);
    assert!((l - expect).abs() < 1e-12 * expect);
}

// Column mapping: entry (i, j) uses row j of the printed c.
#[test]
fn column_mapping_uses_row_j() {
    let s1 = Sigmoid1::paper(CMapping::Column);
    assert!((s1.entries[3 * 2 + 1].c - Vector3::new(0.2963, 0.6868, 0.6256) * 20.0).amax() < 1e-12);
}

fn same_sign_entry() -> impl Strategy<Value = SigmoidEntry> {
    (
        0.05f64..50.0,
        0.05f64..50.0,
        prop::bool::ANY,
        prop::array::uniform3(-3.0f64..3.0),
    )
        .prop_filter("c != 0", |(_, _, _, c)| Vector3::from(*c).norm() > 0.1)
        .prop_map(|(a, b, neg, c)| {
            if neg {
                entry(-a, -b, c)
            } else {
                entry(a, b, c)
            }
        })
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-5.0f64..5.0).prop_map(Vector3::from)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    // sup_abs is an upper bound of |sigma(e)| everywhere and is approached (within 1%) along +c.
    #[test]
    fn sup_abs_is_tight_upper_bound(s in same_sign_entry(), e in vec3()) {
        let sup = s.sup_abs().unwrap();
        prop_assert!(s.eval(&e).0.abs() <= sup * (1.0 + 1e-12));
        let u = s.c / s.c.norm_squared();
        let best = (-4000..=4000)
            .map(|k| s.eval(&(u * (k as f64 * 0.05))).0.abs())
            .fold(0.0f64, f64::max);
        prop_assert!(best <= sup * (1.0 + 1e-12));
        prop_assert!(best >= 0.99 * sup, "best {best} vs sup {sup}");
    }

    // lipschitz is an upper bound of |sigma(e1) - sigma(e2)| / |e1 - e2| and is tight within 1%
    // (the slope |c| |u|/(a+u)^2 peaks at u = b exp(-c^T e) = a).
    #[test]
    fn lipschitz_is_tight_upper_bound(s in same_sign_entry(), e1 in vec3(), e2 in vec3()) {
        let l = s.lipschitz().unwrap();
        let dist = (e1 - e2).norm();
        prop_assume!(dist > 1e-9);
        let diff = (s.eval(&e1).0 - s.eval(&e2).0).abs();
        prop_assert!(diff <= l * dist * (1.0 + 1e-9) + 1e-15, "{diff} > {l} * {dist}");
        let u = s.c / s.c.norm_squared();
        let h = 1e-6 / s.c.norm();
        let best = (-4000..=4000)
            .map(|k| {
                let z = k as f64 * 0.01;
                let p = u * z;
                let dir = s.c / s.c.norm();
                (s.eval(&(p + dir * h)).0 - s.eval(&(p - dir * h)).0).abs() / (2.0 * h)
            })
            .fold(0.0f64, f64::max);
        prop_assert!(best <= l * (1.0 + 1e-6));
        prop_assert!(best >= 0.99 * l, "best slope {best} vs L {l}");
    }

    // Random (a, b, c): the classification agrees with where the denominator can vanish.
    #[test]
    fn pole_classification_matches_sign_rule(a in -5.0f64..5.0, b in -5.0f64..5.0, c in prop::array::uniform3(-2.0f64..2.0)) {
        prop_assume!(a != 0.0 && b != 0.0 && Vector3::from(c).norm() > 1e-3);
        let s = entry(a, b, c);
        match s.pole() {
            Singularity::None => prop_assert!(a * b > 0.0),
            Singularity::Pole { level } => {
                prop_assert!(a * b < 0.0);
                let den = a + b * (-level).exp();
                prop_assert!(den.abs() <= 1e-12 * (a.abs() + b.abs()));
            }
            other => prop_assert!(false, "unexpected {:?}", other),
        }
    }
}
