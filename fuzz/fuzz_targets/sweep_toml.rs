//! Fuzz sweep specs: TOML text -> `SweepSpec` (base scenario, parameter paths, grid or
//! Monte-Carlo design, name rules) -> the per-process cap -> the scenario of a few samples; and
//! every line of the input as a parameter path, set on the paper's resolved table with
//! `sweep::set_path` (deep and long paths). The contract: no panic, no hang, no allocation from
//! an unchecked count, every problem is an `Err` whose message carries no raw control character,
//! an accepted spec's paths and every path `set_path` accepts are within the caps, and every
//! sampled value is finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurotrack::sweep::{check_path, set_path, SweepSpec, MAX_PATH_BYTES, MAX_PATH_COMPONENTS};
use std::path::Path;
use std::sync::OnceLock;

/// The paper preset's resolved table (parsed once).
fn paper_table() -> &'static toml::Table {
    static T: OnceLock<toml::Table> = OnceLock::new();
    T.get_or_init(|| {
        let text = neurotrack::scenario::preset_text("paper").expect("preset");
        neurotrack::Scenario::resolved_table(text, "paper").expect("paper parses")
    })
}

/// One line as a parameter path: refused above the caps (before any edit), else the edited table
/// is a scenario or an `Err`.
fn path_line(line: &str) {
    let components = line.split('.').count();
    let within = line.len() <= MAX_PATH_BYTES && components <= MAX_PATH_COMPONENTS;
    assert_eq!(check_path(line).is_ok(), within, "{} bytes", line.len());
    let mut table = paper_table().clone();
    match set_path(&mut table, line, toml::Value::Float(0.5)) {
        Ok(()) => {
            assert!(within, "a path beyond the caps was set");
            if let Err(e) = neurotrack::Scenario::from_table(table, "fuzz") {
                clean(&e);
            }
        }
        Err(m) => {
            if !within {
                assert_eq!(&table, paper_table(), "edited before refusing");
            }
            assert!(
                !m.chars().any(|c| c.is_control()),
                "raw control character in {m:?}"
            );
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
        assert!(check_path(p).is_ok(), "an accepted path beyond the caps");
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
