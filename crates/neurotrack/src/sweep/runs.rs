//! The runs table `runs.csv`: one row per (sample, controller).

use super::params::ParamValue;
use crate::controllers::ControllerId;
use crate::error::{Error, Result};
use crate::output::printable;
use crate::requirements::{csv_cells, csv_columns, parse_csv_cells, RequirementsJson};
use crate::status::RunStatus;
use neurotrack_core::{Requirement, N_METRICS};
use std::path::Path;

/// The metrics of a run, in column order of `runs.csv` (the names of
/// [`Metrics::NAMES`](neurotrack_core::Metrics::NAMES)).
pub const METRICS: [&str; N_METRICS] = neurotrack_core::Metrics::NAMES;

/// One row of `runs.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRow {
    /// Sample index.
    pub sample: usize,
    /// Controller.
    pub controller: ControllerId,
    /// Parameter values, in `SweepSpec::params` order.
    pub params: Vec<ParamValue>,
    /// `ok`, `barrier_violated`, `diverged`, `invalid` (the sample's scenario is invalid) or
    /// `panicked` (a bug: the run panicked).
    pub status: RunStatus,
    /// The metrics, in [`METRICS`] order (`None` when not defined).
    pub metrics: [Option<f64>; N_METRICS],
    /// Diagnosis when status is not ok.
    pub message: Option<String>,
    /// The margins of the sweep's requirements.
    pub requirements: RequirementsJson,
}

impl RunRow {
    /// The value of a metric by name.
    pub fn metric(&self, name: &str) -> Option<f64> {
        METRICS
            .iter()
            .position(|m| *m == name)
            .and_then(|k| self.metrics[k])
    }
}

/// The header of `runs.csv` for the given (sorted) parameter paths and requirements: `sample`,
/// `controller`, the paths, `status`, the metrics, three columns per requirement
/// (`NAME_margin`, `NAME_satisfied`, `NAME_t_worst`) and `message`.
pub(crate) fn runs_csv_header(params: &[String], requirements: &[Requirement]) -> Vec<String> {
    let mut h = vec!["sample".to_string(), "controller".to_string()];
    h.extend(params.iter().cloned());
    h.push("status".into());
    h.extend(METRICS.iter().map(|m| m.to_string()));
    h.extend(requirements.iter().flat_map(|r| csv_columns(*r)));
    h.push("message".into());
    h
}

/// The requirements named in a sweep.json (`what` names it in the message).
pub(crate) fn requirements_named(names: &[String], what: &Path) -> Result<Vec<Requirement>> {
    names
        .iter()
        .map(|n| {
            Requirement::ALL
                .into_iter()
                .find(|r| r.name() == n)
                .ok_or_else(|| {
                    Error::io(
                        what,
                        format!(
                            "field `requirements`: unknown requirement `{}`",
                            printable(n)
                        ),
                    )
                })
        })
        .collect()
}

/// The bytes of `runs.csv`.
pub(crate) fn runs_csv(
    params: &[String],
    requirements: &[Requirement],
    rows: &[RunRow],
) -> Result<Vec<u8>> {
    let e = |e: csv::Error| Error::csv("runs.csv", e);
    let mut w = csv::Writer::from_writer(Vec::with_capacity(rows.len() * 160 + 200));
    w.write_record(runs_csv_header(params, requirements))
        .map_err(e)?;
    for r in rows {
        let mut rec = vec![r.sample.to_string(), r.controller.to_string()];
        rec.extend(r.params.iter().map(|v| v.cell()));
        rec.push(r.status.as_str().to_string());
        rec.extend(
            r.metrics
                .iter()
                // A non-finite metric is not defined: an empty cell (null), as in JSON.
                .map(|m| {
                    m.filter(|x| x.is_finite())
                        .map(|x| format!("{x:?}"))
                        .unwrap_or_default()
                }),
        );
        for q in requirements {
            rec.extend(csv_cells(r.requirements.get(*q)));
        }
        rec.push(r.message.clone().unwrap_or_default());
        w.write_record(&rec).map_err(e)?;
    }
    w.into_inner()
        .map_err(|err| Error::io("runs.csv", err.into_error()))
}

