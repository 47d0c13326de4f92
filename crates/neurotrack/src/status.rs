//! The status of a run, as written in metrics.json and runs.csv.

use neurotrack_core::controllers::Fault;
use neurotrack_core::{SimFault, StopReason};
use serde::{Deserialize, Serialize};

/// How a run ended. The variants are declared in alphabetical order of their words, so that maps
/// keyed by status (`summary.json`'s `statuses`) list them as the words sort.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// The identifier's barrier was reached (eq. (14)).
    BarrierViolated,
    /// The state or the controller became non-finite or unbounded.
    Diverged,
    /// (Sweeps) the sample's scenario or the controller's parameters break a rule.
    Invalid,
    /// The whole horizon was simulated, but the controller never tracked the reference: see
    /// [`RunStatus::tracking_rule`] for the rule.
    NotTracking,
    /// The whole horizon was simulated (and the run tracked: not [`RunStatus::NotTracking`]).
    Ok,
    /// (Sweeps) the run panicked; the message says where.
    Panicked,
}

impl RunStatus {
    /// Every status.
    pub const ALL: [RunStatus; 6] = [
        RunStatus::BarrierViolated,
        RunStatus::Diverged,
        RunStatus::Invalid,
        RunStatus::NotTracking,
        RunStatus::Ok,
        RunStatus::Panicked,
    ];

    /// The word written in outputs.
    pub const fn as_str(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::BarrierViolated => "barrier_violated",
            RunStatus::Diverged => "diverged",
            RunStatus::Invalid => "invalid",
            RunStatus::NotTracking => "not_tracking",
            RunStatus::Panicked => "panicked",
        }
    }

    /// `true` for [`RunStatus::Ok`].
    pub const fn is_ok(self) -> bool {
        matches!(self, RunStatus::Ok)
    }

    /// The error level below which the not-tracking rule never fires (the units of `|e|`, whose
    /// components are m and rad; three times the largest RMS error of a tracking run of the
    /// presets, 0.08): see [`RunStatus::tracking_rule`].
    pub const TRACKING_FLOOR: f64 = 0.25;

    /// The status of a run that reached its horizon, from its metrics and its initial error:
    /// [`RunStatus::NotTracking`] when the error never came down, i.e. the RMS of `|e|` over
    /// the metrics window (`rms_e`) is at least `max(|e(0)|, TRACKING_FLOOR)`
    /// ([`RunStatus::TRACKING_FLOOR`]); else `self`. Any other status, and a run without a
    /// metrics window, stay as they are. `e0` is `|e(0)|` of the scenario (the true pose, not a
    /// measured one), so that a run and the same run in a sweep's lanes get the same status.
    pub fn tracking_rule(self, rms_e: Option<f64>, e0: f64) -> RunStatus {
        match (self, rms_e) {
            (RunStatus::Ok, Some(rms)) if rms >= e0.max(Self::TRACKING_FLOOR) => {
                RunStatus::NotTracking
            }
            _ => self,
        }
    }
}

impl From<&SimFault> for RunStatus {
    fn from(f: &SimFault) -> Self {
        match f.reason {
            StopReason::Controller(Fault::BarrierViolated(_)) => RunStatus::BarrierViolated,
            StopReason::Controller(Fault::NonFinite)
            | StopReason::NonFinite(_)
            | StopReason::ErrorBound { .. }
            | StopReason::BlowUp(_) => RunStatus::Diverged,
        }
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // `pad` so that `{:<17}` aligns as it did for the strings.
        f.pad(self.as_str())
    }
}

impl std::str::FromStr for RunStatus {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| format!("unknown status `{s}`"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_match_serde_and_from_str() {
        for s in RunStatus::ALL {
            assert_eq!(
                serde_json::to_string(&s).unwrap(),
                format!("\"{}\"", s.as_str())
            );
            assert_eq!(s.as_str().parse::<RunStatus>().unwrap(), s);
        }
        assert_eq!(format!("{:<8}|", RunStatus::Ok), "ok      |");
        // Ord follows the words (maps keyed by status keep their order in outputs).
        let mut words: Vec<&str> = RunStatus::ALL.iter().map(|s| s.as_str()).collect();
        words.sort();
        let by_ord: Vec<&str> = RunStatus::ALL.iter().map(|s| s.as_str()).collect();
        assert_eq!(words, by_ord);
    }
}
