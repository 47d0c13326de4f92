//! Disturbances of eq. (1) and Assumption 1 (eq. (2)).

use neurotrack_core::{
    AssumptionViolation, Disturbance, PiecewiseNoise, Sine, SlipBursts, MAX_SINES,
};
use proptest::prelude::*;

fn sine() -> impl Strategy<Value = Sine> {
    (-1.0f64..1.0, 0.0f64..20.0, -4.0f64..4.0).prop_map(|(amp, freq, phase)| Sine {
        amp,
        freq,
        phase,
    })
}

prop_compose! {
    fn disturbance()(
        offset in -1.0f64..1.0,
        sines in prop::collection::vec(sine(), 0..=MAX_SINES),
        noise in prop::option::of((-0.5f64..0.5, 0.0f64..0.5, 0.01f64..2.0, any::<u64>())),
        bursts in prop::option::of((0.0f64..5.0, 0.1f64..5.0, 0.0f64..1.0, -0.8f64..0.8)),
    ) -> Disturbance {
        let mut d = Disturbance::constant(offset);
        for s in sines {
            assert!(d.push_sine(s));
        }
        d.noise = noise.map(|(lo, w, hold, seed)| PiecewiseNoise { lo, hi: lo + w, hold, seed });
        d.bursts = bursts.map(|(start, period, frac, depth)| SlipBursts {
            start, period, duration: frac * period, depth,
        });
        d
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    // bounds() encloses d(t) for all t: sum of |amp| for sines, [lo, hi] for noise, -depth for bursts.
    #[test]
    fn value_within_bounds(d in disturbance(), ts in prop::collection::vec(0.0f64..200.0, 200)) {
        let (lo, hi) = d.bounds();
        prop_assert!(lo <= hi);
        for t in ts {
            let v = d.value(t);
            prop_assert!(v >= lo - 1e-12 && v <= hi + 1e-12, "d({t}) = {v} outside [{lo}, {hi}]");
        }
        // Dense regular sampling too (hits burst edges and hold boundaries).
        for k in 0..20_000 {
            let v = d.value(k as f64 * 0.01);
            prop_assert!(v >= lo - 1e-12 && v <= hi + 1e-12);
        }
    }

    // For a single sinusoid the bounds offset -/+ |amp| are tight (attained by sin = -/+1).
    #[test]
    fn single_sine_bounds_are_tight(offset in -0.5f64..0.5, s in sine()) {
        prop_assume!(s.freq > 0.1);
        let d = Disturbance::sinusoid(s.amp, s.freq, s.phase, offset);
        let (lo, hi) = d.bounds();
        prop_assert!((lo - (offset - s.amp.abs())).abs() < 1e-15 && (hi - (offset + s.amp.abs())).abs() < 1e-15);
        let period = 2.0 * std::f64::consts::PI / s.freq;
        let (mut mn, mut mx) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..=10_000 {
            let v = d.value(k as f64 * period / 10_000.0);
            mn = mn.min(v);
            mx = mx.max(v);
        }
        prop_assert!((mn - lo).abs() < 1e-6 && (mx - hi).abs() < 1e-6);
    }

    // The paper's disturbances: d1 = 0.5 sin(3t) + 0.3, d2 = 0.5 cos(t) + 0.3 (Sec. IV).
    #[test]
    fn paper_disturbances(t in -100.0f64..100.0) {
        prop_assert!((Disturbance::paper_d1().value(t) - (0.5 * (3.0 * t).sin() + 0.3)).abs() < 1e-12);
        prop_assert!((Disturbance::paper_d2().value(t) - (0.5 * t.cos() + 0.3)).abs() < 1e-12);
    }

    // Piecewise noise is constant on each hold interval [k hold, (k+1) hold) and lies in [lo, hi).
    #[test]
    fn piecewise_noise_is_held(lo in -0.5f64..0.0, hi in 0.0f64..0.5, hold in 0.05f64..1.0, seed in any::<u64>(), k in 0u64..1000) {
        let mut d = Disturbance::zero();
        d.noise = Some(PiecewiseNoise { lo, hi, hold, seed });
        let t0 = k as f64 * hold;
        let v0 = d.value(t0 + 0.01 * hold);
        for f in [0.2, 0.5, 0.9] {
            prop_assert_eq!(d.value(t0 + f * hold), v0);
        }
        prop_assert!(v0 >= lo && v0 <= hi);
    }
}

// Assumption 1: d > -1 strictly; d <= d_max (equality allowed); d_max < 1.
#[test]
fn assumption1_rules() {
    assert!(matches!(
        Disturbance::constant(-1.0).check_assumption1(0.5),
        Err(AssumptionViolation::LowerBound { .. })
    ));
    assert!(matches!(
        Disturbance::sinusoid(0.8, 1.0, 0.0, -0.3).check_assumption1(0.9),
        Err(AssumptionViolation::LowerBound { lo }) if (lo + 1.1).abs() < 1e-12
    ));
    assert!(Disturbance::constant(-0.999).check_assumption1(0.5).is_ok());
    assert!(matches!(
        Disturbance::constant(0.6).check_assumption1(0.5),
        Err(AssumptionViolation::UpperBound { .. })
    ));
    assert_eq!(
        Disturbance::constant(0.5).check_assumption1(0.5),
        Ok((0.5, 0.5))
    );
    assert!(matches!(
        Disturbance::zero().check_assumption1(1.0),
        Err(AssumptionViolation::DMaxTooLarge { .. })
    ));
    assert!(matches!(
        Disturbance::constant(f64::NAN).check_assumption1(0.5),
        Err(AssumptionViolation::NonFinite)
    ));
    // The paper's disturbances: d in [-0.2, 0.8], admissible with d_max = 0.8.
    let (lo, hi) = Disturbance::paper_d1().check_assumption1(0.8).unwrap();
    assert!((lo + 0.2).abs() < 1e-12 && (hi - 0.8).abs() < 1e-12);
    assert!(Disturbance::paper_d2().check_assumption1(0.79).is_err());
}

// Slip bursts subtract depth exactly during [start + k period, start + k period + duration).
#[test]
fn slip_bursts_timing() {
    let mut d = Disturbance::zero();
    d.bursts = Some(SlipBursts {
        start: 1.0,
        period: 2.0,
        duration: 0.5,
        depth: 0.6,
    });
    assert_eq!(d.value(0.99), 0.0);
    assert_eq!(d.value(1.0), -0.6);
    assert_eq!(d.value(1.49), -0.6);
    assert_eq!(d.value(1.51), 0.0);
    assert_eq!(d.value(5.2), -0.6);
    assert_eq!(d.value(5.6), 0.0);
    assert_eq!(d.bounds(), (-0.6, 0.0));
}

// push_sine refuses beyond MAX_SINES and leaves the disturbance unchanged.
#[test]
fn push_sine_capacity() {
    let mut d = Disturbance::zero();
    for _ in 0..MAX_SINES {
        assert!(d.push_sine(Sine {
            amp: 0.01,
            freq: 1.0,
            phase: 0.0
        }));
    }
    let before = d;
    assert!(!d.push_sine(Sine {
        amp: 0.5,
        freq: 1.0,
        phase: 0.0
    }));
    assert_eq!(d, before);
}
