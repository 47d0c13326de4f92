//! The Riccati-like matrix inequality (15) of the DNN identifier (Section III.B):
//!
//! ```text
//! P A0 + A0^T P + P R P + alpha P + Q <= 0,   R = r I,  Q = q I,  P = P^T > 0,
//! r = W1^+ + W2^+ (weight bounds),  q = sigma1^+ + L_sigma2 (activation bounds).
//! ```
//!
//! The inequality is quadratic in `P`. With `M(P) = P A0 + A0^T P + alpha P + Q`, the
//! Schur complement gives, for `r > 0`, the equivalent LMI
//!
//! ```text
//! [[ M(P),      sqrt(r) P ],
//!  [ sqrt(r) P, -I        ]]  <= -margin I,        P >= p_min I
//! ```
//!
//! (the `sqrt(r)` scaling, a congruence of `[[M, P], [P, -R^{-1}]]`, keeps the data
//! well scaled). For `r = 0` it is the Lyapunov inequality `M(P) <= -margin I`. The
//! margin makes the answer strictly feasible: it implies `lhs(15) <= -margin I`.
//!
//! **Objective: minimise `trace(P)`.** Every solution of (15) dominates the minimal
//! solution of the associated Riccati equation, so this returns (up to the margin)
//! that minimal `P`, which gives the widest barrier set `{Delta : Delta^T P Delta <
//! Delta^+}` of (14) for a given `Delta^+`, and the smallest `P`-weighted learning
//! gains.

use std::time::Instant;

use nalgebra::Matrix3;
use serde::Serialize;

use crate::error::DesignError;
use crate::linalg::{
    ensure_finite, ensure_hurwitz, ensure_scalar, max_sym_eig, min_sym_eig, serialize_rows,
    spectral_abscissa, symmetrize, to_dyn, to_m3,
};
use crate::lmi::{AffineExpr, LmiProblem};

/// Data of inequality (15).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RiccatiSpec {
    /// Hurwitz matrix `A0` of the identifier (10), (13).
    #[serde(serialize_with = "serialize_rows")]
    pub a0: Matrix3<f64>,
    /// Learning-law forgetting rate `alpha > 0` of (14), (15).
    pub alpha: f64,
    /// `r = W1^+ + W2^+ >= 0`, so that `R = r I`.
    pub r: f64,
    /// `q = sigma1^+ + L_sigma2 >= 0`, so that `Q = q I`.
    pub q: f64,
    /// Strictness margin: the design enforces `lhs(15) <= -margin I` (default `1e-6`, `< 0.5`).
    pub margin: f64,
    /// Lower bound `P >= p_min I` (default `1e-6`).
    pub p_min: f64,
}

impl RiccatiSpec {
    /// A spec with the default `margin` and `p_min` (both `1e-6`).
    pub fn new(a0: Matrix3<f64>, alpha: f64, r: f64, q: f64) -> Self {
        RiccatiSpec {
            a0,
            alpha,
            r,
            q,
            margin: 1e-6,
            p_min: 1e-6,
        }
    }

    /// Check every input; errors name the offending field.
    pub fn validate(&self) -> Result<(), DesignError> {
        ensure_hurwitz("a0", &self.a0)?;
        ensure_scalar("alpha", self.alpha, 0.0, true)?;
        ensure_scalar("r", self.r, 0.0, false)?;
        ensure_scalar("q", self.q, 0.0, false)?;
        ensure_scalar("margin", self.margin, 0.0, false)?;
        if self.margin >= 0.5 {
            return Err(DesignError::invalid("margin", "must be < 0.5"));
        }
        ensure_scalar("p_min", self.p_min, 0.0, true)
    }

    /// `M(P) = P A0 + A0^T P + alpha P + Q` (the part of (15) that is linear in `P`).
    pub fn linear_part(&self, p: &Matrix3<f64>) -> Matrix3<f64> {
        p * self.a0 + self.a0.transpose() * p + p * self.alpha + Matrix3::identity() * self.q
    }

