//! Theorem 2 (Section III.D): the nominal gain `K` of `u0 = K e_hat` (19) and the
//! Lyapunov matrix `P2` of `V2 = e_hat^T P2 e_hat`, from `Omega <= 0` with
//!
//! ```text
//! Omega = [[ P2 A0 + A0^T P2 + P2 B K + K^T B^T P2 + Qe + mu P2,  P2     ],
//!          [ P2,                                                 -Q_Phi ]].
//! ```
//!
//! The paper prints `B K + K^T B^T` without `P2`; differentiating `V2` along (25)
//! with `u0 = K e_hat` (27) gives `P2 B K + K^T B^T P2`, which is what we use.
//!
//! `Omega` is bilinear in `(P2, K)`. With `X = P2^{-1}`, `Y = K X`, the congruence
//! `diag(X, I)` gives `[[A X + X A^T + B Y + Y^T B^T + mu X + X Qe X, I], [I, -Q_Phi]]`.
//! We then take the Schur complement of the constant block `-Q_Phi` (it moves
//! `Q_Phi^{-1}` into the upper-left block) and of `X Qe X = (X L)(L^T X)`, where
//! `Qe = L L^T` (Cholesky), obtaining the LMI in `(X, Y)`
//!
//! ```text
//! [[ A X + X A^T + B Y + Y^T B^T + mu X + Q_Phi^{-1},  X L ],
//!  [ L^T X,                                           -I   ]]  <= -margin I,   X >= x_min I,
//! ```
//!
//! imposed at every vertex `A` of a polytope (common `X`, `Y`: quadratic stability of
//! the polytopic system; one vertex `A0` is the paper's case). All steps are
//! equivalences of definiteness, so a strictly feasible `(X, Y)` gives `Omega < 0`;
//! the returned `(P2, K)` are certified by evaluating `Omega` itself with nalgebra.
//!
//! **Objective:** minimise `s` with `||Y||_2 <= s` (the LMI `[[s I, Y^T], [Y, s I]] >= 0`),
//! a standard convex proxy for control effort. **Optional hard gain bound**
//! `||K||_2 <= k_max`: with an extra scalar `t`, `X >= t I`, `t >= x_min` and
//! `||Y||_2 <= k_max t` imply `||K||_2 = ||Y X^{-1}||_2 <= k_max t / t = k_max`
//! (convex, slightly conservative).

use std::time::Instant;

use nalgebra::{DMatrix, Matrix2x3, Matrix3, Matrix3x2, SMatrix};
use serde::Serialize;

use crate::error::DesignError;
use crate::linalg::{
    ensure_finite, ensure_scalar, ensure_spd, max_sym_eig, min_sym_eig, serialize_rows,
    spectral_abscissa, symmetrize, to_dyn, to_m3,
};
use crate::lmi::{AffineExpr, LmiProblem};

/// Default gain bound `||K||_2 <= 100` used by [`Theorem2Spec::new`].
pub const DEFAULT_K_MAX: f64 = 100.0;

/// Data of Theorem 2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Theorem2Spec {
    /// Vertices of the polytope of drift matrices (`[A0]` in the paper's case).
    #[serde(serialize_with = "serialize_vertices")]
    pub a_vertices: Vec<Matrix3<f64>>,
    /// Input matrix `B` (full column rank).
    #[serde(serialize_with = "serialize_rows")]
    pub b: Matrix3x2<f64>,
    /// `Qe` (SPD) of the vanishing bound `||Phi||_{Q_Phi} <= e^T Qe e`.
    #[serde(serialize_with = "serialize_rows")]
    pub qe: Matrix3<f64>,
    /// `Q_Phi` (SPD).
    #[serde(serialize_with = "serialize_rows")]
    pub q_phi: Matrix3<f64>,
    /// Decay rate `mu >= 0` (`dV2/dt <= -mu V2`).
    pub mu: f64,
    /// Optional bound `||K||_2 <= k_max` (see the module docs); [`Theorem2Spec::new`]
    /// sets [`DEFAULT_K_MAX`]. With `None`, the minimal-`||Y||` objective alone can return
    /// a nearly singular `X` and hence a huge `K = Y X^{-1}`.
    pub k_max: Option<f64>,
    /// Strictness margin of the transformed LMI (default `1e-6`, `< 0.5`).
    pub margin: f64,
    /// Lower bound `X >= x_min I` (and `P2 >= x_min I` in [`check_gain`]); default `1e-6`.
    pub x_min: f64,
}

