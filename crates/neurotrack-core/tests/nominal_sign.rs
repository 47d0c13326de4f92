//! `NominalSign`: the sign of the nominal feedback (19) as a number (`+1` as printed, `-1` for
//! the working reading) and as its action on `u`, which must agree.

use nalgebra::Vector2;
use neurotrack_core::controllers::{NominalSign, Reading};

#[test]
fn as_f64_is_plus_or_minus_one() {
    assert_eq!(NominalSign::Plus.as_f64(), 1.0);
    assert_eq!(NominalSign::Minus.as_f64(), -1.0);
}

#[test]
fn apply_is_the_product_by_the_sign() {
    let u = Vector2::new(0.7, -2.3);
    for s in [NominalSign::Plus, NominalSign::Minus] {
        assert_eq!(s.apply(u), u * s.as_f64(), "{s:?}");
    }
}

#[test]
fn the_readings_have_the_documented_signs() {
    assert_eq!(Reading::AsPrinted.options().nominal_sign.as_f64(), 1.0);
    assert_eq!(Reading::Working.options().nominal_sign.as_f64(), -1.0);
}
