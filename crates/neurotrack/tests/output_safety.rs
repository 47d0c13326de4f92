//! The output writer cannot be hijacked or mixed up: planted links are never followed, foreign
//! files are refused (and kept) unless forced, sets are all-or-nothing, one writer per folder,
//! stale temporaries are removed, and the manifest tells a complete set.

use neurotrack::output::{
    verify, write_run, CancelToken, Command, Manifest, OutputDir, OutputError, LOCK_NAME,
    MANIFEST_NAME, TMP_PREFIX,
};
use neurotrack::{ControllerKind, RunOptions, RunResult, Scenario};
use std::io::Write;
use std::path::{Path, PathBuf};

fn short_run() -> RunResult {
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = 0.05;
    neurotrack::run(&scn, ControllerKind::C30, RunOptions::default()).unwrap()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn temporaries(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| n.starts_with(TMP_PREFIX) || n.ends_with(".tmp") || n.contains(".tmp-"))
        .collect()
}

fn read(p: impl AsRef<Path>) -> Vec<u8> {
    std::fs::read(p).unwrap()
}

/// A plain bitwise CRC-32 (IEEE, reflected, polynomial 0xEDB88320), independent of the writer's.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn reference_crc32_is_the_standard_one() {
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
}

/// A victim file outside the output folder.
fn victim(root: &Path) -> PathBuf {
    let v = root.join("victim.txt");
    std::fs::write(&v, b"precious\n").unwrap();
    v
}

#[cfg(unix)]
#[test]
fn links_planted_at_temporary_names_are_never_followed() {
    use std::os::unix::fs::symlink;
    let root = tempfile::tempdir().unwrap();
    let v = victim(root.path());
    let out = root.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let pid = std::process::id();
    // Every name a temporary of neurotrack's has had (today's random names cannot be guessed,
    // but their prefix can), and the lock.
    for n in [
        format!(".metrics.json.{pid}.tmp"),
        format!(".timeseries.csv.{pid}.tmp"),
        format!(".fig5_xy.svg.tmp-{pid}-0"),
        format!("{TMP_PREFIX}aaaaaa"),
        format!("{TMP_PREFIX}zzzzzz"),
        LOCK_NAME.to_string(),
    ] {
        symlink(&v, out.join(n)).unwrap();
    }
    let r = short_run();
    write_run(&out, &r).unwrap();
    assert_eq!(
        read(&v),
        b"precious\n",
        "the victim was written through a link"
    );
    for f in ["timeseries.csv", "metrics.json", MANIFEST_NAME] {
        let m = std::fs::symlink_metadata(out.join(f)).unwrap();
        assert!(m.is_file(), "{f} is a regular file");
    }
    assert!(temporaries(&out).is_empty(), "{:?}", names(&out));
    verify(&out).unwrap();
}

#[cfg(unix)]
#[test]
fn links_planted_at_final_names_are_refused_or_replaced_never_followed() {
    use std::os::unix::fs::symlink;
    let root = tempfile::tempdir().unwrap();
    let v = victim(root.path());
    let out = root.path().join("out");
    std::fs::create_dir(&out).unwrap();
    for n in ["metrics.json", "timeseries.csv", MANIFEST_NAME] {
        symlink(&v, out.join(n)).unwrap();
    }
    let r = short_run();
    // A link is not a file neurotrack wrote: refused without --force, and left alone.
    let e = write_run(&out, &r).unwrap_err();
    assert!(e.to_string().contains("not written by neurotrack"), "{e}");
    assert!(std::fs::symlink_metadata(out.join("metrics.json"))
        .unwrap()
        .file_type()
        .is_symlink());
    // With force the links themselves are replaced; the victim is untouched.
    let dir = OutputDir::prepare(&out, Command::Run, true).unwrap();
    let mut set = dir.set();
    set.write("metrics.json", b"{}\n").unwrap();
    set.write("timeseries.csv", b"t\n").unwrap();
    set.commit().unwrap();
    assert_eq!(read(&v), b"precious\n");
    for f in ["metrics.json", "timeseries.csv", MANIFEST_NAME] {
        assert!(
            std::fs::symlink_metadata(out.join(f)).unwrap().is_file(),
            "{f}"
        );
    }
    assert_eq!(read(out.join("metrics.json")), b"{}\n");
}

