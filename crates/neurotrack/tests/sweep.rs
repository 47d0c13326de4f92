//! Sweeps: determinism across thread counts and shard splits, invalid samples, grid expansion,
//! bad sweep files.

use neurotrack::sweep::{
    merge, parse_shard, run_sweep, write_outputs, LaneWidth, ParamValue, SweepOptions,
    SweepOutcome, SweepSpec,
};
use neurotrack::{ControllerKind, RunStatus};
use neurotrack::{Error, Scenario};
use std::path::{Path, PathBuf};

fn spec(text: &str) -> SweepSpec {
    SweepSpec::from_toml_str(text, Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

fn opts(jobs: usize, shard: Option<(usize, usize)>) -> SweepOptions<'static> {
    SweepOptions {
        jobs: Some(jobs),
        shard,
        ..Default::default()
    }
}

fn run(spec: &SweepSpec, jobs: usize, shard: Option<(usize, usize)>) -> SweepOutcome {
    run_sweep(spec, &opts(jobs, shard)).unwrap()
}

/// The `Config` error field of a failed sweep file.
fn config_field(text: &str) -> String {
    match SweepSpec::from_toml_str(text, Path::new(".")) {
        Err(Error::Config { field, rule }) => {
            assert!(!rule.is_empty());
            field
        }
        Err(e) => panic!("expected a configuration error, got {e}"),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

const MC: &str = r#"
name = "mc"
base = "paper"
controllers = ["dnn-ism", "c30"]
duration = 2.0
[monte_carlo]
samples = 4
seed = 11
[monte_carlo.params]
"disturbance.d1.sines.0.amp" = { uniform = [0.0, 0.6] }
"initial_pose.x" = { normal = [1.01, 0.005] }
"initial_pose.theta" = { uniform = [1.52, 1.62] }
"#;

#[test]
fn jobs_1_and_2_give_identical_runs_csv() {
    let s = spec(MC);
    let a = run(&s, 1, None);
    let b = run(&s, 2, None);
    assert_eq!(a.rows.len(), 8);
    assert!(a.rows.iter().all(|r| r.status.is_ok()), "{:?}", a.rows);
    assert_eq!(a.runs_csv().unwrap(), b.runs_csv().unwrap());
    assert_eq!(a.summary_json(), b.summary_json());
    // Different draws per sample (the streams are really per sample).
    assert_ne!(a.rows[0].params, a.rows[2].params);
    assert_eq!(a.rows[0].params, a.rows[1].params);
}

#[test]
fn three_shards_merged_equal_one_run() {
    let s = spec(&MC.replace("samples = 4", "samples = 5").replace(
        r#"controllers = ["dnn-ism", "c30"]"#,
        r#"controllers = ["kanayama", "c30"]"#,
    ));
    let dir = tempfile::tempdir().unwrap();
    let all = dir.path().join("all");
    write_outputs(&all, &run(&s, 2, None)).unwrap();
    let shards: Vec<PathBuf> = (0..3)
        .map(|i| {
            let d = dir.path().join(format!("shard{i}"));
            let o = run(&s, 1, Some((i, 3)));
            assert!(o.rows.iter().all(|r| r.sample % 3 == i));
            write_outputs(&d, &o).unwrap();
            d
        })
        .collect();
    let merged = dir.path().join("merged");
    // Shards in any order.
    let order = vec![shards[2].clone(), shards[0].clone(), shards[1].clone()];
    let m = merge(&order, &merged).unwrap();
    assert_eq!(m.rows.len(), 10);
    for f in ["runs.csv", "summary.json", "summary.md"] {
        let a = std::fs::read(all.join(f)).unwrap();
        let b = std::fs::read(merged.join(f)).unwrap();
        assert!(
            a == b,
            "{f} differs:\n{}\n---\n{}",
            String::from_utf8_lossy(&a),
            String::from_utf8_lossy(&b)
        );
    }
    // A merged folder is itself a complete 1-shard sweep.
    merge(std::slice::from_ref(&merged), &dir.path().join("again")).unwrap();
    assert_eq!(
        std::fs::read(all.join("runs.csv")).unwrap(),
        std::fs::read(dir.path().join("again/runs.csv")).unwrap()
    );

    // Missing, duplicated and foreign shards are refused.
    let err = merge(&shards[..2], &dir.path().join("x"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing shards: 2/3"), "{err}");
    let dup = vec![shards[0].clone(), shards[0].clone(), shards[1].clone()];
    let err = merge(&dup, &dir.path().join("x")).unwrap_err().to_string();
    assert!(err.contains("given twice"), "{err}");
    let other = spec(&MC.replace("seed = 11", "seed = 12"));
    let foreign = dir.path().join("foreign");
    write_outputs(&foreign, &run(&other, 1, Some((2, 3)))).unwrap();
    let mixed = vec![shards[0].clone(), shards[1].clone(), foreign];
    let err = merge(&mixed, &dir.path().join("x"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("not the same sweep"), "{err}");
    assert!(!dir.path().join("x").exists());
}

#[test]
fn a_sample_breaking_assumption_1_is_recorded_invalid() {
    // d1 = 0.3 + amp sin(3t): amp = 0.8 reaches 1.1 and breaks Assumption 1 (d <= d_max < 1).
    let s = spec(
        r#"
name = "a1"
base = "paper"
controllers = ["c30", "kanayama"]
duration = 2.0
[monte_carlo]
samples = 8
seed = 3
[monte_carlo.params]
"disturbance.d1.sines.0.amp" = { choice = [0.2, 0.8] }
"#,
    );
    let o = run(&s, 2, None);
    assert_eq!(o.rows.len(), 16);
    let (mut ok, mut invalid) = (0, 0);
    for r in &o.rows {
        match r.params[0] {
            ParamValue::Float(0.8) => {
                invalid += 1;
                assert_eq!(r.status, RunStatus::Invalid);
                let m = r.message.as_deref().unwrap();
                assert!(
                    m.contains("Assumption 1") && m.contains("disturbance.d1"),
                    "{m}"
                );
                assert!(r.metrics.iter().all(Option::is_none));
            }
            ParamValue::Float(0.2) => {
                ok += 1;
                assert_eq!(r.status, RunStatus::Ok, "{:?}", r.message);
                assert!(r.metric("rms_e").is_some());
            }
            p => panic!("unexpected draw {p:?}"),
        }
    }
    assert!(
        ok > 0 && invalid > 0,
        "ok {ok}, invalid {invalid}: change the seed"
    );
    let sum = &o.summaries[0];
    assert_eq!(sum.runs, 8);
    assert_eq!(sum.success_rate, Some(ok as f64 / 16.0));
    let w = sum.worst.as_ref().unwrap();
    assert_eq!(w.reason, "first failed run");
    assert_eq!(w.status, RunStatus::Invalid);
    assert_eq!(
        w.params["disturbance.d1.sines.0.amp"],
        ParamValue::Float(0.8)
    );
    let w = sum.worst_ok.as_ref().unwrap();
    assert_eq!(
        (w.reason.as_str(), w.status.as_str()),
        ("largest rms_e", "ok")
    );
    assert_eq!(
        w.params["disturbance.d1.sines.0.amp"],
        ParamValue::Float(0.2)
    );
    // The CSV holds the message and empty metric cells.
    let csv = String::from_utf8(o.runs_csv().unwrap()).unwrap();
    assert!(csv.contains(",invalid,,,,,,,,,"), "{csv}");
}

#[test]
fn controller_specific_rules_invalidate_only_that_controller() {
    // theta(0) = 1.2 gives |e(0)| = 0.37: Delta(0)^T P Delta(0) = 2800 * 0.137 > Delta^+ = 15,
    // which only the learning DNN needs (ism is the W = 0 ablation); kx = -1 breaks only c30.
    let s = spec(
        r#"
name = "pose"
base = "paper"
controllers = ["dnn-ism", "ism", "c30", "kanayama"]
duration = 2.0
[grid]
"initial_pose.theta" = [1.2, 1.5]
"controllers.c30.kx" = [-1.0, 4.0]
"#,
    );
    let o = run(&s, 2, None);
    let status: Vec<(usize, &str, &str)> = o
        .rows
        .iter()
        .map(|r| (r.sample, r.controller.as_str(), r.status.as_str()))
        .collect();
    let mut want = Vec::new();
    // Paths sort as (controllers.c30.kx, initial_pose.theta); the last varies fastest.
    for (sample, theta_bad, kx_bad) in [
        (0, true, true),
        (1, false, true),
        (2, true, false),
        (3, false, false),
    ] {
        let st = |bad: bool| if bad { "invalid" } else { "ok" };
        want.extend([
            (sample, "dnn-ism", st(theta_bad)),
            (sample, "ism", "ok"),
            (sample, "c30", st(kx_bad)),
            (sample, "kanayama", "ok"),
        ]);
    }
    assert_eq!(status, want);
    assert!(o.rows[0].message.as_deref().unwrap().contains("barrier"));
    assert!(o.rows[2]
        .message
        .as_deref()
        .unwrap()
        .contains("controllers.c30.kx"));
    // Two sections broken at once: each invalidates only its own controller, with its message.
    let s = spec(
        r#"
name = "two"
base = "paper"
controllers = ["c30", "kanayama", "super-twisting"]
duration = 0.5
[grid]
"controllers.c30.kx" = [-1.0]
"controllers.kanayama.ky" = [-2.0]
"#,
    );
    let o = run(&s, 1, None);
    let got: Vec<(&str, &str, bool)> = o
        .rows
        .iter()
        .map(|r| {
            let msg = r.message.as_deref().unwrap_or("");
            let own = msg.contains(&format!("controllers.{}.", r.controller.as_str()));
            (r.controller.as_str(), r.status.as_str(), own)
        })
        .collect();
    assert_eq!(
        got,
        [
            ("c30", "invalid", true),
            ("kanayama", "invalid", true),
            ("super-twisting", "ok", false)
        ]
    );
}

#[test]
fn grid_is_the_cartesian_product_and_values_are_applied() {
    let s = spec(
        r#"
name = "grid"
base = "paper"
controllers = ["c30", "kanayama"]
duration = 2.0
[grid]
"initial_pose.x" = [1.01, 1.05]
"controllers.c30.kx" = [2.0, 4.0, 6]
"#,
    );
    assert_eq!(s.n_samples(), 6);
    assert_eq!(s.params, vec!["controllers.c30.kx", "initial_pose.x"]);
    let o = run(&s, 2, None);
    assert_eq!(o.rows.len(), 6 * 2);
    let csv = String::from_utf8(o.runs_csv().unwrap()).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "sample,controller,controllers.c30.kx,initial_pose.x,status,rms_e,max_e,iae,ise,itae,effort,tv_omega_per_s,final_e,rms_lateral,max_lateral,rms_heading,max_heading,saturation_fraction,isj_v,isj_omega,message"
    );
    // The last path varies fastest; integers stay integers.
    let cells: Vec<(String, String)> = lines
        .step_by(2)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[2].to_string(), f[3].to_string())
        })
        .collect();
    let want = [
        ("2.0", "1.01"),
        ("2.0", "1.05"),
        ("4.0", "1.01"),
        ("4.0", "1.05"),
        ("6", "1.01"),
        ("6", "1.05"),
    ];
    assert_eq!(cells, want.map(|(a, b)| (a.to_string(), b.to_string())));
    // Each row's metrics are those of the scenario with the values set by hand.
    for r in &o.rows {
        let mut scn = Scenario::preset("paper").unwrap();
        scn.duration = 2.0;
        scn.controllers.c30.kx = r.params[0].as_f64();
        scn.initial_pose.x = r.params[1].as_f64();
        // x = 1.05 breaks the DNN's initial barrier condition, which c30 and kanayama do not use
        // (the sweep runs them anyway); lift it so that `run` checks the rest.
        scn.controllers.dnn_ism.dnn.delta_bar = 1e9;
        let direct =
            neurotrack::run(&scn, r.controller.kind().unwrap(), Default::default()).unwrap();
        assert_eq!(r.status, direct.status);
        let m = direct.metrics;
        let want = m.values();
        assert_eq!(r.metrics, want, "sample {} {}", r.sample, r.controller);
    }
    // The values matter: x changes every controller's metrics, kx only c30's.
    let rms = |sample: usize, c: &str| {
        o.rows
            .iter()
            .find(|r| r.sample == sample && r.controller.as_str() == c)
            .unwrap()
            .metric("rms_e")
            .unwrap()
    };
    assert_ne!(rms(0, "c30"), rms(1, "c30"));
    assert_ne!(rms(0, "kanayama"), rms(1, "kanayama"));
    assert_ne!(rms(0, "c30"), rms(2, "c30"));
    assert_eq!(rms(0, "kanayama"), rms(2, "kanayama"));
    // The summary's worst case can be re-run alone.
    let w = o.summaries[0].worst.as_ref().unwrap();
    assert_eq!(w.reason, "largest rms_e");
    let mut scn = s.scenario_for(w.sample).unwrap();
    scn.controllers.dnn_ism.dnn.delta_bar = 1e9;
    let again = neurotrack::run(&scn, ControllerKind::C30, Default::default()).unwrap();
    assert_eq!(again.metrics.rms_e, w.rms_e);
    let max = o
        .rows
        .iter()
        .filter(|r| r.controller == ControllerKind::C30)
        .filter_map(|r| r.metric("rms_e"))
        .fold(0.0, f64::max);
    assert_eq!(w.rms_e, Some(max));
}

#[test]
fn scenario_file_relative_to_the_sweep_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("sub")).unwrap();
    std::fs::write(
        dir.path().join("sub/scn.toml"),
        "base = \"paper\"\nduration = 1.5\n[initial_pose]\nx = 1.02\ny = 0.0\ntheta = 1.5\n",
    )
    .unwrap();
    let f = dir.path().join("sweep.toml");
    std::fs::write(
        &f,
        "name = \"f\"\nscenario = \"sub/scn.toml\"\ncontrollers = [\"c30\"]\n[grid]\n\"initial_pose.y\" = [0.0, 0.01]\n",
    )
    .unwrap();
    let s = SweepSpec::from_file(&f).unwrap();
    let scn = s.scenario_for(1).unwrap();
    assert_eq!(
        (scn.duration, scn.initial_pose.x, scn.initial_pose.y),
        (1.5, 1.02, 0.01)
    );
    let out = dir.path().join("out");
    write_outputs(&out, &run(&s, 1, None)).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            ".neurotrack.lock",
            "neurotrack-manifest.json",
            "runs.csv",
            "summary.json",
            "summary.md",
            "sweep.json"
        ]
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let c = &j["per_controller"][0];
    assert_eq!(c["controller"], "c30");
    assert_eq!(c["runs"], 2);
    assert_eq!(c["success_rate"], 1.0);
    assert!(c["metrics"]["rms_e"]["p95"].is_f64());
    let sj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(sj["shard"]["count"], 1);
    assert_eq!(sj["samples_total"], 2);
}

