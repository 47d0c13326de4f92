//! `Metrics::available`: each metric under its JSON key, in the documented order, with `None`
//! exactly where the value is not finite (not available), never a made-up value.

use neurotrack_core::prelude::*;
use neurotrack_core::N_METRICS;

/// The JSON keys, a public contract: written out here, not taken from the library.
const NAMES: [&str; N_METRICS] = [
    "rms_e",
    "max_e",
    "iae",
    "ise",
    "itae",
    "effort",
    "tv_omega_per_s",
    "final_e",
    "rms_lateral",
    "max_lateral",
    "rms_heading",
    "max_heading",
    "saturation_fraction",
    "isj_v",
    "isj_omega",
];

#[test]
fn available_names_each_field_and_hides_only_non_finite_values() {
    let mut v: [f64; N_METRICS] = core::array::from_fn(|k| k as f64 + 1.0);
    v[6] = f64::NAN;
    v[7] = f64::INFINITY;
    let m = Metrics::from_values(v);
    // Each field is the value at its name's position.
    assert_eq!(
        (m.rms_e, m.final_e, m.rms_lateral),
        (1.0, f64::INFINITY, 9.0)
    );
    assert_eq!((m.saturation_fraction, m.isj_omega), (13.0, 15.0));
    let got = m.available();
    for (k, (name, value)) in got.iter().enumerate() {
        assert_eq!(*name, NAMES[k]);
        let want = (k != 6 && k != 7).then_some(k as f64 + 1.0);
        assert_eq!(*value, want, "{name}");
    }
    assert!(Metrics::NONE.available().iter().all(|(_, v)| v.is_none()));
}
