//! Output sets stay whole and owned: a commit killed half-way is never merged, a huge runs.csv is
//! refused with a message (no abort), a user's JSON file and another command's folder are not
//! replaced without --force, files follow the umask, and an interrupt while `run` streams its
//! CSV exits 130.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_neurotrack"))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn p(x: &Path) -> String {
    x.display().to_string()
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{:?}: {}", o.status, text(&o.stderr));
}

/// A small Monte-Carlo sweep; `seed` makes two sweeps of the same shape but other rows.
fn sweep_toml(seed: u64) -> String {
    format!(
        r#"
name = "integrity"
base = "paper"
duration = 0.2
controllers = ["kanayama", "c30"]
[monte_carlo]
samples = 6
seed = {seed}
params = {{ "initial_pose.x" = {{ uniform = [1.0, 1.02] }} }}
"#
    )
}

fn write_sweep(root: &Path, seed: u64) -> PathBuf {
    let cfg = root.join(format!("sweep-{seed}.toml"));
    std::fs::write(&cfg, sweep_toml(seed)).unwrap();
    cfg
}

fn shard(cfg: &Path, i: usize, out: &Path) {
    ok(&run(&[
        "sweep",
        "--config",
        &p(cfg),
        "--shard",
        &format!("{i}/3"),
        "--out",
        &p(out),
    ]));
}

/// The commit's renames, in its order, for a sweep's set replacing another: the old manifest
/// moved aside, then per file (runs.csv, summary.json, summary.md, sweep.json) the old file
/// aside and the new one put, then the new manifest put.
const SET: [&str; 4] = ["runs.csv", "summary.json", "summary.md", "sweep.json"];
const MANIFEST: &str = "neurotrack-manifest.json";

/// `old` as a commit of `new` over it leaves it when the process is killed (no destructor runs)
/// after `k` of the commit's renames: files moved aside sit under temporary names.
fn killed_after(old: &Path, new: &Path, k: usize, into: &Path) {
    std::fs::create_dir(into).unwrap();
    for e in std::fs::read_dir(old).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), into.join(e.file_name())).unwrap();
    }
    let mut steps: Vec<(bool, &str)> = vec![(false, MANIFEST)];
    for f in SET {
        steps.push((false, f));
        steps.push((true, f));
    }
    steps.push((true, MANIFEST));
    for (n, (put, name)) in steps.into_iter().take(k).enumerate() {
        if put {
            std::fs::copy(new.join(name), into.join(name)).unwrap();
        } else {
            let aside = into.join(format!(".neurotrack-tmp-killed{n}"));
            std::fs::rename(into.join(name), aside).unwrap();
        }
    }
}

// Issue 27, item 7: `strace -e inject=rename:signal=KILL:when=4` on a sweep over an old shard left
// a folder mixing two sets, and `merge s0 s1 s2` exited 0 with rows of another sweep. Simulated
// here at every point of the commit (each prefix of its renames, as a SIGKILL leaves it); merge
// must refuse every one, naming the shard.
#[test]
fn merge_refuses_a_shard_whose_commit_was_killed_half_way() {
    let root = tempfile::tempdir().unwrap();
    let a = write_sweep(root.path(), 1);
    let b = write_sweep(root.path(), 2);
    let s: Vec<PathBuf> = (0..3).map(|i| root.path().join(format!("s{i}"))).collect();
    for (i, d) in s.iter().enumerate() {
        shard(&a, i, d);
    }
    let new = root.path().join("b0");
    shard(&b, 0, &new);
    // The complete set merges.
    ok(&run(&[
        "merge",
        &p(&s[0]),
        &p(&s[1]),
        &p(&s[2]),
        "--out",
        &p(&root.path().join("m")),
    ]));
    for k in 1..=10 {
        let mixed = root.path().join(format!("killed-{k}"));
        killed_after(&s[0], &new, k, &mixed);
        let out = root.path().join(format!("m-{k}"));
        let o = run(&["merge", &p(&mixed), &p(&s[1]), &p(&s[2]), "--out", &p(&out)]);
        assert_eq!(
            o.status.code(),
            Some(if k == 10 { 2 } else { 1 }),
            "killed after {k} renames: {}",
            text(&o.stderr)
        );
        let err = text(&o.stderr);
        assert!(err.contains(&format!("killed-{k}")), "{k}: {err}");
        if k < 10 {
            assert!(err.contains("not a complete sweep output"), "{k}: {err}");
        }
        assert!(!out.join("runs.csv").exists(), "{k}");
    }
}

