//! The small rules that the scenario's validation and the controllers' sections share: the
//! error of a field, matrices given as a scalar or in full, symmetric positive definiteness,
//! magnitudes, and what a validated scenario carries ([`Checked`]). A leaf: it imports nothing
//! of the scenario or of the controllers.

use crate::error::{Error, Result};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// The serde default `1.0`.
pub(crate) fn one() -> f64 {
    1.0
}

/// A matrix given either as a scalar `c` (meaning `c I`) or in full (rows).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ScalarOrMatrix {
    /// `c I`.
    Scalar(f64),
    /// Rows of the matrix.
    Rows(Vec<Vec<f64>>),
}

pub(crate) fn err(field: &str, rule: impl Into<String>) -> Error {
    Error::config(field, rule)
}

pub(crate) fn matrix3(rows: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| rows[i][j])
}

pub(crate) fn scalar_or_matrix<const N: usize>(
    field: &str,
    v: &ScalarOrMatrix,
) -> Result<nalgebra::SMatrix<f64, N, N>> {
    match v {
        ScalarOrMatrix::Scalar(c) => Ok(nalgebra::SMatrix::<f64, N, N>::identity() * *c),
        ScalarOrMatrix::Rows(rows) => {
            if rows.len() != N || rows.iter().any(|r| r.len() != N) {
                return Err(err(field, format!("must be a scalar or a {N}x{N} matrix")));
            }
            Ok(nalgebra::SMatrix::<f64, N, N>::from_fn(|i, j| rows[i][j]))
        }
    }
}

pub(crate) fn require_spd<const N: usize>(
    field: &str,
    m: &nalgebra::SMatrix<f64, N, N>,
) -> Result<()> {
    if (m - m.transpose()).abs().max() > 1e-12 * m.abs().max().max(1.0) {
        return Err(err(field, "must be symmetric"));
    }
    let min = nalgebra::DMatrix::from_fn(N, N, |i, j| m[(i, j)])
        .symmetric_eigenvalues()
        .min();
    if !(min > 0.0) {
        return Err(err(
            field,
            format!("must be positive definite (smallest eigenvalue {min:.4e})"),
        ));
    }
    Ok(())
}

/// `Err` naming `field` unless every value is finite with magnitude `<= max` (the overflow
/// bounds of [`crate::limits`]: a value above them would write inf or NaN into the outputs).
pub(crate) fn check_magnitude(
    field: &str,
    values: impl IntoIterator<Item = f64>,
    max: f64,
) -> Result<()> {
    for v in values {
        if !(v.abs() <= max) {
            return Err(err(
                field,
                format!("every value must be finite with magnitude <= {max:e} (got {v:e}); larger values overflow the simulation"),
            ));
        }
    }
    Ok(())
}

/// Everything derived from a validated scenario that a run needs. Only [`Scenario::check`](crate::Scenario::check)
/// builds it.
#[derive(Clone, Debug)]
pub struct Checked {
    pub(super) d_bounds: [(f64, f64); 2],
    pub(super) ref_bounds: (f64, f64, f64),
}

impl Checked {
    /// `(lo, hi)` bounds of `d1` and `d2`.
    pub fn d_bounds(&self) -> [(f64, f64); 2] {
        self.d_bounds
    }

    /// `(v_min, v_max, omega_max)` of the reference over the horizon.
    pub fn ref_bounds(&self) -> (f64, f64, f64) {
        self.ref_bounds
    }
}
