//! Typed errors of the design crate.

use thiserror::Error;

/// Everything that can go wrong while setting up, solving or certifying a design.
///
/// Every message is meant to be shown to a user as is: it names the problem
/// (e.g. "inequality (15)") and, for infeasibility, what to relax.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DesignError {
    /// An input value is out of its admissible range (not finite, not Hurwitz, ...).
    #[error("invalid input `{field}`: {reason}")]
    InvalidInput {
        /// Name of the offending input (e.g. `a0`, `alpha`).
        field: String,
        /// Why it was rejected.
        reason: String,
    },
    /// The LMI problem has no solution (the solver returned an infeasibility certificate).
    #[error("{problem} is infeasible: {detail}; to make it feasible, relax: {hint}")]
    Infeasible {
        /// Which problem (e.g. "inequality (15)").
        problem: String,
        /// Which constraints the infeasibility certificate involves.
        detail: String,
        /// What the user could relax.
        hint: String,
    },
    /// The objective is unbounded (the solver returned a dual infeasibility certificate).
    #[error("{problem} is unbounded (dual infeasible): {detail}")]
    Unbounded {
        /// Which problem.
        problem: String,
        /// Explanation.
        detail: String,
    },
    /// The solver stopped without a usable answer (iteration limit, numerical trouble,
    /// or a reduced-accuracy answer that failed our own eigenvalue check).
    #[error("{problem}: solver stopped with status {status}: {detail}")]
    SolverFailed {
        /// Which problem.
        problem: String,
        /// Clarabel's status, as text.
        status: String,
        /// Explanation and suggestion.
        detail: String,
    },
    /// The LMI problem is malformed (dimension mismatch, non-symmetric constraint, ...).
    /// This is a programming error in the caller of the [`crate::lmi`] layer.
    #[error("malformed LMI problem: {0}")]
    Malformed(String),
    /// The solver claimed success but the independent nalgebra check of the answer failed.
    #[error("{problem}: certification failed: {detail}")]
    CertificationFailed {
        /// Which problem.
        problem: String,
        /// What failed.
        detail: String,
    },
}

impl DesignError {
    /// Shorthand for [`DesignError::InvalidInput`].
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        DesignError::InvalidInput {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// True for [`DesignError::Infeasible`].
    pub fn is_infeasible(&self) -> bool {
        matches!(self, DesignError::Infeasible { .. })
    }
}
