//! Per-controller statistics and worst cases, and the `summary.json` / `summary.md` texts.

use super::meta::{LaneRecord, ShardInfo, SweepJson, SweepMeta};
use super::params::ParamValue;
use super::runs::{runs_csv, RunRow, METRICS};
use crate::controllers::ControllerId;
use crate::error::Result;
use crate::output::json_bytes;
use crate::status::RunStatus;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// Statistics of one metric over the ok runs of a controller.
///
/// Percentiles use linear interpolation between order statistics (numpy's default, "type 7"):
/// with the `n` values sorted ascending as `x[0..n]`, the `p`-quantile is at rank
/// `h = (n - 1) p`, `x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h])`. The median is
/// the 0.5-quantile by the same rule; the mean is the sum in sample order divided by `n`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Stats {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 5th percentile.
    pub p5: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// The `p`-quantile (`0 <= p <= 1`) of values sorted ascending, by linear interpolation (see
/// [`Stats`]); `None` for no values.
pub(crate) fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

impl Stats {
    /// Statistics of the values (in the given order for the mean); `None` for no values.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut s = values.to_vec();
        s.sort_by(f64::total_cmp);
        let q = |p| quantile(&s, p).expect("non-empty");
        Some(Stats {
            n: s.len(),
            mean: values.iter().sum::<f64>() / values.len() as f64,
            median: q(0.5),
            p5: q(0.05),
            p95: q(0.95),
            min: s[0],
            max: s[s.len() - 1],
        })
    }
}

/// The worst run of a controller, with what is needed to re-run it alone
/// (`SweepSpec::scenario_for(sample)`).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct WorstCase {
    /// Why this run: `first failed run` or `largest rms_e`.
    pub reason: String,
    /// Sample index.
    pub sample: usize,
    /// Status of the run.
    pub status: RunStatus,
    /// Its `rms_e`, if defined.
    pub rms_e: Option<f64>,
    /// Its message, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// The parameter values of the sample (path -> value).
    pub params: BTreeMap<String, ParamValue>,
}

/// The summary of one controller over the rows of a sweep.
///
/// The worst case ([`Summary::worst`]) is the first failed run (smallest sample index with status
/// not `ok`) if any run failed; otherwise the ok run with the largest `rms_e` (the smallest sample
/// index among ties); `None` if there is neither. [`Summary::worst_ok`] is always the latter.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    /// Controller.
    pub controller: ControllerId,
    /// Number of runs.
    pub runs: usize,
    /// Number of runs with status `ok`.
    pub ok: usize,
    /// `ok / runs` (`None` without runs).
    pub success_rate: Option<f64>,
    /// Number of runs per status.
    pub statuses: BTreeMap<RunStatus, usize>,
    /// Statistics of each metric over the ok runs where it is defined (`None`: no value).
    pub metrics: BTreeMap<String, Option<Stats>>,
    /// The worst run: the first failed run if any failed, else the ok run with the largest
    /// `rms_e`.
    pub worst: Option<WorstCase>,
    /// The ok run with the largest `rms_e` (the smallest sample index among ties), whether or not
    /// other runs failed.
    pub worst_ok: Option<WorstCase>,
    /// Per requirement (by name) over the runs to which it applies (every status): the fraction
    /// that hold it and the worst margin. Empty without requirements.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub requirements: BTreeMap<String, crate::requirements::RequirementSummary>,
}

