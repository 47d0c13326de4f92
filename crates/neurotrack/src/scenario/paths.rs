//! Dotted field paths of a scenario (`disturbance.d1.sines.0.amp`: numeric components index
//! arrays), bounded in length and depth, and the setter that edits a scenario's TOML table by
//! them: what sweeps vary and what [`Scenario::set_paths`](super::Scenario::set_paths) sets.

use crate::error::{Error, Result};
use crate::output::printable;
use crate::scenario::Scenario;

impl Scenario {
    /// Set fields by dotted path (`"disturbance.d2.offset"`, `"controllers.dnn_ism.k.0.1"`:
    /// numeric components index arrays), then parse and validate the result as a scenario file
    /// is: unknown keys, types and finiteness, then, in `run`'s order, the step count
    /// ([`check_steps`](crate::check_steps)) and [`Scenario::check`]. The edits are applied in
    /// order; each path is bounded ([`MAX_PATH_BYTES`], [`MAX_PATH_COMPONENTS`]) before any edit.
    /// On error `self` is unchanged; a path that cannot be set is an error whose field is the path.
    ///
    /// ```
    /// # use neurotrack::Scenario;
    /// let mut scn = Scenario::preset("paper")?;
    /// scn.set_paths([("disturbance.d2.offset", toml::Value::Float(0.2))])?;
    /// assert_eq!(scn.disturbance.d2.offset, 0.2);
    /// assert!(scn.set_paths([("initial_pose.z", toml::Value::Float(1.0))]).is_err());
    /// # Ok::<(), neurotrack::Error>(())
    /// ```
    pub fn set_paths<P: AsRef<str>>(
        &mut self,
        edits: impl IntoIterator<Item = (P, toml::Value)>,
    ) -> Result<()> {
        let edits: Vec<(P, toml::Value)> = edits.into_iter().collect();
        for (path, _) in &edits {
            let path = path.as_ref();
            check_path(path).map_err(|rule| Error::config(short(path), rule))?;
        }
        let mut table: toml::Table =
            toml::from_str(&self.to_toml()).map_err(|e| Error::parse("scenario", e))?;
        for (path, value) in edits {
            let path = path.as_ref();
            set_path(&mut table, path, value)
                .map_err(|rule| Error::config(printable(path), rule))?;
        }
        let new = Scenario::from_table(table, "scenario")?;
        // In `run`'s order: the step count (O(1)) first, then the scenario's rules.
        crate::runner::check_steps(&new)?;
        new.check()?;
        *self = new;
        Ok(())
    }
}

/// A path shortened for an error's field: at most 60 characters, then `...`, escaped.
fn short(path: &str) -> String {
    match path.char_indices().nth(60) {
        Some((i, _)) => format!("{}...", printable(&path[..i])),
        None => printable(path),
    }
}

/// The most components of a parameter path (the deepest path of a scenario,
/// `controllers.dnn_ism.dnn.sigma1.c.0.1`, has 7).
pub const MAX_PATH_COMPONENTS: usize = 16;

/// The longest parameter path, bytes.
pub const MAX_PATH_BYTES: usize = 256;

/// `Err` (a message naming the rule and the path's size) unless `path` has at most
/// [`MAX_PATH_BYTES`] bytes and [`MAX_PATH_COMPONENTS`] components; O(length), before any edit.
pub(crate) fn check_path(path: &str) -> std::result::Result<(), String> {
    let components = path.bytes().filter(|b| *b == b'.').count() + 1;
    if path.len() > MAX_PATH_BYTES || components > MAX_PATH_COMPONENTS {
        return Err(format!(
            "a parameter path has at most {MAX_PATH_COMPONENTS} components and {MAX_PATH_BYTES} bytes; this one has {components} components and {} bytes",
            path.len()
        ));
    }
    Ok(())
}

/// Set `path` (dotted, numeric components index arrays) in `table` to `value`. Missing table keys
/// are created; array indices must exist. A path longer than [`MAX_PATH_BYTES`] or with more
/// than [`MAX_PATH_COMPONENTS`] components is refused before any edit ([`check_path`]).
pub(crate) fn set_path(
    table: &mut toml::Table,
    path: &str,
    value: toml::Value,
) -> std::result::Result<(), String> {
    check_path(path)?;
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("`{}` has an empty component", printable(path)));
    }
    let mut cur: &mut toml::Value = match table.entry(parts[0]) {
        toml::map::Entry::Occupied(o) => o.into_mut(),
        toml::map::Entry::Vacant(v) if parts.len() > 1 => {
            v.insert(toml::Value::Table(toml::Table::new()))
        }
        toml::map::Entry::Vacant(v) => {
            v.insert(value);
            return Ok(());
        }
    };
    if parts.len() == 1 {
        *cur = value;
        return Ok(());
    }
    for (k, part) in parts.iter().enumerate().skip(1) {
        let last = k + 1 == parts.len();
        let prefix = || printable(&parts[..k].join("."));
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(*part)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let len = a.len();
                let i: usize = part.parse().map_err(|_| {
                    let part = printable(part);
                    format!("`{}` is an array: `{part}` must be an index", prefix())
                })?;
                let slot = a.get_mut(i).ok_or_else(|| {
                    format!(
                        "`{}` has {len} entries: index {i} is out of range",
                        prefix()
                    )
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => return Err(format!("`{}` is a value, not a table or array", prefix())),
        };
    }
    unreachable!("the last component returns")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found by the sweep_toml fuzz target: a path with NUL and escape characters was echoed raw.
    #[test]
    fn set_path_messages_escape_control_characters() {
        let mut t: toml::Table = "a = 1\nb = [{ c = 2.0 }]\n".parse().unwrap();
        let v = || toml::Value::Float(0.5);
        for path in ["[\0\0.a.\u{1b}[31m]a.", "b.\u{7}x.c", "a.\0", "b.9\u{1b}.c"] {
            let msg = set_path(&mut t, path, v()).unwrap_err();
            assert!(!msg.chars().any(char::is_control), "{msg:?}");
        }
    }

    #[test]
    fn set_path_rules() {
        let mut t: toml::Table = "a = 1\nb = [{ c = 2.0 }]\n".parse().unwrap();
        set_path(&mut t, "b.0.c", toml::Value::Float(3.5)).unwrap();
        set_path(&mut t, "x.y.z", toml::Value::Integer(4)).unwrap();
        set_path(&mut t, "a", toml::Value::Float(0.5)).unwrap();
        assert_eq!(t["b"][0]["c"].as_float(), Some(3.5));
        assert_eq!(t["x"]["y"]["z"].as_integer(), Some(4));
        assert_eq!(t["a"].as_float(), Some(0.5));
        assert!(set_path(&mut t, "b.1.c", toml::Value::Float(1.0))
            .unwrap_err()
            .contains("out of range"));
        assert!(set_path(&mut t, "b.k", toml::Value::Float(1.0))
            .unwrap_err()
            .contains("index"));
        assert!(set_path(&mut t, "a.q", toml::Value::Float(1.0)).is_err());
        assert!(set_path(&mut t, "a..q", toml::Value::Float(1.0)).is_err());
    }
}
