//! The `neurotrack` binary: exit codes, files and the presets listing.

use std::path::Path;

mod common;

use common::{neurotrack, text};

// A short c30 run exits 0 and writes both files: a CSV with 2001 rows (t_0 .. t_2000 at dt = 1e-3)
// and a JSON whose controller/duration match the arguments.
#[test]
fn run_writes_both_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = neurotrack(&[
        "run",
        "--preset",
        "paper",
        "--controller",
        "c30",
        "--duration",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", text(&o.stderr));
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("t,x,y,theta"), "{}", lines[0]);
    assert_eq!(lines.len(), 1 + 2001);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(json["controller"], "c30");
    assert_eq!(json["duration_s"].as_f64(), Some(2.0));
    assert_eq!(json["status"], "ok");
    assert!(text(&o.stdout).contains("status ok"));
}

// An unknown controller is a configuration error: exit code 2, and stderr lists the known names.
#[test]
fn unknown_controller_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = neurotrack(&[
        "run",
        "--preset",
        "paper",
        "--controller",
        "nope",
        "--duration",
        "1",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    for name in [
        "dnn-ism",
        "dnn-ism-bl",
        "ism",
        "c30",
        "kanayama",
        "super-twisting",
    ] {
        assert!(err.contains(name), "stderr lacks {name}: {err}");
    }
    assert!(!dir.path().join("metrics.json").exists());
}

// A config file with an unknown key is refused with exit code 2 and the key named.
#[test]
fn config_with_unknown_key_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "base = \"paper\"\nnot_a_key = 3\n").unwrap();
    let o = neurotrack(&[
        "run",
        "--config",
        bad.to_str().unwrap(),
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("not_a_key"), "{}", text(&o.stderr));
}

// A missing config file is an I/O error: exit code 1.
#[test]
fn missing_config_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let o = neurotrack(&[
        "run",
        "--config",
        dir.path().join("none.toml").to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
}

// A run that stops early (as-printed reading crosses the barrier) exits 4 but still writes files.
#[test]
fn barrier_violation_exits_4_with_files() {
    let dir = tempfile::tempdir().unwrap();
    let o = neurotrack(&[
        "run",
        "--preset",
        "paper-as-printed",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(4), "{}", text(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("metrics.json")).unwrap())
            .unwrap();
    assert_eq!(json["status"], "barrier_violated");
    assert!(dir.path().join("timeseries.csv").exists());
}

// `presets` lists both embedded presets (and the controllers).
#[test]
fn presets_lists_paper_presets() {
    let o = neurotrack(&["presets"]);
    assert_eq!(o.status.code(), Some(0));
    let s = text(&o.stdout);
    let names: Vec<&str> = s
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(
        names.contains(&"paper") && names.contains(&"paper-as-printed"),
        "{s}"
    );
    assert!(names.contains(&"c30") && names.contains(&"dnn-ism"), "{s}");
}

// `presets --show paper` prints a complete TOML scenario: it parses, and runs with --config.
#[test]
fn presets_show_round_trips_through_run() {
    let o = neurotrack(&["presets", "--show", "paper"]);
    assert_eq!(o.status.code(), Some(0));
    let toml_text = text(&o.stdout);
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("paper.toml");
    std::fs::write(&f, &toml_text).unwrap();
    let out = dir.path().join("out");
    let o = neurotrack(&[
        "run",
        "--config",
        f.to_str().unwrap(),
        "--duration",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(json["preset"], "paper");
    assert_eq!(json["controller"], "dnn-ism");
    check_rows(&out.join("timeseries.csv"), 1001);
    // An unknown preset to --show is exit 2.
    assert_eq!(
        neurotrack(&["presets", "--show", "nope"]).status.code(),
        Some(2)
    );
}

fn check_rows(p: &Path, n: usize) {
    let csv = std::fs::read_to_string(p).unwrap();
    assert_eq!(csv.lines().count(), n + 1);
}

// Command-line overrides that break a rule are refused like config values (dt > duration: exit 2).
#[test]
fn bad_override_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = neurotrack(&[
        "run",
        "--preset",
        "paper",
        "--controller",
        "c30",
        "--duration",
        "0.5",
        "--dt",
        "1",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("dt"));
}