fn serialize_vertices<S: serde::Serializer>(v: &[Matrix3<f64>], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(v.iter().map(crate::linalg::rows))
}

impl Theorem2Spec {
    /// The paper's single-vertex case, `k_max = Some(DEFAULT_K_MAX)`, default margins.
    pub fn new(
        a0: Matrix3<f64>,
        b: Matrix3x2<f64>,
        qe: Matrix3<f64>,
        q_phi: Matrix3<f64>,
        mu: f64,
    ) -> Self {
        Theorem2Spec {
            a_vertices: vec![a0],
            b,
            qe,
            q_phi,
            mu,
            k_max: Some(DEFAULT_K_MAX),
            margin: 1e-6,
            x_min: 1e-6,
        }
    }

    /// Check every input; errors name the offending field.
    pub fn validate(&self) -> Result<(), DesignError> {
        if self.a_vertices.is_empty() {
            return Err(DesignError::invalid(
                "a_vertices",
                "needs at least one vertex",
            ));
        }
        for a in &self.a_vertices {
            ensure_finite("a_vertices", a)?;
        }
        ensure_finite("b", &self.b)?;
        let sv = self.b.singular_values();
        if sv.min() <= 1e-9 * sv.max().max(1e-300) {
            return Err(DesignError::invalid(
                "b",
                format!(
                    "must have full column rank, singular values are {:?}",
                    sv.as_slice()
                ),
            ));
        }
        ensure_spd("qe", &self.qe)?;
        ensure_spd("q_phi", &self.q_phi)?;
        ensure_scalar("mu", self.mu, 0.0, false)?;
        if let Some(k) = self.k_max {
            ensure_scalar("k_max", k, 0.0, true)?;
        }
        ensure_scalar("margin", self.margin, 0.0, false)?;
        if self.margin >= 0.5 {
            return Err(DesignError::invalid("margin", "must be < 0.5"));
        }
        ensure_scalar("x_min", self.x_min, 0.0, true)
    }

    /// `Omega` of Theorem 2 at vertex `a` for given `P2`, `K` and decay rate `mu`.
    pub fn omega(
        &self,
        a: &Matrix3<f64>,
        p2: &Matrix3<f64>,
        k: &Matrix2x3<f64>,
        mu: f64,
    ) -> SMatrix<f64, 6, 6> {
        let pbk = p2 * self.b * k;
        let tl = p2 * a + a.transpose() * p2 + pbk + pbk.transpose() + self.qe + p2 * mu;
        let mut o = SMatrix::<f64, 6, 6>::zeros();
        o.fixed_view_mut::<3, 3>(0, 0).copy_from(&tl);
        o.fixed_view_mut::<3, 3>(0, 3).copy_from(p2);
        o.fixed_view_mut::<3, 3>(3, 0).copy_from(p2);
        o.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-self.q_phi));
        o
    }

    /// Largest real part of `eig(A + B K)` over the vertices.
    pub fn closed_loop_max_re(&self, k: &Matrix2x3<f64>) -> f64 {
        self.a_vertices
            .iter()
            .map(|a| spectral_abscissa(&(a + self.b * k)))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn hint(&self) -> String {
        let bound = if self.k_max.is_some() {
            ", loosen the gain bound k_max"
        } else {
            ""
        };
        format!(
            "decrease mu, Qe or Q_Phi^-1 (i.e. enlarge Q_Phi){bound}, or shrink the polytope \
             of A vertices (each (A, B) must be stabilisable)"
        )
    }
}

