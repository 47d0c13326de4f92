//! `Metrics::available`: each metric under its JSON key, in the documented order, with `None`
//! exactly where the value is not finite (not available), never a made-up value.

use neurotrack_core::prelude::*;

#[test]
fn available_names_each_field_and_hides_only_non_finite_values() {
    let m = Metrics {
        rms_e: 1.0,
        max_e: 2.0,
        iae: 3.0,
        ise: 4.0,
        itae: 5.0,
        effort: 6.0,
        tv_omega_per_s: f64::NAN,
        final_e: f64::INFINITY,
    };
    let names = [
        "rms_e",
        "max_e",
        "iae",
        "ise",
        "itae",
        "effort",
        "tv_omega_per_s",
        "final_e",
    ];
    let got = m.available();
    for (k, (name, value)) in got.iter().enumerate() {
        assert_eq!(*name, names[k]);
        let want = (k < 6).then_some(k as f64 + 1.0);
        assert_eq!(*value, want, "{name}");
    }
    assert!(Metrics::NONE.available().iter().all(|(_, v)| v.is_none()));
}