    /// Left-hand side of (15): `P A0 + A0^T P + r P^2 + alpha P + Q`.
    pub fn lhs(&self, p: &Matrix3<f64>) -> Matrix3<f64> {
        self.linear_part(p) + p * p * self.r
    }
}

/// A certified solution of (15).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RiccatiDesign {
    /// The designed `P = P^T > 0`.
    #[serde(serialize_with = "serialize_rows")]
    pub p: Matrix3<f64>,
    /// Smallest eigenvalue of `P` (> 0).
    pub min_eig_p: f64,
    /// Largest eigenvalue of `lhs(15)` at `P`, computed with nalgebra (< 0).
    pub max_eig_residual: f64,
    /// Wall time of this one design call, in milliseconds: validation, building the LMIs
    /// (about 1.5 % of the instructions), Clarabel's set-up and solve (about 98.5 %), and the
    /// certification (under 0.1 %). One call, not a median: the first call in a process also
    /// pays for page faults and cold caches, and a preemption by the scheduler counts in full.
    /// `benches/lmi.rs` times the paper's printed data (r = 0.001), not a preset's.
    pub solve_ms: f64,
    /// Solver status (`Solved` or `AlmostSolved`).
    pub status: String,
}

/// Independent check of a given `P` against (15).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RiccatiCheck {
    /// `P > 0` and `lhs(15) <= 0` (largest eigenvalue `<= 1e-10 * max(1, |lhs|_max)`).
    pub feasible: bool,
    /// Largest eigenvalue of `lhs(15)` at `P`.
    pub max_eig_residual: f64,
    /// Largest weight bound `r = W1^+ + W2^+` for which `P` satisfies (15):
    /// `lambda_min(P^{-1} (-M) P^{-1})` with `M = P A0 + A0^T P + alpha P + Q`.
    /// Negative means no `r >= 0` works (then `M` itself is not `<= 0`).
    pub max_weight_bound: f64,
    /// Smallest eigenvalue of `P`.
    pub min_eig_p: f64,
}

fn hint(spec: &RiccatiSpec) -> String {
    let decay = -spectral_abscissa(&spec.a0);
    format!(
        "decrease alpha (A0 + alpha/2 I must be Hurwitz: alpha < {:.4}), the weight bound \
         r = W1+ + W2+, or q = sigma1+ + L_sigma2, or choose a faster A0",
        2.0 * decay
    )
}

/// Solve inequality (15) for `P` (minimal trace, see the module docs) and certify it.
pub fn design_riccati(spec: &RiccatiSpec) -> Result<RiccatiDesign, DesignError> {
    let t0 = Instant::now();
    spec.validate()?;
    let name = "inequality (15)";
    let mut prob = LmiProblem::new(name).with_hint(hint(spec));
    let pv = prob.symmetric(3);
    let p = AffineExpr::sym(pv);
    let m = p.rmul(&to_dyn(&spec.a0)).sym_part2()
        + p.clone() * spec.alpha
        + AffineExpr::identity(3) * spec.q;
    prob.psd(
        "P >= p_min I",
        p.clone() - AffineExpr::identity(3) * spec.p_min,
    )?;
    if spec.r > 0.0 {
        let sp = p.clone() * spec.r.sqrt();
        let schur = AffineExpr::block(&[vec![m, sp.clone()], vec![sp, -AffineExpr::identity(3)]])?;
        prob.nsd_strict("Schur form of (15)", schur, spec.margin)?;
    } else {
        prob.nsd_strict("(15) with r = 0 (Lyapunov)", m, spec.margin)?;
    }
    prob.minimize(p.trace())?;
    let sol = prob.solve()?;
    let p = symmetrize(&to_m3(&sol.sym(pv)));
    let min_eig_p = min_sym_eig(&p);
    let lhs = spec.lhs(&p);
    let max_eig_residual = max_sym_eig(&lhs);
    let tol = 1e-10 * lhs.amax().max(1.0);
    if !(min_eig_p > 0.0 && max_eig_residual <= tol) {
        return Err(DesignError::CertificationFailed {
            problem: name.into(),
            detail: format!(
                "returned P has min eigenvalue {min_eig_p:.3e} and lhs(15) max eigenvalue \
                 {max_eig_residual:.3e}"
            ),
        });
    }
    Ok(RiccatiDesign {
        p,
        min_eig_p,
        max_eig_residual,
        solve_ms: t0.elapsed().as_secs_f64() * 1e3,
        status: sol.status,
    })
}