/// A certified solution of Theorem 2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Theorem2Design {
    /// The gain `K` of `u0 = K e_hat` (19).
    #[serde(serialize_with = "serialize_rows")]
    pub k: Matrix2x3<f64>,
    /// `P2 = X^{-1} > 0`.
    #[serde(serialize_with = "serialize_rows")]
    pub p2: Matrix3<f64>,
    /// Decay rate used.
    pub mu: f64,
    /// Largest eigenvalue of `Omega(P2, K)` over all vertices (nalgebra check, `< 0`).
    pub max_eig_residual: f64,
    /// Largest eigenvalue of `Omega(P2, K)` at each vertex.
    pub vertex_residuals: Vec<f64>,
    /// Largest real part of `eig(A + B K)` over the vertices (`< 0`).
    pub closed_loop_max_re: f64,
    /// Smallest eigenvalue of `P2`.
    pub min_eig_p2: f64,
    /// Spectral norm `||K||_2`.
    pub k_norm: f64,
    /// Wall time of this one design call, in milliseconds: validation, building the LMIs
    /// (about 1.5 % of the instructions), Clarabel's set-up and solve (about 98.5 %), and the
    /// certification (under 0.1 %). One call, not a median: the first call in a process also
    /// pays for page faults and cold caches, and a preemption by the scheduler counts in full.
    /// With several vertices (`a_vertices`) it is one LMI per vertex, so the time grows with
    /// their number (`design --preset paper` has 4; `benches/lmi.rs` times the 1-vertex problem).
    pub solve_ms: f64,
    /// Solver status (`Solved` or `AlmostSolved`).
    pub status: String,
}

/// Verdict on a given gain `K` (see [`check_gain`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GainCheck {
    /// Some `P2 >= x_min I` gives `Omega <= -margin I` at `spec.mu` (certified).
    pub admissible: bool,
    /// Largest decay rate `mu` for which such a `P2` exists (bisection, certified at the
    /// returned value); `None` if there is none even for `mu = 0`.
    pub max_mu: Option<f64>,
    /// Largest real part of `eig(A + B K)` over the vertices.
    pub closed_loop_max_re: f64,
}

