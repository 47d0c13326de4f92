//! Requirements' margins in the outputs: `requirements` of metrics.json and Python, the
//! requirement columns of runs.csv and the sweep summaries. The semantics are the core's
//! ([`neurotrack_core::Requirements`]).

use neurotrack_core::{Margin, Requirement, RequirementsOutcome};
use serde::{Deserialize, Serialize};

/// One requirement's margin in a run's outputs.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct MarginJson {
    /// The robustness margin (the smallest signed distance to violation over the window), in
    /// the requirement's unit; `null` when not finite.
    pub margin: Option<f64>,
    /// Whether the run holds the requirement.
    pub satisfied: bool,
    /// The time of the smallest distance, s.
    pub t_worst: Option<f64>,
    /// The run stopped inside the window: the margin is the margin up to the stop, capped at 0.
    pub stopped: bool,
}

impl From<Margin> for MarginJson {
    fn from(m: Margin) -> Self {
        let fin = |x: f64| x.is_finite().then_some(x);
        Self {
            margin: fin(m.margin),
            satisfied: m.satisfied(),
            t_worst: fin(m.t_worst),
            stopped: m.stopped,
        }
    }
}

/// The margins of a run, one per requirement that applies to it (`barrier` applies only to the
/// DNN controllers), keyed by the requirement's name.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RequirementsJson {
    /// `requirements.error_after`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_after: Option<MarginJson>,
    /// `requirements.lateral_after`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_after: Option<MarginJson>,
    /// `requirements.v_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_max: Option<MarginJson>,
    /// `requirements.omega_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega_max: Option<MarginJson>,
    /// `requirements.barrier`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub barrier: Option<MarginJson>,
    /// `requirements.no_divergence`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_divergence: Option<MarginJson>,
}

impl RequirementsJson {
    /// The margin of `r`, if it applies to the run.
    pub fn get(&self, r: Requirement) -> Option<MarginJson> {
        *self.slot(r)
    }

    fn slot(&self, r: Requirement) -> &Option<MarginJson> {
        match r {
            Requirement::ErrorAfter => &self.error_after,
            Requirement::LateralAfter => &self.lateral_after,
            Requirement::VMax => &self.v_max,
            Requirement::OmegaMax => &self.omega_max,
            Requirement::Barrier => &self.barrier,
            Requirement::NoDivergence => &self.no_divergence,
        }
    }

    fn slot_mut(&mut self, r: Requirement) -> &mut Option<MarginJson> {
        match r {
            Requirement::ErrorAfter => &mut self.error_after,
            Requirement::LateralAfter => &mut self.lateral_after,
            Requirement::VMax => &mut self.v_max,
            Requirement::OmegaMax => &mut self.omega_max,
            Requirement::Barrier => &mut self.barrier,
            Requirement::NoDivergence => &mut self.no_divergence,
        }
    }

    /// Set the margin of `r`.
    pub fn set(&mut self, r: Requirement, m: Option<MarginJson>) {
        *self.slot_mut(r) = m;
    }

    /// `(requirement, margin)` of those that apply, in [`Requirement::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Requirement, MarginJson)> + '_ {
        Requirement::ALL
            .into_iter()
            .filter_map(|r| self.get(r).map(|m| (r, m)))
    }

    /// Whether no requirement applies.
    pub fn is_empty(&self) -> bool {
        self.iter().next().is_none()
    }

    /// The smallest margin (a non-finite margin counts as `-inf`); `None` without requirements.
    pub fn min_margin(&self) -> Option<f64> {
        self.iter()
            .map(|(_, m)| m.margin.unwrap_or(f64::NEG_INFINITY))
            .reduce(f64::min)
    }

    /// Whether every requirement that applies holds.
    pub fn all_satisfied(&self) -> bool {
        self.iter().all(|(_, m)| m.satisfied)
    }
}

impl From<&RequirementsOutcome> for RequirementsJson {
    fn from(o: &RequirementsOutcome) -> Self {
        let mut j = Self::default();
        for m in o.iter() {
            j.set(m.requirement, Some(m.into()));
        }
        j
    }
}

/// The columns of one requirement in runs.csv: `NAME_margin`, `NAME_satisfied`, `NAME_t_worst`
/// (empty cells where it does not apply).
pub fn csv_columns(r: Requirement) -> [String; 3] {
    let n = r.name();
    [
        format!("{n}_margin"),
        format!("{n}_satisfied"),
        format!("{n}_t_worst"),
    ]
}

/// The three cells of a margin in runs.csv (the `stopped` flag is the row's status).
pub fn csv_cells(m: Option<MarginJson>) -> [String; 3] {
    let num = |x: Option<f64>| x.map(|x| format!("{x:?}")).unwrap_or_default();
    match m {
        None => Default::default(),
        Some(m) => [num(m.margin), m.satisfied.to_string(), num(m.t_worst)],
    }
}

/// A margin from its three runs.csv cells (all empty: not applicable), else the message.
pub fn parse_csv_cells(
    cells: [&str; 3],
    stopped: bool,
) -> std::result::Result<Option<MarginJson>, String> {
    if cells.iter().all(|c| c.is_empty()) {
        return Ok(None);
    }
    let num = |c: &str| -> std::result::Result<Option<f64>, String> {
        if c.is_empty() {
            return Ok(None);
        }
        match c.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(format!("`{c}` is not a finite number")),
        }
    };
    let satisfied = match cells[1] {
        "true" => true,
        "false" => false,
        c => return Err(format!("`{c}` is not `true` or `false`")),
    };
    Ok(Some(MarginJson {
        margin: num(cells[0])?,
        satisfied,
        t_worst: num(cells[2])?,
        stopped,
    }))
}

/// Per requirement over a set of runs (one controller's in a sweep): how many hold it and the
/// worst margin.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct RequirementSummary {
    /// Runs to which it applies.
    pub runs: usize,
    /// The fraction of those that hold it.
    pub fraction_satisfied: f64,
    /// The smallest margin over them (`null` when none is finite).
    pub worst_margin: Option<f64>,
}

/// The summaries of every requirement that applies to some of `runs`, keyed by name.
pub fn summarise<'a>(
    runs: impl Iterator<Item = &'a RequirementsJson> + Clone,
) -> std::collections::BTreeMap<String, RequirementSummary> {
    let mut out = std::collections::BTreeMap::new();
    for r in Requirement::ALL {
        let ms: Vec<MarginJson> = runs.clone().filter_map(|j| j.get(r)).collect();
        if ms.is_empty() {
            continue;
        }
        let held = ms.iter().filter(|m| m.satisfied).count();
        let worst = ms
            .iter()
            .map(|m| m.margin.unwrap_or(f64::NEG_INFINITY))
            .fold(f64::INFINITY, f64::min);
        out.insert(
            r.name().to_string(),
            RequirementSummary {
                runs: ms.len(),
                fraction_satisfied: held as f64 / ms.len() as f64,
                worst_margin: worst.is_finite().then_some(worst),
            },
        );
    }
    out
}
