//! Numerical data printed in Section IV of the paper (and the benchmark data of this crate).

use nalgebra::{Matrix2x3, Matrix3, Matrix3x2};

/// Identifier matrix `A0` of Section IV.A.
pub fn a0() -> Matrix3<f64> {
    Matrix3::new(-10.0, 0.0, 0.0, 0.0, -10.0, 0.0, 0.1833, 0.0, -10.0)
}

/// The paper's `P = 280 I` (Section IV.A).
pub fn p() -> Matrix3<f64> {
    Matrix3::identity() * 280.0
}

/// Input matrix `B` of (8).
pub fn b() -> Matrix3x2<f64> {
    Matrix3x2::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
}

/// The paper's nominal gain `K` of (19) (Section IV.B), used as `u0 = K e_hat`.
pub fn k() -> Matrix2x3<f64> {
    Matrix2x3::new(1.75, 0.0, 3.4097, 0.0, 1.55, 0.0)
}
