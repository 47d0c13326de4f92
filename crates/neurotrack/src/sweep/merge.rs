//! Writing a sweep's outputs, and merging shards back into one sweep.

use super::cfg_err;
use super::meta::{SweepJson, SWEEP_JSON_FORMAT};
use super::runs::parse_runs_from;
use super::summary::{outcome_from_rows, SweepOutcome};
use crate::error::{Error, Result};
use crate::limits;
use crate::output::{json_bytes, verify, CancelToken, Command, OutputDir, OutputError};
use std::path::{Path, PathBuf};

/// The largest shard count `merge` accepts from a sweep.json.
const MAX_SHARDS: usize = 100_000;

/// Write `runs.csv`, `summary.json`, `summary.md` and `sweep.json` into `dir` as one set (the
/// folder is prepared for `sweep`: locked, foreign files refused). A command prepares the folder
/// itself before running and calls [`write_outputs_into`].
pub fn write_outputs(dir: &Path, outcome: &SweepOutcome) -> Result<()> {
    let out = OutputDir::prepare(dir, Command::Sweep, false)?;
    write_outputs_into(&out, outcome, None)
}

/// Write `runs.csv`, `summary.json`, `summary.md` and `sweep.json` into the prepared folder `out`
/// as one set, manifest last (all or nothing); `cancel` stops the write.
pub fn write_outputs_into(
    out: &OutputDir,
    outcome: &SweepOutcome,
    cancel: Option<&CancelToken>,
) -> Result<()> {
    let mut set = out.set();
    if let Some(c) = cancel {
        set.cancel_on(c.clone());
    }
    set.write("runs.csv", &outcome.runs_csv()?)?;
    set.write("summary.json", &outcome.summary_json())?;
    set.write("summary.md", outcome.summary_md().as_bytes())?;
    set.write("sweep.json", &json_bytes(&outcome.sweep_json()))?;
    set.commit()?;
    Ok(())
}

/// Merge shard output folders into `out`: their `sweep.json` must describe the same sweep with
/// distinct shards `0..N` (all `N` present), and their rows must cover every (sample,
/// controller) once. Writes the same `runs.csv`, `summary.json` and `summary.md` as an
/// unsharded run (byte for byte), and a `sweep.json` with shard `0/1` and `merged_from_shards`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<SweepOutcome> {
    let out = OutputDir::prepare(out, Command::Merge, false)?;
    merge_into(dirs, &out, None)
}

