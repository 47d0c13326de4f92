//! Golden traces: the conformance kit. A small set of closed-loop runs (3 scenarios x 3
//! controllers, 2,000 steps each) recorded as digests plus a few samples, which the CLI, the Rust
//! API, Python and the C ABI reproduce bit for bit
//! (`crates/neurotrack/tests/golden/traces.json`; docs/testing.md, "Golden traces", says how a
//! new binding proves itself against it).
//!
//! Each trace has two parts:
//! - **the run**: the series of `neurotrack run` (`t, x, y, theta, theta_d, v, omega` at every
//!   step `k = 0..=steps`, the columns of timeseries.csv), as a [`Digest`] and the rows at
//!   [`SAMPLE_STEPS`];
//! - **the loop**: the command `(v, omega)` of the controller's `ControlLoop` (period `dt`, the
//!   scenario's saturation), updated at every step's `t` with the run's pose `(x, y, theta)` and
//!   the reference sample at `t` with the run's (continuous) `theta_d`, as a digest and samples.
//!   This is what a robot program computes through the C ABI or Python's `ControlLoop`.

use crate::controllers::ControllerKind;
use crate::error::{Error, Result};
use crate::runner::{run, RunOptions, RunResult};
use crate::scenario::Scenario;
use crate::scenario_loop::{loop_config, reference_sample, scenario_loop};
use neurotrack_core::Pose;
use serde::{Deserialize, Serialize};

/// Version of the golden file's format.
pub const GOLDEN_FORMAT: u32 = 1;
/// The scenarios and controllers of the kit.
pub const GOLDEN_CASES: [(&str, ControllerKind); 9] = [
    ("paper", ControllerKind::C30),
    ("paper", ControllerKind::DnnIsm),
    ("paper", ControllerKind::SuperTwisting),
    ("circle", ControllerKind::C30),
    ("circle", ControllerKind::Kanayama),
    ("circle", ControllerKind::SuperTwisting),
    ("slip", ControllerKind::C30),
    ("slip", ControllerKind::DnnIsm),
    ("slip", ControllerKind::SuperTwisting),
];
/// Steps per trace.
pub const GOLDEN_STEPS: usize = 2000;
/// The steps whose rows are recorded in full.
pub const SAMPLE_STEPS: [usize; 4] = [0, 1, 1000, 2000];
/// The run's columns, in digest order.
pub const SERIES_COLUMNS: [&str; 7] = ["t", "x", "y", "theta", "theta_d", "v", "omega"];
/// What [`Digest`] computes, as the golden file states it.
pub const DIGEST_RULE: &str = "FNV-1a 64 over the 8 little-endian bytes of each f64, row by row, columns in order (offset basis 0xcbf29ce484222325, prime 0x100000001b3), as 16 lowercase hex digits";

/// FNV-1a 64 over the little-endian bytes of a sequence of `f64` ([`DIGEST_RULE`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest(u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    /// Add one value.
    pub fn push(&mut self, x: f64) {
        for b in x.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// Add a row.
    pub fn push_all(&mut self, xs: &[f64]) {
        for x in xs {
            self.push(*x);
        }
    }

    /// The digest as 16 lowercase hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// One trace of the kit.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct GoldenTrace {
    /// The preset.
    pub scenario: String,
    /// The controller.
    pub controller: ControllerKind,
    /// Steps (`duration = steps x dt`).
    pub steps: usize,
    /// The step, s.
    pub dt: f64,
    /// The digest of the run's series.
    pub series_digest: String,
    /// `(k, row)` at [`SAMPLE_STEPS`], the row in [`SERIES_COLUMNS`] order.
    pub series_samples: Vec<(usize, [f64; 7])>,
    /// The digest of the loop's commands `(v, omega)`.
    pub loop_digest: String,
    /// `(k, [v, omega])` at [`SAMPLE_STEPS`].
    pub loop_samples: Vec<(usize, [f64; 2])>,
}

/// The golden file.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct GoldenFile {
    /// [`GOLDEN_FORMAT`].
    pub format: u32,
    /// [`DIGEST_RULE`].
    pub digest: String,
    /// [`SERIES_COLUMNS`].
    pub series_columns: Vec<String>,
    /// The traces, in [`GOLDEN_CASES`] order.
    pub traces: Vec<GoldenTrace>,
}

/// The scenario of a trace: the preset over `GOLDEN_STEPS` of its `dt`.
pub fn golden_scenario(preset: &str) -> Result<Scenario> {
    let mut scn = Scenario::preset(preset)?;
    scn.duration = GOLDEN_STEPS as f64 * scn.dt;
    Ok(scn)
}

/// A run's row in [`SERIES_COLUMNS`] order.
pub fn series_row(r: &crate::runner::Row) -> [f64; 7] {
    [r.t, r.x, r.y, r.theta, r.theta_d, r.v, r.omega]
}

/// The digest and samples of rows given in [`SERIES_COLUMNS`] (or any fixed) order.
pub fn digest_rows<const N: usize>(rows: &[[f64; N]]) -> (String, Vec<(usize, [f64; N])>) {
    let mut d = Digest::default();
    for row in rows {
        d.push_all(row);
    }
    let samples = SAMPLE_STEPS
        .iter()
        .filter(|k| **k < rows.len())
        .map(|k| (*k, rows[*k]))
        .collect();
    (d.hex(), samples)
}

/// The loop's commands along a run: the `ControlLoop` of `kind` updated with the run's poses.
pub fn loop_commands(
    scn: &Scenario,
    kind: ControllerKind,
    run: &RunResult,
) -> Result<Vec<[f64; 2]>> {
    let (mut lp, _) = scenario_loop(scn, kind, scn.dt, loop_config(scn, scn.dt))?;
    run.series
        .iter()
        .map(|row| {
            let r = reference_sample(scn, row.t, Some(row.theta_d))?;
            let u = lp
                .update(row.t, Pose::new(row.x, row.y, row.theta), r)
                .map_err(|e| Error::config("control_loop", e.to_string()))?;
            Ok([u.v, u.omega])
        })
        .collect()
}

/// The trace of `(preset, kind)` computed through the Rust API.
pub fn golden_trace(preset: &str, kind: ControllerKind) -> Result<GoldenTrace> {
    let scn = golden_scenario(preset)?;
    let r = run(&scn, kind, RunOptions::default())?;
    if r.series.len() != GOLDEN_STEPS + 1 {
        return Err(Error::config(
            "golden",
            format!(
                "{preset} / {kind} stopped after {} of {GOLDEN_STEPS} steps: a golden trace is a complete run",
                r.series.len().saturating_sub(1)
            ),
        ));
    }
    let rows: Vec<[f64; 7]> = r.series.iter().map(series_row).collect();
    let (series_digest, series_samples) = digest_rows(&rows);
    let (loop_digest, loop_samples) = digest_rows(&loop_commands(&scn, kind, &r)?);
    Ok(GoldenTrace {
        scenario: preset.to_string(),
        controller: kind,
        steps: GOLDEN_STEPS,
        dt: scn.dt,
        series_digest,
        series_samples,
        loop_digest,
        loop_samples,
    })
}

/// Every trace of the kit, computed through the Rust API (the golden file's content).
pub fn golden_file() -> Result<GoldenFile> {
    Ok(GoldenFile {
        format: GOLDEN_FORMAT,
        digest: DIGEST_RULE.to_string(),
        series_columns: SERIES_COLUMNS.iter().map(|c| c.to_string()).collect(),
        traces: GOLDEN_CASES
            .iter()
            .map(|(p, k)| golden_trace(p, *k))
            .collect::<Result<_>>()?,
    })
}
