//! `tv_omega_per_s` is the total variation of omega divided by the span of the error samples,
//! `t_end - t_first`, which is not `t_end` when sampling starts after 0; on a zero span it is not
//! available.

use neurotrack_core::prelude::*;

/// omega alternates +-1 at every step: total variation 2 per step after the first.
fn feed(t0: f64, dt: f64, n: usize) -> Metrics {
    let mut acc = MetricsAccumulator::new(0.0);
    for k in 0..=n {
        let t = t0 + k as f64 * dt;
        acc.push_error(t, 1.0);
        acc.push_input(1.0, if k % 2 == 0 { 1.0 } else { -1.0 }, dt);
    }
    acc.finish()
}

#[test]
fn rate_is_per_second_of_the_sampled_span() {
    for t0 in [0.0, 1.0, 7.5] {
        let (dt, n) = (0.01, 400);
        let m = feed(t0, dt, n);
        let want = 2.0 * n as f64 / (n as f64 * dt);
        assert!(
            (m.tv_omega_per_s - want).abs() <= 1e-9 * want,
            "t0 = {t0}: {} vs {want}",
            m.tv_omega_per_s
        );
    }
}

#[test]
fn zero_span_has_no_rate() {
    let mut acc = MetricsAccumulator::new(0.0);
    acc.push_error(2.0, 0.5);
    acc.push_input(1.0, 1.0, 0.01);
    acc.push_input(1.0, -1.0, 0.01);
    let m = acc.finish();
    assert!(m.tv_omega_per_s.is_nan(), "{}", m.tv_omega_per_s);
    assert_eq!(m.final_e, 0.5);
}
