//! `neurotrack design` and `run --design` from the command line.

use std::process::Command;

fn neurotrack() -> Command {
    Command::new(env!("CARGO_BIN_EXE_neurotrack"))
}

fn write(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

// The paper preset gives P and K with the contract's JSON keys; the certificates say P > 0, the
// residuals of (15) and Omega are negative semidefinite, P is symmetric and A + B K is Hurwitz.
#[test]
fn design_json_has_certified_p_and_k() {
    let out = neurotrack()
        .args(["design", "--preset", "paper", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "solved");
    for k in ["status", "P", "min_eig_P", "max_eig_residual", "solve_ms"] {
        assert!(v["riccati"].get(k).is_some(), "riccati.{k}");
    }
    for k in ["status", "K", "P2", "mu", "max_eig_residual", "solve_ms"] {
        assert!(v["theorem2"].get(k).is_some(), "theorem2.{k}");
    }
    assert!(v["riccati"]["min_eig_P"].as_f64().unwrap() > 0.0);
    assert!(v["riccati"]["max_eig_residual"].as_f64().unwrap() <= 0.0);
    assert!(v["theorem2"]["max_eig_residual"].as_f64().unwrap() <= 0.0);
    assert!(v["theorem2"]["closed_loop_max_re"].as_f64().unwrap() < 0.0);
    // P is symmetric.
    let p = &v["riccati"]["P"];
    for i in 0..3 {
        for j in 0..3 {
            let (a, b) = (p[i][j].as_f64().unwrap(), p[j][i].as_f64().unwrap());
            assert!((a - b).abs() <= 1e-12 * a.abs().max(1e-300), "P[{i}][{j}]");
        }
    }
}

// A deliberately infeasible design (Qe too large for the sliding-surface polytope) exits 3 with
// "infeasible" in the message; a non-Hurwitz A0 is a configuration error (exit 2).
#[test]
fn infeasible_design_exits_3_and_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(
        dir.path(),
        "inf.toml",
        "base = \"paper\"\n[design]\nqe = 10.0\n",
    );
    let out = neurotrack()
        .args(["design", "--json", "--config"])
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("infeasible"));
    let f = write(
        dir.path(),
        "a0.toml",
        "base = \"paper\"\n[controllers.dnn_ism.dnn]\na0 = [[1.0, 0.0, 0.0], [0.0, -10.0, 0.0], [0.0, 0.0, -10.0]]\n",
    );
    let out = neurotrack()
        .args(["design", "--config"])
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Hurwitz"));
}

// design -> simulate in two commands: the design JSON file feeds `run --design FILE`.
#[test]
fn design_file_feeds_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = neurotrack()
        .args(["design", "--preset", "paper", "--json"])
        .output()
        .unwrap();
    let f = write(
        dir.path(),
        "design.json",
        &String::from_utf8_lossy(&out.stdout),
    );
    let o = dir.path().join("run");
    let st = neurotrack()
        .args(["run", "--preset", "paper", "--duration", "5", "--design"])
        .arg(&f)
        .arg("--out")
        .arg(&o)
        .status()
        .unwrap();
    assert!(st.success());
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["status"], "ok");
}