/// [`merge`] into a folder prepared (for [`Command::Merge`]) before reading the shards; `cancel`
/// stops the write. The inputs are read with size caps, and every count they claim is checked
/// against their contents before anything is allocated from it.
pub fn merge_into(
    dirs: &[PathBuf],
    out: &OutputDir,
    cancel: Option<&CancelToken>,
) -> Result<SweepOutcome> {
    if dirs.is_empty() {
        return Err(cfg_err("merge", "give at least one shard folder"));
    }
    let mut metas: Vec<(PathBuf, SweepJson)> = Vec::new();
    for d in dirs {
        check_shard_set(d)?;
        let p = d.join("sweep.json");
        let text = limits::read_input_text(&p, limits::MAX_SWEEP_JSON_BYTES, "a sweep.json")?;
        let j: SweepJson = serde_json::from_str(&text).map_err(|e| Error::Json {
            what: p.display().to_string(),
            source: e,
        })?;
        if j.meta.format != SWEEP_JSON_FORMAT {
            return Err(Error::io(
                &p,
                format!(
                    "format {} (this build reads {SWEEP_JSON_FORMAT})",
                    j.meta.format
                ),
            ));
        }
        // A bound on the count read from the file before anything is sized by it; a count above
        // the folders given is reported below as the missing shards.
        if j.shard.count == 0 || j.shard.count > MAX_SHARDS {
            return Err(Error::io(
                &p,
                format!(
                    "field `shard.count` = {} is outside 1..={MAX_SHARDS}",
                    j.shard.count
                ),
            ));
        }
        metas.push((p, j));
    }
    let (p0, first) = &metas[0];
    let n = first.shard.count;
    let mut seen = vec![None::<&Path>; n];
    for (p, j) in &metas {
        if j.meta != first.meta {
            return Err(cfg_err(
                "merge",
                format!(
                    "{} and {} are not the same sweep (definition, base scenario, version or lane math differ)",
                    p0.display(),
                    p.display()
                ),
            ));
        }
        if j.shard.count != n {
            return Err(cfg_err(
                "merge",
                format!(
                    "{} is shard {}/{} but {} is one of {n}",
                    p.display(),
                    j.shard.index,
                    j.shard.count,
                    p0.display()
                ),
            ));
        }
        let i = j.shard.index;
        if i >= n {
            return Err(cfg_err(
                "merge",
                format!("{}: bad shard {i}/{n}", p.display()),
            ));
        }
        if let Some(prev) = seen[i] {
            return Err(cfg_err(
                "merge",
                format!(
                    "shard {i}/{n} given twice: {} and {}",
                    prev.display(),
                    p.display()
                ),
            ));
        }
        seen[i] = Some(p);
    }
    let n_missing = seen.iter().filter(|s| s.is_none()).count();
    if n_missing > 0 {
        let missing: Vec<String> = (0..n)
            .filter(|i| seen[*i].is_none())
            .take(10)
            .map(|i| format!("{i}/{n}"))
            .collect();
        let more = if n_missing > missing.len() {
            format!(" and {} more", n_missing - missing.len())
        } else {
            String::new()
        };
        return Err(cfg_err(
            "merge",
            format!("missing shards: {}{more}", missing.join(", ")),
        ));
    }
    let meta = first.meta.clone();
    // Each row of runs.csv takes at least a few bytes: reserve no more than the files can hold.
    let claimed: u64 = metas
        .iter()
        .map(|(_, j)| j.runs as u64)
        .fold(0, u64::saturating_add);
    let mut rows = Vec::new();
    let capacity = limits::bounded_capacity(
        claimed,
        dirs.iter()
            .filter_map(|d| std::fs::metadata(d.join("runs.csv")).ok())
            .map(|m| m.len())
            .fold(0, u64::saturating_add),
        8,
        limits::MAX_RUNS_PER_PROCESS,
    );
    rows.try_reserve(capacity)
        .map_err(|_| out_of_memory(p0, capacity))?;
    for (d, (_, j)) in dirs.iter().zip(&metas) {
        let p = d.join("runs.csv");
        // Streamed, never read whole: each record is capped, the rows reserved fallibly.
        let file = open_table(&p)?;
        let reqs = super::runs::requirements_named(&meta.requirements, &d.join("sweep.json"))?;
        let shard_rows = parse_runs_from(
            RecordCap::new(std::io::BufReader::with_capacity(1 << 16, file)),
            &meta.params,
            &reqs,
            &p,
        )?;
        rows.try_reserve(shard_rows.len())
            .map_err(|_| out_of_memory(&p, shard_rows.len()))?;
        if shard_rows.len() != j.runs {
            return Err(Error::io(
                &p,
                format!(
                    "holds {} rows but field `runs` of its sweep.json says {}",
                    shard_rows.len(),
                    j.runs
                ),
            ));
        }
        if let Some(r) = shard_rows.iter().find(|r| r.sample % n != j.shard.index) {
            return Err(Error::io(
                &p,
                format!(
                    "sample {} does not belong to shard {}/{n}",
                    r.sample, j.shard.index
                ),
            ));
        }
        rows.extend(shard_rows);
    }
    let mut outcome = outcome_from_rows(meta, (0, 1), rows);
    let nc = outcome.meta.controllers.len();
    let Some(expected) = outcome.meta.samples_total.checked_mul(nc) else {
        return Err(Error::io(
            p0,
            format!(
                "field `samples_total` = {} x {nc} controllers overflows a count",
                outcome.meta.samples_total
            ),
        ));
    };
    let complete =
        outcome.rows.len() == expected
            && outcome.rows.iter().enumerate().all(|(k, r)| {
                r.sample == k / nc && r.controller == outcome.meta.controllers[k % nc]
            });
    if !complete {
        return Err(cfg_err(
            "merge",
            format!(
                "the shards hold {} runs, but the sweep needs exactly {expected} ({} samples x {nc} controllers, each (sample, controller) once){}",
                outcome.rows.len(),
                outcome.meta.samples_total,
                if outcome.rows.len() == expected {
                    "; some runs are duplicated or missing"
                } else {
                    ""
                }
            ),
        ));
    }
    outcome.merged_from_shards = Some(n);
    write_outputs_into(out, &outcome, cancel)?;
    Ok(outcome)
}