// The case: `mkdir f; echo mine > f/metrics.json; neurotrack run --out f` replaced it.
#[test]
fn a_users_file_is_refused_and_kept_unless_forced() {
    let root = tempfile::tempdir().unwrap();
    let f = root.path().join("f");
    std::fs::create_dir(&f).unwrap();
    std::fs::write(f.join("metrics.json"), b"mine\n").unwrap();
    std::fs::write(f.join("notes.txt"), b"also mine\n").unwrap();
    let r = short_run();
    let e = write_run(&f, &r).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("metrics.json") && msg.contains("notes.txt") && msg.contains("--force"),
        "{msg}"
    );
    assert!(matches!(e, neurotrack::Error::Io { .. }), "{e:?}");
    assert_eq!(read(f.join("metrics.json")), b"mine\n");
    // Nothing of neurotrack's was left behind by the refusal.
    assert_eq!(names(&f), ["metrics.json", "notes.txt"]);
    let e = OutputDir::prepare(&f, Command::Run, false).unwrap_err();
    assert!(
        matches!(e, OutputError::Foreign { ref entries, .. } if entries.len() == 2),
        "{e:?}"
    );
    // With force: the set's own names are replaced, everything else is kept.
    let dir = OutputDir::prepare(&f, Command::Run, true).unwrap();
    let mut set = dir.set();
    set.write("metrics.json", b"{\"preset\": 1}\n").unwrap();
    set.commit().unwrap();
    drop(dir);
    assert_eq!(read(f.join("metrics.json")), b"{\"preset\": 1}\n");
    assert_eq!(read(f.join("notes.txt")), b"also mine\n");
    // The folder is now marked: a second write of its own files needs no force, but the foreign
    // notes.txt still needs it.
    assert!(OutputDir::prepare(&f, Command::Run, false).is_err());
    std::fs::remove_file(f.join("notes.txt")).unwrap();
    write_run(&f, &r).unwrap();
}

#[test]
fn own_folders_old_and_new_are_accepted() {
    let root = tempfile::tempdir().unwrap();
    let r = short_run();
    // A folder written by a version without manifests: the run's two files.
    let old = root.path().join("old");
    std::fs::create_dir(&old).unwrap();
    std::fs::write(
        old.join("timeseries.csv"),
        neurotrack::output::series_csv(&r).unwrap(),
    )
    .unwrap();
    std::fs::write(old.join("metrics.json"), neurotrack::output::json_bytes(&r)).unwrap();
    write_run(&old, &r).unwrap();
    // A folder holding neurotrack output subfolders (out/ with out/c30/).
    let out = root.path().join("out");
    write_run(&out.join("c30"), &r).unwrap();
    write_run(&out.join("kanayama"), &r).unwrap();
    OutputDir::prepare(&out, Command::Compare, false).unwrap();
    // A subfolder with a user's file is foreign.
    std::fs::create_dir(out.join("mine")).unwrap();
    std::fs::write(out.join("mine").join("thesis.tex"), b"x").unwrap();
    let e = OutputDir::prepare(&out, Command::Compare, false).unwrap_err();
    assert!(e.to_string().contains("mine/"), "{e}");
}

#[test]
fn the_manifest_lists_sizes_and_checksums_that_match() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("run");
    let r = short_run();
    write_run(&out, &r).unwrap();
    let m = Manifest::read(&out).unwrap().unwrap();
    assert_eq!(m.command, Command::Run);
    assert_eq!(m.version, env!("CARGO_PKG_VERSION"));
    let listed: Vec<&str> = m.files.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(listed, ["timeseries.csv", "metrics.json"]);
    for f in &m.files {
        let bytes = read(out.join(&f.name));
        assert_eq!(f.bytes, bytes.len() as u64, "{}", f.name);
        assert_eq!(f.crc32, format!("{:08x}", crc32(&bytes)), "{}", f.name);
    }
    verify(&out).unwrap();
    // A reader can tell an incomplete or altered set.
    let mut csv = read(out.join("timeseries.csv"));
    csv[0] ^= 1;
    std::fs::write(out.join("timeseries.csv"), &csv).unwrap();
    assert!(verify(&out).unwrap_err().to_string().contains("CRC-32"));
    csv.pop();
    std::fs::write(out.join("timeseries.csv"), &csv).unwrap();
    assert!(verify(&out).unwrap_err().to_string().contains("bytes"));
    std::fs::remove_file(out.join(MANIFEST_NAME)).unwrap();
    assert!(verify(&out).is_err());
}

