//! The baselines `fosm` and `approx-lin` (Mera, Rios and Martinez's setting, not in the paper)
//! through the application: `run`, `compare` and `sweep`, their scenario tables, and their
//! parameter rules refused with the field and the rule named.

use neurotrack::scenario::DisturbanceCfg;
use neurotrack::sweep::{run_sweep, SweepOptions, SweepSpec};
use neurotrack::RunOptions;
use neurotrack::{ControllerKind, Error, RunResult, RunStatus, Scenario};

const BASELINES: [ControllerKind; 2] = [ControllerKind::Fosm, ControllerKind::ApproxLin];

fn quick() -> RunOptions<'static> {
    RunOptions {
        keep_series: false,
        ..Default::default()
    }
}

fn run(scn: &Scenario, kind: ControllerKind) -> neurotrack::Result<RunResult> {
    neurotrack::run(scn, kind, quick())
}

/// `base = "paper"` + `over`, parsed.
fn paper_with(over: &str) -> Scenario {
    Scenario::from_toml_str(&format!("base = \"paper\"\n{over}"), "test.toml")
        .unwrap_or_else(|e| panic!("{e}\n{over}"))
}

/// The (field, rule) of the Config error a 0.01 s run of `kind` on `scn` fails with.
fn refused(scn: &Scenario, kind: ControllerKind) -> (String, String) {
    let mut short = scn.clone();
    short.duration = 10.0 * short.dt;
    match run(&short, kind) {
        Err(Error::Config { field, rule }) => (field, rule),
        Err(e) => panic!("expected a Config error, got {e:?}"),
        Ok(r) => panic!("accepted ({:?})", r.status),
    }
}

#[test]
fn names_descriptions_and_sections() {
    assert_eq!(
        "fosm".parse::<ControllerKind>().unwrap(),
        ControllerKind::Fosm
    );
    assert_eq!(
        "approx-lin".parse::<ControllerKind>().unwrap(),
        ControllerKind::ApproxLin
    );
    for k in BASELINES {
        assert!(ControllerKind::ALL.contains(&k));
        assert!(k.description().contains("extension"), "{k}");
    }
    assert_eq!(ControllerKind::Fosm.section().as_str(), "fosm");
    assert_eq!(ControllerKind::ApproxLin.section().as_str(), "approx_lin");
    let msg = "approxlin"
        .parse::<ControllerKind>()
        .unwrap_err()
        .to_string();
    assert!(msg.contains("did you mean `approx-lin`"), "{msg}");
}

// Without disturbances both drive |e| from 0.07 (the paper's initial pose) to zero.
#[test]
fn both_converge_to_zero_error_without_disturbances() {
    let mut scn = Scenario::preset("paper").unwrap();
    scn.disturbance = DisturbanceCfg::default();
    scn.duration = 30.0;
    for k in BASELINES {
        let r = run(&scn, k).unwrap();
        assert_eq!(r.status, RunStatus::Ok, "{k}: {:?}", r.message);
        let final_e = r.metrics.final_e.unwrap();
        let max_e = r.metrics.max_e.unwrap();
        // From |e(0)| = 0.07 m: FOSM (sat() is linear of slope k/beta near 0) reaches the
        // round-off floor; approx-lin (frozen-time poles at -2.8 and -2.8 +- 2.9i rad/s, but
        // time-varying gains) measured 2.6e-6 m at 30 s.
        assert!(final_e < 1e-5, "{k}: final |e| = {final_e:e}");
        assert!(max_e < 1e-3, "{k}: max |e| over [10, 30] s = {max_e:e}");
    }
}

// Under the paper's disturbances (preset `paper`, 60 s): status ok, max_e over [10, 60] s
// below 0.2 m (docs/paper-notes.md: 9.7e-4 m for fosm, 0.164 m for approx-lin).
#[test]
fn both_track_under_the_papers_disturbances() {
    let scn = Scenario::preset("paper").unwrap();
    assert_eq!(scn.window_start, 10.0);
    assert_eq!(scn.duration, 60.0);
    for k in BASELINES {
        let r = run(&scn, k).unwrap();
        assert_eq!(r.status, RunStatus::Ok, "{k}: {:?}", r.message);
        assert_eq!(r.controller, k);
        let max_e = r.metrics.max_e.unwrap();
        assert!(max_e < 0.2, "{k}: max_e = {max_e}");
        // Neither carries a DNN or an ISM: no barrier, identification or rho in metrics.json.
        assert!(
            r.barrier.is_none() && r.rho.is_none() && r.sigmoid.is_none(),
            "{k}"
        );
    }
}

