//! Fuzz `merge` on one shard folder: the input is `sweep.json`, a line `=====`, then `runs.csv`
//! (without the separator the whole input is `sweep.json` and the `runs.csv` is empty), written
//! as one output set with its manifest. The contract: no panic, no allocation from a count read
//! from the files before it is checked, every problem is an `Err` whose message carries no raw
//! control character, and a merge that succeeds leaves a complete, verified output set.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    let dir = DIR.get_or_init(|| tempfile::tempdir().expect("a scratch folder"));
    let (json, csv) = match data.windows(7).position(|w| w == b"\n=====\n") {
        Some(k) => (&data[..k], &data[k + 7..]),
        None => (data, &[][..]),
    };
    let shard = dir.path().join("s0");
    let out = dir.path().join("out");
    let _ = std::fs::remove_dir_all(&out);
    // Written as one verified output set (merge refuses a folder whose manifest does not verify,
    // before reading it).
    {
        let set_dir = neurotrack::output::OutputDir::prepare(
            &shard,
            neurotrack::output::Command::Sweep,
            true,
        )
        .unwrap();
        let mut set = set_dir.set();
        set.write("sweep.json", json).unwrap();
        set.write("runs.csv", csv).unwrap();
        set.commit().unwrap();
    }
    match neurotrack::sweep::merge(std::slice::from_ref(&shard), &out) {
        Ok(outcome) => {
            neurotrack::output::verify(&out).expect("a merged set verifies");
            assert_eq!(
                outcome.rows.len(),
                outcome.meta.samples_total * outcome.meta.controllers.len()
            );
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(
                !msg.chars().any(|c| c.is_control() && c != '\n'),
                "raw control character in {msg:?}"
            );
            assert!(!out.exists(), "a failed merge left {}", out.display());
        }
    }
});