#[test]
fn an_inline_base_scenario_runs_as_the_same_scenario_in_a_file() {
    let scn = "base = \"paper\"\nduration = 0.5\n[initial_pose]\nx = 1.02\ny = 0.0\ntheta = 1.5\n";
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scn.toml"), scn).unwrap();
    let tail = "controllers = [\"c30\"]\n[grid]\n\"initial_pose.y\" = [0.0, 0.01]\n";
    let from_file = SweepSpec::from_toml_str(
        &format!("name = \"f\"\nscenario = \"scn.toml\"\n{tail}"),
        dir.path(),
    )
    .unwrap();
    let inline = spec(&format!(
        "name = \"f\"\n{tail}[base_scenario]\n{}",
        scn.replace("[initial_pose]", "[base_scenario.initial_pose]")
    ));
    let (a, b) = (run(&from_file, 1, None), run(&inline, 1, None));
    assert_eq!(a.rows.len(), 2);
    for (x, y) in a.rows.iter().zip(&b.rows) {
        assert_eq!(
            x.metric("rms_e").map(f64::to_bits),
            y.metric("rms_e").map(f64::to_bits)
        );
    }
    // Exactly one base: a preset and an inline table together are refused.
    let both = format!("name = \"f\"\nbase = \"paper\"\n{tail}[base_scenario]\nbase = \"paper\"\n");
    assert_eq!(config_field(&both), "base/scenario");
}

