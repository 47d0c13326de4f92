//! Statuses and metrics that tell the truth: the divergence rule of every run, `null` metrics for
//! a run without samples, the whole-steps rule.

use neurotrack::scenario::Scenario;
use neurotrack::{run, RunOptions};
use std::path::Path;

/// Write `files` into `dir` as one output set of `sweep` (with a manifest that verifies), so that
/// `merge` reads their contents instead of refusing an unverified folder.
fn write_shard(dir: &Path, files: &[(&str, &[u8])]) {
    let out = neurotrack::output::OutputDir::prepare(dir, neurotrack::output::Command::Sweep, true)
        .unwrap();
    let mut set = out.set();
    for (name, bytes) in files {
        set.write(name, bytes).unwrap();
    }
    set.commit().unwrap();
}
use neurotrack::{ControllerKind, RunStatus};

fn scenario(over: &str) -> Scenario {
    Scenario::from_toml_str(&format!("base = \"paper\"\n{over}"), "test.toml").unwrap()
}

fn quick() -> RunOptions<'static> {
    RunOptions {
        keep_series: true,
        progress: &neurotrack::NoProgress,
    }
}

// Kanayama at dt = 0.5 blows up slowly (final |e| ~ 2.5e7 m, never non-finite): under the rule
// |e| > 5 (bbox diagonal + |e(0)|) it is `diverged`, and the message gives the time.
#[test]
fn a_run_whose_error_exceeds_the_divergence_bound_is_diverged_with_its_time() {
    let scn = scenario("duration = 60.0\ndt = 0.5\n");
    let r = run(&scn, ControllerKind::Kanayama, quick()).unwrap();
    assert_eq!(r.status, RunStatus::Diverged, "{:?}", r.message);
    let msg = r.message.clone().unwrap();
    assert!(msg.contains("diverged at t ="), "{msg}");
    assert!(r.simulated_s < 60.0);
    let (xs, ys): (Vec<f64>, Vec<f64>) = (0..=120)
        .map(|k| {
            let p = scn.path().unwrap();
            let q = neurotrack_core::reference::Path::eval(&p, k as f64 * 0.5).p;
            (q[0], q[1])
        })
        .unzip();
    let span = |v: &[f64]| {
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    let diag = span(&xs).hypot(span(&ys));
    let e0 = r.series[0].e_norm();
    let bound = 5.0 * (diag + e0);
    // Every kept sample is inside the bound (the offending one stops the run unrecorded), and
    // the message names the bound, which matches 5 (diagonal + |e(0)|) to sampling accuracy.
    for row in &r.series {
        assert!(row.e_norm() <= bound * (1.0 + 1e-9), "t = {}", row.t);
    }
    assert!(msg.contains("divergence bound"), "{msg}");
}

// A run refused at t = 0 (a measurement noise that breaks the controller at once) produced no
// window: its metrics are null, never 0 (which would read as perfect tracking).
#[test]
fn a_run_without_samples_has_null_metrics() {
    let scn = scenario("[noise]\nstd = [1e3, 1e3, 1e3]\nseed = 1\n");
    let r = run(&scn, ControllerKind::DnnIsm, quick()).unwrap();
    if !r.status.is_ok() && r.series.len() <= 1 {
        assert_eq!(r.metrics.rms_e, None);
        assert_eq!(r.metrics.max_e, None);
    }
    let json = serde_json::to_value(&r).unwrap();
    for k in ["rms_e", "max_e", "final_e"] {
        assert_ne!(json[k], serde_json::json!(0.0), "{k}");
    }
}

// duration / dt not a whole number: refused (naming both values), never silently extended.
#[test]
fn a_dt_that_does_not_divide_the_duration_is_refused() {
    let scn = scenario("duration = 1.0\ndt = 0.6\n");
    let e = run(&scn, ControllerKind::C30, quick()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("0.6") && msg.contains("duration = 1"), "{msg}");
    assert!(matches!(e, neurotrack::Error::Config { .. }));
    // A long horizon is refused in O(1), before the reference scan.
    let scn = scenario("duration = 1000000.0\ndt = 0.00001\n");
    let t = std::time::Instant::now();
    assert!(run(&scn, ControllerKind::C30, quick()).is_err());
    assert!(t.elapsed().as_secs() < 5);
}

// merge: a shard's runs.csv with a NaN or infinite metric, an unknown status or a non-finite
// parameter is refused with the file and the field named (a summary of null would follow).
#[test]
fn merge_refuses_non_finite_metrics_and_unknown_statuses() {
    let dir = tempfile::tempdir().unwrap();
    let spec = neurotrack::sweep::SweepSpec::from_toml_str(
        r#"
name = "st"
base = "paper"
duration = 0.2
controllers = ["kanayama"]
[monte_carlo]
samples = 2
params = { "initial_pose.x" = { uniform = [1.0, 1.02] } }
"#,
        std::path::Path::new("."),
    )
    .unwrap();
    let outcome = neurotrack::sweep::run_sweep(
        &spec,
        &neurotrack::sweep::SweepOptions {
            jobs: Some(1),
            shard: None,
            progress: &neurotrack::NoProgress,
            ..Default::default()
        },
    )
    .unwrap();
    let shard = dir.path().join("s0");
    neurotrack::sweep::write_outputs(&shard, &outcome).unwrap();
    let csv = std::fs::read_to_string(shard.join("runs.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let cases = [
        ("rms_e", "NaN", "`rms_e`"),
        ("max_e", "inf", "`max_e`"),
        ("status", "great", "`status`"),
        ("initial_pose.x", "NaN", "`initial_pose.x`"),
    ];
    for (k, (field, value, named)) in cases.iter().enumerate() {
        let mut bad_row = row.clone();
        bad_row[col(field)] = value;
        let bad = dir.path().join(format!("bad{k}"));
        let mut lines: Vec<String> = csv.lines().map(String::from).collect();
        lines[1] = bad_row.join(",");
        write_shard(
            &bad,
            &[
                (
                    "sweep.json",
                    &std::fs::read(shard.join("sweep.json")).unwrap(),
                ),
                ("runs.csv", (lines.join("\n") + "\n").as_bytes()),
            ],
        );
        let out = dir.path().join(format!("out{k}"));
        let e = neurotrack::sweep::merge(std::slice::from_ref(&bad), &out).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("runs.csv") && msg.contains(named) && msg.contains(value),
            "{field}: {msg}"
        );
        assert!(!out.exists(), "{field}");
    }
}

// A0 with an eigenvalue exactly 0 (computed as about -4.9e-31): refused by `run` and by `design`
// alike, by one rule with a stated margin, as a configuration error naming the field.
#[test]
fn a_non_hurwitz_a0_is_refused_by_run_and_design_alike() {
    let scn = scenario(
        "[controllers.dnn_ism.dnn]\na0 = [[-10.0, 0.0, 0.0], [0.0, -10.0, 0.0], [0.1833, 0.0, 0.0]]\n",
    );
    let e = run(&scn, ControllerKind::DnnIsm, quick()).unwrap_err();
    let d = neurotrack::design::design(&scn).unwrap_err();
    for e in [e, d] {
        let msg = e.to_string();
        assert!(matches!(e, neurotrack::Error::Config { .. }), "{msg}");
        assert!(
            msg.contains("controllers.dnn_ism.dnn.a0")
                && msg.contains("Hurwitz")
                && msg.contains("1e-9"),
            "{msg}"
        );
    }
    // A margin well inside the rule still runs.
    let ok = scenario(
        "duration = 0.2\n[controllers.dnn_ism.dnn]\na0 = [[-10.0, 0.0, 0.0], [0.0, -10.0, 0.0], [0.1833, 0.0, -1e-6]]\n",
    );
    assert!(run(&ok, ControllerKind::DnnIsm, quick()).is_ok());
}

// Invalid design inputs are configuration errors (exit 2) naming the field and the rule, never
// "infeasible" (exit 3).
#[test]
fn invalid_design_inputs_are_configuration_errors() {
    for (field, value) in [
        ("q", "-1.0"),
        ("k_max", "0.0"),
        ("k_max", "-5.0"),
        ("qe", "1e308"),
        ("q_phi", "1e300"),
        ("mu", "-0.5"),
    ] {
        let scn = scenario(&format!("[design]\n{field} = {value}\n"));
        let e = neurotrack::design::design(&scn).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, neurotrack::Error::Config { .. })
                && msg.contains(&format!("`design.{field}`"))
                && msg.contains("must be in"),
            "{field} = {value}: {msg}"
        );
    }
}