// The case: a directory where metrics.json should be. Today timeseries.csv appeared
// without metrics.json; now nothing appears.
#[test]
fn a_folder_at_a_final_name_fails_the_whole_set() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    std::fs::create_dir_all(out.join("metrics.json")).unwrap();
    let r = short_run();
    // Without force the empty folder is foreign.
    assert!(write_run(&out, &r).is_err());
    let dir = OutputDir::prepare(&out, Command::Run, true).unwrap();
    let mut set = dir.set();
    set.write_with("timeseries.csv", |w| {
        neurotrack::output::write_series_csv(&r, w)
    })
    .unwrap();
    set.write("metrics.json", b"{}").unwrap();
    let e = set.commit().unwrap_err();
    assert!(matches!(e, OutputError::FinalIsDirectory { .. }), "{e:?}");
    drop(dir);
    assert_eq!(names(&out), [LOCK_NAME, "metrics.json"]);
}

#[test]
fn a_failed_set_leaves_the_previous_complete_set_intact() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let r = short_run();
    write_run(&out, &r).unwrap();
    let before: Vec<(String, Vec<u8>)> = names(&out)
        .into_iter()
        .filter(|n| n != LOCK_NAME)
        .map(|n| {
            let b = read(out.join(&n));
            (n, b)
        })
        .collect();
    let check_intact = || {
        for (n, b) in &before {
            assert_eq!(&read(out.join(n)), b, "{n} changed");
        }
        verify(&out).unwrap();
        assert!(temporaries(&out).is_empty(), "{:?}", names(&out));
    };
    // An injected writer error in the second file (disk full, say).
    {
        let dir = OutputDir::prepare(&out, Command::Run, false).unwrap();
        let mut set = dir.set();
        set.write("timeseries.csv", b"new\n").unwrap();
        let e = set
            .write_with("metrics.json", |w| {
                w.write_all(b"{\"half\":")?;
                Err(std::io::Error::other("no space left on device (injected)"))
            })
            .unwrap_err();
        assert!(e.to_string().contains("injected"), "{e}");
        drop(set);
    }
    check_intact();
    // A set dropped before its commit (an error elsewhere, a panic unwinding).
    {
        let dir = OutputDir::prepare(&out, Command::Run, false).unwrap();
        let mut set = dir.set();
        set.write("timeseries.csv", b"new\n").unwrap();
        let mut s = set.stream("metrics.json").unwrap();
        s.write_all(b"{").unwrap();
        drop(s);
        drop(set);
    }
    check_intact();
}

#[test]
fn cancelling_removes_the_temporaries_and_keeps_the_previous_set() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let r = short_run();
    write_run(&out, &r).unwrap();
    let old = read(out.join("timeseries.csv"));
    let token = CancelToken::new();
    let flag = token.flag(); // what a SIGINT/SIGTERM handler sets
    let dir = OutputDir::prepare(&out, Command::Run, false).unwrap();
    let writer = std::thread::scope(|s| {
        let h = s.spawn(|| {
            let mut set = dir.set();
            set.cancel_on(token.clone());
            let mut csv = set.stream("timeseries.csv").unwrap();
            let mut rows = 0u64;
            // A long run streaming its rows until it is told to stop.
            let res = loop {
                if let Err(e) = writeln!(csv, "{rows},0,0") {
                    break Err(e);
                }
                rows += 1;
                if rows == 10_000 {
                    flag.store(true, std::sync::atomic::Ordering::SeqCst);
                }
                if rows > 10_000_000 {
                    break Ok(());
                }
            };
            assert!(res.is_err(), "the write fails once cancelled");
            let e = set.add(csv).unwrap_err();
            (e, rows)
        });
        h.join().unwrap()
    });
    assert!(matches!(writer.0, OutputError::Cancelled), "{:?}", writer.0);
    assert!(writer.1 < 10_100);
    drop(dir);
    assert!(temporaries(&out).is_empty(), "{:?}", names(&out));
    assert_eq!(read(out.join("timeseries.csv")), old);
    verify(&out).unwrap();
    // A cancelled token also stops a commit.
    let dir = OutputDir::prepare(&out, Command::Run, false).unwrap();
    let mut set = dir.set();
    set.cancel_on(token);
    assert!(matches!(
        set.write("metrics.json", b"{}"),
        Err(OutputError::Cancelled)
    ));
    assert!(matches!(set.commit(), Err(OutputError::Cancelled)));
    assert!(temporaries(&out).is_empty());
}

