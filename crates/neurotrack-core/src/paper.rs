//! The numbers printed in Section IV of the paper, in one place.
//!
//! Every constructor named `paper()` in this crate ([`DnnParams::paper`], [`Sigmoid1::paper`],
//! [`Sigmoid2::paper`], [`DnnIsm::paper_k`], [`Lissajous::paper`]) reads its numbers from here.
//! Where the printed value and the value the simulations use differ, both are here and the doc
//! comment says which is which; docs/paper-notes.md gives the evidence.
//!
//! [`DnnParams::paper`]: crate::identifier::DnnParams::paper
//! [`Sigmoid1::paper`]: crate::sigmoid::Sigmoid1::paper
//! [`Sigmoid2::paper`]: crate::sigmoid::Sigmoid2::paper
//! [`DnnIsm::paper_k`]: crate::controllers::DnnIsm::paper_k
//! [`Lissajous::paper`]: crate::reference::Lissajous::paper

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2};

/// `w0 = 0.2094` rad/s of the reference `x_d = cos(w0 t)`, `y_d = sin(2 w0 t)` (Sec. IV).
pub const W0: f64 = 0.2094;

/// The initial pose `(x(0), y(0), theta(0)) = (1.01, 0, 1.5)` (Sec. IV).
pub const POSE0: [f64; 3] = [1.01, 0.0, 1.5];

/// The sampling (and RK4) period, 0.001 s (Sec. IV).
pub const DT: f64 = 1e-3;

/// `A0` of Sec. IV-A (Hurwitz, eq. (10)), as printed.
pub fn a0() -> Matrix3<f64> {
    Matrix3::new(-10.0, 0.0, 0.0, 0.0, -10.0, 0.0, 0.1833, 0.0, -10.0)
}

/// The scale of `P` as printed in Sec. IV-A: `P = 280 I`.
pub const P_PRINTED_SCALE: f64 = 280.0;

/// The scale of `P` that reproduces the printed initial barrier value
/// `Delta(0)^T P Delta(0) = 14.3139` (Sec. IV-A) with `e_hat(0) = 0`: `P = 2800 I`
/// (with 280 I the value is 1.43139; docs/paper-notes.md, eq. (14)). The simulations use this one.
pub const P_SCALE: f64 = 2800.0;

/// `P = 280 I`, as printed in Sec. IV-A.
pub fn p_printed() -> Matrix3<f64> {
    Matrix3::identity() * P_PRINTED_SCALE
}

/// `P = 2800 I`, the `P` that reproduces `Delta(0)^T P Delta(0) = 14.3139` (see [`P_SCALE`]).
pub fn p() -> Matrix3<f64> {
    Matrix3::identity() * P_SCALE
}

/// The printed initial barrier value `Delta(0)^T P Delta(0) = 14.3139` (Sec. IV-A).
pub const BARRIER_0: f64 = 14.3139;

/// The barrier bound `Delta^+ = 15` (Sec. IV-A).
pub const DELTA_BAR: f64 = 15.0;

/// The learning gain `K1 = 10.5 I_3` of eq. (14), its scale (Sec. IV-A).
pub const K1_SCALE: f64 = 10.5;

/// The learning gain `K2 = 10.7 I_2` of eq. (14), its scale (Sec. IV-A).
pub const K2_SCALE: f64 = 10.7;

/// `K1 = 10.5 I_3` (Sec. IV-A).
pub fn k1() -> Matrix3<f64> {
    Matrix3::identity() * K1_SCALE
}

/// `K2 = 10.7 I_2` (Sec. IV-A).
pub fn k2() -> Matrix2<f64> {
    Matrix2::identity() * K2_SCALE
}

/// The leakage `alpha` of eq. (14): **not given** by the paper; 1 is this crate's choice.
pub const ALPHA: f64 = 1.0;

/// The input matrix `B = [I_2; 0]` of eq. (8).
pub fn b() -> Matrix3x2<f64> {
    Matrix3x2::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
}

/// `G = B^+ = (B^T B)^{-1} B^T = [I_2, 0]` (Sec. IV-B), so that `GB = I_2`.
pub fn g() -> Matrix2x3<f64> {
    Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
}

/// `gamma = 0.75 > 0` of Theorem 2 (`rho = ||f1 - (GB)^{-1} G f2|| + gamma`), Sec. IV-B.
pub const GAMMA: f64 = 0.75;

