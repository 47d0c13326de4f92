//! Bounded resources: checked counts and the cap on the runs per process, size caps on input
//! files, counts read from files checked against their contents.

use neurotrack::sweep::SweepSpec;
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

const SWEEP: &str = r#"
name = "res"
base = "paper"
duration = 0.2
controllers = ["kanayama", "c30"]
[monte_carlo]
samples = 4
params = { "initial_pose.x" = { uniform = [1.0, 1.02] } }
"#;

fn spec(samples: &str) -> neurotrack::Result<SweepSpec> {
    SweepSpec::from_toml_str(
        &SWEEP.replace("samples = 4", &format!("samples = {samples}")),
        Path::new("."),
    )
}

// 2^63 - 1 samples (a capacity overflow before) and 1e8 samples (55 GB) are refused with the cap,
// the memory estimate and the --shard way out; sharded, 1e8 samples fit.
#[test]
fn too_many_runs_are_refused_per_process_not_per_study() {
    for n in ["9223372036854775807", "100000000"] {
        let e = spec(n)
            .and_then(|s| s.check_runs((0, 1)).map(|_| ()))
            .unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("10000000") && msg.contains("GB") && msg.contains("--shard"),
            "{msg}"
        );
    }
    let s = spec("100000000").unwrap();
    assert!(s.check_runs((0, 100)).is_ok());
    // Above a million runs: a warning with the estimate.
    let w = spec("1000000")
        .unwrap()
        .check_runs((0, 1))
        .unwrap()
        .unwrap();
    assert_eq!(w.runs, 2_000_000);
}

#[test]
fn a_sweep_name_is_never_a_path() {
    // TOML string literals: a relative escape, an absolute path, an ANSI escape, `..`.
    for name in [
        r#""../../escaped""#,
        r#""/tmp/abs""#,
        r#""a\u001b[31m""#,
        r#""..""#,
    ] {
        let text = SWEEP.replace("\"res\"", name);
        let e = SweepSpec::from_toml_str(&text, Path::new(".")).unwrap_err();
        assert!(e.to_string().contains("`name`"), "{name}: {e}");
    }
}

// An input file larger than its cap is refused before parsing, naming the limit.
#[test]
fn oversized_input_files_are_refused_before_parsing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big.toml");
    let mut text = String::from("base = \"paper\"\n");
    while text.len() <= neurotrack::limits::MAX_CONFIG_BYTES as usize {
        text += "# padding padding padding padding padding padding padding padding\n";
    }
    std::fs::write(&p, &text).unwrap();
    let e = neurotrack::scenario::Scenario::from_file(&p).unwrap_err();
    assert!(
        e.to_string()
            .contains(&neurotrack::limits::MAX_CONFIG_BYTES.to_string()),
        "{e}"
    );
    let q = dir.path().join("big-sweep.toml");
    std::fs::write(&q, format!("{SWEEP}{text}")).unwrap();
    assert!(SweepSpec::from_file(&q).is_err());
}

// merge: counts claimed by sweep.json (a huge shard count, a samples_total that overflows) are
// errors naming the file, never a panic or an allocation from the count.
#[test]
fn merge_checks_claimed_counts_against_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let s = spec("4").unwrap();
    let shard = dir.path().join("s0");
    let outcome = neurotrack::sweep::run_sweep(
        &s,
        &neurotrack::sweep::SweepOptions {
            jobs: Some(1),
            shard: None,
            progress: &neurotrack::NoProgress,
            ..Default::default()
        },
    )
    .unwrap();
    neurotrack::sweep::write_outputs(&shard, &outcome).unwrap();
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(shard.join("sweep.json")).unwrap()).unwrap();
    let cases = [
        (
            "/shard/count",
            serde_json::json!(1_000_000_000_000_000_000u64),
        ),
        (
            "/samples_total",
            serde_json::json!(9_223_372_036_854_775_808u64),
        ),
        ("/runs", serde_json::json!(1_000_000_000_000u64)),
    ];
    for (ptr, v) in cases {
        let bad = dir.path().join(format!("bad{}", ptr.replace('/', "_")));
        let mut j = json.clone();
        *j.pointer_mut(ptr).unwrap() = v;
        write_shard(
            &bad,
            &[
                ("runs.csv", &std::fs::read(shard.join("runs.csv")).unwrap()),
                ("sweep.json", &serde_json::to_vec(&j).unwrap()),
            ],
        );
        let out = dir.path().join(format!("out{}", ptr.replace('/', "_")));
        let r =
            std::panic::catch_unwind(|| neurotrack::sweep::merge(std::slice::from_ref(&bad), &out));
        let e = r.expect("no panic").unwrap_err();
        assert!(
            e.to_string().contains("sweep.json") || e.to_string().contains("runs.csv"),
            "{ptr}: {e}"
        );
        assert!(!out.exists(), "{ptr}");
    }
}

// compare holds every controller's series at once: their total is capped, refused at once (before
// any simulation or folder) with the total, the estimate and the cap.
#[test]
fn compare_bounds_the_total_of_its_series() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let mut scn = neurotrack::Scenario::preset("paper").unwrap();
    scn.duration = 10000.0;
    let t = std::time::Instant::now();
    let e = neurotrack::compare(&scn, &neurotrack::default_controllers(), &out, false).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, neurotrack::Error::Config { .. })
            && msg.contains(&neurotrack::limits::MAX_SERIES_ROWS_TOTAL.to_string())
            && msg.contains("GB"),
        "{msg}"
    );
    assert!(t.elapsed().as_secs() < 5);
    assert!(!out.exists());
    // One run of that length alone is within the per-run cap.
    assert!(neurotrack::limits::check_series_total(1, 10_000_001).is_ok());
}