#[test]
fn bad_sweep_files_are_configuration_errors() {
    let head = "name = \"bad\"\nbase = \"paper\"\ncontrollers = [\"c30\"]\n";
    let grid = "[grid]\n\"initial_pose.x\" = [1.0]\n";
    let mc = "[monte_carlo]\nsamples = 2\n[monte_carlo.params]\n\"initial_pose.x\" = { uniform = [1.0, 1.1] }\n";
    assert_eq!(
        config_field(&format!("{head}{grid}{mc}")),
        "grid/monte_carlo"
    );
    assert_eq!(config_field(head), "grid/monte_carlo");
    assert_eq!(
        config_field(&format!("{head}{}", mc.replace("uniform", "gauss"))),
        "monte_carlo.params.\"initial_pose.x\""
    );
    assert_eq!(
        config_field(&format!("{head}{}", mc.replace("[1.0, 1.1]", "[1.1, 1.0]"))),
        "monte_carlo.params.\"initial_pose.x\""
    );
    assert_eq!(
        config_field(&format!(
            "{head}{}",
            mc.replace("samples = 2", "samples = 0")
        )),
        "monte_carlo.samples"
    );
    assert_eq!(config_field(&format!("{head}[grid]\n")), "grid");
    assert_eq!(
        config_field(&format!("{head}[grid]\n\"initial_pose.x\" = []\n")),
        "grid.\"initial_pose.x\""
    );
    // Array index out of range; unknown key; wrong type.
    assert_eq!(
        config_field(&format!(
            "{head}[grid]\n\"disturbance.d1.sines.1.amp\" = [0.1]\n"
        )),
        "grid.\"disturbance.d1.sines.1.amp\""
    );
    assert_eq!(
        config_field(&format!("{head}[grid]\n\"initial_pose.z\" = [0.1]\n")),
        "grid.\"initial_pose.z\""
    );
    assert_eq!(
        config_field(&format!(
            "{head}[grid]\n\"controllers.dnn_ism.dnn.w_init_seed\" = [1, 2.5]\n"
        )),
        "grid.\"controllers.dnn_ism.dnn.w_init_seed\""
    );
    assert_eq!(
        config_field(&format!(
            "{}{grid}",
            head.replace("[\"c30\"]", "[\"c30\", \"pid\"]")
        )),
        "controllers"
    );
    assert_eq!(
        config_field(&format!("{}{grid}", head.replace("base = \"paper\"\n", ""))),
        "base/scenario"
    );
    // Unknown keys of the sweep file itself.
    assert!(matches!(
        SweepSpec::from_toml_str(&format!("{head}sample = 3\n{grid}"), Path::new(".")),
        Err(Error::Parse { .. })
    ));
    // Shards.
    for bad in ["3/3", "0/0", "1", "a/b", "-1/2"] {
        match parse_shard(bad) {
            Err(Error::Config { field, .. }) => assert_eq!(field, "shard"),
            other => panic!("{bad}: {other:?}"),
        }
    }
    assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
    let s = spec(&format!("{head}{grid}"));
    assert!(run_sweep(&s, &opts(1, Some((3, 3)))).is_err());
    assert!(run_sweep(&s, &opts(0, None)).is_err());
}

