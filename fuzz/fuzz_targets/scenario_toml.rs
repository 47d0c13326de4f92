//! Fuzz the scenario pipeline: TOML text -> `Scenario` -> `check()` -> a short run of every
//! controller. The contract: no panic, no hang, every problem is an `Err`, and every run ends with
//! status `ok`, `not_tracking`, `barrier_violated` or `diverged`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurotrack::{run_checked, RunOptions};
use neurotrack::{ControllerKind, NoProgress, RunStatus, Scenario};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut scn) = Scenario::from_toml_str(text, "fuzz") else {
        return;
    };
    // Keep every run cheap: at least 1 ms per step and at most ~0.05 s of simulated time (<= 50
    // steps), with a whole number of steps (`check()` refuses a `dt` that does not divide the
    // duration, which would otherwise reject most mutated inputs before the run).
    scn.dt = scn.dt.max(1e-3);
    scn.duration = (scn.duration.min(0.05) / scn.dt).round().max(1.0) * scn.dt;
    let Ok(checked) = scn.check() else {
        return;
    };
    let opts = RunOptions {
        keep_series: false,
        progress: &NoProgress,
    };
    for name in ControllerKind::ALL {
        if let Ok(run) = run_checked(&scn, &checked, name, opts) {
            assert!(
                matches!(
                    run.status,
                    RunStatus::Ok
                        | RunStatus::NotTracking
                        | RunStatus::BarrierViolated
                        | RunStatus::Diverged
                ),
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
