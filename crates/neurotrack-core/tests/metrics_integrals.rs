//! Online metrics against exact integrals.

use neurotrack_core::MetricsAccumulator;
use proptest::prelude::*;

fn feed_linear(a: f64, b: f64, dt: f64, n: usize, window: f64) -> MetricsAccumulator {
    let mut acc = MetricsAccumulator::new(window);
    for k in 0..=n {
        let t = k as f64 * dt;
        acc.push_error(t, a + b * t);
    }
    acc
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    // |e| = a + b t on [0, T]: the trapezoid rule is exact for iae = aT + bT^2/2; for the convex
    // quadratics the trapezoid error is exactly T dt^2 f''/12: ise = int (a+bt)^2 + T dt^2 b^2/6,
    // itae = int t(a+bt) + T dt^2 b/6.
    #[test]
    fn integrals_of_linear_error(a in 0.0f64..2.0, b in 0.0f64..1.0, n in 10usize..3000, dt in 1e-3f64..1e-2) {
        let t_end = n as f64 * dt;
        let m = feed_linear(a, b, dt, n, 0.0).finish();
        let iae = a * t_end + b * t_end * t_end / 2.0;
        let ise = a * a * t_end + a * b * t_end * t_end + b * b * t_end.powi(3) / 3.0;
        let itae = a * t_end * t_end / 2.0 + b * t_end.powi(3) / 3.0;
        let tol = |x: f64| 1e-9 * (1.0 + x.abs());
        prop_assert!((m.iae - iae).abs() <= tol(iae), "iae {} vs {iae}", m.iae);
        let ise_trap = ise + t_end * dt * dt * b * b / 6.0;
        prop_assert!((m.ise - ise_trap).abs() <= tol(ise), "ise {} vs {ise_trap}", m.ise);
        let itae_trap = itae + t_end * dt * dt * b / 6.0;
        prop_assert!((m.itae - itae_trap).abs() <= tol(itae), "itae {} vs {itae_trap}", m.itae);
        prop_assert!((m.final_e - (a + b * t_end)).abs() <= 1e-12 * (1.0 + a + b * t_end));
    }

    // (a >= 0.5 > 0.05 T keeps |e| = a + b t >= 0 over [0, T].)
    // rms_e = sqrt(mean |e_k|^2) and max_e over the samples with t_k in [t_w, T]; the discrete RMS is
    // within O(dt) of the continuous one sqrt(int_{t_w}^T (a+bt)^2 / (T - t_w)).
    #[test]
    fn rms_and_max_over_window(a in 0.5f64..2.0, b in -0.05f64..1.0, frac in 0.05f64..0.95) {
        let (dt, n) = (1e-3, 10_000usize);
        let t_end = n as f64 * dt;
        // A window start strictly between two samples, so membership is unambiguous.
        let tw = ((frac * n as f64).floor() + 0.5) * dt;
        let m = feed_linear(a, b, dt, n, tw).finish();
        let samples: Vec<f64> = (0..=n).map(|k| k as f64 * dt).filter(|t| *t >= tw).map(|t| a + b * t).collect();
        let rms = (samples.iter().map(|x| x * x).sum::<f64>() / samples.len() as f64).sqrt();
        let max = samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        prop_assert!((m.rms_e - rms).abs() <= 1e-9 * (1.0 + rms), "rms {} vs {rms}", m.rms_e);
        prop_assert!((m.max_e - max).abs() <= 1e-12 * (1.0 + max));
        let f = |t: f64| if b.abs() > 1e-12 { (a + b * t).powi(3) / (3.0 * b) } else { a * a * t };
        let cont = ((f(t_end) - f(tw)) / (t_end - tw)).sqrt();
        prop_assert!((m.rms_e - cont).abs() <= 10.0 * dt * (1.0 + max), "{} vs {cont}", m.rms_e);
    }

    // Constant inputs held over T: effort = (v^2 + omega^2) T, and tv = 0.
    #[test]
    fn effort_of_constant_input(v in -2.0f64..2.0, w in -3.0f64..3.0, n in 1usize..5000) {
        let dt = 1e-3;
        let mut acc = MetricsAccumulator::new(0.0);
        for k in 0..n {
            acc.push_error(k as f64 * dt, 0.0);
            acc.push_input(v, w, dt);
        }
        acc.push_error(n as f64 * dt, 0.0);
        let m = acc.finish();
        let t_end = n as f64 * dt;
        prop_assert!((m.effort - (v * v + w * w) * t_end).abs() <= 1e-9 * (1.0 + m.effort));
        prop_assert_eq!(m.tv_omega_per_s, 0.0);
    }

    // A square wave omega = +-A switching every `half` samples: total variation 2A per switch,
    // tv_omega_per_s = 2A (number of switches) / T.
    #[test]
    fn tv_of_square_wave(amp in 0.1f64..5.0, half in 1usize..200, periods in 1usize..20) {
        let dt = 1e-3;
        let n = 2 * half * periods;
        let mut acc = MetricsAccumulator::new(0.0);
        for k in 0..n {
            let w = if (k / half) % 2 == 0 { amp } else { -amp };
            acc.push_error(k as f64 * dt, 1.0);
            acc.push_input(1.0, w, dt);
        }
        acc.push_error(n as f64 * dt, 1.0);
        let m = acc.finish();
        let switches = (2 * periods - 1) as f64;
        let t_end = n as f64 * dt;
        let expect = 2.0 * amp * switches / t_end;
        prop_assert!((m.tv_omega_per_s - expect).abs() <= 1e-9 * expect, "{} vs {expect}", m.tv_omega_per_s);
        prop_assert!((m.effort - (1.0 + amp * amp) * t_end).abs() <= 1e-9 * m.effort);
    }
}

// No sample in the window: rms_e and max_e are undefined (NaN), integrals still accumulate.
#[test]
fn empty_window_is_nan() {
    let m = feed_linear(1.0, 0.0, 0.01, 100, 5.0).finish();
    assert!(m.rms_e.is_nan() && m.max_e.is_nan());
    assert!((m.iae - 1.0).abs() < 1e-12);
}

// A window start exactly on a sample time includes that sample (window is [t_w, T]).
#[test]
fn window_start_on_sample_is_included() {
    let mut acc = MetricsAccumulator::new(0.3);
    for (k, e) in [1.0, 1.0, 1.0, 3.0, 5.0].iter().enumerate() {
        acc.push_error(k as f64 * 0.1, *e);
    }
    let m = acc.finish();
    // Samples at t = 0.3, 0.4 (0.1 * 3 = 0.30000000000000004 must count too).
    assert!(
        (m.rms_e - ((9.0 + 25.0) / 2.0f64).sqrt()).abs() < 1e-12,
        "{}",
        m.rms_e
    );
    assert_eq!(m.max_e, 5.0);
}
