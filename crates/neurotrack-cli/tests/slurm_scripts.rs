//! scripts/slurm/ without a cluster: `shard.sbatch` with hostile SLURM_ARRAY_TASK_ID values,
//! `submit.sh` with a fake `sbatch` (it records its arguments) and awkward OUT values, and
//! `merge.sbatch` with a huge shard count. (.ci/slurm.sh runs them on a real one-node cluster.)
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scripts/slurm")
        .join(name)
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn bash(name: &str) -> Command {
    let mut c = Command::new("bash");
    c.arg(script(name))
        .env("NEUROTRACK", env!("CARGO_BIN_EXE_neurotrack"))
        .env_remove("CDPATH")
        .env_remove("SLURM_ARRAY_TASK_ID");
    c
}

// Issue 27, item 18: `SLURM_ARRAY_TASK_ID='x/../../victim'` made shard.sbatch `rm -rf` a folder
// outside OUT. The index must be a plain integer below N.
#[test]
fn shard_sbatch_takes_only_an_integer_task_id() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    std::fs::create_dir_all(out.join(".shard-x")).unwrap();
    std::fs::create_dir_all(out.join("shard-x")).unwrap();
    // Where `$out/.shard-x/../../victim-of-2.partial` (and .old) resolve: outside OUT.
    let victims = [
        root.path().join("victim-of-2.partial"),
        root.path().join("victim-of-2.old"),
    ];
    for v in &victims {
        std::fs::create_dir_all(v).unwrap();
        std::fs::write(v.join("precious.txt"), "mine\n").unwrap();
    }
    let cfg = root.path().join("s.toml");
    std::fs::write(&cfg, "").unwrap();
    for id in [
        "x/../../victim",
        "-1",
        "01",
        "1 ",
        "2",
        "99999999999999999999",
        "1e0",
        "",
    ] {
        let o = bash("shard.sbatch")
            .args([cfg.as_os_str(), out.as_os_str(), "2".as_ref()])
            .env("SLURM_ARRAY_TASK_ID", id)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{id:?}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains("SLURM_ARRAY_TASK_ID"),
            "{id:?}: {}",
            text(&o.stderr)
        );
        for v in &victims {
            assert_eq!(
                std::fs::read_to_string(v.join("precious.txt")).unwrap(),
                "mine\n",
                "{id:?} removed {}",
                v.display()
            );
        }
    }
}

/// A fake `sbatch` on PATH: it appends its arguments (one a line, then `--`) to `log` and prints
/// a job id, as `sbatch --parsable` does.
fn fake_sbatch(root: &Path) -> (PathBuf, PathBuf) {
    let dir = root.join("fakebin");
    std::fs::create_dir_all(&dir).unwrap();
    let log = root.join("sbatch.log");
    let sbatch = dir.join("sbatch");
    std::fs::write(
        &sbatch,
        format!(
            "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\" >> '{}'; done\necho -- >> '{}'\necho 4242\n",
            log.display(),
            log.display()
        ),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&sbatch, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:{}", dir.display(), std::env::var("PATH").unwrap());
    (PathBuf::from(path), log)
}

/// A filename pattern of sbatch's `--output` as sbatch expands it: `%%` is `%`, and every other
/// `%` with an optional width and a letter (`%j`, `%A`, `%a`, `%5a`, ...) is replaced by a value,
/// here `<v>`.
fn sbatch_expand(pat: &str) -> String {
    let mut out = String::new();
    let mut chars = pat.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '%' {
            out.push(c);
            continue;
        }
        if chars.peek() == Some(&'%') {
            chars.next();
            out.push('%');
            continue;
        }
        while chars.peek().is_some_and(char::is_ascii_digit) {
            chars.next();
        }
        chars.next();
        out.push_str("<v>");
    }
    out
}

#[test]
fn the_expansion_is_sbatchs() {
    assert_eq!(
        sbatch_expand("a/100%%j/shard-%a-job%A.out"),
        "a/100%j/shard-<v>-job<v>.out"
    );
    assert_eq!(sbatch_expand("a/100%j/x%5a"), "a/100<v>/x<v>");
}

