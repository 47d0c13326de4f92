//! `LaneMath::Vector` (`--lane-math vector`: `wide`'s vectorised exp/sin/cos on the x86-64-v3
//! kernel) against the scalar runs, by the rules of issue 15 where they hold:
//! - c30 and kanayama: every run's status is the scalar run's and every metric is within 1e-9
//!   relative;
//! - ism and super-twisting (switching): at most 1 % of the runs change status and the median and
//!   95th percentile of `rms_e` agree within 0.5 %.
//!
//! dnn-ism and dnn-ism-bl meet neither rule (issue 15 puts dnn-ism-bl with c30): their runs near
//! the barrier flip, which moves the statistics of the ok runs (here 1 of 96 of each; in
//! the README's study 32 of 1000 dnn-ism runs and 2.6 % on the 95th percentile; recorded in
//! docs/performance.md, "Lanes"). That is why `exact` stays the default; for them this test
//! only bounds the flips at 5 %.

use neurotrack::sweep::{
    run_sweep, LaneKernel, LaneMath, LaneRecord, LaneWidth, SweepOptions, SweepOutcome, SweepSpec,
};
use neurotrack::ControllerKind;
use std::path::Path;

/// A small version of the README's study (`sweeps/paper-mc.toml`): the same draws of the
/// disturbance amplitudes and initial pose, 96 samples of 20 s, the six controllers that have a
/// lane form.
const STUDY: &str = r#"
name = "lane-math"
base = "paper"
controllers = ["c30", "kanayama", "dnn-ism-bl", "dnn-ism", "ism", "super-twisting"]
duration = 20.0
[monte_carlo]
samples = 96
seed = 11
[monte_carlo.params]
"disturbance.d1.sines.0.amp" = { uniform = [0.0, 0.6] }
"disturbance.d2.sines.0.amp" = { uniform = [0.0, 0.6] }
"initial_pose.x" = { normal = [1.01, 0.02] }
"initial_pose.y" = { normal = [0.0, 0.02] }
"initial_pose.theta" = { uniform = [1.2, 1.8] }
"#;

fn sweep(lanes: LaneWidth, lane_math: LaneMath, jobs: usize) -> SweepOutcome {
    let spec = SweepSpec::from_toml_str(STUDY, Path::new(".")).unwrap();
    run_sweep(
        &spec,
        &SweepOptions {
            jobs: Some(jobs),
            lanes,
            lane_math,
            ..Default::default()
        },
    )
    .unwrap()
}

/// `|a - b| / max(|a|, |b|)`, 0 for two zeros.
fn rel(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    if d == 0.0 {
        0.0
    } else {
        d / a.abs().max(b.abs())
    }
}

