//! Output files of a run (timeseries.csv, metrics.json), also for runs that stop early.

use neurotrack::output::{write_run, CSV_HEADER};
use neurotrack::RunOptions;
use neurotrack::RunStatus;
use neurotrack::{RunResult, Scenario};
use std::path::Path;

fn opts() -> RunOptions<'static> {
    RunOptions {
        keep_series: true,
        ..Default::default()
    }
}

/// Read back both files: the CSV rows (checked against the header) and the JSON object.
fn read_back(dir: &Path) -> (Vec<csv::StringRecord>, serde_json::Value) {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        !names.iter().any(|n| n.ends_with(".tmp")),
        "temporary files left: {names:?}"
    );
    let mut sorted = names.clone();
    sorted.sort();
    // The set, its manifest (written last) and the folder's lock.
    assert_eq!(
        sorted,
        vec![
            ".neurotrack.lock",
            "metrics.json",
            "neurotrack-manifest.json",
            "timeseries.csv"
        ]
    );
    neurotrack::output::verify(dir).unwrap();
    let mut rd = csv::Reader::from_path(dir.join("timeseries.csv")).unwrap();
    let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, CSV_HEADER);
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    for r in &rows {
        assert_eq!(r.len(), CSV_HEADER.len());
        // Every cell is a number (NaN allowed for inapplicable diagnostics).
        for cell in r.iter() {
            cell.parse::<f64>()
                .unwrap_or_else(|_| panic!("not a number: {cell:?}"));
        }
    }
    let text = std::fs::read_to_string(dir.join("metrics.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    (rows, json)
}

fn run(scn: &Scenario, controller: &str) -> RunResult {
    neurotrack::run(scn, controller.parse().unwrap(), opts()).unwrap()
}

// A barrier crossing mid-run (robot starts on the reference, Delta(0) = 0, and Delta^+ = 5 is
// below the identification error reached later) stops with barrier_violated at t = violated_at,
// and the files still hold every sample up to the stop.
#[test]
fn barrier_crossing_mid_run_writes_complete_outputs() {
    let text = "base = \"paper\"\n[initial_pose]\nx = 1.0\ny = 0.0\ntheta = 1.5707963267948966\n[controllers.dnn_ism.dnn]\ndelta_bar = 5.0\n";
    let scn = Scenario::from_toml_str(text, "crossing").unwrap();
    let r = run(&scn, "dnn-ism");
    assert_eq!(r.status, RunStatus::BarrierViolated, "{:?}", r.message);
    let b = r.barrier.unwrap();
    assert_eq!(b.initial, 0.0, "Delta(0) = 0 on the reference");
    let t_stop = b.violated_at.expect("violated_at");
    assert!(t_stop > 1.0 && t_stop < scn.duration, "mid-run: {t_stop}");
    assert!((r.simulated_s - t_stop).abs() < 1e-12);
    assert!(r.message.as_deref().unwrap_or("").contains("barrier"));
    assert!(r.last_state.is_some());
    assert!(r.series.iter().all(|row| row.barrier < 5.0));
    // Samples at t_0 .. t_k where t_k = t_stop (the stop is detected inside the step after t_k or at t_k+1).
    let n = r.series.len();
    assert!((r.series[n - 1].t - t_stop).abs() <= scn.dt + 1e-9);
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), &r).unwrap();
    let (rows, json) = read_back(dir.path());
    assert_eq!(rows.len(), n);
    let last_t: f64 = rows[n - 1][0].parse().unwrap();
    assert_eq!(last_t, r.series[n - 1].t);
    assert_eq!(json["status"], "barrier_violated");
    assert_eq!(json["barrier"]["violated_at"].as_f64().unwrap(), t_stop);
    assert_eq!(json["simulated_s"].as_f64().unwrap(), t_stop);
}

// write_run leaves no temporary files, the CSV has N + 1 rows for N steps (t_0 .. t_N), and
// metrics.json has every documented key (with the DNN reports for dnn-ism only).
#[test]
fn write_run_is_atomic_and_complete() {
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = 3.0;
    scn.window_start = 1.0;
    for controller in ["dnn-ism", "c30"] {
        let r = run(&scn, controller);
        assert_eq!(r.status, RunStatus::Ok);
        let dir = tempfile::tempdir().unwrap();
        write_run(dir.path(), &r).unwrap();
        // Writing twice replaces the files, still without leftovers.
        write_run(dir.path(), &r).unwrap();
        let (rows, json) = read_back(dir.path());
        assert_eq!(rows.len(), 3000 + 1);
        let t: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
        assert_eq!(t[0], 0.0);
        assert!((t[3000] - 3.0).abs() < 1e-9);
        assert!(t.windows(2).all(|w| (w[1] - w[0] - 1e-3).abs() < 1e-9));
        let obj = json.as_object().unwrap();
        for key in [
            "preset",
            "controller",
            "duration_s",
            "dt",
            "window",
            "status",
            "rms_e",
            "max_e",
            "iae",
            "ise",
            "itae",
            "effort",
            "tv_omega_per_s",
            "final_e",
        ] {
            assert!(obj.contains_key(key), "{controller}: missing {key}");
        }
        assert_eq!(json["preset"], "paper");
        assert_eq!(json["controller"], controller);
        assert_eq!(json["duration_s"].as_f64(), Some(3.0));
        assert_eq!(json["dt"].as_f64(), Some(1e-3));
        assert_eq!(json["window"], serde_json::json!([1.0, 3.0]));
        assert_eq!(json["status"], "ok");
        // metrics.json's final_e is |e| of the last CSV row.
        let last = &rows[3000];
        let e: Vec<f64> = (7..10).map(|i| last[i].parse().unwrap()).collect();
        let norm = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        assert!((json["final_e"].as_f64().unwrap() - norm).abs() <= 1e-12 * (1.0 + norm));
        if controller == "dnn-ism" {
            for (k, subs) in [
                ("barrier", &["initial", "max", "bound", "violated_at"][..]),
                ("identification", &["window", "rms_delta", "rms_e"][..]),
                ("sigmoid", &["min_abs_denominator", "sign_changes"][..]),
            ] {
                let o = obj
                    .get(k)
                    .and_then(|v| v.as_object())
                    .unwrap_or_else(|| panic!("missing {k}"));
                for s in subs {
                    assert!(o.contains_key(*s), "missing {k}.{s}");
                }
            }
            assert!(json["barrier"]["violated_at"].is_null());
            assert_eq!(json["barrier"]["bound"].as_f64(), Some(15.0));
        } else {
            for k in ["barrier", "identification", "sigmoid"] {
                assert!(!obj.contains_key(k), "c30 must not report {k}");
            }
        }
    }
}

// A failed write (the target path is an existing directory) reports an Io error and leaves no temp file.
#[test]
fn failed_write_leaves_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("timeseries.csv")).unwrap();
    std::fs::write(dir.path().join("timeseries.csv").join("x"), b"keep").unwrap();
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = 0.1;
    let r = run(&scn, "c30");
    let err = write_run(dir.path(), &r).unwrap_err();
    assert!(matches!(err, neurotrack::Error::Io { .. }), "{err:?}");
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!left.iter().any(|n| n.ends_with(".tmp")), "{left:?}");
}