#[test]
fn a_second_writer_fails_at_once() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("shared");
    let first = OutputDir::prepare(&out, Command::Run, false).unwrap();
    let t = std::time::Instant::now();
    let e = OutputDir::prepare(&out, Command::Run, false).unwrap_err();
    assert!(t.elapsed().as_secs_f64() < 5.0);
    assert!(matches!(e, OutputError::Locked { .. }), "{e:?}");
    assert!(
        e.to_string().contains("shared") && e.to_string().contains("another neurotrack process")
    );
    // The compat writer (what `run` uses today) is refused too.
    let r = short_run();
    assert!(write_run(&out, &r).is_err());
    let mut set = first.set();
    set.write("metrics.json", b"{}").unwrap();
    set.commit().unwrap();
    drop(first);
    write_run(&out, &r).unwrap();
}

#[test]
fn stale_temporaries_are_removed_by_the_lock_holder() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let r = short_run();
    write_run(&out, &r).unwrap();
    // Left by killed writers, on this node or another (PIDs mean nothing here).
    let stale = [
        format!("{TMP_PREFIX}k1ll3d"),
        ".metrics.json.999999.tmp".to_string(),
        ".timeseries.csv.1.tmp".to_string(),
        ".fig5_xy.svg.tmp-77-3".to_string(),
    ];
    for n in &stale {
        std::fs::write(out.join(n), vec![0u8; 4096]).unwrap();
    }
    let dir = OutputDir::prepare(&out, Command::Run, false).unwrap();
    assert_eq!(dir.stale_removed().len(), stale.len());
    drop(dir);
    assert!(temporaries(&out).is_empty(), "{:?}", names(&out));
    // The compat writer too.
    std::fs::write(out.join(&stale[1]), b"x").unwrap();
    write_run(&out, &r).unwrap();
    assert!(temporaries(&out).is_empty());
}

