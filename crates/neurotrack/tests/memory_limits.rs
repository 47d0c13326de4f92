//! A run whose series the system cannot hold is refused with a clear error, never aborted: under
//! `ulimit -v 2000000` (2 GB of address space), the paper's c30 run of 19 999 999 steps would
//! keep 20 million rows of 168 B (3.36 GB).
//!
//! The limit must apply to a process of its own, so the test re-runs this test binary under
//! `sh -c 'ulimit -v ...; exec ...'` with `NEUROTRACK_TEST_CHILD` set, and the child does the
//! run. An abort (the old behaviour: `reserve_exact` on a failed allocation) kills the child
//! with SIGABRT and fails the parent.

use neurotrack::{run, ControllerKind, Error, RunOptions, Scenario};

const CHILD: &str = "NEUROTRACK_TEST_CHILD";

/// The child: the run must fail with a configuration error on `duration` that names the rows
/// and the memory, before any step.
fn child() {
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = 19999.999;
    match run(&scn, ControllerKind::C30, RunOptions::default()) {
        Err(Error::Config { field, rule }) => {
            assert_eq!(field, "duration", "{rule}");
            assert!(
                rule.contains("20000000 rows") && rule.contains("3.36 GB"),
                "{rule}"
            );
        }
        Err(e) => panic!("expected a configuration error on `duration`, got {e}"),
        Ok(r) => panic!("the run was not refused: status {}", r.status),
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_series_the_system_cannot_hold_is_refused_not_aborted() {
    if std::env::var_os(CHILD).is_some() {
        return child();
    }
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2000000 && exec \"$0\" --exact a_series_the_system_cannot_hold_is_refused_not_aborted --test-threads 1 --nocapture")
        .arg(&exe)
        .env(CHILD, "1")
        .output()
        .unwrap();
    let text = format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "child: {:?}\n{text}", out.status);
    assert!(text.contains("1 passed"), "{text}");
}