/// Solve the Theorem 2 LMI at decay rate `mu`; with `objective = false` it is a pure
/// feasibility problem (used by [`max_mu`]).
fn solve_design(
    spec: &Theorem2Spec,
    mu: f64,
    objective: bool,
) -> Result<Theorem2Design, DesignError> {
    let t0 = Instant::now();
    let name = format!("Theorem 2 (Omega <= 0, mu = {mu})");
    let mut prob = LmiProblem::new(name.clone()).with_hint(spec.hint());
    let xv = prob.symmetric(3);
    let yv = prob.matrix(2, 3);
    let x = AffineExpr::sym(xv);
    let y = AffineExpr::mat(yv);
    let b = to_dyn(&spec.b);
    let l = spec
        .qe
        .cholesky()
        .map(|c| to_dyn(&c.l()))
        .ok_or_else(|| DesignError::invalid("qe", "must be positive definite"))?;
    let q_phi_inv = spec
        .q_phi
        .try_inverse()
        .map(|m| to_dyn(&symmetrize(&m)))
        .ok_or_else(|| DesignError::invalid("q_phi", "must be invertible"))?;
    let xl = x.rmul(&l);
    for (i, a) in spec.a_vertices.iter().enumerate() {
        let n = (x.lmul(&to_dyn(a)) + y.lmul(&b)).sym_part2()
            + x.clone() * mu
            + AffineExpr::constant(q_phi_inv.clone());
        let blk = AffineExpr::block(&[
            vec![n, xl.clone()],
            vec![xl.transpose(), -AffineExpr::identity(3)],
        ])?;
        prob.nsd_strict(format!("Omega(vertex {i}) <= 0"), blk, spec.margin)?;
    }
    // Objective variable s >= ||Y||_2 (only when optimising).
    let s = objective.then(|| prob.scalar());
    if let Some(s) = s {
        prob.psd("||Y|| <= s", norm_ball(s, 1.0, &y)?)?;
        prob.minimize(AffineExpr::scalar(s))?;
    }
    match spec.k_max {
        Some(k_max) => {
            let t = prob.scalar();
            prob.psd(
                "X >= t I",
                x.clone() - AffineExpr::scaled(t, DMatrix::identity(3, 3)),
            )?;
            prob.psd(
                "t >= x_min",
                AffineExpr::scalar(t) - AffineExpr::identity(1) * spec.x_min,
            )?;
            let name = format!("||Y|| <= k_max t (||K|| <= k_max = {k_max})");
            match s {
                // ||Y|| <= s <= k_max t: one scalar row instead of a second norm ball.
                Some(s) => prob.psd(
                    name,
                    AffineExpr::scaled(t, DMatrix::identity(1, 1) * k_max) - AffineExpr::scalar(s),
                )?,
                None => prob.psd(name, norm_ball(t, k_max, &y)?)?,
            }
        }
        None => prob.psd(
            "X >= x_min I",
            x.clone() - AffineExpr::identity(3) * spec.x_min,
        )?,
    }
    let sol = prob.solve()?;
    let xm = symmetrize(&to_m3(&sol.sym(xv)));
    let ym = sol.mat(yv);
    let p2 = xm.try_inverse().map(|m| symmetrize(&m)).ok_or_else(|| {
        DesignError::CertificationFailed {
            problem: name.clone(),
            detail: "X is singular".into(),
        }
    })?;
    let k: Matrix2x3<f64> = Matrix2x3::from_fn(|i, j| ym[(i, j)]) * p2;
    let vertex_residuals: Vec<f64> = spec
        .a_vertices
        .iter()
        .map(|a| max_sym_eig(&spec.omega(a, &p2, &k, mu)))
        .collect();
    let max_eig_residual = vertex_residuals
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let closed_loop_max_re = spec.closed_loop_max_re(&k);
    let min_eig_p2 = min_sym_eig(&p2);
    let k_norm = k.singular_values().max();
    let gain_ok = spec.k_max.is_none_or(|km| k_norm <= km * (1.0 + 1e-6));
    // Theorem 2 needs Omega < 0 strictly: a round-off tolerance here once certified a design
    // whose Omega had an eigenvalue of +1.6e-8 (tests/properties.proptest-regressions).
    if !(max_eig_residual < 0.0 && min_eig_p2 > 0.0 && closed_loop_max_re < 0.0 && gain_ok) {
        return Err(DesignError::CertificationFailed {
            problem: name,
            detail: format!(
                "max eig Omega = {max_eig_residual:.3e}, min eig P2 = {min_eig_p2:.3e}, \
                 closed-loop max Re = {closed_loop_max_re:.3e}, ||K|| = {k_norm:.3e}"
            ),
        });
    }
    Ok(Theorem2Design {
        k,
        p2,
        mu,
        max_eig_residual,
        vertex_residuals,
        closed_loop_max_re,
        min_eig_p2,
        k_norm,
        solve_ms: t0.elapsed().as_secs_f64() * 1e3,
        status: sol.status,
    })
}

/// `[[c s I3, Y^T], [Y, c s I2]] >= 0`, i.e. `||Y||_2 <= c s` (for `s >= 0`).
fn norm_ball(s: crate::lmi::ScalarVar, c: f64, y: &AffineExpr) -> Result<AffineExpr, DesignError> {
    AffineExpr::block(&[
        vec![
            AffineExpr::scaled(s, DMatrix::identity(3, 3) * c),
            y.transpose(),
        ],
        vec![
            y.clone(),
            AffineExpr::scaled(s, DMatrix::identity(2, 2) * c),
        ],
    ])
}

/// Design `(K, P2)` of Theorem 2 at `spec.mu` (see the module docs) and certify them.
pub fn design_theorem2(spec: &Theorem2Spec) -> Result<Theorem2Design, DesignError> {
    spec.validate()?;
    solve_design(spec, spec.mu, true)
}

/// Is the failure a "no" answer (as opposed to an input/programming error)?
fn is_negative_answer(e: &DesignError) -> bool {
    matches!(
        e,
        DesignError::Infeasible { .. }
            | DesignError::SolverFailed { .. }
            | DesignError::CertificationFailed { .. }
    )
}

