//! The golden traces through the CLI: `neurotrack run` of each case writes a timeseries.csv
//! whose columns `t, x, y, theta, theta_d, v, omega` have the committed digest (the CSV's floats
//! parse back to the same bits).

use std::process::Command;

#[test]
fn the_cli_reproduces_the_golden_runs() {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../neurotrack/tests/golden/traces.json"
    );
    let want: neurotrack::golden::GoldenFile =
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (i, t) in want.traces.iter().enumerate() {
        let out = dir.path().join(format!("t{i}"));
        let done = Command::new(env!("CARGO_BIN_EXE_neurotrack"))
            .args(["run", "--preset", &t.scenario, "--controller"])
            .arg(t.controller.as_str())
            .arg("--duration")
            .arg(format!("{:?}", t.steps as f64 * t.dt))
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            done.status.success(),
            "{}",
            String::from_utf8_lossy(&done.stderr)
        );
        let mut rd = csv::Reader::from_path(out.join("timeseries.csv")).unwrap();
        let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
        let cols: Vec<usize> = want
            .series_columns
            .iter()
            .map(|c| header.iter().position(|h| h == c).unwrap())
            .collect();
        let rows: Vec<[f64; 7]> = rd
            .records()
            .map(|r| {
                let r = r.unwrap();
                std::array::from_fn(|j| r[cols[j]].parse::<f64>().unwrap())
            })
            .collect();
        let (digest, samples) = neurotrack::golden::digest_rows(&rows);
        let what = format!("{} / {}", t.scenario, t.controller);
        assert_eq!(samples, t.series_samples, "{what}");
        assert_eq!(digest, t.series_digest, "{what}");
    }
}