#[test]
fn vector_math_keeps_the_answers_of_the_scalar_runs() {
    let scalar = sweep(LaneWidth::One, LaneMath::Exact, 2);
    let vector = sweep(LaneWidth::Four, LaneMath::Vector, 2);
    let v3 = LaneKernel::x86_64_v3_available();
    // The record says what ran: the x86-64-v3 kernel where the CPU has it, else the exact lanes
    // (then nothing is recorded, and the rows are the scalar runs bit for bit).
    let record = v3.then_some(LaneRecord {
        math: LaneMath::Vector,
        kernel: LaneKernel::X86_64V3Vector,
    });
    assert_eq!(vector.meta.lanes, record);
    assert_eq!(scalar.meta.lanes, None);
    if !v3 {
        assert_eq!(vector.runs_csv().unwrap(), scalar.runs_csv().unwrap());
        return;
    }
    assert_ne!(
        vector.runs_csv().unwrap(),
        scalar.runs_csv().unwrap(),
        "vector math is expected to differ in the last bits somewhere"
    );
    assert_eq!(vector.rows.len(), scalar.rows.len());
    use ControllerKind as K;
    let mut worst_rel = 0.0f64;
    let mut changed = std::collections::BTreeMap::<ControllerKind, usize>::new();
    for (v, s) in vector.rows.iter().zip(&scalar.rows) {
        assert_eq!((v.sample, v.controller), (s.sample, s.controller));
        *changed.entry(v.controller).or_default() += usize::from(v.status != s.status);
        if !matches!(v.controller, K::C30 | K::Kanayama) {
            continue;
        }
        assert_eq!(v.status, s.status, "{} sample {}", v.controller, v.sample);
        for (k, (a, b)) in v.metrics.iter().zip(&s.metrics).enumerate() {
            match (a, b) {
                (Some(a), Some(b)) => {
                    let r = rel(*a, *b);
                    worst_rel = worst_rel.max(r);
                    assert!(
                        r <= 1e-9,
                        "{} sample {} metric {k}: {a} vs {b} ({r:e} relative)",
                        v.controller,
                        v.sample
                    );
                }
                (a, b) => assert_eq!(a.is_some(), b.is_some()),
            }
        }
    }
    eprintln!("c30, kanayama: largest relative metric difference {worst_rel:e}");
    let runs = vector.rows.len() / vector.summaries.len();
    for (v, s) in vector.summaries.iter().zip(&scalar.summaries) {
        let c = v.controller;
        let (Some(Some(vs)), Some(Some(ss))) = (v.metrics.get("rms_e"), s.metrics.get("rms_e"))
        else {
            panic!("{c}: no rms_e statistics");
        };
        let (dm, dp, n) = (rel(vs.median, ss.median), rel(vs.p95, ss.p95), changed[&c]);
        eprintln!(
            "{c}: {n} of {runs} runs changed status; median rms_e {dm:.3e} relative, p95 {dp:.3e}; \
             {} ok (scalar {})",
            v.ok, s.ok
        );
        match c {
            // Issue 15's rule for controllers that amplify last-bit differences.
            K::Ism | K::SuperTwisting => {
                assert!(n * 100 <= runs, "{c}: {n} of {runs} runs changed status");
                assert!(dm <= 5e-3 && dp <= 5e-3, "{c}: {dm:e}, {dp:e}");
            }
            // Near the barrier their runs flip (the rule is not met: docs/performance.md,
            // "Lanes"); only a gross departure fails here.
            K::DnnIsm | K::DnnIsmBl => assert!(n * 20 <= runs, "{c}: {n} of {runs} changed"),
            _ => assert_eq!(n, 0),
        }
    }
    // Reproducible: the same spec, seed, lane width and math give the same rows.
    let again = sweep(LaneWidth::Four, LaneMath::Vector, 1);
    assert_eq!(again.runs_csv().unwrap(), vector.runs_csv().unwrap());
    assert_eq!(again.summary_json(), vector.summary_json());
}

/// The build script links the x86-64-v3 kernel on x86_64 Linux: where the CPU has AVX2 and FMA
/// it must be usable (else the vector-math test above would test the fallback only).
#[test]
#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
fn the_x86_64_v3_kernel_is_linked_where_the_cpu_can_run_it() {
    let cpu = std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
        && std::arch::is_x86_feature_detected!("bmi2")
        && std::arch::is_x86_feature_detected!("movbe");
    if std::env::var("NEUROTRACK_LANES_V3").is_ok_and(|v| v == "off") {
        assert!(!LaneKernel::x86_64_v3_available());
        return;
    }
    assert_eq!(LaneKernel::x86_64_v3_available(), cpu);
    let (exact, vector) = match cpu {
        true => (LaneKernel::X86_64V3, LaneKernel::X86_64V3Vector),
        false => (LaneKernel::Baseline, LaneKernel::Baseline),
    };
    assert_eq!(LaneKernel::for_math(LaneMath::Exact), exact);
    assert_eq!(LaneKernel::for_math(LaneMath::Vector), vector);
}

#[test]
fn a_lane_math_other_than_exact_or_vector_is_refused() {
    for bad in ["", "fast", "Vector", "exact "] {
        match LaneMath::from_name(bad, "--lane-math") {
            Err(neurotrack::Error::Config { field, rule }) => {
                assert_eq!(field, "--lane-math");
                assert!(rule.contains("exact") && rule.contains("vector"), "{rule}");
            }
            other => panic!("{bad:?}: {other:?}"),
        }
    }
    assert_eq!(
        LaneMath::from_name("vector", "x").unwrap(),
        LaneMath::Vector
    );
    assert_eq!(LaneMath::from_name("exact", "x").unwrap(), LaneMath::Exact);
}