// Configurations that overflow into inf/NaN are refused up front, naming the field and the bound.
#[test]
fn overflowing_configurations_are_refused_up_front() {
    for (over, field) in [
        (
            "[controllers.dnn_ism.dnn]\nw_init_range = [0.0, 1e308]\n",
            "controllers.dnn_ism.dnn.w_init_range",
        ),
        (
            "[controllers.dnn_ism.dnn]\nk2 = 1e308\n",
            "controllers.dnn_ism.dnn.k2",
        ),
        (
            "[disturbance.d1]\nsines = [{ amp = 0.1, freq = 1e308, phase = 0.0 }]\n",
            "disturbance.d1.sines.freq",
        ),
    ] {
        let scn = Scenario::from_toml_str(&format!("base = \"paper\"\n{over}"), "t.toml");
        let e = scn
            .and_then(|s| run(&s, ControllerKind::DnnIsm, quick()).map(|_| ()))
            .unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, neurotrack::Error::Config { .. })
                && msg.contains(field)
                && msg.contains("magnitude"),
            "{over}: {msg}"
        );
    }
}

// The CSV writers never write inf or NaN as a value: a series row with inf is refused (NaN is
// allowed only in the identifier's columns), and a non-finite metric is an empty cell (null).
#[test]
fn csv_writers_never_write_non_finite_values() {
    let mut scn = scenario("duration = 0.05\n");
    scn.duration = 0.05;
    let good = run(&scn, ControllerKind::C30, quick()).unwrap();
    let text = String::from_utf8(neurotrack::output::series_csv(&good).unwrap()).unwrap();
    // c30 has no identifier: its NaN columns are the documented ones only.
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    for line in text.lines().skip(1) {
        for (k, cell) in line.split(',').enumerate() {
            let v: f64 = cell.parse().unwrap();
            assert!(
                v.is_finite() || (v.is_nan() && k >= 14),
                "{} = {cell}",
                header[k]
            );
        }
    }
    for poison in [f64::INFINITY, f64::NAN, f64::NEG_INFINITY] {
        let mut bad = good.clone();
        bad.series[1].x = poison;
        let e = neurotrack::output::series_csv(&bad).unwrap_err();
        assert!(e.to_string().contains("`x`"), "{e}");
        let mut bad = good.clone();
        bad.series[1].barrier = f64::INFINITY;
        assert!(neurotrack::output::series_csv(&bad).is_err());
    }
}