/// The nominal gain `K` of eq. (19), Sec. IV-B, as printed (used as `u0 = K e_hat` when read
/// literally, as `u0 = -K e` in the working reading; docs/paper-notes.md, eq. (19)).
pub fn k() -> Matrix2x3<f64> {
    Matrix2x3::new(1.75, 0.0, 3.4097, 0.0, 1.55, 0.0)
}

/// `a~` of `sigma1` (Sec. IV-A), row-major entries; the last one, printed "02", is read as 0.2.
pub const SIGMA1_A_TILDE: [f64; 9] = [0.5, 0.7, -0.2, 1.0, 0.5, 0.7, -0.2, 1.0, 0.2];
/// `a_sigma1 = 150 a~`.
pub const SIGMA1_A_SCALE: f64 = 150.0;
/// `b~` of `sigma1` (Sec. IV-A), row-major entries.
pub const SIGMA1_B_TILDE: [f64; 9] = [1.5, 1.7, 1.2, 1.0, 2.3, -1.2, 2.2, 0.9, 0.1];
/// `b_sigma1 = 20 b~`.
pub const SIGMA1_B_SCALE: f64 = 20.0;
/// The printed 3x3 matrix of `c_sigma1 = 20 C~`, row-major (three vectors for nine entries; see
/// [`CMapping`](crate::sigmoid::CMapping)).
pub const SIGMA1_C_TILDE: [f64; 9] = [
    0.5470, 0.1890, 0.3685, 0.2963, 0.6868, 0.6256, 0.7447, 0.1835, 0.7802,
];
/// `c_sigma1 = 20 C~`.
pub const SIGMA1_C_SCALE: f64 = 20.0;

/// `a_sigma2 = 15 (0.5, 0.7)` (Sec. IV-A), already scaled.
pub const SIGMA2_A: [f64; 2] = [7.5, 10.5];
/// `b_sigma2 = 50 (1.5, 1.7)` (Sec. IV-A), already scaled.
pub const SIGMA2_B: [f64; 2] = [75.0, 85.0];
/// The (common) row of `c_sigma2 = 5 (0.5470, 0.1890, 0.3685)` (both rows printed equal).
pub const SIGMA2_C_TILDE: [f64; 3] = [0.5470, 0.1890, 0.3685];
/// `c_sigma2 = 5 c~`.
pub const SIGMA2_C_SCALE: f64 = 5.0;

/// The gains `K_x = K_y = K_theta = 4` of the comparison controller (30), Sec. IV-B.
pub const C30_GAIN: f64 = 4.0;

// Delta^+ was selected above the initial barrier value (Sec. IV-A).
const _: () = assert!(BARRIER_0 < DELTA_BAR);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g_is_the_pseudo_inverse_of_b() {
        let b = b();
        let pinv = (b.transpose() * b).try_inverse().unwrap() * b.transpose();
        assert_eq!(pinv, g());
        assert_eq!(g() * b, Matrix2::identity());
    }

    #[test]
    fn a0_is_hurwitz() {
        // Lower triangular: the eigenvalues are the diagonal.
        let a = a0();
        assert!(a.upper_triangle() == Matrix3::from_diagonal(&a.diagonal()));
        assert!(a.diagonal().iter().all(|&l| l < 0.0));
    }

    // Delta(0) = -e(0) with e_hat(0) = 0 and e(0) from the initial pose and theta_d(0) = pi/2,
    // (x_d, y_d) = (1, 0): P = 2800 I gives the printed 14.3139 to its 4 decimals, 280 I a tenth.
    #[test]
    fn p_reproduces_the_printed_barrier() {
        let [x, y, th] = POSE0;
        let th_d = core::f64::consts::FRAC_PI_2;
        let (ex, ey) = (1.0 - x, 0.0 - y);
        let (s, c) = (crate::math::sin(th), crate::math::cos(th));
        let e = nalgebra::Vector3::new(th_d - th, c * ex + s * ey, c * ey - s * ex);
        let v = e.dot(&(p() * e));
        assert!((v - BARRIER_0).abs() < 5e-5, "{v}");
        let printed = e.dot(&(p_printed() * e));
        assert!((printed - BARRIER_0 / 10.0).abs() < 5e-6, "{printed}");
    }
}
