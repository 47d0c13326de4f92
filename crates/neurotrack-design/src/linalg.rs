//! Small nalgebra helpers: conversions, independent eigenvalue checks, serde of matrices.

use nalgebra::{DMatrix, Dim, Matrix, Matrix3, RawStorage};
use serde::Serializer;

use crate::error::DesignError;

/// Rows of a matrix as nested vectors (row-major), e.g. for JSON output.
pub fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// serde `serialize_with` helper: a matrix as row-major nested arrays.
pub fn serialize_rows<R, C, S, Ser>(m: &Matrix<f64, R, C, S>, s: Ser) -> Result<Ser::Ok, Ser::Error>
where
    R: Dim,
    C: Dim,
    S: RawStorage<f64, R, C>,
    Ser: Serializer,
{
    s.collect_seq(rows(m))
}

/// Copy any matrix into a dynamically sized one.
pub fn to_dyn<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// Largest eigenvalue of the symmetric part of `m` (nalgebra `SymmetricEigen`).
pub fn max_sym_eig<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> f64 {
    crate::lmi::max_eig(&to_dyn(m))
}

/// Smallest eigenvalue of the symmetric part of `m` (nalgebra `SymmetricEigen`).
pub fn min_sym_eig<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> f64 {
    crate::lmi::min_eig(&to_dyn(m))
}

/// Real parts of the eigenvalues of a real 3x3 matrix.
pub fn eig_real_parts(a: &Matrix3<f64>) -> Vec<f64> {
    a.complex_eigenvalues().iter().map(|z| z.re).collect()
}

/// Largest real part of the eigenvalues of a real 3x3 matrix (spectral abscissa).
pub fn spectral_abscissa(a: &Matrix3<f64>) -> f64 {
    eig_real_parts(a)
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Error unless every entry of `m` is finite.
pub fn ensure_finite<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    field: &str,
    m: &Matrix<f64, R, C, S>,
) -> Result<(), DesignError> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(DesignError::invalid(field, "all entries must be finite"))
    }
}

/// The relative stability margin of the Hurwitz rule: a matrix `A` is Hurwitz when every
/// eigenvalue has real part `<= -HURWITZ_MARGIN * max(1, max |a_ij|)`. An eigenvalue that is 0 in
/// exact arithmetic (computed as, say, -4.9e-31) is refused, not accepted by round-off.
pub const HURWITZ_MARGIN: f64 = 1e-9;

/// The Hurwitz rule shared by runs and designs: `Err` (the rule, the margin and the largest real
/// part) unless `a` is finite and every eigenvalue has real part
/// `<= -`[`HURWITZ_MARGIN`]` * max(1, max |a_ij|)`.
pub fn check_hurwitz(a: &Matrix3<f64>) -> Result<(), String> {
    if !a.iter().all(|v| v.is_finite()) {
        return Err("all entries must be finite".into());
    }
    let bound = -HURWITZ_MARGIN * a.amax().max(1.0);
    let re = spectral_abscissa(a);
    if re <= bound {
        Ok(())
    } else {
        Err(format!(
            "must be Hurwitz with margin: every eigenvalue's real part <= {bound:.3e} \
             (-{HURWITZ_MARGIN:e} x max(1, max |a_ij|)), but the largest is {re:.4e}"
        ))
    }
}

/// Error unless `a` is finite and Hurwitz with the margin of [`check_hurwitz`].
pub fn ensure_hurwitz(field: &str, a: &Matrix3<f64>) -> Result<(), DesignError> {
    check_hurwitz(a).map_err(|rule| DesignError::invalid(field, rule))
}

/// Error unless `m` is finite, symmetric (to 1e-12 relative) and positive definite.
pub fn ensure_spd(field: &str, m: &Matrix3<f64>) -> Result<(), DesignError> {
    ensure_finite(field, m)?;
    if (m - m.transpose()).amax() > 1e-12 * m.amax().max(1.0) {
        return Err(DesignError::invalid(field, "must be symmetric"));
    }
    let lam = min_sym_eig(m);
    if lam > 0.0 {
        Ok(())
    } else {
        Err(DesignError::invalid(
            field,
            format!("must be positive definite, but its smallest eigenvalue is {lam:.3e}"),
        ))
    }
}

/// Error unless `v` is finite and `v >= lo` (or `v > lo` when `strict`).
pub fn ensure_scalar(field: &str, v: f64, lo: f64, strict: bool) -> Result<(), DesignError> {
    let ok = v.is_finite() && if strict { v > lo } else { v >= lo };
    if ok {
        Ok(())
    } else {
        let op = if strict { ">" } else { ">=" };
        Err(DesignError::invalid(
            field,
            format!("must be finite and {op} {lo}, got {v}"),
        ))
    }
}

/// Symmetrise a matrix coming from a solver (removes round-off asymmetry).
pub fn symmetrize(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}

/// A `3 x 3` fixed matrix from a `3 x 3` dynamic one (panics on a size mismatch).
pub fn to_m3(m: &DMatrix<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[(i, j)])
}
