//! Fuzz sweep specs: TOML text -> `SweepSpec` (base scenario, parameter paths, grid or
//! Monte-Carlo design, name rules) -> the per-process cap -> the scenario of a few samples. The
//! contract: no panic, no hang, no allocation from an unchecked count, every problem is an `Err`
//! whose message carries no raw control character.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurotrack::sweep::SweepSpec;
use std::path::Path;

fn clean(e: &neurotrack::Error) {
    let msg = e.to_string();
    assert!(
        !msg.chars().any(|c| c.is_control() && c != '\n'),
        "raw control character in {msg:?}"
    );
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let spec = match SweepSpec::from_toml_str(text, Path::new(".")) {
        Ok(s) => s,
        Err(e) => return clean(&e),
    };
    for shard in [(0, 1), (0, 7), (3, 4)] {
        if let Err(e) = spec.check_runs(shard) {
            clean(&e);
        }
    }
    assert!(neurotrack::output::validate_name("name", spec.name()).is_ok());
    let n = spec.n_samples();
    let _ = spec.meta();
    for i in [0, 1, n / 2, n.saturating_sub(1)] {
        if i >= n {
            continue;
        }
        let values = spec.sample_params(i);
        assert!(values.len() == spec.meta().params.len());
        match spec.scenario_for(i) {
            Ok(scn) => {
                if let Err(e) = scn.check() {
                    clean(&e);
                }
            }
            Err(e) => clean(&e),
        }
    }
});