#[test]
fn validation_comes_first_and_leaves_nothing_behind() {
    let root = tempfile::tempdir().unwrap();
    let file = root.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let e = OutputDir::prepare(&file, Command::Run, true).unwrap_err();
    assert!(matches!(e, OutputError::NotADirectory { .. }), "{e:?}");
    let e = OutputDir::prepare(&file.join("sub"), Command::Run, true).unwrap_err();
    assert!(
        matches!(e, OutputError::NotADirectory { ref path } if *path == file),
        "{e:?}"
    );
    // A folder prepare created is removed again when nothing is committed (e.g. the run then
    // failed its configuration check).
    let deep = root.path().join("a").join("b").join("c");
    let dir = OutputDir::prepare(&deep, Command::Paper, false).unwrap();
    assert!(deep.is_dir());
    drop(dir);
    assert!(!root.path().join("a").exists());
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let ro = root.path().join("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        // (root ignores permissions; only check when they are enforced.)
        if std::fs::write(ro.join("probe"), b"x").is_err() {
            let e = OutputDir::prepare(&ro, Command::Run, false).unwrap_err();
            assert!(matches!(e, OutputError::Io { .. }), "{e:?}");
            let e = OutputDir::prepare(&ro.join("sub"), Command::Run, false).unwrap_err();
            assert!(matches!(e, OutputError::Io { .. }), "{e:?}");
        }
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

#[test]
fn reserved_and_path_like_file_names_are_refused() {
    let root = tempfile::tempdir().unwrap();
    let dir = OutputDir::prepare(root.path(), Command::Sweep, false).unwrap();
    let mut set = dir.set();
    for n in [
        "../escape.csv",
        "/etc/x",
        MANIFEST_NAME,
        LOCK_NAME,
        ".neurotrack-tmp-x",
        "",
    ] {
        assert!(set.write(n, b"x").is_err(), "{n}");
    }
    set.write("runs.csv", b"x").unwrap();
    assert!(set.write("runs.csv", b"y").is_err(), "twice in one set");
    assert!(!root.path().parent().unwrap().join("escape.csv").exists());
}

// Messages that echo a file or a user string never carry raw control characters (ANSI escapes,
// NUL, carriage returns) to the terminal, and echoed input is truncated.
#[test]
fn messages_never_echo_control_characters() {
    let raw = |s: &str| s.chars().any(|c| c.is_control() && c != '\n');
    let long = "y".repeat(5000);
    let mut errors = vec![
        // A TOML parse error quoting the offending line.
        Scenario::from_toml_str("base = \"paper\"\nx\u{1b}[31m\0 = = 1\n", "t.toml").unwrap_err(),
        Scenario::from_toml_str(&format!("duration = \"{long}\u{1b}[2J\" = 1\n"), "t.toml")
            .unwrap_err(),
        // An unknown key and an unknown preset name.
        Scenario::from_toml_str("base = \"paper\"\n\"k\u{1b}[31m\" = 1\n", "t.toml").unwrap_err(),
        Scenario::preset("pa\u{1b}[31mper\0").unwrap_err(),
        neurotrack::sweep::SweepSpec::from_toml_str(
            "name = \"s\"\nbase = \"paper\"\n\"a\u{1b}]0;x\u{7}\" = 1\n",
            Path::new("."),
        )
        .unwrap_err(),
    ];
    // merge: a sweep.json that is not JSON, a runs.csv with control characters in its header.
    let dir = tempfile::tempdir().unwrap();
    let shard = dir.path().join("s0");
    // As a verified set, so that merge parses it (an unverified folder is refused first).
    let set_dir = OutputDir::prepare(&shard, Command::Sweep, true).unwrap();
    let mut set = set_dir.set();
    set.write("sweep.json", "{\"format\u{1b}[31m\0\": 1,,}".as_bytes())
        .unwrap();
    set.write("runs.csv", b"").unwrap();
    set.commit().unwrap();
    drop(set_dir);
    errors.push(
        neurotrack::sweep::merge(std::slice::from_ref(&shard), &dir.path().join("o")).unwrap_err(),
    );
    for e in errors {
        let msg = e.to_string();
        assert!(!raw(&msg), "{msg:?}");
        assert!(msg.len() < 4500, "{} bytes", msg.len());
    }
}

// Issue 27, item 10: `rm d/.neurotrack.lock` during a long run let a second writer in (the lock
// was on the file, and a new file of that name is a new lock). The folder itself is locked too.
#[cfg(unix)]
#[test]
fn removing_the_lock_files_name_does_not_release_the_lock() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("shared");
    let first = OutputDir::prepare(&out, Command::Run, false).unwrap();
    std::fs::remove_file(out.join(LOCK_NAME)).unwrap();
    let e = OutputDir::prepare(&out, Command::Run, false).unwrap_err();
    assert!(matches!(e, OutputError::Locked { .. }), "{e:?}");
    // Replacing the name by a file of one's own does not help either.
    std::fs::write(out.join(LOCK_NAME), b"").unwrap();
    let e = OutputDir::prepare(&out, Command::Run, false).unwrap_err();
    assert!(matches!(e, OutputError::Locked { .. }), "{e:?}");
    let mut set = first.set();
    set.write("metrics.json", b"{}").unwrap();
    set.commit().unwrap();
    drop(first);
    // Released with the first writer.
    OutputDir::prepare(&out, Command::Run, false).unwrap();
}

// Issue 27, item 17: a cancellation while timeseries.csv streams through the CSV writer came back
// as an I/O error ("cancelled", exit 1), not as the cancellation (exit 130).
#[test]
fn a_cancellation_while_the_csv_streams_is_a_cancellation() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("run");
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = 2.0;
    let opts = RunOptions {
        keep_series: true,
        ..RunOptions::default()
    };
    let r = neurotrack::run(&scn, ControllerKind::C30, opts).unwrap();
    assert!(r.series.len() > 1000);
    let dir = OutputDir::prepare(&out, Command::Run, false).unwrap();
    let token = CancelToken::new();
    token.cancel();
    let e = neurotrack::output::write_run_into(&dir, &r, Some(&token)).unwrap_err();
    assert!(matches!(e, neurotrack::Error::Cancelled), "{e:?}");
    drop(dir);
    assert!(!out.exists(), "{:?}", names(&out));
}