/// The folders the recorded sbatch calls' `--output=` patterns expand to.
fn output_dirs(log: &Path) -> Vec<String> {
    std::fs::read_to_string(log)
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("--output="))
        .map(|pat| {
            let expanded = sbatch_expand(pat);
            let dir = Path::new(&expanded).parent().unwrap().to_path_buf();
            dir.display().to_string()
        })
        .collect()
}

fn submit(root: &Path, cwd: &Path, out: &str, cdpath: Option<&Path>) -> (Output, PathBuf) {
    let (path, log) = fake_sbatch(root);
    let _ = std::fs::remove_file(&log);
    let cfg = root.join("s.toml");
    std::fs::write(&cfg, "").unwrap();
    let mut c = bash("submit.sh");
    c.args([cfg.as_os_str(), out.as_ref(), "2".as_ref()])
        .current_dir(cwd)
        .env("PATH", path);
    if let Some(cd) = cdpath {
        c.env("CDPATH", cd);
    }
    (c.output().unwrap(), log)
}

// Issue 27, item 18: `submit.sh s.toml 'out/100%j' 2` logged elsewhere than it printed (sbatch
// expands `%` in --output).
#[test]
fn submit_logs_where_it_says_with_a_percent_in_out() {
    let root = tempfile::tempdir().unwrap();
    let (o, log) = submit(root.path(), root.path(), "out/100%j", None);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let real = root.path().join("out/100%j/logs");
    assert!(real.is_dir());
    let dirs = output_dirs(&log);
    assert_eq!(dirs.len(), 2, "{dirs:?}");
    for d in &dirs {
        assert_eq!(d, &real.display().to_string());
    }
    let printed = text(&o.stdout);
    assert!(
        printed.contains(&format!("(logs in {}/)", real.display())),
        "{printed}"
    );
}

// Issue 27, item 18: OUT resolved wrongly with CDPATH set (cd found another folder of that name,
// and printed it) or with OUT=- (`cd -` is the previous folder).
#[test]
fn submit_resolves_out_in_the_current_folder() {
    let root = tempfile::tempdir().unwrap();
    let here = root.path().join("here");
    let elsewhere = root.path().join("elsewhere");
    std::fs::create_dir_all(here.join("study")).unwrap();
    std::fs::create_dir_all(elsewhere.join("study")).unwrap();
    for (out, cdpath) in [("study", Some(elsewhere.as_path())), ("-", None)] {
        let (o, log) = submit(root.path(), &here, out, cdpath);
        assert!(o.status.success(), "{out}: {}", text(&o.stderr));
        let want = here.join(out);
        let printed = text(&o.stdout);
        assert!(
            printed.contains(&format!("-> {}/shard-I-of-2/", want.display())),
            "{out}: {printed}"
        );
        let recorded = std::fs::read_to_string(&log).unwrap();
        assert!(
            recorded.lines().any(|l| l == want.display().to_string()),
            "{out}: OUT passed to the jobs is not {}: {recorded}",
            want.display()
        );
        for d in output_dirs(&log) {
            assert_eq!(d, want.join("logs").display().to_string(), "{out}");
        }
        assert!(!elsewhere.join("study/logs").exists(), "{out}");
    }
}

// Issue 27, item 18: `merge.sbatch OUT 3000000` took 41 s and printed a 45 MB message.
#[test]
fn merge_sbatch_bounds_the_count_and_its_message() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let t = std::time::Instant::now();
    let o = bash("merge.sbatch")
        .args([out.as_os_str(), "3000000".as_ref()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(t.elapsed().as_secs() < 10);
    assert!(o.stderr.len() < 1000, "{} bytes", o.stderr.len());
    assert!(text(&o.stderr).contains("at most") || text(&o.stderr).contains("1 to 100000"));
    // Many missing shards: listed as ranges, at most 20 of them.
    std::fs::create_dir_all(out.join("shard-3-of-5000")).unwrap();
    for f in ["sweep.json", "runs.csv", "neurotrack-manifest.json"] {
        std::fs::write(out.join("shard-3-of-5000").join(f), "").unwrap();
    }
    let o = bash("merge.sbatch")
        .args([out.as_os_str(), "5000".as_ref()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.len() < 1000, "{err}");
    assert!(
        err.contains("shard(s) 0-2,4-4999 of 5000 have no complete output"),
        "{err}"
    );
    assert!(err.contains("--array 0-2,4-4999"), "{err}");
}
