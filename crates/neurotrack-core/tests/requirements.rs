//! The requirements' robustness margins on hand-made signals whose minima are known.

use neurotrack_core::controllers::Fault;
use neurotrack_core::{
    BarrierCrossed, BoundAfter, Requirement, Requirements, RequirementsAccumulator, SimFault,
    StopReason,
};

const ALL: Requirements = Requirements {
    error_after: Some(BoundAfter { t: 1.0, bound: 0.5 }),
    lateral_after: Some(BoundAfter { t: 0.0, bound: 0.3 }),
    v_max: Some(2.0),
    omega_max: Some(1.0),
    barrier: true,
    no_divergence: true,
};

/// `|e| = 0.4 + 0.1 sin(...)`-like samples with a known minimum margin, and commands of both signs.
fn feed(acc: &mut RequirementsAccumulator, n: usize) {
    for k in 0..n {
        let t = k as f64 * 0.5;
        // |e| = 0.9 at t = 0 (before the window of error_after), then 0.2, 0.45, 0.2, ...
        let e = if k == 0 {
            0.9
        } else if k % 2 == 1 {
            0.2
        } else {
            0.45
        };
        // lateral of both signs: its magnitude counts.
        let lat = if k % 2 == 0 { -0.25 } else { 0.1 };
        acc.push_errors(t, e, lat, 5.0);
        // v = -1.5 at k = 3 (a reverse: |v| counts), omega = -0.75 twice (the first counts).
        let v = if k == 3 { -1.5 } else { 1.0 };
        let w = if k == 2 || k == 4 { -0.75 } else { 0.5 };
        acc.push_command(t, v, w);
        acc.push_barrier(t, 1.0 + k as f64 * 0.1, 10.0);
    }
}

#[test]
fn margins_are_the_minimum_signed_distance_and_its_first_time() {
    let mut acc = RequirementsAccumulator::new(ALL, true);
    feed(&mut acc, 6);
    let o = acc.finish(None);
    let m = |r: Requirement| o.get(r).unwrap();
    // error_after: from t = 1 (k = 2) on, max |e| = 0.45 first at t = 1.0.
    assert_eq!(m(Requirement::ErrorAfter).margin, 0.5 - 0.45);
    assert_eq!(m(Requirement::ErrorAfter).t_worst, 1.0);
    // lateral: |-0.25| first at t = 0.
    assert_eq!(m(Requirement::LateralAfter).margin, 0.3 - 0.25);
    assert_eq!(m(Requirement::LateralAfter).t_worst, 0.0);
    // v: |-1.5| at t = 1.5.
    assert_eq!(m(Requirement::VMax).margin, 0.5);
    assert_eq!(m(Requirement::VMax).t_worst, 1.5);
    // omega: |-0.75| first at t = 1.0 (a tie at t = 2.0 keeps the first).
    assert_eq!(m(Requirement::OmegaMax).margin, 0.25);
    assert_eq!(m(Requirement::OmegaMax).t_worst, 1.0);
    // barrier: the largest value 1.5 at the last sample.
    assert_eq!(m(Requirement::Barrier).margin, 10.0 - 1.5);
    assert_eq!(m(Requirement::Barrier).t_worst, 2.5);
    assert_eq!(m(Requirement::NoDivergence).margin, 5.0 - 0.9);
    assert!(o.all_satisfied());
    assert_eq!(o.min_margin(), Some(0.3 - 0.25));
    assert!(o.iter().all(|m| !m.stopped));
}

#[test]
fn a_violation_is_a_negative_margin_and_the_barrier_is_strict() {
    let req = Requirements {
        v_max: Some(1.0),
        barrier: true,
        ..Default::default()
    };
    let mut acc = RequirementsAccumulator::new(req, true);
    acc.push_command(0.0, 1.25, 0.0);
    acc.push_barrier(0.0, 10.0, 10.0);
    let o = acc.finish(None);
    let v = o.get(Requirement::VMax).unwrap();
    assert_eq!(v.margin, -0.25);
    assert!(!v.satisfied());
    // Delta^T P Delta = Delta^+ breaks the strict barrier at margin 0; |v| = v_max holds.
    let b = o.get(Requirement::Barrier).unwrap();
    assert_eq!(b.margin, 0.0);
    assert!(!b.satisfied());
    let mut acc = RequirementsAccumulator::new(req, true);
    acc.push_command(0.0, 1.0, 0.0);
    assert!(acc.finish(None).get(Requirement::VMax).unwrap().satisfied());
}

#[test]
fn a_stopped_run_counts_its_stop_and_caps_the_margins_at_zero() {
    let mut acc = RequirementsAccumulator::new(ALL, true);
    feed(&mut acc, 3);
    let crossing = SimFault {
        t: 1.5,
        reason: StopReason::Controller(Fault::BarrierViolated(BarrierCrossed {
            value: 10.5,
            bound: 10.0,
        })),
    };
    let o = acc.finish(Some(&crossing));
    let b = o.get(Requirement::Barrier).unwrap();
    assert_eq!(
        (b.margin, b.t_worst),
        (-0.5, 1.5),
        "the crossing's own margin"
    );
    let v = o.get(Requirement::VMax).unwrap();
    assert_eq!((v.margin, v.t_worst), (0.0, 1.5), "capped at 0 at the stop");
    assert!(o.iter().all(|m| m.stopped && !m.satisfied()));
    assert!(!o.all_satisfied());
    let diverged = SimFault {
        t: 1.5,
        reason: StopReason::ErrorBound {
            e_norm: 6.0,
            bound: 5.0,
        },
    };
    let o = acc.finish(Some(&diverged));
    let d = o.get(Requirement::NoDivergence).unwrap();
    assert_eq!((d.margin, d.t_worst), (-1.0, 1.5));
}

#[test]
fn the_barrier_applies_only_to_runs_that_have_one_and_nan_is_a_violation() {
    let mut acc = RequirementsAccumulator::new(ALL, false);
    feed(&mut acc, 4);
    let o = acc.finish(None);
    assert!(o.get(Requirement::Barrier).is_none());
    assert_eq!(o.iter().count(), 5);
    let mut acc = RequirementsAccumulator::new(ALL, true);
    acc.push_errors(1.0, f64::NAN, 0.0, 5.0);
    let e = acc.finish(None).get(Requirement::ErrorAfter).unwrap();
    assert_eq!(e.margin, f64::NEG_INFINITY);
    assert!(!e.satisfied());
    assert!(RequirementsAccumulator::new(Requirements::default(), true)
        .finish(None)
        .min_margin()
        .is_none());
}

#[test]
fn names_and_units_are_the_documented_keys() {
    // The keys of `[requirements]`, metrics.json and runs.csv (a public contract) and the units
    // of docs/falsify.md's table.
    let names: Vec<&str> = Requirement::ALL.iter().map(|r| r.name()).collect();
    assert_eq!(
        names,
        [
            "error_after",
            "lateral_after",
            "v_max",
            "omega_max",
            "barrier",
            "no_divergence"
        ]
    );
    let units: Vec<&str> = Requirement::ALL.iter().map(|r| r.unit()).collect();
    assert_eq!(units, ["m", "m", "m/s", "rad/s", "barrier units", "m"]);
    // Nothing required: no requirement is active and the accumulator says so.
    assert!(Requirements::default().is_empty());
    assert!(!ALL.is_empty());
    assert!(!RequirementsAccumulator::new(Requirements::default(), true).is_active());
    assert!(RequirementsAccumulator::new(ALL, false).is_active());
    assert_eq!(ALL.active().count(), 6);
}