// The same with a real SIGKILL, where strace can inject one (skipped, saying so, without strace or
// without the right to trace).
#[cfg(target_os = "linux")]
#[test]
fn merge_refuses_a_shard_killed_by_sigkill_inside_its_commit() {
    use std::os::unix::process::ExitStatusExt;
    if Command::new("strace").arg("-V").output().is_err() {
        eprintln!("skipped: no strace");
        return;
    }
    let root = tempfile::tempdir().unwrap();
    let a = write_sweep(root.path(), 1);
    let b = write_sweep(root.path(), 2);
    let s: Vec<PathBuf> = (0..3).map(|i| root.path().join(format!("s{i}"))).collect();
    for (i, d) in s.iter().enumerate() {
        shard(&a, i, d);
    }
    for when in [2, 4, 7] {
        let target = root.path().join(format!("k{when}"));
        shard(&a, 0, &target);
        let o = Command::new("strace")
            .args(["-f", "-qq", "-o", "/dev/null", "-e"])
            .arg(format!(
                "inject=rename,renameat,renameat2:signal=KILL:when={when}"
            ))
            .arg(env!("CARGO_BIN_EXE_neurotrack"))
            .args(["sweep", "--config", &p(&b), "--shard", "0/3", "--out"])
            .arg(&target)
            .output()
            .unwrap();
        if o.status.signal() != Some(9) {
            eprintln!(
                "skipped: strace could not kill at rename {when} ({:?}: {})",
                o.status,
                text(&o.stderr)
            );
            return;
        }
        let out = root.path().join(format!("m{when}"));
        let o = run(&[
            "merge",
            &p(&target),
            &p(&s[1]),
            &p(&s[2]),
            "--out",
            &p(&out),
        ]);
        assert_eq!(o.status.code(), Some(1), "{when}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains("not a complete sweep output"),
            "{when}: {}",
            text(&o.stderr)
        );
        // The next writer of the folder makes it whole again.
        shard(&b, 0, &target);
        neurotrack::output::verify(&target).unwrap();
    }
}

// Issue 27, item 4: `truncate -s 3G s/runs.csv; ulimit -v 2000000; neurotrack merge s` aborted
// (SIGABRT) reserving the whole file. Here a 512 MiB runs.csv of NUL bytes, with a manifest that
// verifies, under a 400 MB address-space limit: a clear refusal, exit 1.
#[cfg(target_os = "linux")]
#[test]
fn merge_of_a_huge_runs_csv_is_refused_not_aborted() {
    use neurotrack::output::{Command as Out, OutputDir};
    use std::io::Write;
    use std::os::unix::process::ExitStatusExt;
    let root = tempfile::tempdir().unwrap();
    let cfg = write_sweep(root.path(), 1);
    let d = root.path().join("whole");
    ok(&run(&["sweep", "--config", &p(&cfg), "--out", &p(&d)]));
    {
        let dir = OutputDir::prepare(&d, Out::Sweep, false).unwrap();
        let mut set = dir.set();
        let mut f = set.stream("runs.csv").unwrap();
        let zeros = vec![0u8; 1 << 20];
        for _ in 0..512 {
            f.write_all(&zeros).unwrap();
        }
        set.add(f).unwrap();
        for name in ["summary.json", "summary.md", "sweep.json"] {
            set.write(name, &std::fs::read(d.join(name)).unwrap())
                .unwrap();
        }
        set.commit().unwrap();
    }
    let out = root.path().join("merged");
    let o = Command::new("bash")
        .arg("-c")
        .arg("ulimit -v 400000 && exec \"$0\" merge \"$1\" --out \"$2\"")
        .arg(env!("CARGO_BIN_EXE_neurotrack"))
        .arg(&d)
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.signal(),
        None,
        "{:?}: {}",
        o.status,
        text(&o.stderr)
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains("runs.csv") && err.contains("longer than 1048576 bytes"),
        "{err}"
    );
    assert!(!out.join("runs.csv").exists());
}

// Issue 27, item 8: `echo '{"name": "mine"}' > d/summary.json; neurotrack sweep ... --out d`
// replaced the user's file without --force.
#[test]
fn a_users_summary_json_is_not_replaced_without_force() {
    let root = tempfile::tempdir().unwrap();
    let cfg = write_sweep(root.path(), 1);
    let d = root.path().join("d");
    std::fs::create_dir(&d).unwrap();
    std::fs::write(d.join("summary.json"), "{\"name\": \"mine\"}\n").unwrap();
    let o = run(&["sweep", "--config", &p(&cfg), "--out", &p(&d)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains("summary.json") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("summary.json")).unwrap(),
        "{\"name\": \"mine\"}\n"
    );
    ok(&run(&[
        "sweep",
        "--config",
        &p(&cfg),
        "--out",
        &p(&d),
        "--force",
    ]));
    neurotrack::output::verify(&d).unwrap();
}