/// Check a given `P` against (15) and compute the largest admissible weight bound `r`.
///
/// `M + r P^2 <= 0` is congruent (by `P^{-1}`) to `P^{-1} M P^{-1} + r I <= 0`, hence
/// `r_max = lambda_min(P^{-1} (-M) P^{-1})` in closed form. `spec.r` is used only for
/// `feasible` and `max_eig_residual`. `p` must be symmetric positive definite.
pub fn check_riccati(spec: &RiccatiSpec, p: &Matrix3<f64>) -> Result<RiccatiCheck, DesignError> {
    spec.validate()?;
    ensure_finite("p", p)?;
    if (p - p.transpose()).amax() > 1e-12 * p.amax().max(1.0) {
        return Err(DesignError::invalid("p", "must be symmetric"));
    }
    let min_eig_p = min_sym_eig(p);
    let p_inv = match p.try_inverse() {
        Some(inv) if min_eig_p > 0.0 => symmetrize(&inv),
        _ => {
            return Err(DesignError::invalid(
                "p",
                format!("must be positive definite, smallest eigenvalue is {min_eig_p:.3e}"),
            ))
        }
    };
    let lhs = spec.lhs(p);
    let max_eig_residual = max_sym_eig(&lhs);
    let m = spec.linear_part(p);
    let max_weight_bound = min_sym_eig(&(p_inv * (-m) * p_inv));
    Ok(RiccatiCheck {
        feasible: max_eig_residual <= 1e-10 * lhs.amax().max(1.0),
        max_eig_residual,
        max_weight_bound,
        min_eig_p,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper;

    /// For `A0 = -a I` the problem is invariant under orthogonal congruence, so the
    /// minimal-trace solution is `p* I` with `p*` the smallest root of
    /// `r p^2 - (2a - alpha) p + q + margin = 0`.
    #[test]
    fn isotropic_case_matches_closed_form() {
        for (a, alpha, r, q) in [
            (10.0, 1.0, 0.001, 0.5),
            (2.0, 0.5, 0.3, 1.0),
            (3.0, 1.0, 0.0, 2.0),
        ] {
            let spec = RiccatiSpec::new(-Matrix3::identity() * a, alpha, r, q);
            let d = design_riccati(&spec).unwrap();
            let c = 2.0 * a - alpha;
            let qm = q + spec.margin;
            let p_star = if r > 0.0 {
                (c - (c * c - 4.0 * r * qm).sqrt()) / (2.0 * r)
            } else {
                qm / c
            };
            let err = (d.p - Matrix3::identity() * p_star).amax();
            assert!(
                err < 1e-5 * p_star,
                "a={a} r={r}: P = {} vs p* = {p_star}",
                d.p
            );
            assert!(d.max_eig_residual <= 0.0);
        }
    }

    /// Infeasible exactly when the discriminant `(2a - alpha)^2 - 4 r q` is negative.
    #[test]
    fn isotropic_infeasibility_threshold() {
        let (a, alpha, q) = (2.0_f64, 1.0, 1.0);
        let r_crit = (2.0 * a - alpha).powi(2) / (4.0 * q);
        let ok = design_riccati(&RiccatiSpec::new(
            -Matrix3::identity() * a,
            alpha,
            0.97 * r_crit,
            q,
        ));
        assert!(ok.is_ok(), "{ok:?}");
        let err = design_riccati(&RiccatiSpec::new(
            -Matrix3::identity() * a,
            alpha,
            1.03 * r_crit,
            q,
        ))
        .unwrap_err();
        let msg = err.to_string();
        assert!(err.is_infeasible() && msg.contains("infeasible"), "{msg}");
        assert!(
            msg.contains("inequality (15)") && msg.contains("alpha"),
            "{msg}"
        );
    }

    /// Paper data: the designed P satisfies (15) (independent eigen check) and, being the
    /// minimal solution, makes the Riccati equation (with q + margin) nearly tight:
    /// all eigenvalues of lhs(15) are close to -margin.
    #[test]
    fn paper_data_design_is_certified_and_minimal() {
        let spec = RiccatiSpec::new(paper::a0(), 1.0, 0.001, 0.5);
        let d = design_riccati(&spec).unwrap();
        assert!(d.min_eig_p > 0.0);
        let eig = (spec.lhs(&d.p)).symmetric_eigenvalues();
        assert!(eig.max() <= 0.0, "{eig}");
        assert!(eig.min() > -1e-3, "not minimal: lhs eigenvalues {eig}");
        // Minimality against a perturbation: shrinking P along any eigen-direction breaks (15).
        let shrunk = d.p * 0.99;
        assert!(!check_riccati(&spec, &shrunk).unwrap().feasible);
    }

    /// r_max from the closed form agrees with a bisection on r using the eigen check.
    #[test]
    fn max_weight_bound_matches_bisection() {
        let p = Matrix3::new(300.0, 20.0, -10.0, 20.0, 250.0, 5.0, -10.0, 5.0, 320.0);
        let base = RiccatiSpec::new(paper::a0(), 1.0, 0.0, 0.5);
        let r_max = check_riccati(&base, &p).unwrap().max_weight_bound;
        assert!(r_max > 0.0);
        let feasible = |r: f64| max_sym_eig(&RiccatiSpec { r, ..base.clone() }.lhs(&p)) <= 0.0;
        let (mut lo, mut hi) = (0.0, 1.0);
        assert!(feasible(lo) && !feasible(hi));
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if feasible(mid) {
                lo = mid
            } else {
                hi = mid
            }
        }
        assert!(
            (lo - r_max).abs() < 1e-9 * r_max.max(1.0),
            "bisection {lo} vs {r_max}"
        );
        let below = check_riccati(
            &RiccatiSpec {
                r: 0.999 * r_max,
                ..base.clone()
            },
            &p,
        )
        .unwrap();
        let above = check_riccati(
            &RiccatiSpec {
                r: 1.001 * r_max,
                ..base
            },
            &p,
        )
        .unwrap();
        assert!(below.feasible && !above.feasible);
    }

    /// The paper's P = 280 I (and 2800 I): for a scaled identity p I,
    /// r_max = lambda_min(-(A0 + A0^T) - alpha I)/p - q/p^2 in closed form.
    #[test]
    fn paper_p_identity_scalings() {
        let spec = RiccatiSpec::new(paper::a0(), 1.0, 0.001, 0.5);
        let s = paper::a0() + paper::a0().transpose();
        let lam = min_sym_eig(&(-s));
        for pv in [280.0, 2800.0] {
            let c = check_riccati(&spec, &(Matrix3::identity() * pv)).unwrap();
            let expect = (lam - spec.alpha) / pv - spec.q / (pv * pv);
            assert!(
                (c.max_weight_bound - expect).abs() < 1e-12,
                "{} vs {expect}",
                c.max_weight_bound
            );
            assert_eq!(c.feasible, spec.r <= expect);
        }
    }

    #[test]
    fn invalid_inputs_are_named() {
        let unstable = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        let msg = design_riccati(&RiccatiSpec::new(unstable, 1.0, 0.0, 1.0))
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("a0") && msg.contains("must be Hurwitz") && msg.contains("1.0"),
            "{msg}"
        );
        for (alpha, r, q, field) in [
            (0.0, 0.0, 1.0, "alpha"),
            (1.0, -1.0, 1.0, "r"),
            (1.0, 0.0, f64::NAN, "q"),
        ] {
            let e = design_riccati(&RiccatiSpec::new(paper::a0(), alpha, r, q)).unwrap_err();
            assert!(e.to_string().contains(field), "{e}");
        }
        let not_pd = -Matrix3::identity();
        assert!(check_riccati(&RiccatiSpec::new(paper::a0(), 1.0, 0.0, 1.0), &not_pd).is_err());
    }
}