// Issue 27, item 9: a folder written by one command is not taken over by another without force;
// the error names the owner. `sweep` and `merge` write the same set and share folders.
#[test]
fn a_folder_of_one_command_is_not_taken_over_by_another() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("d");
    let dir = OutputDir::prepare(&out, Command::Paper, false).unwrap();
    let mut set = dir.set();
    set.write("report.html", b"<!DOCTYPE html><p>neurotrack</p>\n")
        .unwrap();
    set.write("metrics.md", b"# neurotrack\n").unwrap();
    set.commit().unwrap();
    drop(dir);
    for cmd in [
        Command::Run,
        Command::Compare,
        Command::Sweep,
        Command::Merge,
    ] {
        let e = OutputDir::prepare(&out, cmd, false).unwrap_err();
        assert!(
            matches!(
                e,
                OutputError::OwnedByAnother {
                    owner: Command::Paper,
                    ..
                }
            ),
            "{cmd}: {e:?}"
        );
        let m = e.to_string();
        assert!(
            m.contains("`neurotrack paper`") && m.contains("--force"),
            "{m}"
        );
    }
    OutputDir::prepare(&out, Command::Paper, false).unwrap();
    OutputDir::prepare(&out, Command::Run, true).unwrap();
    // Without the manifest, a file only `paper` writes tells the owner.
    std::fs::remove_file(out.join(MANIFEST_NAME)).unwrap();
    let e = OutputDir::prepare(&out, Command::Run, false).unwrap_err();
    assert!(
        matches!(
            e,
            OutputError::OwnedByAnother {
                owner: Command::Paper,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("report.html"), "{e}");
    // sweep <-> merge.
    let s = root.path().join("s");
    let dir = OutputDir::prepare(&s, Command::Sweep, false).unwrap();
    let mut set = dir.set();
    set.write("runs.csv", b"sample,controller,\n").unwrap();
    set.commit().unwrap();
    drop(dir);
    OutputDir::prepare(&s, Command::Merge, false).unwrap();
    assert!(OutputDir::prepare(&s, Command::Run, false).is_err());
}

// Issue 27, item 8: a user's `{"name": "mine"}` saved as summary.json was taken for neurotrack's
// (its first key was one neurotrack writes) and replaced without force.
#[test]
fn a_users_json_under_an_output_name_is_foreign() {
    for (name, cmd) in [
        ("summary.json", Command::Sweep),
        ("sweep.json", Command::Sweep),
        ("metrics.json", Command::Run),
    ] {
        for text in [
            "{\"name\": \"mine\"}\n",
            "{\"runs\": 3}\n",
            "{\"preset\": \"mine\"}\n",
            "{\"sweep\": \"mine\", \"kind\": 1}\n",
        ] {
            let root = tempfile::tempdir().unwrap();
            let d = root.path().join("d");
            std::fs::create_dir(&d).unwrap();
            std::fs::write(d.join(name), text).unwrap();
            let e = OutputDir::prepare(&d, cmd, false).unwrap_err();
            assert!(
                matches!(e, OutputError::Foreign { .. }),
                "{name} = {text}: {e:?}"
            );
            assert_eq!(read(d.join(name)), text.as_bytes());
        }
    }
    // neurotrack's own files, in a folder whose manifest is gone, are still its own.
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join("run");
    write_run(&d, &short_run()).unwrap();
    std::fs::remove_file(d.join(MANIFEST_NAME)).unwrap();
    OutputDir::prepare(&d, Command::Run, false).unwrap();
}