/// The per-controller summaries of `rows` (sorted by sample), in `controllers` order; `params`
/// names the parameter values of the rows.
pub fn summarize(controllers: &[ControllerId], params: &[String], rows: &[RunRow]) -> Vec<Summary> {
    controllers
        .iter()
        .map(|c| {
            let mine: Vec<&RunRow> = rows.iter().filter(|r| r.controller == *c).collect();
            let ok: Vec<&RunRow> = mine.iter().copied().filter(|r| r.status.is_ok()).collect();
            let mut statuses = BTreeMap::new();
            for r in &mine {
                *statuses.entry(r.status).or_insert(0) += 1;
            }
            let metrics = METRICS
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    let v: Vec<f64> = ok.iter().filter_map(|r| r.metrics[k]).collect();
                    (m.to_string(), Stats::of(&v))
                })
                .collect();
            let case = |r: &RunRow, reason: &str| WorstCase {
                reason: reason.into(),
                sample: r.sample,
                status: r.status,
                rms_e: r.metrics[0],
                message: r.message.clone(),
                params: params
                    .iter()
                    .cloned()
                    .zip(r.params.iter().copied())
                    .collect(),
            };
            let first_failed = mine
                .iter()
                .find(|r| !r.status.is_ok())
                .map(|r| case(r, "first failed run"));
            let mut largest: Option<(&RunRow, f64)> = None;
            for r in &ok {
                if let Some(e) = r.metrics[0] {
                    if largest.is_none_or(|(_, b)| e > b) {
                        largest = Some((r, e));
                    }
                }
            }
            let worst_ok = largest.map(|(r, _)| case(r, "largest rms_e"));
            Summary {
                controller: c.clone(),
                runs: mine.len(),
                ok: ok.len(),
                success_rate: (!mine.is_empty()).then(|| ok.len() as f64 / mine.len() as f64),
                statuses,
                metrics,
                worst: first_failed.or_else(|| worst_ok.clone()),
                worst_ok,
                requirements: crate::requirements::summarise(mine.iter().map(|r| &r.requirements)),
            }
        })
        .collect()
}

/// The result of a sweep (or of a merge): its metadata, rows and summaries.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// The sweep.
    pub meta: SweepMeta,
    /// The shard the rows cover (`(0, 1)` for the whole sweep).
    pub shard: (usize, usize),
    /// For merged outcomes: how many shards were merged.
    pub merged_from_shards: Option<usize>,
    /// The rows, sorted by (sample, controller order).
    pub rows: Vec<RunRow>,
    /// One summary per controller, in controller order.
    pub summaries: Vec<Summary>,
}

/// Sort rows by (sample, controller order).
fn sort_rows(rows: &mut [RunRow], controllers: &[ControllerId]) {
    let pos = |c: &ControllerId| {
        controllers
            .iter()
            .position(|x| x == c)
            .unwrap_or(usize::MAX)
    };
    rows.sort_by_key(|a| (a.sample, pos(&a.controller)));
}

/// Build an outcome from rows (sorts them and computes the summaries).
pub(crate) fn outcome_from_rows(
    meta: SweepMeta,
    shard: (usize, usize),
    mut rows: Vec<RunRow>,
) -> SweepOutcome {
    sort_rows(&mut rows, &meta.controllers);
    let summaries = summarize(&meta.controllers, &meta.params, &rows);
    SweepOutcome {
        meta,
        shard,
        merged_from_shards: None,
        rows,
        summaries,
    }
}

#[derive(Serialize)]
struct SummaryJson<'a> {
    sweep: &'a str,
    kind: &'a str,
    samples_total: usize,
    samples: usize,
    controllers: &'a [ControllerId],
    params: &'a [String],
    percentiles: &'static str,
    worst_case: &'static str,
    per_controller: &'a [Summary],
    #[serde(skip_serializing_if = "Option::is_none")]
    lanes: Option<LaneRecord>,
}

const PERCENTILE_RULE: &str =
    "linear interpolation between order statistics (numpy default): rank h = (n-1) p";
const WORST_RULE: &str =
    "worst: the first failed run (smallest sample index, status not ok) if any failed, else the ok run with the largest rms_e; worst_ok: the ok run with the largest rms_e";

impl SweepOutcome {
    /// The bytes of `runs.csv`.
    pub fn runs_csv(&self) -> Result<Vec<u8>> {
        let reqs = super::runs::requirements_named(
            &self.meta.requirements,
            std::path::Path::new("sweep.json"),
        )?;
        runs_csv(&self.meta.params, &reqs, &self.rows)
    }

    fn samples_run(&self) -> usize {
        self.rows
            .iter()
            .map(|r| r.sample)
            .collect::<BTreeSet<_>>()
            .len()
    }

