//! Requirements' margins: each against its definition recomputed from the run's time series
//! (an independent computation), the margins of stopped runs, the refusals of bad bounds, and
//! the sweep's columns (lanes against one run at a time, shards merged against the whole).

use neurotrack::sweep::{merge, run_sweep, write_outputs, LaneWidth, SweepOptions, SweepSpec};
use neurotrack::{run, ControllerKind, Error, MarginJson, RunOptions, RunStatus, Scenario};
use std::path::Path;

/// The paper's scenario over 12 s (unless `extra` starts with its own `duration`).
fn scenario(extra: &str) -> Scenario {
    let duration = if extra.starts_with("duration") {
        ""
    } else {
        "duration = 12.0\n"
    };
    Scenario::from_toml_str(&format!("base = \"paper\"\n{duration}{extra}"), "test")
        .unwrap_or_else(|e| panic!("{e}"))
}

const ALL: &str = r#"
[requirements]
error_after = { t = 10.0, bound = 0.02 }
lateral_after = { t = 5.0, bound = 0.01 }
v_max = 1.2
omega_max = 2.0
barrier = true
no_divergence = true
"#;

/// `min (b - s(t_k))` over the samples with `t_k >= t0` and its first time, from the series.
fn min_margin(rows: &[(f64, f64)], t0: f64, b: f64) -> (f64, f64) {
    let mut best = (f64::INFINITY, f64::NAN);
    for &(t, s) in rows {
        if t >= t0 - 1e-12 && b - s < best.0 {
            best = (b - s, t);
        }
    }
    best
}

fn assert_margin(m: Option<MarginJson>, want: (f64, f64), what: &str) {
    let m = m.unwrap_or_else(|| panic!("{what}: no margin"));
    let got = m.margin.unwrap();
    assert!(
        (got - want.0).abs() <= 1e-12 * want.0.abs().max(1.0),
        "{what}: margin {got} against {}",
        want.0
    );
    assert_eq!(m.t_worst, Some(want.1), "{what}: t_worst");
    assert_eq!(m.satisfied, want.0 >= 0.0, "{what}: satisfied");
    assert!(!m.stopped, "{what}");
}

#[test]
fn each_margin_is_its_definition_on_the_series() {
    let scn = scenario(ALL);
    for kind in [ControllerKind::C30, ControllerKind::DnnIsm] {
        let r = run(&scn, kind, RunOptions::default()).unwrap();
        assert_eq!(r.status, RunStatus::Ok, "{kind}");
        let s = &r.series;
        let n = s.len() - 1; // the last sample's input is held after T: not a command of [0, T)
        let e: Vec<(f64, f64)> = s
            .iter()
            .map(|w| (w.t, (w.e1 * w.e1 + w.e2 * w.e2 + w.e3 * w.e3).sqrt()))
            .collect();
        // The lateral error in the reference's frame: c(theta_d)(y - y_d) - s(theta_d)(x - x_d).
        let lat: Vec<(f64, f64)> = s
            .iter()
            .map(|w| {
                let l = w.theta_d.cos() * (w.y - w.y_d) - w.theta_d.sin() * (w.x - w.x_d);
                (w.t, l.abs())
            })
            .collect();
        let v: Vec<(f64, f64)> = s[..n].iter().map(|w| (w.t, w.v.abs())).collect();
        let w: Vec<(f64, f64)> = s[..n].iter().map(|w| (w.t, w.omega.abs())).collect();
        let q = &r.requirements;
        assert_margin(q.error_after, min_margin(&e, 10.0, 0.02), "error_after");
        assert_margin(q.v_max, min_margin(&v, 0.0, 1.2), "v_max");
        assert_margin(q.omega_max, min_margin(&w, 0.0, 2.0), "omega_max");
        // The lateral error of the series is recomputed with std's sin/cos: equal to round-off.
        let want = min_margin(&lat, 5.0, 0.01);
        let got = q.lateral_after.unwrap();
        assert!(
            (got.margin.unwrap() - want.0).abs() < 1e-12,
            "{kind}: lateral"
        );
        assert_eq!(got.t_worst, Some(want.1));
        // The divergence bound is 5 (bbox diagonal + |e(0)|): the margin is that minus max |e|.
        let nd = q.no_divergence.unwrap();
        let max_e = e.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!(nd.margin.unwrap() > 0.0 && nd.margin.unwrap() < 20.0 - max_e);
        match kind {
            ControllerKind::DnnIsm => {
                let b = r.barrier.unwrap();
                let m = q.barrier.unwrap().margin.unwrap();
                assert_eq!(m, b.bound - b.max, "barrier: Delta^+ - max Delta^T P Delta");
            }
            _ => assert!(q.barrier.is_none(), "{kind} has no barrier"),
        }
    }
}

