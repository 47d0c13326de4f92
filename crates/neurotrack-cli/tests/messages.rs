//! The binary's messages: stdout that is what it says it is, and errors that reach the rule.

mod common;

use common::{neurotrack, text};

// `design --json` prints one JSON object on stdout and nothing else (notes go to stderr).
#[test]
fn design_json_stdout_is_clean_json() {
    let o = neurotrack(&["design", "--preset", "paper", "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}):\n{}", text(&o.stdout)));
    assert_eq!(v["scenario"], "paper");
    assert!(v.pointer("/theorem2/K").is_some());
    // The paper preset's sigmoids have poles: its note is on stderr.
    assert!(text(&o.stderr).contains("note:"), "{}", text(&o.stderr));
    assert!(!text(&o.stdout).contains("note:"));
}

// Without `--json` the design is text: feasibility, P and K, the verdicts on the paper's P and K.
#[test]
fn design_text_names_p_and_k() {
    let o = neurotrack(&["design", "--preset", "paper"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        serde_json::from_str::<serde_json::Value>(&out).is_err(),
        "{out}"
    );
    for want in [
        "Inequality (15), P: solved",
        "P =",
        "Theorem 2, K: solved",
        "K (u0 = K e) =",
        "the paper's P = 280 I:",
        "the paper's K with u0 = +K e",
        "ms",
    ] {
        assert!(out.contains(want), "missing `{want}` in:\n{out}");
    }
    // 4 significant digits: K[0][2] = -99.975... is printed as -99.98.
    assert!(out.contains("-99.98"), "{out}");
    assert!(!out.contains("note:"), "{out}");
}

// A negative horizon or step reaches the scenario's own rule, not clap's "unexpected argument".
#[test]
fn negative_numbers_reach_the_rule() {
    for args in [
        &["run", "--preset", "paper", "--duration", "-5"][..],
        &["run", "--preset", "paper", "--dt", "-1"][..],
        &["compare", "--preset", "paper", "--duration", "-5"][..],
    ] {
        let o = neurotrack(args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("must be > 0") || err.contains("positive"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper-out");
    let o = neurotrack(&["paper", "--duration", "-5", "--out", out.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("must be > 0") || err.contains("positive"),
        "{err}"
    );
    // Validated before anything is created.
    assert!(!out.exists(), "{err}");
}

// `--design autp` is a configuration error that names both readings and suggests `auto`.
#[test]
fn design_typo_suggests_auto() {
    let o = neurotrack(&["run", "--preset", "paper", "--design", "autp"]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("neither `auto` nor an existing"), "{err}");
    assert!(err.contains("did you mean `auto`?"), "{err}");
}

// A preset typo gets the closest name.
#[test]
fn preset_typo_suggests_the_name() {
    let o = neurotrack(&["design", "--preset", "papr"]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("did you mean `paper`?"), "{err}");
}

// `presets --show` documents each field and still parses back to the preset.
#[test]
fn presets_show_is_documented_and_parses_back() {
    for name in ["paper", "slip", "noisy", "waypoints"] {
        let o = neurotrack(&["presets", "--show", name]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let out = text(&o.stdout);
        let back = neurotrack::scenario::Scenario::from_toml_str(&out, name).unwrap();
        assert_eq!(back, neurotrack::scenario::Scenario::preset(name).unwrap());
        assert!(out.contains("# freq: angular frequency, rad/s"), "{out}");
        assert!(
            out.contains("# dt: integration step and control period, s; > 0"),
            "{out}"
        );
    }
}

// The singular-sigmoid warning of a dnn-ism run is one short line on stderr; metrics.json keeps
// the full text.
#[test]
fn sigmoid_warning_is_short_and_detailed_in_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = neurotrack(&[
        "run",
        "--preset",
        "paper",
        "--duration",
        "0.01",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(warnings[0].len() <= 140, "{}", warnings[0]);
    assert!(warnings[0].contains("metrics.json"), "{}", warnings[0]);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let full = m["warnings"][0].as_str().unwrap();
    assert!(
        full.starts_with("controllers.dnn_ism.dnn.sigma: singular sigmoids"),
        "{full}"
    );
    assert!(full.contains("has a pole at"), "{full}");
}