#[test]
fn example_sweep_files_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mc = SweepSpec::from_file(&dir.join("paper-mc.toml")).unwrap();
    assert_eq!(mc.n_samples(), 1000);
    assert_eq!(mc.controllers().len(), 5);
    // Every draw keeps Assumption 1: no sample is invalid for all controllers.
    for i in 0..1000 {
        let scn = mc.scenario_for(i).unwrap();
        let mut c30_only = scn.clone();
        c30_only.controllers.dnn_ism.dnn.delta_bar = 1e9;
        c30_only
            .check()
            .unwrap_or_else(|e| panic!("sample {i}: {e}"));
    }
    let grid = SweepSpec::from_file(&dir.join("paper-grid.toml")).unwrap();
    assert_eq!(grid.n_samples(), 9);
}

/// The first samples of `sweeps/paper-mc.toml` (shortened to 2 s): one row per (sample,
/// controller) in order, and every row is what a direct run of that sample's scenario gives
/// (status and all eight metrics), or `invalid` exactly when the direct run is refused.
/// Every controller, 7 samples (a partial last batch of lanes), samples broken for all
/// controllers (Assumption 1) or for dnn-ism only (its initial barrier), initial poses and gains
/// that differ within a batch.
const LANES_MC: &str = r#"
name = "lanes"
base = "paper"
controllers = ["dnn-ism", "dnn-ism-bl", "ism", "c30", "kanayama", "super-twisting", "fosm", "approx-lin"]
duration = 3.0
[monte_carlo]
samples = 7
seed = 5
[monte_carlo.params]
"disturbance.d1.sines.0.amp" = { choice = [0.1, 0.3, 0.5, 0.8] }
"disturbance.d2.sines.0.amp" = { uniform = [0.0, 0.6] }
"initial_pose.x" = { normal = [1.01, 0.01] }
"initial_pose.theta" = { uniform = [1.4, 1.75] }
"controllers.c30.kx" = { uniform = [2.0, 6.0] }
"#;

