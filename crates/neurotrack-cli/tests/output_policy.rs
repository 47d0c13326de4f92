//! The output-folder policy for every command that writes (`run`, `paper`, `compare`, `sweep`,
//! `merge`): a user's file is refused and kept unless `--force`; a link planted at a final name
//! never redirects a write; a second writer fails at once; an interrupted write (SIGINT) exits
//! 130 and leaves neither temporaries nor a partial set; invalid requests create nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_neurotrack"))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const SWEEP: &str = r#"
name = "policy"
base = "paper"
duration = 0.2
controllers = ["kanayama"]
[monte_carlo]
samples = 4
params = { "initial_pose.x" = { uniform = [1.0, 1.02] } }
"#;

/// A command writing into `out` (the `merge` case first writes two shards under `root`).
struct Case {
    name: &'static str,
    /// A file the command writes.
    written: &'static str,
    args: fn(&Path, &Path) -> Vec<String>,
}

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

fn p(x: &Path) -> String {
    x.display().to_string()
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "run",
            written: "metrics.json",
            args: |_, out| {
                let mut a = s(&["run", "--preset", "paper", "--controller", "c30"]);
                a.extend(s(&["--duration", "0.5", "--out", &p(out)]));
                a
            },
        },
        Case {
            name: "paper",
            written: "metrics.json",
            args: |_, out| s(&["paper", "--duration", "0.5", "--out", &p(out)]),
        },
        Case {
            name: "compare",
            written: "metrics.json",
            args: |_, out| {
                let mut a = s(&[
                    "compare",
                    "--preset",
                    "paper",
                    "--controllers",
                    "c30,kanayama",
                ]);
                a.extend(s(&["--duration", "0.5", "--out", &p(out)]));
                a
            },
        },
        Case {
            name: "sweep",
            written: "runs.csv",
            args: |root, out| {
                let cfg = root.join("policy.toml");
                std::fs::write(&cfg, SWEEP).unwrap();
                s(&["sweep", "--config", &p(&cfg), "--out", &p(out)])
            },
        },
        Case {
            name: "merge",
            written: "runs.csv",
            args: |root, out| {
                let cfg = root.join("policy.toml");
                std::fs::write(&cfg, SWEEP).unwrap();
                let mut a = s(&["merge"]);
                for i in 0..2 {
                    let shard = root.join(format!("shard-{i}"));
                    if !shard.join("sweep.json").exists() {
                        let o = bin()
                            .args(["sweep", "--config", &p(&cfg), "--shard", &format!("{i}/2")])
                            .args(["--out", &p(&shard)])
                            .output()
                            .unwrap();
                        assert!(o.status.success(), "{}", text(&o.stderr));
                    }
                    a.push(p(&shard));
                }
                a.extend(s(&["--out", &p(out)]));
                a
            },
        },
    ]
}

fn run(args: &[String]) -> Output {
    bin().args(args).output().unwrap()
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(".neurotrack-tmp-") || n.ends_with(".tmp"))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn a_users_file_is_refused_and_kept_unless_forced() {
    for c in cases() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join(c.written), "mine\n").unwrap();
        let args = (c.args)(root.path(), &out);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(1), "{}: {}", c.name, text(&o.stderr));
        assert!(text(&o.stderr).contains("--force"), "{}", c.name);
        assert_eq!(
            std::fs::read_to_string(out.join(c.written)).unwrap(),
            "mine\n"
        );
        let mut forced = args.clone();
        forced.push("--force".into());
        let o = run(&forced);
        assert!(
            o.status.success(),
            "{} --force: {}",
            c.name,
            text(&o.stderr)
        );
        assert_ne!(
            std::fs::read_to_string(out.join(c.written)).unwrap(),
            "mine\n"
        );
        neurotrack::output::verify(&out).unwrap();
    }
}

#[cfg(unix)]
#[test]
fn links_planted_in_the_folder_are_never_followed() {
    for c in cases() {
        let root = tempfile::tempdir().unwrap();
        let victim = root.path().join("victim.txt");
        std::fs::write(&victim, "precious\n").unwrap();
        let out = root.path().join("out");
        let args = (c.args)(root.path(), &out);
        // A complete set first, then links at a final name and at old-style temporary names.
        assert!(run(&args).status.success(), "{}", c.name);
        let final_name = out.join(c.written);
        std::fs::remove_file(&final_name).unwrap();
        std::os::unix::fs::symlink(&victim, &final_name).unwrap();
        for pid in 1..50u32 {
            let tmp: PathBuf = out.join(format!(".{}.{pid}.tmp", c.written));
            std::os::unix::fs::symlink(&victim, tmp).unwrap();
        }
        let _ = run(&args);
        assert_eq!(
            std::fs::read_to_string(&victim).unwrap(),
            "precious\n",
            "{}: the victim was written through a link",
            c.name
        );
    }
}

#[cfg(unix)]
#[test]
fn a_second_writer_fails_at_once_while_the_first_holds_the_lock() {
    for c in cases() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let args = (c.args)(root.path(), &out);
        std::fs::create_dir(&out).unwrap();
        // Hold the folder's lock as a first writer would.
        let lock = std::fs::File::create(out.join(neurotrack::output::LOCK_NAME)).unwrap();
        lock.try_lock().unwrap();
        let o = run(&args);
        assert_eq!(o.status.code(), Some(1), "{}: {}", c.name, text(&o.stderr));
        assert!(
            text(&o.stderr).contains("another neurotrack process"),
            "{}: {}",
            c.name,
            text(&o.stderr)
        );
        assert!(!out.join(c.written).exists(), "{}", c.name);
        drop(lock);
    }
}