    /// The bytes of `summary.json`.
    pub fn summary_json(&self) -> Vec<u8> {
        json_bytes(&SummaryJson {
            sweep: &self.meta.name,
            kind: &self.meta.kind,
            samples_total: self.meta.samples_total,
            samples: self.samples_run(),
            controllers: &self.meta.controllers,
            params: &self.meta.params,
            percentiles: PERCENTILE_RULE,
            worst_case: WORST_RULE,
            per_controller: &self.summaries,
            lanes: self.meta.lanes,
        })
    }

    /// The text of `summary.md`.
    pub fn summary_md(&self) -> String {
        let m = &self.meta;
        let mut s = String::new();
        let _ = writeln!(s, "# Sweep `{}`\n", m.name);
        let _ = writeln!(
            s,
            "{} with {} of {} samples; controllers: {}; parameters: {}.\n",
            m.kind.replace('_', "-"),
            self.samples_run(),
            m.samples_total,
            m.controllers
                .iter()
                .map(|c| c.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            m.params
                .iter()
                .map(|p| format!("`{p}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(
            s,
            "Statistics over the ok runs; percentiles by {PERCENTILE_RULE}.\n"
        );
        let _ = writeln!(s, "| controller | runs | ok | success rate | statuses |");
        let _ = writeln!(s, "|---|---:|---:|---:|---|");
        for c in &self.summaries {
            let st: Vec<String> = c
                .statuses
                .iter()
                .map(|(k, v)| format!("{k}: {v}"))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                c.controller,
                c.runs,
                c.ok,
                c.success_rate
                    .map(|r| format!("{:.1}%", 100.0 * r))
                    .unwrap_or_else(|| "-".into()),
                st.join(", ")
            );
        }
        if self.summaries.iter().any(|c| !c.requirements.is_empty()) {
            let _ = writeln!(
                s,
                "\n## Requirements\n\nOver every run to which a requirement applies; the margin is the signed distance to violation (negative: violated).\n"
            );
            let _ = writeln!(
                s,
                "| controller | requirement | runs | satisfied | worst margin |"
            );
            let _ = writeln!(s, "|---|---|---:|---:|---:|");
            for c in &self.summaries {
                for (name, r) in &c.requirements {
                    let _ = writeln!(
                        s,
                        "| {} | {name} | {} | {:.1}% | {} |",
                        c.controller,
                        r.runs,
                        100.0 * r.fraction_satisfied,
                        r.worst_margin.map(num).unwrap_or_else(|| "-".into())
                    );
                }
            }
        }
        for metric in METRICS {
            let _ = writeln!(s, "\n## {metric}\n");
            let _ = writeln!(
                s,
                "| controller | n | mean | median | p5 | p95 | min | max |"
            );
            let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
            for c in &self.summaries {
                match c.metrics.get(metric).copied().flatten() {
                    Some(st) => {
                        let _ = writeln!(
                            s,
                            "| {} | {} | {} | {} | {} | {} | {} | {} |",
                            c.controller,
                            st.n,
                            num(st.mean),
                            num(st.median),
                            num(st.p5),
                            num(st.p95),
                            num(st.min),
                            num(st.max)
                        );
                    }
                    None => {
                        let _ = writeln!(s, "| {} | 0 | - | - | - | - | - | - |", c.controller);
                    }
                }
            }
        }
        let _ = writeln!(s, "\n## Worst cases\n");
        let _ = writeln!(s, "{WORST_RULE}.\n");
        let _ = writeln!(
            s,
            "| controller | sample | why | status | rms_e | parameters | message |"
        );
        let _ = writeln!(s, "|---|---:|---|---|---:|---|---|");
        for c in &self.summaries {
            let cases = [c.worst.as_ref(), c.worst_ok.as_ref()];
            for (k, w) in cases.iter().enumerate() {
                let Some(w) = w else { continue };
                if k == 1 && c.worst.as_ref() == Some(w) {
                    continue;
                }
                let p: Vec<String> = w.params.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} |",
                    c.controller,
                    w.sample,
                    w.reason,
                    w.status,
                    w.rms_e.map(num).unwrap_or_else(|| "-".into()),
                    p.join(", "),
                    w.message
                        .as_deref()
                        .unwrap_or("")
                        .replace('|', "\\|")
                        .replace('\n', " ")
                );
            }
        }
        s
    }

