//! The embedded presets and `base` inheritance (deep merge of TOML tables).

use crate::error::{Error, Result};

/// The embedded presets: `(name, TOML text)`.
pub const PRESETS: &[(&str, &str)] = &[
    ("paper", include_str!("../../presets/paper.toml")),
    (
        "paper-as-printed",
        include_str!("../../presets/paper-as-printed.toml"),
    ),
    (
        "paper-identifier",
        include_str!("../../presets/paper-identifier.toml"),
    ),
    ("circle", include_str!("../../presets/circle.toml")),
    (
        "figure-eight",
        include_str!("../../presets/figure-eight.toml"),
    ),
    ("line", include_str!("../../presets/line.toml")),
    ("slip", include_str!("../../presets/slip.toml")),
    ("noisy", include_str!("../../presets/noisy.toml")),
    ("waypoints", include_str!("../../presets/waypoints.toml")),
];
/// Deep-merge `over` into `base` (tables merge key by key; other values replace).
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            // A table that changes its `kind` (e.g. the reference) is replaced, not merged.
            (Some(toml::Value::Table(b)), toml::Value::Table(o))
                if o.get("kind").is_none() || o.get("kind") == b.get("kind") =>
            {
                merge(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

pub(super) fn parse_table(text: &str, what: &str) -> Result<toml::Table> {
    text.parse::<toml::Table>()
        .map_err(|e| Error::parse(what, e))
}

pub(super) fn resolve(mut table: toml::Table, depth: usize) -> Result<toml::Table> {
    let Some(base) = table.remove("base") else {
        return Ok(table);
    };
    let name = base
        .as_str()
        .ok_or_else(|| Error::config("base", "must be the name of a preset (a string)"))?;
    if depth > 8 {
        return Err(Error::config(
            "base",
            "presets inherit too deeply (a cycle?)",
        ));
    }
    let text = preset_text(name)?;
    let mut resolved = resolve(parse_table(text, name)?, depth + 1)?;
    merge(&mut resolved, table);
    Ok(resolved)
}

/// The TOML text of a preset.
pub fn preset_text(name: &str) -> Result<&'static str> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            let names: Vec<_> = PRESETS.iter().map(|(n, _)| *n).collect();
            let hint =
                suggestion(name).map_or(String::new(), |n| format!(" (did you mean `{n}`?)"));
            Error::config(
                "preset",
                format!("unknown preset `{name}`{hint}; known: {}", names.join(", ")),
            )
        })
}

/// The closest preset name to a misspelt one, when it is close enough to be a typo (at most
/// one edit per three characters, and at least one).
fn suggestion(name: &str) -> Option<&'static str> {
    let normalised = name.to_lowercase().replace(['_', ' '], "-");
    PRESETS
        .iter()
        .map(|(n, _)| (crate::controllers::kind::edit_distance(&normalised, n), *n))
        .filter(|(d, n)| *d <= (n.len() / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| n)
}

/// Check every float of a TOML value is finite; report the first offender's dotted path.
pub(super) fn check_finite(v: &toml::Value, path: &str) -> Result<()> {
    match v {
        toml::Value::Float(x) if !x.is_finite() => {
            Err(Error::config(path, "must be a finite number"))
        }
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                check_finite(v, &p)?;
            }
            Ok(())
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                check_finite(v, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    // Every embedded preset parses, validates, and its printed TOML parses back to the same
    // scenario (the schema accepts what it writes).
    #[test]
    fn every_preset_parses_and_round_trips() {
        assert!(PRESETS.len() >= 9);
        for (name, _) in PRESETS {
            let scn = Scenario::preset(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            scn.check().unwrap_or_else(|e| panic!("{name}: {e}"));
            let back = Scenario::from_toml_str(&scn.to_toml(), name).unwrap();
            assert_eq!(back, scn, "{name}");
        }
    }

    // A misspelt preset gets the closest name; a name far from every preset gets none.
    #[test]
    fn unknown_preset_suggests_the_closest_name() {
        for (typo, want) in [
            ("papr", "paper"),
            ("Paper", "paper"),
            ("paper_as_printed", "paper-as-printed"),
            ("circel", "circle"),
            ("figure_eigth", "figure-eight"),
            ("waypoint", "waypoints"),
        ] {
            let msg = Scenario::preset(typo).unwrap_err().to_string();
            assert!(
                msg.contains(&format!("did you mean `{want}`")),
                "{typo}: {msg}"
            );
            assert!(msg.contains("known: paper,"), "{msg}");
        }
        let msg = Scenario::preset("quadrotor").unwrap_err().to_string();
        assert!(!msg.contains("did you mean"), "{msg}");
        assert!(msg.contains("unknown preset `quadrotor`"), "{msg}");
    }

    // Every sweep file of the repository parses against its base scenario.
    #[test]
    fn every_sweep_file_parses() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "toml") {
                // `*-scenario.toml` files are the scenarios that sweep files name as their base.
                if p.to_string_lossy().ends_with("-scenario.toml") {
                    let scn =
                        Scenario::from_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                    scn.check()
                        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                } else {
                    crate::sweep::SweepSpec::from_file(&p)
                        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                }
                n += 1;
            }
        }
        assert!(n > 0, "no sweep files in {}", dir.display());
    }
}
