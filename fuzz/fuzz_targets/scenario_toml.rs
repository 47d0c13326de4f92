//! Fuzz the scenario pipeline: TOML text -> `Scenario` -> `check()` -> a short run of every
//! controller. The contract: no panic, no hang, every problem is an `Err`, and every run ends with
//! status `ok`, `barrier_violated` or `diverged`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurotrack::runner::{run_checked, RunOptions};
use neurotrack::scenario::CONTROLLERS;
use neurotrack::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut scn) = Scenario::from_toml_str(text, "fuzz") else {
        return;
    };
    // Keep every run cheap: at most 0.05 s of simulated time, at least 1 ms per step (<= 51 steps).
    scn.duration = scn.duration.min(0.05);
    scn.dt = scn.dt.max(1e-3);
    let Ok(checked) = scn.check() else {
        return;
    };
    let opts = RunOptions {
        keep_series: false,
        progress: false,
    };
    for (name, _) in CONTROLLERS {
        if let Ok(run) = run_checked(&scn, &checked, name, opts) {
            assert!(
                matches!(run.status.as_str(), "ok" | "barrier_violated" | "diverged"),
                "controller {name}: unexpected status {:?}",
                run.status
            );
            assert!(
                run.simulated_s <= scn.duration + scn.dt,
                "ran past the horizon"
            );
        }
    }
});
