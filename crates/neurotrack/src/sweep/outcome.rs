//! What a sweep keeps of one run ([`Outcome`]), from a batch of lanes or a run of its own.

use crate::requirements::RequirementsJson;
use crate::runner::MetricsJson;
use crate::status::RunStatus;
use neurotrack_core::N_METRICS;

/// What a sweep keeps of a run: its status, metrics (in [`super::METRICS`] order), message and
/// requirements' margins.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Outcome {
    pub(crate) status: RunStatus,
    pub(crate) metrics: [Option<f64>; N_METRICS],
    pub(crate) message: Option<String>,
    pub(crate) requirements: RequirementsJson,
}

impl Outcome {
    /// A run's outcome from its status, metrics, message (an empty message is none) and
    /// margins.
    pub(super) fn of(
        status: RunStatus,
        m: &MetricsJson,
        message: Option<String>,
        requirements: RequirementsJson,
    ) -> Self {
        Self {
            status,
            metrics: m.values(),
            message: message.filter(|s| !s.is_empty()),
            requirements,
        }
    }

    /// A run that could not start or did not finish: `status` (`invalid`, `panicked`), no
    /// metrics, the message.
    pub(super) fn failed(status: RunStatus, message: String) -> Self {
        Self {
            status,
            metrics: [None; N_METRICS],
            message: Some(message),
            requirements: RequirementsJson::default(),
        }
    }
}
