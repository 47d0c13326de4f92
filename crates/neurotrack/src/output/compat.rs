//! The series CSV, JSON bytes and the run's output set (written through
//! [`OutputDir`](super::OutputDir) and [`OutputSet`](super::OutputSet)).

use super::{CancelToken, Command, Manifest, OutputDir};
use crate::error::{Error, Result};
use crate::runner::{Row, RunResult};
use std::path::Path;

/// Stream a run's series as CSV (header line first) into `w`.
pub fn write_series_csv<W: std::io::Write>(result: &RunResult, w: W) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(w);
    if result.series.is_empty() {
        w.write_record(CSV_HEADER)?;
    }
    for row in &result.series {
        check_row(row)?;
        w.serialize(row)?;
    }
    w.flush()
}

/// The columns of a row that are NaN when not applicable (controllers without a DNN identifier):
/// `e_hat1` ... `w2_norm`, the last 7 of [`CSV_HEADER`].
const NAN_ALLOWED_FROM: usize = 14;

/// No inf or NaN is ever written as a value: every column is finite, except that the identifier's
/// columns may be NaN (not applicable); anything else is a bug, refused as an error.
fn check_row(row: &Row) -> std::io::Result<()> {
    let values = [
        row.t,
        row.x,
        row.y,
        row.theta,
        row.x_d,
        row.y_d,
        row.theta_d,
        row.e1,
        row.e2,
        row.e3,
        row.v,
        row.omega,
        row.d1,
        row.d2,
        row.e_hat1,
        row.e_hat2,
        row.e_hat3,
        row.barrier,
        row.s_norm,
        row.w1_norm,
        row.w2_norm,
    ];
    for (k, v) in values.iter().enumerate() {
        let documented_nan = k >= NAN_ALLOWED_FROM && v.is_nan();
        if !v.is_finite() && !documented_nan {
            return Err(std::io::Error::other(format!(
                "refusing to write the non-finite value {v} in column `{}` at t = {}",
                CSV_HEADER[k], row.t
            )));
        }
    }
    Ok(())
}

/// The CSV text of a run's series (header line first), in memory.
pub fn series_csv(result: &RunResult) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(result.series.len() * 200);
    write_series_csv(result, &mut out).map_err(|e| Error::io("timeseries.csv", e))?;
    Ok(out)
}

/// The columns of timeseries.csv.
pub const CSV_HEADER: &[&str] = &[
    "t", "x", "y", "theta", "x_d", "y_d", "theta_d", "e1", "e2", "e3", "v", "omega", "d1", "d2",
    "e_hat1", "e_hat2", "e_hat3", "barrier", "s_norm", "w1_norm", "w2_norm",
];

/// Pretty JSON of any serialisable value, with a final newline.
pub fn json_bytes<T: serde::Serialize>(v: &T) -> Vec<u8> {
    let mut s = serde_json::to_vec_pretty(v).expect("serialisable");
    s.push(b'\n');
    s
}

/// Write `timeseries.csv` and `metrics.json` of a run into `dir` as one set (see the module
/// documentation): the folder is prepared (refused if it holds foreign files), locked, and both
/// files appear together with the manifest, or neither does. A command prepares the folder
/// itself before simulating and calls [`write_run_into`].
pub fn write_run(dir: &Path, result: &RunResult) -> Result<()> {
    let out = OutputDir::prepare(dir, Command::Run, false)?;
    write_run_into(&out, result, None)?;
    Ok(())
}

/// Write `timeseries.csv` (streamed row by row) and `metrics.json` of a run into the prepared
/// folder `out` as one set, manifest last; `cancel` stops the write (the temporaries are removed
/// and the previous set stays).
pub fn write_run_into(
    out: &OutputDir,
    result: &RunResult,
    cancel: Option<&CancelToken>,
) -> Result<Manifest> {
    let mut set = out.set();
    if let Some(c) = cancel {
        set.cancel_on(c.clone());
    }
    set.write_with("timeseries.csv", |w| write_series_csv(result, w))?;
    set.write("metrics.json", &json_bytes(result))?;
    Ok(set.commit()?)
}
