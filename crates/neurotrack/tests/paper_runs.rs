//! Full runs of the paper's scenario (Sec. IV) and its as-printed reading.

use neurotrack::Scenario;
use neurotrack::{run_checked, RunOptions};
use neurotrack::{ControllerKind, RunStatus};
use std::f64::consts::FRAC_PI_2;

fn opts() -> RunOptions<'static> {
    RunOptions {
        keep_series: true,
        ..Default::default()
    }
}

fn as_printed(dt: f64) -> neurotrack::RunResult {
    let mut scn = Scenario::preset("paper-as-printed").unwrap();
    scn.dt = dt;
    let checked = scn.check().unwrap();
    run_checked(&scn, &checked, ControllerKind::DnnIsm, opts()).unwrap()
}

fn max_e_hat_and_s(r: &neurotrack::RunResult, t_max: f64) -> (f64, f64) {
    r.series
        .iter()
        .filter(|row| row.t <= t_max)
        .fold((0.0f64, 0.0f64), |(m, s), row| {
            let n = (row.e_hat1.powi(2) + row.e_hat2.powi(2) + row.e_hat3.powi(2)).sqrt();
            (m.max(n), s.max(row.s_norm))
        })
}

// Eqs. (19)-(21) as printed: with e_hat(0) = 0, u1 = -phi2 cancels the DNN's matched terms, so in
// continuous time e_hat' = 0 and s = 0: Delta = -e, the barrier value is e^T P e = 2800 |e|^2 (the
// robot runs open loop) until it reaches Delta^+ = 15. With a small step (the residual is O(dt),
// see below) the barrier samples must equal 2800 |e|^2 to 1 %, and the run must stop on the barrier.
#[test]
fn as_printed_reading_is_degenerate() {
    let mut scn = Scenario::preset("paper-as-printed").unwrap();
    scn.dt = 1e-4;
    scn.duration = 4.0;
    let r = neurotrack::run(&scn, ControllerKind::DnnIsm, RunOptions::default()).unwrap();
    assert_eq!(r.status, RunStatus::BarrierViolated, "{:?}", r.message);
    assert!(r.series.len() > 100);
    // Except for short spikes where sigma1 crosses one of its poles (W1 sigma1 e_hat blows up for
    // a few steps), e_hat stays ~0 and the barrier is the open-loop error: 99 % of the samples.
    let close = r
        .series
        .iter()
        .filter(|row| {
            let open_loop = 2800.0 * row.e_norm().powi(2);
            (row.barrier - open_loop).abs() <= 0.02 * open_loop
        })
        .count();
    assert!(
        close as f64 >= 0.99 * r.series.len() as f64,
        "{close} of {} samples have barrier = 2800 |e|^2",
        r.series.len()
    );
    let (max_e_hat, max_s) = max_e_hat_and_s(&r, 1.0);
    assert!(
        max_e_hat < 1e-3 && max_s < 1e-3,
        "|e_hat| {max_e_hat:e}, |s| {max_s:e}"
    );
}

// What does hold for the as-printed reading: it stops with barrier_violated, the stop time is the
// simulated time, every recorded barrier sample is below Delta^+, and the departure of e_hat and s
// from 0 is a pure discretisation effect, O(dt): halving dt halves max |e_hat| and max |s| on [0, 0.3] s.
#[test]
fn as_printed_reading_stops_and_e_hat_is_o_dt() {
    let r1 = as_printed(1e-3);
    assert_eq!(r1.status, RunStatus::BarrierViolated, "{:?}", r1.message);
    let b = r1.barrier.expect("dnn-ism reports the barrier");
    let t_stop = b.violated_at.expect("violated_at is set");
    assert!(
        (r1.simulated_s - t_stop).abs() < 1e-12,
        "simulated {} vs stop {t_stop}",
        r1.simulated_s
    );
    assert!(!r1.series.is_empty());
    assert!(r1.series.iter().all(|row| row.barrier < b.bound));
    assert!(t_stop - r1.series.last().unwrap().t <= 1e-3 + 1e-12);
    let r2 = as_printed(5e-4);
    let (e1, s1) = max_e_hat_and_s(&r1, 0.3);
    let (e2, s2) = max_e_hat_and_s(&r2, 0.3);
    eprintln!("as-printed: stop {t_stop} s (dt = 1e-3), {:?} s (dt = 5e-4); max |e_hat| {e1:e} -> {e2:e}, max |s| {s1:e} -> {s2:e}",
        r2.barrier.unwrap().violated_at);
    for (a, b) in [(e1, e2), (s1, s2)] {
        assert!(
            a > 0.0 && (1.6..2.4).contains(&(a / b)),
            "ratio {} ({a:e} -> {b:e})",
            a / b
        );
    }
}