    /// The content of `sweep.json`.
    pub fn sweep_json(&self) -> SweepJson {
        SweepJson {
            meta: self.meta.clone(),
            shard: ShardInfo {
                index: self.shard.0,
                count: self.shard.1,
            },
            runs: self.rows.len(),
            merged_from_shards: self.merged_from_shards,
        }
    }
}

fn num(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e5) {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::outcome_from_rows;
    use super::*;
    use crate::controllers::ControllerKind;
    use crate::sweep::meta::SweepMeta;

    #[test]
    fn quantiles_by_linear_interpolation() {
        let v = [4.0, 1.0, 3.0, 2.0, 5.0];
        let s = Stats::of(&v).unwrap();
        assert_eq!(s.n, 5);
        assert_eq!(s.mean, 3.0);
        assert_eq!(s.median, 3.0);
        // h = 4 * 0.05 = 0.2 -> 1 + 0.2 * (2 - 1); h = 3.8 -> 4 + 0.8 * (5 - 4).
        assert!((s.p5 - 1.2).abs() < 1e-12, "{}", s.p5);
        assert!((s.p95 - 4.8).abs() < 1e-12, "{}", s.p95);
        assert_eq!((s.min, s.max), (1.0, 5.0));
        let even = Stats::of(&[10.0, 0.0, 30.0, 20.0]).unwrap();
        assert_eq!(even.median, 15.0);
        assert_eq!(even.mean, 15.0);
        assert!((even.p95 - 28.5).abs() < 1e-12, "{}", even.p95);
        let one = Stats::of(&[7.0]).unwrap();
        assert_eq!((one.median, one.p5, one.p95), (7.0, 7.0, 7.0));
        assert!(Stats::of(&[]).is_none());
        assert_eq!(quantile(&[1.0, 2.0], 0.0), Some(1.0));
        assert_eq!(quantile(&[1.0, 2.0], 1.0), Some(2.0));
    }

    #[test]
    fn worst_case_rules() {
        let row = |sample, status: &str, rms: Option<f64>| RunRow {
            sample,
            controller: ControllerKind::C30.into(),
            params: vec![ParamValue::Float(sample as f64 / 10.0)],
            status: status.parse().unwrap(),
            metrics: {
                let mut m = [None; neurotrack_core::N_METRICS];
                m[0] = rms;
                m
            },
            message: None,
            requirements: Default::default(),
        };
        let c: Vec<ControllerId> = vec![ControllerKind::C30.into()];
        let p = vec!["initial_pose.x".to_string()];
        let meta = |rows| {
            outcome_from_rows(
                SweepMeta {
                    format: 1,
                    name: "t".into(),
                    kind: "grid".into(),
                    samples_total: 4,
                    controllers: c.clone(),
                    params: p.clone(),
                    requirements: Vec::new(),
                    definition: serde_json::Value::Null,
                    base_scenario: serde_json::Value::Null,
                    lanes: None,
                },
                (0, 1),
                rows,
            )
        };
        let o = meta(vec![
            row(0, "ok", Some(1.0)),
            row(1, "ok", Some(3.0)),
            row(2, "ok", Some(3.0)),
        ]);
        let w = o.summaries[0].worst.as_ref().unwrap();
        assert_eq!((w.sample, w.reason.as_str()), (1, "largest rms_e"));
        assert_eq!(w.params["initial_pose.x"], ParamValue::Float(0.1));
        let o = meta(vec![
            row(3, "diverged", None),
            row(0, "ok", Some(9.0)),
            row(2, "invalid", None),
        ]);
        let s = &o.summaries[0];
        let w = s.worst.as_ref().unwrap();
        assert_eq!((w.sample, w.reason.as_str()), (2, "first failed run"));
        let w = s.worst_ok.as_ref().unwrap();
        assert_eq!(
            (w.sample, w.reason.as_str(), w.rms_e),
            (0, "largest rms_e", Some(9.0))
        );
        assert_eq!(s.success_rate, Some(1.0 / 3.0));
        assert_eq!(s.statuses[&RunStatus::Diverged], 1);
        assert_eq!(s.metrics["rms_e"].unwrap().n, 1);
        assert!(s.metrics["max_e"].is_none());
    }
}