#[test]
fn a_stopped_run_has_margins_capped_at_zero_and_says_so() {
    // Started on the reference (Delta(0) = 0) with Delta^+ = 5 below the identification error
    // reached later, the DNN + ISM crosses its barrier mid-run.
    let scn = scenario(&format!(
        "duration = 50.0\n{ALL}\n[initial_pose]\nx = 1.0\ny = 0.0\ntheta = 1.5707963267948966\n[controllers.dnn_ism.dnn]\ndelta_bar = 5.0\n"
    ));
    let r = run(&scn, ControllerKind::DnnIsm, RunOptions::default()).unwrap();
    assert_eq!(r.status, RunStatus::BarrierViolated, "{:?}", r.message);
    let q = &r.requirements;
    for (name, m) in [
        ("error_after", q.error_after),
        ("lateral_after", q.lateral_after),
        ("v_max", q.v_max),
        ("omega_max", q.omega_max),
        ("barrier", q.barrier),
        ("no_divergence", q.no_divergence),
    ] {
        let m = m.unwrap_or_else(|| panic!("{name}"));
        assert!(m.stopped && !m.satisfied, "{name}: {m:?}");
        assert!(m.margin.unwrap() <= 0.0, "{name}: {m:?}");
    }
    // The barrier's margin is the crossing's: Delta^+ - Delta^T P Delta <= 0 at the stop.
    let b = q.barrier.unwrap();
    let at = r.barrier.unwrap().violated_at.unwrap();
    assert_eq!(b.t_worst, Some(at));
}

#[test]
fn bad_requirements_are_refused_naming_the_field() {
    for (extra, field) in [
        (
            "[requirements]\nerror_after = { t = 1.0, bound = 0.0 }",
            "requirements.error_after.bound",
        ),
        (
            "[requirements]\nerror_after = { t = 13.0, bound = 0.1 }",
            "requirements.error_after.t",
        ),
        (
            "[requirements]\nlateral_after = { t = -1.0, bound = 0.1 }",
            "requirements.lateral_after.t",
        ),
        ("[requirements]\nv_max = -1.0", "requirements.v_max"),
        ("[requirements]\nomega_max = 0.0", "requirements.omega_max"),
    ] {
        match scenario(extra).check() {
            Err(Error::Config { field: f, .. }) => assert_eq!(f, field, "{extra}"),
            other => panic!("{extra}: {other:?}"),
        }
    }
    let typo = Scenario::from_toml_str(
        "base = \"paper\"\n[requirements]\nerror_afer = { t = 1.0, bound = 0.1 }",
        "t",
    );
    assert!(typo.unwrap_err().to_string().contains("error_afer"));
}

const SWEEP: &str = r#"
name = "req"
base = "paper"
controllers = ["c30", "dnn-ism"]
duration = 11.0
[requirements]
error_after = { t = 10.0, bound = 0.02 }
barrier = true
[monte_carlo]
samples = 6
seed = 4
[monte_carlo.params]
"disturbance.d1.sines.0.amp" = { uniform = [0.0, 0.69] }
"requirements.v_max" = { uniform = [0.9, 1.4] }
"#;

#[test]
fn sweep_margins_are_the_runs_and_survive_lanes_shards_and_merges() {
    let spec = SweepSpec::from_toml_str(SWEEP, Path::new(".")).unwrap();
    let four = run_sweep(&spec, &SweepOptions::default()).unwrap();
    let one = run_sweep(
        &spec,
        &SweepOptions {
            lanes: LaneWidth::One,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(four.runs_csv().unwrap(), one.runs_csv().unwrap());
    let csv = String::from_utf8(four.runs_csv().unwrap()).unwrap();
    let header = csv.lines().next().unwrap();
    for col in ["error_after_margin", "v_max_satisfied", "barrier_t_worst"] {
        assert!(header.contains(col), "{header}");
    }
    // Each row's margins are the single run's.
    for row in four.rows.iter().take(4) {
        let params: Vec<_> = row.params.clone();
        let scn = spec.scenario_with(&params).unwrap();
        let kind: ControllerKind = row.controller.as_str().parse().unwrap();
        let r = run(&scn, kind, RunOptions::default()).unwrap();
        assert_eq!(row.requirements, r.requirements, "sample {}", row.sample);
    }
    // The summaries count them.
    let c30 = &four.summaries[0].requirements;
    assert_eq!(c30["error_after"].runs, 6);
    assert!(!c30.contains_key("barrier"), "c30 has no barrier");
    assert_eq!(four.summaries[1].requirements["barrier"].runs, 6);
    let worst = four
        .rows
        .iter()
        .filter(|r| r.controller.as_str() == "c30")
        .map(|r| r.requirements.v_max.unwrap().margin.unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(c30["v_max"].worst_margin, Some(worst));
    // Two shards merged give the whole sweep's runs.csv: the margins parse back.
    let dir = tempfile::tempdir().unwrap();
    let mut shards = Vec::new();
    for i in 0..2 {
        let o = run_sweep(
            &spec,
            &SweepOptions {
                shard: Some((i, 2)),
                ..Default::default()
            },
        )
        .unwrap();
        let d = dir.path().join(format!("s{i}"));
        write_outputs(&d, &o).unwrap();
        shards.push(d);
    }
    let merged = merge(&shards, &dir.path().join("m")).unwrap();
    assert_eq!(merged.runs_csv().unwrap(), four.runs_csv().unwrap());
    assert_eq!(merged.rows, four.rows);
}