#[test]
fn lanes_of_four_give_the_rows_of_one_run_at_a_time_bit_for_bit() {
    let s = spec(LANES_MC);
    let with = |lanes, jobs| {
        run_sweep(
            &s,
            &SweepOptions {
                jobs: Some(jobs),
                lanes,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let one = with(LaneWidth::One, 1);
    let statuses: std::collections::BTreeSet<_> = one.rows.iter().map(|r| r.status).collect();
    assert!(
        statuses.contains(&RunStatus::Ok) && statuses.contains(&RunStatus::Invalid),
        "{statuses:?}"
    );
    let csv = one.runs_csv().unwrap();
    for jobs in [1, 2] {
        let four = with(LaneWidth::Four, jobs);
        assert_eq!(four.runs_csv().unwrap(), csv, "lanes 4, jobs {jobs}");
        assert_eq!(four.summary_json(), one.summary_json());
    }
    // A shard's batches hold other samples than the whole sweep's: the same rows still.
    let shard = run_sweep(
        &s,
        &SweepOptions {
            jobs: Some(2),
            shard: Some((1, 2)),
            ..Default::default()
        },
    )
    .unwrap();
    let want: Vec<_> = one.rows.iter().filter(|r| r.sample % 2 == 1).collect();
    assert_eq!(
        format!("{:?}", shard.rows.iter().collect::<Vec<_>>()),
        format!("{want:?}")
    );
}

#[test]
fn a_lane_width_other_than_1_or_4_is_refused() {
    for n in [0, 2, 3, 8] {
        match LaneWidth::from_count(n, "--lanes") {
            Err(Error::Config { field, rule }) => {
                assert_eq!(field, "--lanes");
                assert!(rule.contains("1") && rule.contains("4"), "{rule}");
            }
            other => panic!("{n}: {other:?}"),
        }
    }
    assert_eq!(
        LaneWidth::from_count(4, "--lanes").unwrap(),
        LaneWidth::Four
    );
    assert_eq!(LaneWidth::from_count(1, "--lanes").unwrap().get(), 1);
}

#[test]
fn paper_mc_prefix_matches_direct_runs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/paper-mc.toml");
    let s = SweepSpec::from_file(&path).unwrap();
    let mut f = s.file.clone();
    f.monte_carlo.as_mut().unwrap().samples = 4;
    f.duration = Some(2.0);
    let s = SweepSpec::from_sweep_file(f, path.parent().unwrap()).unwrap();
    let o = run_sweep(&s, &opts(2, None)).unwrap();
    check_rows_against_direct_runs(&s, &o, 4);
}

/// Asserts the rows of `o` are `n` samples x the controllers, in order, each equal to a direct run.
fn check_rows_against_direct_runs(s: &SweepSpec, o: &neurotrack::sweep::SweepOutcome, n: usize) {
    let nc = s.controllers().len();
    assert_eq!(o.rows.len(), n * nc);
    for (k, r) in o.rows.iter().enumerate() {
        assert_eq!(
            (r.sample, r.controller.clone()),
            (k / nc, s.controllers()[k % nc].into())
        );
        let scn = s.scenario_for(r.sample).unwrap();
        let direct = neurotrack::run(
            &scn,
            r.controller.kind().unwrap(),
            neurotrack::RunOptions {
                keep_series: false,
                ..Default::default()
            },
        );
        match direct {
            Ok(d) => {
                assert_eq!(r.status, d.status, "sample {} {}", r.sample, r.controller);
                let m = d.metrics;
                let want = m.values();
                assert_eq!(r.metrics, want, "sample {} {}", r.sample, r.controller);
            }
            Err(e) => assert_eq!(
                r.status,
                RunStatus::Invalid,
                "sample {} {}: direct run refused ({e}) but the sweep says {}",
                r.sample,
                r.controller,
                r.status
            ),
        }
    }
}

/// The full paper-mc sweep, timed, with the checks of [`paper_mc_prefix_matches_direct_runs`] on
/// every row. Run by hand:
/// `NT_SWEEP_SAMPLES=50 NT_SWEEP_OUT=/tmp/paper-mc cargo test --release -p neurotrack --test sweep -- --ignored --nocapture`
/// (`NT_SWEEP_SAMPLES` limits the samples, `NT_SWEEP_JOBS` sets the threads, default 2).
#[test]
#[ignore = "minutes to hours: run by hand"]
fn paper_mc_timing() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/paper-mc.toml");
    let mut s = SweepSpec::from_file(&path).unwrap();
    if let Ok(n) = std::env::var("NT_SWEEP_SAMPLES") {
        let n: usize = n.parse().unwrap();
        let mut f = s.file.clone();
        f.monte_carlo.as_mut().unwrap().samples = n;
        s = SweepSpec::from_sweep_file(f, path.parent().unwrap()).unwrap();
    }
    let jobs = std::env::var("NT_SWEEP_JOBS").map_or(2, |j| j.parse().unwrap());
    let t0 = std::time::Instant::now();
    let o = run_sweep(
        &s,
        &SweepOptions {
            jobs: Some(jobs),
            shard: None,
            ..Default::default()
        },
    )
    .unwrap();
    let dt = t0.elapsed().as_secs_f64();
    eprintln!(
        "{} samples x {} controllers = {} runs in {dt:.1} s with {jobs} jobs ({:.3} s per run per job)",
        s.n_samples(),
        s.controllers().len(),
        o.rows.len(),
        dt * jobs as f64 / o.rows.len() as f64
    );
    for c in &o.summaries {
        eprintln!(
            "{}: success {:?}, statuses {:?}",
            c.controller, c.success_rate, c.statuses
        );
    }
    if let Ok(out) = std::env::var("NT_SWEEP_OUT") {
        write_outputs(Path::new(&out), &o).unwrap();
    }
    check_rows_against_direct_runs(&s, &o, s.n_samples());
}

// A parameter path is capped (components and bytes) before any work: a path of 100,000
// components (a 200 kB sweep file) is refused at once, in a grid and in Monte-Carlo draws, the
// field naming the section and the start of the path, the rule naming the caps.
#[test]
fn deep_parameter_paths_are_refused_before_any_work() {
    use neurotrack::sweep::{MAX_PATH_BYTES, MAX_PATH_COMPONENTS};
    let head = "name = \"deep\"\nbase = \"paper\"\ncontrollers = [\"c30\"]\n";
    let deep = vec!["a"; 100_000].join(".");
    for (section, body) in [
        ("grid", format!("[grid]\n\"{deep}\" = [1.0]\n")),
        (
            "monte_carlo.params",
            format!("[monte_carlo]\nsamples = 2\n[monte_carlo.params]\n\"{deep}\" = {{ uniform = [0.0, 1.0] }}\n"),
        ),
    ] {
        let t0 = std::time::Instant::now();
        match SweepSpec::from_toml_str(&format!("{head}{body}"), Path::new(".")) {
            Err(Error::Config { field, rule }) => {
                assert!(field.starts_with(&format!("{section}.\"a.a.a")), "{field}");
                assert!(field.len() < 100, "{field}");
                assert!(
                    rule.contains(&format!("at most {MAX_PATH_COMPONENTS} components"))
                        && rule.contains("100000 components"),
                    "{rule}"
                );
            }
            other => panic!("{section}: expected a configuration error, got {other:?}"),
        }
        assert!(t0.elapsed().as_secs_f64() < 2.0, "{:?}", t0.elapsed());
    }
    // The byte cap: few components, a long name.
    let long = format!("initial_pose.{}", "x".repeat(MAX_PATH_BYTES));
    let e = SweepSpec::from_toml_str(
        &format!("{head}[grid]\n\"{long}\" = [1.0]\n"),
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains(&format!("{MAX_PATH_BYTES} bytes")), "{e}");
    // At the cap the path is tried on the base scenario as usual (an unknown key here).
    let at_cap = vec!["initial_pose"; MAX_PATH_COMPONENTS].join(".");
    let e = SweepSpec::from_toml_str(
        &format!("{head}[grid]\n\"{at_cap}\" = [1.0]\n"),
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("does not give a scenario"), "{e}");
    // `Scenario::set_paths` (also the Python setter's) refuses before editing the scenario.
    let mut scn = neurotrack::Scenario::preset("paper").unwrap();
    let before = scn.clone();
    let e = scn
        .set_paths([(deep.as_str(), toml::Value::Float(1.0))])
        .unwrap_err()
        .to_string();
    assert!(e.contains("100000 components"), "{e}");
    assert_eq!(scn, before);
}

// Sampled values are finite like configured ones: a distribution whose draws can overflow to inf
// is refused when the sweep is loaded (before this, `uniform = [-1e308, 1e308]` ran, wrote `inf`
// into runs.csv, and merge then refused the sweep's own shards).
#[test]
fn distributions_whose_draws_overflow_are_refused() {
    use neurotrack::sweep::NORMAL_Z_MAX;
    let sweep = |dist: &str| {
        format!(
            "name = \"wide\"\nbase = \"paper\"\ncontrollers = [\"c30\"]\nduration = 0.01\n[monte_carlo]\nsamples = 8\nseed = 3\n[monte_carlo.params]\n\"initial_pose.x\" = {dist}\n"
        )
    };
    let field = "monte_carlo.params.\"initial_pose.x\"";
    for dist in [
        "{ uniform = [-1e308, 1e308] }",
        "{ uniform = [-1.7976931348623157e308, 1e300] }",
        "{ normal = [0.0, 1e308] }",
        "{ normal = [1.79e308, 1e306] }",
    ] {
        match SweepSpec::from_toml_str(&sweep(dist), Path::new(".")) {
            Err(Error::Config { field: f, rule }) => {
                assert_eq!(f, field, "{dist}");
                assert!(rule.contains("overflow"), "{dist}: {rule}");
            }
            other => panic!("{dist}: expected a configuration error, got {other:?}"),
        }
    }
    // Just inside the rules every draw is finite, the rows hold finite parameters and the
    // sweep's own outputs merge.
    let widest_normal_std = f64::MAX / NORMAL_Z_MAX / 2.0;
    for dist in [
        "{ uniform = [-8e307, 8e307] }".to_string(),
        format!("{{ normal = [0.0, {widest_normal_std:e}] }}"),
    ] {
        let s = spec(&sweep(&dist));
        for i in 0..1000 {
            let v = s.sample_params(i)[0].as_f64();
            assert!(v.is_finite(), "{dist}: sample {i} drew {v}");
        }
        let o = run(&s, 1, None);
        assert!(
            o.rows.iter().all(|r| r.params[0].as_f64().is_finite()),
            "{dist}"
        );
        let dir = tempfile::tempdir().unwrap();
        write_outputs(&dir.path().join("s"), &o).unwrap();
        merge(&[dir.path().join("s")], &dir.path().join("m"))
            .unwrap_or_else(|e| panic!("{dist}: {e}"));
    }
}

// A sweep of one gain of every controller on `base = "paper"` (whose file writes out only the
// c30 and dnn_ism sections): the other gains of the section keep their defaults.
#[test]
fn a_sweep_of_one_gain_works_for_every_controller() {
    let defaults = neurotrack::scenario::ControllersCfg::default();
    let paper = Scenario::preset("paper").unwrap();
    for kind in ControllerKind::ALL {
        let (path, value) = match kind {
            ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => {
                ("controllers.dnn_ism.gamma", 0.7)
            }
            ControllerKind::C30 => ("controllers.c30.ky", 3.5),
            ControllerKind::Kanayama => ("controllers.kanayama.kx", 3.5),
            ControllerKind::SuperTwisting => ("controllers.super_twisting.k3", 2.5),
            ControllerKind::Fosm => ("controllers.fosm.eps", 0.5),
            ControllerKind::ApproxLin => ("controllers.approx_lin.gains.scheduled.zeta", 0.8),
            ControllerKind::Rpp => ("controllers.rpp.lookahead_dist", 0.5),
            ControllerKind::Mpc => ("controllers.mpc.period", 0.01),
        };
        let text = format!(
            "name = \"one-gain\"\nbase = \"paper\"\ncontrollers = [\"{kind}\"]\nduration = 0.5\n[grid]\n\"{path}\" = [{value:?}]\n"
        );
        let s = SweepSpec::from_toml_str(&text, Path::new("."))
            .unwrap_or_else(|e| panic!("{kind}: {e}"));
        let o = run(&s, 1, None);
        assert_eq!(o.rows.len(), 1);
        assert!(o.rows[0].status.is_ok(), "{kind}: {:?}", o.rows[0]);
        let c = s.scenario_for(0).unwrap().controllers;
        let mut want = paper.controllers.clone();
        match kind {
            ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => {
                want.dnn_ism.gamma = value
            }
            ControllerKind::C30 => want.c30.ky = value,
            ControllerKind::Kanayama => want.kanayama.kx = value,
            ControllerKind::SuperTwisting => want.super_twisting.k3 = value,
            ControllerKind::Fosm => want.fosm.eps = value,
            ControllerKind::ApproxLin => {
                want.approx_lin.gains = neurotrack_core::controllers::ApproxLinGains::Scheduled {
                    zeta: value,
                    a: 4.0,
                }
            }
            ControllerKind::Rpp => want.rpp.lookahead_dist = value,
            ControllerKind::Mpc => want.mpc.period = value,
        }
        assert_eq!(c, want, "{kind}");
    }
    // The same in a scenario file: one key of a section; another variant of approx_lin's gains
    // replaces the default one.
    let scn = Scenario::from_toml_str(
        "base = \"paper\"\n[controllers.kanayama]\nky = 9.0\n[controllers.approx_lin.gains.constant]\nkx = 1.0\nky = 2.0\nktheta = 3.0\n",
        "t",
    )
    .unwrap();
    assert_eq!(scn.controllers.kanayama.ky, 9.0);
    assert_eq!(scn.controllers.kanayama.kx, defaults.kanayama.kx);
    assert_eq!(scn.controllers.kanayama.ktheta, defaults.kanayama.ktheta);
    assert_eq!(
        scn.controllers.approx_lin.gains,
        neurotrack_core::controllers::ApproxLinGains::Constant {
            kx: 1.0,
            ky: 2.0,
            ktheta: 3.0
        }
    );
    // A misspelt key of a section is still refused, naming it.
    let e = Scenario::from_toml_str("base = \"paper\"\n[controllers.fosm]\nk9 = 1.0\n", "t")
        .unwrap_err()
        .to_string();
    assert!(e.contains("k9"), "{e}");
}

// The not-tracking rule applies to a sweep's runs as to a single run, whether they are stepped
// in lanes or one at a time.
#[test]
fn not_tracking_runs_of_a_sweep_match_single_runs_in_lanes_and_alone() {
    let s = spec(
        r#"
name = "weak"
base = "paper"
controllers = ["kanayama", "c30"]
duration = 20.0
[grid]
"controllers.kanayama.kx" = [0.001, 4.0]
"controllers.kanayama.ky" = [0.001, 16.0]
"controllers.kanayama.ktheta" = [0.001, 8.0]
"#,
    );
    let lanes = run_sweep(&s, &opts(2, None)).unwrap();
    let one = run_sweep(
        &s,
        &SweepOptions {
            lanes: LaneWidth::One,
            ..opts(2, None)
        },
    )
    .unwrap();
    assert_eq!(lanes.runs_csv().unwrap(), one.runs_csv().unwrap());
    let mut seen = std::collections::BTreeSet::new();
    for row in &lanes.rows {
        let scn = s.scenario_for(row.sample).unwrap();
        let direct = neurotrack::run(
            &scn,
            row.controller.kind().unwrap(),
            neurotrack::RunOptions {
                keep_series: false,
                progress: &neurotrack::NoProgress,
            },
        )
        .unwrap();
        assert_eq!(row.status, direct.status, "sample {}", row.sample);
        assert_eq!(row.message, direct.message, "sample {}", row.sample);
        seen.insert(row.status);
    }
    assert!(seen.contains(&RunStatus::NotTracking), "{seen:?}");
    assert!(seen.contains(&RunStatus::Ok), "{seen:?}");
    assert!(lanes.summaries[0].statuses[&RunStatus::NotTracking] > 0);
}

#[test]
fn a_robot_on_the_sweep_is_recorded_and_shards_with_another_robot_do_not_merge() {
    let text = MC.replace(
        r#"controllers = ["dnn-ism", "c30"]"#,
        r#"controllers = ["c30"]"#,
    );
    let on_robot = text.replace(
        "duration = 2.0",
        "duration = 2.0\nrobot = \"turtlebot3-burger\"",
    );
    let s = spec(&on_robot);
    assert_eq!(
        s.base_table.get("robot").and_then(|v| v.as_str()),
        Some("turtlebot3-burger")
    );
    // The paper's lemniscate asks up to 0.47 m/s of a 0.22 m/s robot: saturated, which the
    // robot-less sweep never is.
    let o = run(&s, 1, Some((0, 2)));
    assert!(o
        .rows
        .iter()
        .all(|r| r.metric("saturation_fraction").unwrap() > 0.5));
    let plain = run(&spec(&text), 1, Some((1, 2)));
    assert!(plain
        .rows
        .iter()
        .all(|r| r.metric("saturation_fraction") == Some(0.0)));
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    write_outputs(&a, &o).unwrap();
    write_outputs(&b, &plain).unwrap();
    let e = merge(&[a, b], &dir.path().join("m")).unwrap_err();
    assert!(e.to_string().contains("not the same sweep"), "{e}");
    // An unknown robot is refused naming the field.
    let bad = text.replace(
        "duration = 2.0",
        "duration = 2.0\nrobot = \"no-such-robot\"",
    );
    assert!(config_field(&bad).contains("robot"));
}