// Degenerate gains are refused with the field and the meaningful range (before this, approx-lin
// with zeta = 1e-308 and c30 with a saturation of 1e-300 ran to status `ok`).
#[test]
fn degenerate_gains_and_saturations_are_refused() {
    use neurotrack::controllers::{MAX_GAIN, MIN_GAIN};
    for (over, kind, field) in [
        (
            "[controllers.approx_lin.gains.scheduled]\nzeta = 1e-308\na = 4.0\n",
            ControllerKind::ApproxLin,
            "controllers.approx_lin.gains.scheduled.zeta",
        ),
        (
            "[controllers.approx_lin.gains.constant]\nkx = 1.0\nky = 1e-300\nktheta = 1.0\n",
            ControllerKind::ApproxLin,
            "controllers.approx_lin.gains.constant.ky",
        ),
        (
            "[controllers.c30]\nkx = 1e-300\n",
            ControllerKind::C30,
            "controllers.c30.kx",
        ),
        (
            "[controllers.kanayama]\nktheta = 1e300\n",
            ControllerKind::Kanayama,
            "controllers.kanayama.ktheta",
        ),
        (
            "[controllers.super_twisting]\nk_lin = 1e-300\n",
            ControllerKind::SuperTwisting,
            "controllers.super_twisting.k_lin",
        ),
        (
            "[controllers.fosm]\neps = 1e-300\n",
            ControllerKind::Fosm,
            "controllers.fosm.eps",
        ),
        (
            "[saturation]\nv_max = 1e-300\nomega_max = 1e-300\n",
            ControllerKind::C30,
            "saturation.v_max",
        ),
    ] {
        let scn = scenario(over);
        match run(&scn, kind, quick()) {
            Err(neurotrack::Error::Config { field: f, rule }) => {
                assert_eq!(f, field, "{over}: {rule}");
                assert!(
                    rule.contains(&format!("{MIN_GAIN:e}")) || f.starts_with("saturation"),
                    "{rule}"
                );
            }
            Err(e) => panic!("{over}: expected a configuration error, got {e}"),
            Ok(r) => panic!("{over}: ran to status {}", r.status),
        }
    }
    // The ends of the range are accepted; k_lin = 0 (pure super-twisting) too.
    for over in [
        format!("[controllers.c30]\nkx = {MIN_GAIN:e}\nky = {MAX_GAIN:e}\n"),
        "[controllers.super_twisting]\nk_lin = 0.0\n".to_string(),
    ] {
        scenario(&over)
            .check()
            .unwrap_or_else(|e| panic!("{over}: {e}"));
    }
    // The saturation rule is the robot's top speed against the reference's slowest: on the
    // paper's lemniscate |v_d|^2 = w0^2 (16 s^2 - 15 s + 4), s = sin^2(w0 t), is smallest at
    // s = 15/32 (v_min = w0 sqrt(31/64)), and d2 = 0.3 + 0.5 cos(t) <= 0.8.
    let checked = scenario("").check().unwrap();
    let v_min = 0.2094 * (31.0f64 / 64.0).sqrt();
    assert!(
        (checked.ref_bounds().0 - v_min).abs() < 1e-4,
        "{:?}",
        checked.ref_bounds()
    );
    assert!((checked.d_bounds()[1].1 - 0.8).abs() < 1e-9);
    let edge = v_min / 1.8;
    for (v_max, ok) in [(edge * 1.01, true), (edge * 0.99, false)] {
        let scn = scenario(&format!(
            "[saturation]\nv_max = {v_max}\nomega_max = 10.0\n"
        ));
        assert_eq!(scn.check().is_ok(), ok, "v_max = {v_max}");
    }
}