// The working reading: the barrier Delta^T P Delta < Delta^+ holds at every sample (Gamma > 0),
// and DNN+ISM tracks at least 10x better (RMS over [10, 60] s) than controller (30).
#[test]
fn working_reading_beats_c30_and_keeps_barrier() {
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let dnn = run_checked(&scn, &checked, ControllerKind::DnnIsm, opts()).unwrap();
    assert_eq!(dnn.status, RunStatus::Ok, "{:?}", dnn.message);
    let b = dnn.barrier.unwrap();
    assert_eq!(b.bound, 15.0);
    assert!(b.max < b.bound && b.violated_at.is_none());
    let n_steps = (scn.duration / scn.dt).round() as usize;
    assert_eq!(dnn.series.len(), n_steps + 1);
    let mut max_barrier = f64::NEG_INFINITY;
    for row in &dnn.series {
        assert!(
            row.barrier < 15.0,
            "barrier {} at t = {}",
            row.barrier,
            row.t
        );
        max_barrier = max_barrier.max(row.barrier);
    }
    assert_eq!(max_barrier, b.max);
    let c30 = run_checked(&scn, &checked, ControllerKind::C30, opts()).unwrap();
    assert_eq!(c30.status, RunStatus::Ok);
    let (rd, rc) = (dnn.metrics.rms_e.unwrap(), c30.metrics.rms_e.unwrap());
    eprintln!(
        "rms_e over [10, 60] s: dnn-ism {rd:e}, c30 {rc:e}, barrier max {}",
        b.max
    );
    assert!(rd * 10.0 <= rc, "dnn-ism {rd:e} vs c30 {rc:e}");
    // The metrics' rms_e is the RMS of |e| over the series rows with t in [10, 60].
    let w: Vec<f64> = dnn
        .series
        .iter()
        .filter(|r| r.t >= 10.0 - 1e-9)
        .map(|r| r.e_norm())
        .collect();
    let rms = (w.iter().map(|x| x * x).sum::<f64>() / w.len() as f64).sqrt();
    assert!((rms - rd).abs() <= 1e-9 * rd);
}

// The W = 0 ablation ("ism") also runs to the end; its effect is printed, not judged.
#[test]
fn ism_ablation_runs() {
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let ism = run_checked(
        &scn,
        &checked,
        ControllerKind::Ism,
        RunOptions {
            keep_series: false,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(ism.status, RunStatus::Ok, "{:?}", ism.message);
    assert!(ism.series.is_empty());
    let dnn = run_checked(
        &scn,
        &checked,
        ControllerKind::DnnIsm,
        RunOptions {
            keep_series: false,
            ..Default::default()
        },
    )
    .unwrap();
    eprintln!(
        "rms_e over [10, 60] s: ism (W = 0) {:e}, dnn-ism {:e}",
        ism.metrics.rms_e.unwrap(),
        dnn.metrics.rms_e.unwrap()
    );
    assert!(ism.metrics.rms_e.unwrap().is_finite());
}

// Delta(0) = e_hat(0) - e(0) = -e(0) with e(0) from eq. (4) at x = 1.01, y = 0, theta = 1.5 and
// x_d = 1, y_d = 0, theta_d = pi/2: Delta^T P Delta = 2800 (e1^2 + e2^2 + e3^2) = 14.3139 (Sec. IV-A).
#[test]
fn initial_barrier_value_by_hand() {
    let (x, y, th) = (1.01f64, 0.0f64, 1.5f64);
    let (xd, yd, thd) = (1.0f64, 0.0f64, FRAC_PI_2);
    let e1 = thd - th;
    let e2 = th.cos() * (xd - x) + th.sin() * (yd - y);
    let e3 = th.cos() * (yd - y) - th.sin() * (xd - x);
    let v0 = 2800.0 * (e1 * e1 + e2 * e2 + e3 * e3);
    assert!((v0 - 14.3139).abs() < 1e-4, "hand value {v0}");
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = 0.01;
    let r = neurotrack::run(&scn, ControllerKind::DnnIsm, opts()).unwrap();
    let b = r.barrier.unwrap();
    assert!(
        (b.initial - v0).abs() < 1e-10 * v0,
        "run {} vs hand {v0}",
        b.initial
    );
    assert!((r.series[0].barrier - v0).abs() < 1e-10 * v0);
    let e0 = scn.initial_error();
    assert!((e0 - nalgebra::Vector3::new(e1, e2, e3)).amax() < 1e-15);
}

/// The series of the first `t_cut` seconds of a run of the paper scenario with horizon `duration`.
fn prefix(controller: &str, duration: f64, t_cut: f64) -> Vec<neurotrack::Row> {
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = duration;
    let r = neurotrack::run(&scn, controller.parse().unwrap(), opts()).unwrap();
    r.series
        .into_iter()
        .filter(|row| row.t <= t_cut + 1e-9)
        .collect()
}

// Causality: a closed loop's trajectory on [0, 2] s cannot depend on how long the run goes on, so
// the first 2 s of a 2 s run and of a 20 s run are identical (c30 has no horizon-dependent parameter).
#[test]
fn short_run_is_prefix_of_long_run_c30() {
    let (a, b) = (prefix("c30", 2.0, 2.0), prefix("c30", 20.0, 2.0));
    assert_eq!(a.len(), 2001);
    let key = |r: &neurotrack::Row| (r.t, r.x, r.y, r.theta, r.v, r.omega);
    assert!(a.iter().map(key).eq(b.iter().map(key)));
}

// The same causality for dnn-ism: its derived switching gain rho must not depend on the horizon.
#[test]
fn short_run_is_prefix_of_long_run_dnn_ism() {
    let (a, b) = (prefix("dnn-ism", 2.0, 2.0), prefix("dnn-ism", 20.0, 2.0));
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x.e_norm() - y.e_norm()).abs())
        .fold(0.0f64, f64::max);
    assert!(worst < 1e-12, "|e| differs by up to {worst:e} on [0, 2] s");
}