#[cfg(unix)]
#[test]
fn sigint_exits_130_and_leaves_no_temporaries_and_no_partial_set() {
    // A sweep long enough to be interrupted while working (no series kept: little memory).
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let cfg = root.path().join("long.toml");
    let long = SWEEP
        .replace("samples = 4", "samples = 5000")
        .replace("duration = 0.2", "duration = 60.0");
    std::fs::write(&cfg, long).unwrap();
    let child = bin()
        .args([
            "sweep",
            "--config",
            &p(&cfg),
            "--jobs",
            "1",
            "--out",
            &p(&out),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let pid = child.id().to_string();
    let k = Command::new("kill").args(["-INT", &pid]).status().unwrap();
    assert!(k.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
    assert!(!out.join("runs.csv").exists());
    assert!(!out.join("sweep.json").exists());
}

#[test]
fn invalid_requests_create_nothing() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("paper-out");
    let o = run(&s(&["paper", "--duration", "0.0001", "--out", &p(&out)]));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(!out.exists());
    let out = root.path().join("run-out");
    let o = run(&s(&[
        "run",
        "--preset",
        "paper",
        "--duration",
        "1",
        "--dt",
        "0.6",
        "--out",
        &p(&out),
    ]));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains("0.6") && err.contains("duration = 1"), "{err}");
    assert!(!out.exists());
}

#[test]
fn compare_refuses_a_controller_named_twice() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let o = run(&s(&[
        "compare",
        "--preset",
        "paper",
        "--controllers",
        "c30,c30",
        "--duration",
        "0.5",
        "--out",
        &p(&out),
    ]));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("named twice"));
    assert!(!out.exists());
}

#[test]
fn a_sweep_name_is_never_a_path() {
    let root = tempfile::tempdir().unwrap();
    let cfg = root.path().join("s.toml");
    std::fs::write(&cfg, SWEEP.replace("\"policy\"", "\"../../escaped\"")).unwrap();
    let o = bin()
        .current_dir(root.path())
        .args(["sweep", "--config", &p(&cfg)])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("`name`"));
    assert!(!root.path().join("out").exists());
}

#[test]
fn too_many_runs_per_process_are_refused_with_the_shard_way_out() {
    let root = tempfile::tempdir().unwrap();
    let cfg = root.path().join("s.toml");
    for samples in ["100000000", "9223372036854775807"] {
        std::fs::write(
            &cfg,
            SWEEP.replace("samples = 4", &format!("samples = {samples}")),
        )
        .unwrap();
        let o = bin()
            .current_dir(root.path())
            .args(["sweep", "--config", &p(&cfg)])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
        let err = text(&o.stderr);
        assert!(
            err.contains("10000000") && err.contains("GB") && err.contains("--shard"),
            "{err}"
        );
        assert!(!root.path().join("out").exists());
    }
}

#[test]
fn run_without_out_writes_a_folder_named_after_scenario_controller_and_gain() {
    let root = tempfile::tempdir().unwrap();
    for (extra, folder) in [
        (&[][..], "out/run-paper-c30"),
        (&["--controller", "kanayama"][..], "out/run-paper-kanayama"),
    ] {
        let mut args = vec!["run", "--preset", "paper", "--duration", "0.05"];
        if extra.is_empty() {
            args.extend(["--controller", "c30"]);
        }
        args.extend(extra);
        let o = bin().current_dir(root.path()).args(&args).output().unwrap();
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(
            root.path().join(folder).join("metrics.json").is_file(),
            "{folder}: {}",
            text(&o.stdout)
        );
        assert!(text(&o.stdout).contains(folder), "{}", text(&o.stdout));
    }
}

// Issue 27, item 3: `sweep --jobs 20000` on a 3-run sweep started 16,866 threads. The threads are
// capped (one per run, MAX_JOBS_PER_CPU per CPU) with a note.
#[test]
fn jobs_above_the_runs_are_lowered_with_a_note() {
    let root = tempfile::tempdir().unwrap();
    let cfg = root.path().join("policy.toml");
    std::fs::write(&cfg, SWEEP).unwrap();
    let out = root.path().join("out");
    let o = run(&s(&[
        "sweep",
        "--config",
        &p(&cfg),
        "--jobs",
        "64",
        "--out",
        &p(&out),
    ]));
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains("note: --jobs: 64 worker threads asked for, 4 started"),
        "{err}"
    );
    // Within the bounds: no note.
    let o = run(&s(&[
        "sweep",
        "--config",
        &p(&cfg),
        "--jobs",
        "2",
        "--out",
        &p(&out),
    ]));
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!text(&o.stderr).contains("note:"), "{}", text(&o.stderr));
}

// Issue 27, item 3: SIGTERM stops a sweep whatever --jobs asks for (it ran 673 s at --jobs 20000).
#[cfg(unix)]
#[test]
fn sigterm_stops_a_sweep_at_any_jobs() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let cfg = root.path().join("long.toml");
    let long = SWEEP
        .replace("samples = 4", "samples = 5000")
        .replace("duration = 0.2", "duration = 60.0");
    std::fs::write(&cfg, long).unwrap();
    let mut child = bin()
        .args([
            "sweep",
            "--config",
            &p(&cfg),
            "--jobs",
            "20000",
            "--out",
            &p(&out),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let pid = child.id().to_string();
    let k = Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    assert!(k.success());
    let t = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t.elapsed().as_secs() > 60 {
            let _ = child.kill();
            panic!("the sweep did not stop within 60 s of SIGTERM");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("20000 worker threads asked for"));
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
    assert!(!out.join("runs.csv").exists());
}