/// Parse `runs.csv` written by [`runs_csv`] from a reader (the header must match `params` and
/// `requirements`; streamed: only one record is held at a time besides the
/// rows); the rows are reserved fallibly, so a table too large for the memory available is
/// refused with an error naming `what`, never an abort.
pub(super) fn parse_runs_from<R: std::io::Read>(
    reader: R,
    params: &[String],
    requirements: &[Requirement],
    what: &Path,
) -> Result<Vec<RunRow>> {
    let bad = |m: String| Error::io(what, m);
    let mut rd = csv::ReaderBuilder::new().from_reader(reader);
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| Error::csv(what, e))?
        .iter()
        .map(String::from)
        .collect();
    let want = runs_csv_header(params, requirements);
    if header != want {
        return Err(bad(format!(
            "header `{}` does not match the sweep's `{}`",
            printable(&header.join(",")),
            printable(&want.join(","))
        )));
    }
    let np = params.len();
    let mut rows = Vec::new();
    for (line, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| Error::csv(what, e))?;
        let row_err = |m: &str| bad(format!("row {}: {m}", line + 1));
        let sample = rec[0].parse::<usize>().map_err(|_| {
            row_err(&format!(
                "field `sample` = `{}` is not a sample index",
                printable(&rec[0])
            ))
        })?;
        let params = (0..np)
            .map(|k| {
                ParamValue::parse_cell(&rec[2 + k])
                    .filter(|v| !matches!(v, ParamValue::Float(x) if !x.is_finite()))
                    .ok_or_else(|| {
                        row_err(&format!(
                            "field `{}` = `{}` is not a finite number",
                            printable(&params[k]),
                            printable(&rec[2 + k])
                        ))
                    })
            })
            .collect::<Result<Vec<_>>>()?;
        let mut metrics = [None; N_METRICS];
        for (k, m) in metrics.iter_mut().enumerate() {
            *m = parse_metric(&rec[3 + np + k], METRICS[k]).map_err(|m| row_err(&m))?;
        }
        let status: RunStatus = rec[2 + np].parse().map_err(|_| {
            row_err(&format!(
                "field `status`: unknown status `{}`",
                printable(&rec[2 + np])
            ))
        })?;
        let mut reqs = RequirementsJson::default();
        for (q, r) in requirements.iter().enumerate() {
            let c = 3 + np + N_METRICS + 3 * q;
            let cells = [&rec[c], &rec[c + 1], &rec[c + 2]];
            let m = parse_csv_cells(
                cells,
                !matches!(status, RunStatus::Ok | RunStatus::NotTracking),
            )
            .map_err(|m| row_err(&format!("field `{}`: {m}", csv_columns(*r)[0])))?;
            reqs.set(*r, m);
        }
        let message = &rec[3 + np + N_METRICS + 3 * requirements.len()];
        let field = |name: &str, cell: &str| {
            row_err(&format!(
                "field `{name}`: unknown {name} `{}`",
                printable(cell)
            ))
        };
        if rows.len() == rows.capacity() {
            let more = rows.capacity().clamp(1024, 1 << 20);
            rows.try_reserve(more).map_err(|_| {
                bad(format!(
                    "not enough memory to hold its rows ({} read so far)",
                    rows.len()
                ))
            })?;
        }
        rows.push(RunRow {
            sample,
            controller: ControllerId::parse(&rec[1]).map_err(|_| field("controller", &rec[1]))?,
            params,
            status,
            metrics,
            message: (!message.is_empty()).then(|| message.to_string()),
            requirements: reqs,
        });
    }
    Ok(rows)
}

/// A metric cell of `runs.csv`: empty (not defined) or a finite number; NaN and infinities are
/// never written, so a file holding one was not written by neurotrack.
fn parse_metric(cell: &str, name: &str) -> std::result::Result<Option<f64>, String> {
    if cell.is_empty() {
        return Ok(None);
    }
    match cell.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(Some(x)),
        Ok(_) => Err(format!(
            "field `{name}` = `{}` is not finite (a metric is a finite number or empty)",
            printable(cell)
        )),
        Err(_) => Err(format!(
            "field `{name}` = `{}` is not a number",
            printable(cell)
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::ControllerKind;

    /// A NaN or inf metric is written as an empty cell, never as `NaN`/`inf`.
    #[test]
    fn non_finite_metrics_are_empty_cells() {
        let mut metrics = [None; N_METRICS];
        metrics[0] = Some(f64::NAN);
        metrics[1] = Some(f64::INFINITY);
        metrics[2] = Some(1.0);
        let row = RunRow {
            sample: 0,
            controller: ControllerKind::C30.into(),
            params: vec![],
            status: RunStatus::Diverged,
            metrics,
            message: None,
            requirements: Default::default(),
        };
        let csv = String::from_utf8(runs_csv(&[], &[], &[row]).unwrap()).unwrap();
        let line = csv.lines().nth(1).unwrap();
        assert!(
            !line.to_lowercase().contains("nan") && !line.contains("inf"),
            "{line}"
        );
        assert!(line.contains(",,1.0,"), "{line}");
    }
}
