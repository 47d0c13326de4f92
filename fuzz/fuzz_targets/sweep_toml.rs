//! Fuzz sweep specs: TOML text -> `SweepSpec` (base scenario, parameter paths, grid or
//! Monte-Carlo design, name rules) -> the per-process cap -> the scenario of a few samples; and
//! every line of the input as a field path, set on the paper preset with
//! `Scenario::set_paths` (deep and long paths). The contract: no panic, no hang, no allocation from
//! an unchecked count, every problem is an `Err` whose message carries no raw control character,
//! an accepted spec's paths and every path `set_paths` accepts are within the caps, and every
//! sampled value is finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurotrack::sweep::{SweepSpec, MAX_PATH_BYTES, MAX_PATH_COMPONENTS};
use std::path::Path;
use std::sync::OnceLock;

/// The paper preset (parsed once).
fn paper() -> &'static neurotrack::Scenario {
    static S: OnceLock<neurotrack::Scenario> = OnceLock::new();
    S.get_or_init(|| neurotrack::Scenario::preset("paper").expect("paper parses"))
}

/// One line as a field path: refused above the caps, and on any refusal the scenario is
/// unchanged and the message clean.
fn path_line(line: &str) {
    let components = line.split('.').count();
    let within = line.len() <= MAX_PATH_BYTES && components <= MAX_PATH_COMPONENTS;
    let mut scn = paper().clone();
    match scn.set_paths([(line, toml::Value::Float(0.5))]) {
        Ok(()) => assert!(within, "a path beyond the caps was set"),
        Err(e) => {
            assert_eq!(&scn, paper(), "edited before refusing");
            clean(&e);
        }
    }
}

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
    for line in text.lines().take(8) {
        path_line(line.trim_matches('"'));
    }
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
    for p in &spec.params {
        let within = p.len() <= MAX_PATH_BYTES && p.split('.').count() <= MAX_PATH_COMPONENTS;
        assert!(within, "an accepted path beyond the caps");
    }
    let n = spec.n_samples();
    let _ = spec.meta();
    for i in [0, 1, n / 2, n.saturating_sub(1)] {
        if i >= n {
            continue;
        }
        let values = spec.sample_params(i);
        assert!(values.len() == spec.meta().params.len());
        assert!(
            values.iter().all(|v| v.as_f64().is_finite()),
            "sample {i} drew a non-finite value: {values:?}"
        );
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
