//! What a controller adds to a run's report beyond the common metrics ([`Reporting`]).

use serde::Serialize;

/// The solves of a run: how many, how many failed, and their times.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MpcReport {
    /// QPs solved.
    pub solves: u64,
    /// Solves that did not end `Solved`/`AlmostSolved` (the last command was held).
    pub failed_solves: u64,
    /// Mean wall time of a solve, s (set-up included; not reproducible bit for bit).
    pub mean_solve_s: f64,
    /// Longest solve, s.
    pub max_solve_s: f64,
}

/// The sigmoid report (metrics.json key `sigmoid`).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct SigmoidReport {
    /// Smallest `|a + b exp(-c^T e)|` sampled.
    pub min_abs_denominator: f64,
    /// How many times an entry's denominator changed sign.
    pub sign_changes: u64,
}

/// What a controller can add to the report beyond the common metrics.
pub trait Reporting {
    /// The sigmoid pole monitor, for DNN controllers.
    fn sigmoid_report(&self) -> Option<SigmoidReport> {
        None
    }
    /// The switching gain, for ISM controllers.
    fn rho(&self) -> Option<f64> {
        None
    }
    /// The barrier bound `Delta^+`, for DNN controllers.
    fn barrier_bound(&self) -> Option<f64> {
        None
    }
    /// The QP solves, for `mpc`.
    fn mpc_report(&self) -> Option<MpcReport> {
        None
    }
    /// A user controller's own report.
    fn user_report(&self) -> Option<serde_json::Value> {
        None
    }
}