// A run that reaches its horizon but never tracks is `not_tracking`, by the documented rule (the
// RMS of |e| over the metrics window at least max(|e(0)|, TRACKING_FLOOR)), computed here from
// the run's own series; the paper's controllers that track stay `ok`.
#[test]
fn a_run_that_never_tracks_is_not_tracking() {
    let rule = |r: &neurotrack::RunResult| {
        let e0 = r.series[0].e_norm();
        let w: Vec<f64> = r
            .series
            .iter()
            .filter(|row| row.t >= r.window[0] - 1e-12)
            .map(|row| row.e_norm())
            .collect();
        let rms = (w.iter().map(|e| e * e).sum::<f64>() / w.len() as f64).sqrt();
        rms >= e0.max(RunStatus::TRACKING_FLOOR)
    };
    for (over, kind) in [
        // The smallest gains accepted: the laws barely act (rms_e ~ 1.3 m).
        (
            "[controllers.kanayama]\nkx = 1e-3\nky = 1e-3\nktheta = 1e-3\n",
            ControllerKind::Kanayama,
        ),
        (
            "[controllers.approx_lin.gains.scheduled]\nzeta = 1e-3\na = 4.0\n",
            ControllerKind::ApproxLin,
        ),
        // The robot cannot turn (rms_e ~ 2.2 m), though it is back near the reference at T.
        (
            "[saturation]\nv_max = 10.0\nomega_max = 1e-3\n",
            ControllerKind::C30,
        ),
    ] {
        let r = run(&scenario(over), kind, quick()).unwrap();
        assert!(rule(&r), "{over}: {:?}", r.metrics);
        assert_eq!(r.status, RunStatus::NotTracking, "{over}: {:?}", r.metrics);
        assert_eq!(r.simulated_s, r.duration_s, "{over}");
        let msg = r.message.unwrap();
        assert!(msg.contains("never came down"), "{msg}");
    }
    for kind in [
        ControllerKind::C30,
        ControllerKind::Kanayama,
        ControllerKind::ApproxLin,
        ControllerKind::Fosm,
    ] {
        let r = run(&scenario(""), kind, quick()).unwrap();
        assert!(!rule(&r), "{kind}: {:?}", r.metrics);
        assert_eq!(r.status, RunStatus::Ok, "{kind}");
    }
    // The word, and its place among the statuses.
    assert_eq!(RunStatus::NotTracking.as_str(), "not_tracking");
    assert_eq!(
        "not_tracking".parse::<RunStatus>(),
        Ok(RunStatus::NotTracking)
    );
    assert!(!RunStatus::NotTracking.is_ok());
}