#[test]
fn compare_runs_both_and_writes_them_into_metrics_json() {
    let dir = tempfile::tempdir().unwrap();
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = 2.0;
    scn.window_start = 1.0;
    let runs = neurotrack::compare(&scn, &BASELINES, dir.path(), false).unwrap();
    assert_eq!(runs.len(), 2);
    assert!(runs.iter().all(|r| r.status == RunStatus::Ok));
    let json = std::fs::read_to_string(dir.path().join("metrics.json")).unwrap();
    for k in BASELINES {
        assert!(json.contains(&format!("\"{k}\"")), "{k} missing: {json}");
    }
    // And the default set of `compare` includes them.
    let default = neurotrack::default_controllers();
    assert!(BASELINES.iter().all(|k| default.contains(k)));
}

// A sweep over the baselines' own parameters: the rows vary with them, and a sample with a bad
// parameter is `invalid` for that controller only, with the rule in its message.
#[test]
fn sweep_runs_both_and_a_bad_sample_is_invalid_for_that_controller_only() {
    // A sweep path edits the base scenario's TOML: the tables it edits must be in the file
    // (as for every controller table, the tables have no per-field defaults), as they are in
    // the written TOML of a scenario.
    let dir = tempfile::tempdir().unwrap();
    let base = Scenario::preset("paper").unwrap().to_toml();
    assert!(
        base.contains("[controllers.approx_lin.gains.scheduled]"),
        "{base}"
    );
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    let spec = SweepSpec::from_toml_str(
        r#"
name = "baselines"
scenario = "base.toml"
controllers = ["fosm", "approx-lin", "c30"]
duration = 2.0
[grid]
"controllers.fosm.eps" = [0.3, 0.55, 1.2]
"controllers.approx_lin.gains.scheduled.a" = [3.0, 1.0]
"#,
        dir.path(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let out = run_sweep(
        &spec,
        &SweepOptions {
            jobs: Some(2),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(out.rows.len(), 3 * 2 * 3);
    let mut seen = [0usize; 3];
    for row in &out.rows {
        // The grid's paths in sorted order: `controllers.approx_lin...a`, `controllers.fosm.eps`.
        let (a, eps) = (row.params[0].as_f64(), row.params[1].as_f64());
        let msg = row.message.clone().unwrap_or_default();
        let (want_ok, rule) = match row.controller.kind().unwrap() {
            ControllerKind::Fosm => (eps < 1.0, "controllers.fosm.eps"),
            ControllerKind::ApproxLin => (a > 1.2211, "controllers.approx_lin.gains.scheduled.a"),
            ControllerKind::C30 => (true, ""),
            other => panic!("unexpected {other}"),
        };
        if want_ok {
            assert_eq!(row.status, RunStatus::Ok, "{row:?}");
        } else {
            assert_eq!(row.status, RunStatus::Invalid, "{row:?}");
            assert!(msg.contains(rule), "{msg}");
        }
        seen[usize::from(row.controller == ControllerKind::ApproxLin)
            + 2 * usize::from(row.controller == ControllerKind::C30)] += 1;
    }
    assert_eq!(seen, [6, 6, 6]);
}

#[test]
fn the_tables_parse_and_unknown_fields_are_refused() {
    let scn = paper_with(
        r#"
[controllers.fosm]
k1 = 20.0
k2 = 30.0
beta = 0.1
eps = 0.5
[controllers.approx_lin.gains.constant]
kx = 10.0
ky = 100.0
ktheta = 10.0
"#,
    );
    assert_eq!(scn.controllers.fosm.k2, 30.0);
    // The scenario's TOML writes them back (and `presets --show` documents every key).
    let back = Scenario::from_toml_str(&scn.to_toml_documented(), "back.toml").unwrap();
    assert_eq!(back, scn);
    let shown = scn.to_toml_documented();
    for key in [
        "# eps:",
        "# ktheta:",
        "# controllers.approx_lin.gains.constant:",
    ] {
        assert!(shown.contains(key), "{key} not in\n{shown}");
    }
    for k in BASELINES {
        let r = run(&scn, k).unwrap();
        assert_eq!(r.status, RunStatus::Ok, "{k}");
    }
    for bad in [
        "[controllers.fosm]\nk1 = 1.0\nk2 = 1.0\nbeta = 1.0\neps = 0.5\ngain = 3.0\n",
        "[controllers.approx_lin.gains.scheduled]\nzeta = 0.5\na = 3.0\nb = 1.0\n",
        "[controllers.approx_lin.gains.linear]\nzeta = 0.5\n",
    ] {
        let e = Scenario::from_toml_str(&format!("base = \"paper\"\n{bad}"), "bad.toml");
        assert!(e.is_err(), "accepted:\n{bad}");
    }
}

#[test]
fn bad_parameters_are_refused_naming_the_field_and_the_rule() {
    let fosm = |body: &str| paper_with(&format!("[controllers.fosm]\n{body}"));
    // (k / beta) * dt: 50 / 0.07 * 0.003 = 2.14 >= 2 for both gains; k1 is named first.
    let mut slow = Scenario::preset("paper").unwrap();
    slow.dt = 0.003;
    for (scn, field, rule) in [
        (
            fosm("k1 = 50.0\nk2 = 50.0\nbeta = 0.07\neps = 1.0"),
            "eps",
            "(0, 1)",
        ),
        (
            fosm("k1 = 50.0\nk2 = 50.0\nbeta = 0.07\neps = 0.0"),
            "eps",
            "(0, 1)",
        ),
        (slow, "k1", "(k1 / beta) * dt must be < 2"),
        (
            fosm("k1 = 1.0\nk2 = 150.0\nbeta = 0.07\neps = 0.5"),
            "k2",
            "(k2 / beta) * dt must be < 2",
        ),
    ] {
        let (f, r) = refused(&scn, ControllerKind::Fosm);
        assert_eq!(f, format!("controllers.fosm.{field}"));
        assert!(r.contains(rule), "{r}");
    }
    // The same FOSM at dt = 1 ms runs: the rule is on dt, not on the gains alone.
    assert!(run(&paper_with(""), ControllerKind::Fosm).is_ok());

    let sched = |zeta: f64, a: f64| {
        paper_with(&format!(
            "[controllers.approx_lin.gains.scheduled]\nzeta = {zeta:?}\na = {a:?}"
        ))
    };
    // The paper's lemniscate reaches max |omega_d| = 1.2211 rad/s.
    for a in [1.0, 1.2] {
        let (field, rule) = refused(&sched(0.7, a), ControllerKind::ApproxLin);
        assert_eq!(field, "controllers.approx_lin.gains.scheduled.a");
        assert!(
            rule.contains("max |omega_d|") && rule.contains("1.2211"),
            "{rule}"
        );
    }
    assert!(run(&sched(0.7, 1.3), ControllerKind::ApproxLin).is_ok());
    for zeta in [0.0, 1.0, 1.5] {
        let (field, rule) = refused(&sched(zeta, 4.0), ControllerKind::ApproxLin);
        assert_eq!(field, "controllers.approx_lin.gains.scheduled.zeta");
        assert!(rule.contains("(0, 1)"), "{rule}");
    }
    let (field, _) = refused(
        &paper_with("[controllers.approx_lin.gains.constant]\nkx = 1.0\nky = -1.0\nktheta = 1.0"),
        ControllerKind::ApproxLin,
    );
    assert_eq!(field, "controllers.approx_lin.gains.constant.ky");
    // A bad baseline does not stop another controller of the same scenario.
    let bad = sched(0.7, 1.0);
    bad.check().unwrap();
    assert!(run(&bad, ControllerKind::C30).is_ok());
}