// Issue 27, item 9: `neurotrack paper --duration 1 --out d; neurotrack run ... --out d` deleted
// report.html, metrics.md and the figures; a sweep's results went the same way.
#[test]
fn one_commands_folder_is_not_taken_over_by_another_without_force() {
    let root = tempfile::tempdir().unwrap();
    let paper = root.path().join("paper");
    ok(&run(&["paper", "--duration", "0.5", "--out", &p(&paper)]));
    let cfg = write_sweep(root.path(), 1);
    let sweep = root.path().join("sweep");
    ok(&run(&["sweep", "--config", &p(&cfg), "--out", &p(&sweep)]));
    let run_args = |out: &Path| {
        vec![
            "run".to_string(),
            "--preset".into(),
            "paper".into(),
            "--controller".into(),
            "c30".into(),
            "--duration".into(),
            "0.5".into(),
            "--out".into(),
            p(out),
        ]
    };
    for (dir, owner, kept) in [
        (&paper, "paper", "report.html"),
        (&sweep, "sweep", "runs.csv"),
    ] {
        let o = bin().args(run_args(dir)).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{owner}: {}", text(&o.stderr));
        let err = text(&o.stderr);
        assert!(
            err.contains(&format!("`neurotrack {owner}`")) && err.contains("--force"),
            "{owner}: {err}"
        );
        assert!(dir.join(kept).exists(), "{owner}");
        assert!(!dir.join("timeseries.csv").exists(), "{owner}");
    }
    // A sweep does not take over paper's folder either; the same command rewrites its own.
    let o = run(&["sweep", "--config", &p(&cfg), "--out", &p(&paper)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("`neurotrack paper`"));
    ok(&run(&["sweep", "--config", &p(&cfg), "--out", &p(&sweep)]));
    // With --force the other command writes its set; paper's other files stay.
    let mut forced = run_args(&paper);
    forced.push("--force".into());
    ok(&bin().args(forced).output().unwrap());
    assert!(paper.join("timeseries.csv").exists());
    assert!(paper.join("report.html").exists());
}

// Issue 27, item 19: outputs were written 0600 whatever the umask.
#[cfg(unix)]
#[test]
fn outputs_follow_the_umask() {
    use std::os::unix::fs::PermissionsExt;
    let root = tempfile::tempdir().unwrap();
    for (umask, mode) in [("022", 0o644), ("002", 0o664), ("077", 0o600)] {
        let out = root.path().join(format!("u{umask}"));
        let o = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "umask {umask} && exec \"$0\" run --preset paper --controller c30 --duration 0.2 --out \"$1\""
            ))
            .arg(env!("CARGO_BIN_EXE_neurotrack"))
            .arg(&out)
            .output()
            .unwrap();
        ok(&o);
        for f in ["timeseries.csv", "metrics.json", MANIFEST] {
            let m = std::fs::metadata(out.join(f)).unwrap().permissions().mode() & 0o777;
            assert_eq!(m, mode, "umask {umask}: {f} has mode {m:o}");
        }
    }
}

// Issue 27, item 17: SIGINT/SIGTERM while `run` streams its timeseries.csv exited 1 ("cancelled")
// instead of 130. The signal is sent once the CSV's temporary has bytes in it.
#[cfg(unix)]
#[test]
fn an_interrupt_while_run_streams_its_csv_exits_130() {
    let root = tempfile::tempdir().unwrap();
    for signal in ["-INT", "-TERM"] {
        let out = root.path().join(format!("run{signal}"));
        let mut child = bin()
            .args(["run", "--preset", "paper", "--controller", "c30"])
            .args(["--duration", "1000", "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let started = std::time::Instant::now();
        let streaming = loop {
            let growing = std::fs::read_dir(&out).ok().and_then(|r| {
                r.filter_map(|e| e.ok()).find(|e| {
                    e.file_name()
                        .to_string_lossy()
                        .starts_with(".neurotrack-tmp-")
                        && e.metadata().is_ok_and(|m| m.len() > 0)
                })
            });
            if growing.is_some() {
                break true;
            }
            if child.try_wait().unwrap().is_some() || started.elapsed().as_secs() > 120 {
                break false;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        };
        assert!(streaming, "the CSV never started streaming");
        let k = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(k.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(130), "{signal}: {}", text(&o.stderr));
        assert!(!out.join("timeseries.csv").exists(), "{signal}");
    }
}