/// Largest decay rate `mu` in `[0, mu_hi]` for which Theorem 2 is feasible (some `K`),
/// by bisection to width `tol` on feasibility at fixed `mu`. The returned value is
/// certified feasible. Errors with [`DesignError::Infeasible`] if `mu = 0` already is
/// infeasible. Solver failures near the boundary count as infeasible (conservative).
pub fn max_mu(spec: &Theorem2Spec, mu_hi: f64, tol: f64) -> Result<f64, DesignError> {
    spec.validate()?;
    ensure_scalar("mu_hi", mu_hi, 0.0, false)?;
    ensure_scalar("tol", tol, 0.0, true)?;
    let feasible = |mu: f64| match solve_design(spec, mu, false) {
        Ok(_) => Ok(true),
        Err(e) if is_negative_answer(&e) => Ok(false),
        Err(e) => Err(e),
    };
    solve_design(spec, 0.0, false)?;
    if feasible(mu_hi)? {
        return Ok(mu_hi);
    }
    let (mut lo, mut hi) = (0.0, mu_hi);
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if feasible(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// For a GIVEN gain `K`, find `P2 >= x_min I` with `Omega(P2, K) <= -margin I` at every
/// vertex and decay rate `mu` (an LMI in `P2`). Returns `Ok(None)` when the solver finds
/// none; a returned `P2` is certified by the nalgebra eigenvalue check of `Omega`.
pub fn find_p2(
    spec: &Theorem2Spec,
    k: &Matrix2x3<f64>,
    mu: f64,
) -> Result<Option<Matrix3<f64>>, DesignError> {
    spec.validate()?;
    ensure_finite("k", k)?;
    ensure_scalar("mu", mu, 0.0, false)?;
    let mut prob =
        LmiProblem::new(format!("Omega <= 0 for a given K (mu = {mu})")).with_hint(spec.hint());
    let pv = prob.symmetric(3);
    let p = AffineExpr::sym(pv);
    for (i, a) in spec.a_vertices.iter().enumerate() {
        let acl = to_dyn(&(a + spec.b * k));
        let tl = p.rmul(&acl).sym_part2() + p.clone() * mu + AffineExpr::constant(to_dyn(&spec.qe));
        let blk = AffineExpr::block(&[
            vec![tl, p.clone()],
            vec![p.clone(), AffineExpr::constant(-to_dyn(&spec.q_phi))],
        ])?;
        prob.nsd_strict(format!("Omega(vertex {i}) <= 0"), blk, spec.margin)?;
    }
    prob.psd("P2 >= x_min I", p - AffineExpr::identity(3) * spec.x_min)?;
    let sol = match prob.solve() {
        Ok(s) => s,
        Err(e) if is_negative_answer(&e) => return Ok(None),
        Err(e) => return Err(e),
    };
    let p2 = symmetrize(&to_m3(&sol.sym(pv)));
    let certified = min_sym_eig(&p2) > 0.0
        && spec.a_vertices.iter().all(|a| {
            let o = spec.omega(a, &p2, k, mu);
            max_sym_eig(&o) < 0.0
        });
    Ok(certified.then_some(p2))
}

/// Check a GIVEN gain `K`: is Theorem 2 feasible at `spec.mu`, and what is the largest
/// admissible `mu`? `Omega` is linear in `P2` for fixed `K`, so feasibility at fixed `mu`
/// is an LMI ([`find_p2`]); `max_mu` is found by bisection on `[0, mu_bar]` where
/// `mu_bar = -2 max_vertices Re eig(A + B K)` (the `(1,1)` block of `Omega` needs
/// `A + B K + mu/2 I` Hurwitz), to a width of `1e-6 max(1, mu_bar)`.
pub fn check_gain(spec: &Theorem2Spec, k: &Matrix2x3<f64>) -> Result<GainCheck, DesignError> {
    spec.validate()?;
    ensure_finite("k", k)?;
    let closed_loop_max_re = spec.closed_loop_max_re(k);
    let admissible = find_p2(spec, k, spec.mu)?.is_some();
    let mu_bar = -2.0 * closed_loop_max_re;
    let max_mu = if mu_bar <= 0.0 || find_p2(spec, k, 0.0)?.is_none() {
        None
    } else {
        let (mut lo, mut hi) = (0.0, mu_bar);
        let tol = 1e-6 * mu_bar.max(1.0);
        while hi - lo > tol {
            let mid = 0.5 * (lo + hi);
            if find_p2(spec, k, mid)?.is_some() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    };
    Ok(GainCheck {
        admissible,
        max_mu,
        closed_loop_max_re,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper;

    fn paper_spec(mu: f64) -> Theorem2Spec {
        Theorem2Spec::new(
            paper::a0(),
            paper::b(),
            Matrix3::identity() * 0.1,
            Matrix3::identity(),
            mu,
        )
    }

    /// Linearised unicycle error dynamics (8): A(rho) with v = v_d sc(e1), w = (1 + d1) omega.
    fn a_rho(v: f64, w: f64) -> Matrix3<f64> {
        Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, w, v, -w, 0.0)
    }

    fn assert_certified(spec: &Theorem2Spec, d: &Theorem2Design) {
        for a in &spec.a_vertices {
            let acl = a + spec.b * d.k;
            assert!(spectral_abscissa(&acl) < 0.0);
            // Omega <= 0  =>  P2 (A + BK) + (A + BK)^T P2 <= -(Qe + mu P2) < 0 (Lyapunov).
            let lyap = d.p2 * acl + acl.transpose() * d.p2 + d.p2 * spec.mu;
            assert!(max_sym_eig(&lyap) < -min_sym_eig(&spec.qe) * 0.999);
            assert!(max_sym_eig(&spec.omega(a, &d.p2, &d.k, spec.mu)) < 0.0);
        }
        assert!(d.min_eig_p2 > 0.0 && d.closed_loop_max_re < 0.0 && d.max_eig_residual < 0.0);
    }

    #[test]
    fn paper_data_design_is_certified() {
        let spec = paper_spec(1.0);
        let d = design_theorem2(&spec).unwrap();
        assert_certified(&spec, &d);
    }

    /// A(rho) is not Hurwitz (eigenvalues 0 and +-i sqrt(w^2 + ...)), so K must act.
    #[test]
    fn unicycle_polytope_two_vertices() {
        let mut spec = paper_spec(0.5);
        spec.a_vertices = vec![a_rho(0.5, -1.0), a_rho(0.5, 1.0)];
        assert!(spectral_abscissa(&spec.a_vertices[0]) >= -1e-12);
        let d = design_theorem2(&spec).unwrap();
        assert_certified(&spec, &d);
        assert_eq!(d.vertex_residuals.len(), 2);
        assert!(d.k_norm <= DEFAULT_K_MAX * (1.0 + 1e-6));
        // Quadratic stability on the segment between the vertices (convexity of Omega in A).
        for th in [0.25, 0.5, 0.75] {
            let a = spec.a_vertices[0] * (1.0 - th) + spec.a_vertices[1] * th;
            assert!(max_sym_eig(&spec.omega(&a, &d.p2, &d.k, spec.mu)) < 0.0);
        }
    }

    #[test]
    fn gain_bound_is_respected_or_infeasible() {
        let mut spec = paper_spec(0.5);
        spec.a_vertices = vec![a_rho(0.5, -1.0), a_rho(0.5, 1.0)];
        spec.k_max = Some(20.0);
        let d = design_theorem2(&spec).unwrap();
        assert!(d.k_norm <= 20.0 * (1.0 + 1e-6));
        assert_certified(&spec, &d);
        // mu = 4 needs A + BK + 2 I Hurwitz: eigenvalues must move by >= 2, impossible with tiny K.
        spec.mu = 4.0;
        spec.k_max = Some(0.05);
        let msg = design_theorem2(&spec).unwrap_err().to_string();
        assert!(
            msg.contains("infeasible") && msg.contains("Theorem 2") && msg.contains("k_max"),
            "{msg}"
        );
    }

    /// Unstabilisable: the third state is unstable and neither actuated nor coupled.
    #[test]
    fn unstabilisable_pair_is_infeasible() {
        let mut spec = paper_spec(0.0);
        spec.a_vertices = vec![Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.5)];
        let err = design_theorem2(&spec).unwrap_err();
        assert!(
            err.is_infeasible() && err.to_string().contains("Omega(vertex 0)"),
            "{err}"
        );
        assert!(max_mu(&spec, 10.0, 1e-3).unwrap_err().is_infeasible());
    }

    #[test]
    fn invalid_inputs_are_named() {
        let mut spec = paper_spec(1.0);
        spec.b = Matrix3x2::new(1.0, 2.0, 0.0, 0.0, 0.0, 0.0);
        assert!(design_theorem2(&spec)
            .unwrap_err()
            .to_string()
            .contains("full column rank"));
        let mut spec = paper_spec(1.0);
        spec.qe = Matrix3::identity() * -1.0;
        assert!(design_theorem2(&spec)
            .unwrap_err()
            .to_string()
            .contains("qe"));
        assert!(design_theorem2(&paper_spec(-1.0))
            .unwrap_err()
            .to_string()
            .contains("mu"));
        let mut spec = paper_spec(1.0);
        spec.a_vertices.clear();
        assert!(design_theorem2(&spec).is_err());
    }

    /// For A + BK = -a I, Qe = qe I, Q_Phi = qf I, symmetry reduces P2 to p I and
    /// Omega <= 0 to p (mu - 2a) + qe + p^2 / qf <= 0: feasible iff
    /// mu <= 2a - 2 sqrt(qe / qf).
    #[test]
    fn check_gain_max_mu_matches_closed_form() {
        let (a, qe, qf) = (3.0, 0.5, 2.0);
        let mut spec = paper_spec(1.0);
        spec.a_vertices = vec![-Matrix3::identity() * a];
        spec.qe = Matrix3::identity() * qe;
        spec.q_phi = Matrix3::identity() * qf;
        let c = check_gain(&spec, &Matrix2x3::zeros()).unwrap();
        let expect = 2.0 * a - 2.0 * (qe / qf).sqrt();
        let got = c.max_mu.unwrap();
        assert!((got - expect).abs() < 1e-3, "{got} vs {expect}");
        assert!(c.admissible && (c.closed_loop_max_re + a).abs() < 1e-9);
    }

    /// Consistency of check_gain with find_p2 just below and above max_mu, for the
    /// paper's K; the certificate below is re-checked here independently.
    #[test]
    fn check_gain_is_consistent_for_paper_gain() {
        let spec = paper_spec(1.0);
        let k = paper::k();
        let c = check_gain(&spec, &k).unwrap();
        let m = c.max_mu.unwrap();
        assert!(c.admissible && m > spec.mu);
        assert!(m < -2.0 * c.closed_loop_max_re);
        let below = find_p2(&spec, &k, m * (1.0 - 1e-3))
            .unwrap()
            .expect("feasible below");
        assert!(max_sym_eig(&spec.omega(&spec.a_vertices[0], &below, &k, m * (1.0 - 1e-3))) < 0.0);
        assert!(find_p2(&spec, &k, m * (1.0 + 1e-3)).unwrap().is_none());
    }

    #[test]
    fn max_mu_of_design_is_consistent() {
        let mut spec = paper_spec(0.0);
        spec.a_vertices = vec![a_rho(0.5, -1.0), a_rho(0.5, 1.0)];
        spec.k_max = Some(5.0);
        let m = max_mu(&spec, 50.0, 1e-3).unwrap();
        assert!(m > 0.0 && m < 50.0, "{m}");
        let at = |mu: f64| design_theorem2(&Theorem2Spec { mu, ..spec.clone() });
        assert_certified(
            &Theorem2Spec {
                mu: m,
                ..spec.clone()
            },
            &at(m).unwrap(),
        );
        assert!(at(m + 0.05).is_err());
    }

    #[test]
    fn unstable_gain_is_not_admissible() {
        let spec = paper_spec(1.0);
        let k = Matrix2x3::new(20.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let c = check_gain(&spec, &k).unwrap();
        assert!(c.closed_loop_max_re > 0.0 && !c.admissible && c.max_mu.is_none());
    }
}