/// Refuse a shard folder whose output set does not verify against its manifest (e.g. a commit
/// killed half-way, which leaves the files of two sets and no manifest), or whose manifest is not
/// that of a sweep's outputs: only a complete set of `sweep` (or `merge`) is merged.
fn check_shard_set(dir: &Path) -> Result<()> {
    let refuse = |reason: String| {
        Error::io(
            dir,
            format!("not a complete sweep output: {reason}; run this shard again before merging"),
        )
    };
    let m = verify(dir).map_err(|e| match e {
        OutputError::Incomplete { reason, .. } => refuse(reason),
        OutputError::Io { path, source } => refuse(format!("{}: {source}", path.display())),
        other => other.into(),
    })?;
    if !matches!(m.command, Command::Sweep | Command::Merge) {
        return Err(refuse(format!(
            "its manifest was written by `neurotrack {}`",
            m.command
        )));
    }
    for f in ["runs.csv", "sweep.json"] {
        if !m.lists(f) {
            return Err(refuse(format!("its manifest does not list {f}")));
        }
    }
    Ok(())
}

/// Open a shard's `runs.csv`, refusing one larger than [`limits::MAX_TABLE_BYTES`].
fn open_table(p: &Path) -> Result<std::fs::File> {
    let file = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
    let len = file.metadata().map_err(|e| Error::io(p, e))?.len();
    if len > limits::MAX_TABLE_BYTES {
        return Err(limits::LimitError::FileTooLarge {
            path: p.to_path_buf(),
            bytes: len,
            limit: limits::MAX_TABLE_BYTES,
            what: "a runs.csv".into(),
        }
        .into());
    }
    Ok(file)
}

fn out_of_memory(p: &Path, rows: usize) -> Error {
    Error::io(
        p,
        format!(
            "not enough memory to hold {rows} rows of the shards; merge fewer or smaller shards"
        ),
    )
}

/// A reader of a CSV table that fails once one record (a line outside quotes) exceeds
/// [`limits::MAX_RUNS_CSV_RECORD_BYTES`], so that the CSV reader never buffers an unbounded
/// record (e.g. a file of NUL bytes without a line feed). Quotes are counted as the CSV writer
/// writes them (a field with `"` is quoted and its quotes doubled).
struct RecordCap<R> {
    inner: R,
    in_quotes: bool,
    record: u64,
}

impl<R> RecordCap<R> {
    fn new(inner: R) -> Self {
        Self {
            inner,
            in_quotes: false,
            record: 0,
        }
    }
}

impl<R: std::io::Read> std::io::Read for RecordCap<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            match b {
                b'"' => self.in_quotes = !self.in_quotes,
                b'\n' if !self.in_quotes => {
                    self.record = 0;
                    continue;
                }
                _ => {}
            }
            self.record += 1;
            if self.record > limits::MAX_RUNS_CSV_RECORD_BYTES {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!(
                        "a record is longer than {} bytes, the most a row of runs.csv may have (this is not a runs.csv written by neurotrack)",
                        limits::MAX_RUNS_CSV_RECORD_BYTES
                    ),
                ));
            }
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    #[test]
    fn a_record_longer_than_the_cap_fails_the_read() {
        let cap = limits::MAX_RUNS_CSV_RECORD_BYTES as usize;
        let mut ok = Vec::new();
        // Many short lines, and a quoted field with line feeds and doubled quotes: no failure.
        let text = format!("a,b\n{}\"x\n\"\"y\",1\n", "1,2\n".repeat(cap));
        RecordCap::new(text.as_bytes())
            .read_to_end(&mut ok)
            .unwrap();
        assert_eq!(ok, text.as_bytes());
        // One line one byte longer than the cap fails; one of exactly the cap does not.
        let exact = vec![b'x'; cap];
        RecordCap::new(&exact[..])
            .read_to_end(&mut Vec::new())
            .unwrap();
        let long = vec![0u8; cap + 1];
        let e = RecordCap::new(&long[..])
            .read_to_end(&mut Vec::new())
            .unwrap_err();
        assert!(e.to_string().contains("longer than"), "{e}");
        // A line feed inside quotes does not end the record.
        let mut quoted = b"\"".to_vec();
        quoted.extend(std::iter::repeat_n(b'\n', cap + 1));
        assert!(RecordCap::new(&quoted[..])
            .read_to_end(&mut Vec::new())
            .is_err());
    }
}
