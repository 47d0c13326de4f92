//! The identifier's state and activations against their definitions: `DnnState::max_abs` is the
//! infinity norm over `e_hat`, `W1` and `W2` together, and the negative-denominator mask of
//! `DnnParams::activations` puts sigma1's entries in bits 0..9 and sigma2's in bits 9..11.

use nalgebra::{Matrix2, Matrix3, Vector3};
use neurotrack_core::OdeState;
use neurotrack_core::SigmoidEntry;
use neurotrack_core::{DnnParams, DnnState};
use proptest::prelude::*;

proptest! {
    /// Put the largest |component| in any one of the 3 + 9 + 4 places, with either sign.
    #[test]
    fn max_abs_is_the_infinity_norm(place in 0usize..16, big in 1.5f64..1e6, neg in any::<bool>(),
                                    fill in -1.0f64..1.0) {
        let v = if neg { -big } else { big };
        let mut s = DnnState {
            e_hat: Vector3::repeat(fill),
            w1: Matrix3::repeat(fill),
            w2: Matrix2::repeat(fill),
        };
        match place {
            0..=2 => s.e_hat[place] = v,
            3..=11 => s.w1[place - 3] = v,
            _ => s.w2[place - 12] = v,
        }
        prop_assert_eq!(s.max_abs(), big);
    }
}

/// An entry whose denominator `a + b exp(-c^T e)` is `+1.5` or `-0.5` for every `e` (`c = 0`).
fn entry(negative: bool) -> SigmoidEntry {
    SigmoidEntry {
        a: if negative { -1.0 } else { 1.0 },
        b: 0.5,
        c: Vector3::zeros(),
    }
}

#[test]
fn negative_mask_puts_sigma2_above_sigma1() {
    let e = Vector3::new(0.3, -0.2, 0.1);
    for mask1 in [0u16, 0b1, 0b1_0000_0001, 0b1_1111_1111] {
        for mask2 in [0u16, 0b01, 0b10, 0b11] {
            let mut p = DnnParams::paper();
            for (k, en) in p.sigma1.entries.iter_mut().enumerate() {
                *en = entry(mask1 >> k & 1 == 1);
            }
            for (k, en) in p.sigma2.entries.iter_mut().enumerate() {
                *en = entry(mask2 >> k & 1 == 1);
            }
            let act = p.activations(&e);
            assert_eq!(act.negative, mask1 | mask2 << 9, "{mask1:#b} {mask2:#b}");
            assert_eq!(act.min_abs_den, if mask1 | mask2 == 0 { 1.5 } else { 0.5 });
        }
    }
}
