//! `mpc`: linear time-varying model predictive control on the tracking-error dynamics, a
//! practitioners' baseline (not in the paper), after G. Klancar and I. Skrjanc, "Tracking-error
//! model-based predictive control for mobile robots in real time", Robotics and Autonomous
//! Systems 55 (2007), in the paper's coordinates.
//!
//! The model: eq. (5) without disturbances, linearised about the reference (`e = 0`,
//! `omega = omega_d`): `e' = A(t) e + B tau` with `A = [[0, 0, 0], [0, 0, omega_d],
//! [v_d, -omega_d, 0]]`, `B = [[1, 0], [0, 1], [0, 0]]` (eq. (8)'s `A(rho)` at `e1 = 0`) and the
//! virtual input `tau` of eq. (6); discretised by forward Euler at the MPC's period `h`
//! (`e_{j+1} = (I + h A_j) e_j + h B tau_j`) over `N` steps of the reference ahead. At each
//! solve it minimises `sum_{j=1}^{N} e_j^T Q e_j + sum_{j=0}^{N-1} tau_j^T R tau_j` subject to
//! the model and the robot's limits on `v_j = v_d,j c_j - tau_2,j`, `omega_j = omega_d,j -
//! tau_1,j` (`c_0 = cos e1` measured, `c_j = 1` after: the limits are linear in `tau`): `|v_j|
//! <= v_max`, `|omega_j| <= omega_max`, the changes `|v_j - v_{j-1}| <= a_max h`,
//! `|omega_j - omega_{j-1}| <= alpha_max h` from the command applied last, and the wheel speeds
//! `|v_j +- omega_j b / 2| <= r wheel_speed_max`. The QP goes to Clarabel; the command is
//! `v_0, omega_0` (the inverse of eq. (6) at the measured `e1`).
//!
//! It solves at most every `h`: between solves the last command is held (so that a 1 ms
//! integration step does not mean a QP per millisecond; on a robot with a longer period, each of
//! its samples solves). A solve that does not end `Solved` (or `AlmostSolved`) holds the last
//! command and is counted (`mpc.failed_solves` in metrics.json). Each solve allocates (Clarabel's
//! setup): the one law of neurotrack whose sample is not allocation-free.

use super::reporting::{MpcReport, Reporting};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use neurotrack_core::controllers::{Context, Controller, Fault};
use neurotrack_core::reference::{sample, Path};
use neurotrack_core::{Input, InvalidParam};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The largest horizon accepted (the QP has `5 N` variables).
pub const MAX_HORIZON: usize = 200;

/// The relative tightening of every limit in the QP.
const MARGIN: f64 = 1e-6;

/// The `[controllers.mpc]` table: horizon, period, weights.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MpcParams {
    /// Steps of the horizon `N`.
    pub horizon: usize,
    /// The prediction step and the shortest time between solves `h`, s.
    pub period: f64,
    /// The diagonal of `Q` (weights of `e1`, `e2`, `e3`).
    pub q: [f64; 3],
    /// The diagonal of `R` (weights of `tau1`, `tau2`).
    pub r: [f64; 2],
}

impl Default for MpcParams {
    /// `N = 25` steps of `h = 0.02 s` (0.5 s ahead), `Q = diag(1, 10, 10)`, `R = diag(0.1, 0.1)`.
    fn default() -> Self {
        Self {
            horizon: 25,
            period: 0.02,
            q: [1.0, 10.0, 10.0],
            r: [0.1, 0.1],
        }
    }
}

impl MpcParams {
    /// Check: `1 <= horizon <= MAX_HORIZON`, `period > 0`, the weights finite with `Q >= 0`
    /// and `R > 0` (so that the QP is strictly convex in `tau`).
    pub fn validate(&self) -> Result<(), InvalidParam> {
        if !(1..=MAX_HORIZON).contains(&self.horizon) {
            return Err(InvalidParam {
                field: "horizon",
                rule: "must be an integer in [1, 200]",
            });
        }
        if !(self.period > 0.0 && self.period.is_finite()) {
            return Err(InvalidParam {
                field: "period",
                rule: "must be a finite number > 0",
            });
        }
        if !self.q.iter().all(|w| *w >= 0.0 && w.is_finite()) {
            return Err(InvalidParam {
                field: "q",
                rule: "each weight must be a finite number >= 0",
            });
        }
        if !self.r.iter().all(|w| *w > 0.0 && w.is_finite()) {
            return Err(InvalidParam {
                field: "r",
                rule: "each weight must be a finite number > 0",
            });
        }
        Ok(())
    }
}

/// The robot's limits the QP respects (infinite: none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MpcLimits {
    /// `|v| <= v_max`.
    pub v_max: f64,
    /// `|omega| <= omega_max`.
    pub omega_max: f64,
    /// `|dv/dt| <= a_max`.
    pub a_max: f64,
    /// `|d omega/dt| <= alpha_max`.
    pub alpha_max: f64,
    /// `(r wheel_speed_max, b / 2)`: `|v +- omega b/2| <= r wheel_speed_max`.
    pub wheels: Option<(f64, f64)>,
}

impl MpcLimits {
    /// No limit.
    pub const NONE: MpcLimits = MpcLimits {
        v_max: f64::INFINITY,
        omega_max: f64::INFINITY,
        a_max: f64::INFINITY,
        alpha_max: f64::INFINITY,
        wheels: None,
    };
}

/// The MPC controller on the reference's path `P`.
#[derive(Clone, Debug)]
pub struct Mpc<P> {
    params: MpcParams,
    limits: MpcLimits,
    path: P,
    settings: DefaultSettings<f64>,
    /// The time of the last solve and its command.
    last: Option<(f64, Input)>,
    report: MpcReport,
    total_solve_s: f64,
}

/// The QP of one solve: `min 1/2 x^T P x + q^T x` s.t. `A x + s = b`, `s` in the cones, over
/// `x = (e_1, ..., e_N, tau_0, ..., tau_{N-1})`.
struct Qp {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl<P: Path> Mpc<P> {
    /// MPC with `params` and the robot's `limits` on `path`.
    pub fn new(params: MpcParams, limits: MpcLimits, path: P) -> Self {
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 100,
            direct_solve_method: "qdldl".into(),
            max_threads: 1,
            ..DefaultSettings::default()
        };
        Self {
            params,
            limits,
            path,
            settings,
            last: None,
            report: MpcReport::default(),
            total_solve_s: 0.0,
        }
    }

    /// The solves so far.
    pub fn report(&self) -> MpcReport {
        MpcReport {
            mean_solve_s: if self.report.solves > 0 {
                self.total_solve_s / self.report.solves as f64
            } else {
                0.0
            },
            ..self.report
        }
    }

    /// The QP at `ctx` with `prev` the command applied last.
    fn qp(&self, ctx: &Context, prev: Input) -> Qp {
        let (n, h) = (self.params.horizon, self.params.period);
        let (ne, nu) = (3 * n, 2 * n);
        let ie = |j: usize, i: usize| 3 * (j - 1) + i; // e_j, j = 1..=N
        let iu = |j: usize, i: usize| ne + 2 * j + i; // tau_j, j = 0..N
                                                      // Cost: P = 2 diag(Q, ..., R, ...) (Clarabel's 1/2 x^T P x), q = 0.
        let mut diag = Vec::with_capacity(ne + nu);
        for _ in 0..n {
            diag.extend(self.params.q.iter().map(|w| 2.0 * w));
        }
        for _ in 0..n {
            diag.extend(self.params.r.iter().map(|w| 2.0 * w));
        }
        let idx: Vec<usize> = (0..ne + nu).collect();
        let p = CscMatrix::new_from_triplets(ne + nu, ne + nu, idx.clone(), idx, diag);
        let (mut ri, mut ci, mut vals, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut row = 0;
        let mut put = |r: usize, c: usize, v: f64| {
            ri.push(r);
            ci.push(c);
            vals.push(v);
        };
        // The reference ahead: t_j = t + j h.
        let refs: Vec<_> = (0..=n)
            .map(|j| {
                let t = ctx.t + j as f64 * h;
                sample(&self.path, t, 0.0)
            })
            .collect();
        // Dynamics: e_{j+1} - (I + h A_j) e_j - h B tau_j = 0 (e_0 the measured error, moved to
        // the right-hand side).
        for (j, r) in refs.iter().take(n).enumerate() {
            // (I + h A_j), row by row: [1, 0, 0], [0, 1, h wd], [h vd, -h wd, 1].
            let (hv, hw) = (h * r.v_d, h * r.omega_d);
            let ad = [[1.0, 0.0, 0.0], [0.0, 1.0, hw], [hv, -hw, 1.0]];
            for (i, a_row) in ad.iter().enumerate() {
                put(row + i, ie(j + 1, i), 1.0);
                let mut rhs = 0.0;
                for (k, a) in a_row.iter().enumerate().filter(|(_, a)| **a != 0.0) {
                    if j == 0 {
                        rhs += a * ctx.e[k];
                    } else {
                        put(row + i, ie(j, k), -a);
                    }
                }
                if i < 2 {
                    put(row + i, iu(j, i), -h);
                }
                b.push(rhs);
            }
            row += 3;
        }
        let n_eq = row;
        // Inequalities G x <= g, as A x + s = b with s >= 0.
        let lim = self.limits;
        let cos_e1 = ctx.e[0].cos();
        // Each bound is tightened by `MARGIN` of itself (at least 1e-9), so that the
        // interior-point answer, exact only to its tolerance, stays inside the robot's limits.
        let mut ineq = |coef: &[(usize, f64)], g: f64, row: &mut usize, b: &mut Vec<f64>| {
            if g.is_finite() {
                let g = g - (MARGIN * g.abs()).max(1e-9);
                for (c, v) in coef {
                    put(*row, *c, *v);
                }
                b.push(g);
                *row += 1;
            }
        };
        for j in 0..n {
            let (vd, wd) = (refs[j].v_d, refs[j].omega_d);
            let c = if j == 0 { cos_e1 } else { 1.0 };
            // v_j = vd c - tau2, omega_j = wd - tau1.
            let (t1, t2) = (iu(j, 0), iu(j, 1));
            // |v_j| <= v_max: -tau2 <= v_max - vd c, tau2 <= v_max + vd c.
            ineq(&[(t2, -1.0)], lim.v_max - vd * c, &mut row, &mut b);
            ineq(&[(t2, 1.0)], lim.v_max + vd * c, &mut row, &mut b);
            ineq(&[(t1, -1.0)], lim.omega_max - wd, &mut row, &mut b);
            ineq(&[(t1, 1.0)], lim.omega_max + wd, &mut row, &mut b);
            // Changes from the previous step (j = 0: from the command applied last).
            let dv = lim.a_max * h;
            let dw = lim.alpha_max * h;
            if j == 0 {
                // v_0 - prev.v = vd c - tau2 - prev.v.
                ineq(&[(t2, -1.0)], dv - (vd * c - prev.v), &mut row, &mut b);
                ineq(&[(t2, 1.0)], dv + (vd * c - prev.v), &mut row, &mut b);
                ineq(&[(t1, -1.0)], dw - (wd - prev.omega), &mut row, &mut b);
                ineq(&[(t1, 1.0)], dw + (wd - prev.omega), &mut row, &mut b);
            } else {
                let (vd0, wd0) = (refs[j - 1].v_d, refs[j - 1].omega_d);
                let c0 = if j == 1 { cos_e1 } else { 1.0 };
                let (p1, p2) = (iu(j - 1, 0), iu(j - 1, 1));
                // v_j - v_{j-1} = (vd c - vd0 c0) - tau2 + tau2_prev.
                let base_v = vd * c - vd0 * c0;
                let base_w = wd - wd0;
                ineq(&[(t2, -1.0), (p2, 1.0)], dv - base_v, &mut row, &mut b);
                ineq(&[(t2, 1.0), (p2, -1.0)], dv + base_v, &mut row, &mut b);
                ineq(&[(t1, -1.0), (p1, 1.0)], dw - base_w, &mut row, &mut b);
                ineq(&[(t1, 1.0), (p1, -1.0)], dw + base_w, &mut row, &mut b);
            }
            // Wheels: |v_j + s omega_j half| <= cap for s = +-1.
            if let Some((cap, half)) = lim.wheels {
                for s in [1.0, -1.0] {
                    // v + s half omega = (vd c + s half wd) - tau2 - s half tau1.
                    let base = vd * c + s * half * wd;
                    ineq(&[(t2, -1.0), (t1, -s * half)], cap - base, &mut row, &mut b);
                    ineq(&[(t2, 1.0), (t1, s * half)], cap + base, &mut row, &mut b);
                }
            }
        }
        let n_ineq = row - n_eq;
        let a = CscMatrix::new_from_triplets(row, ne + nu, ri, ci, vals);
        let mut cones = vec![SupportedConeT::ZeroConeT(n_eq)];
        if n_ineq > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(n_ineq));
        }
        Qp {
            p,
            q: vec![0.0; ne + nu],
            a,
            b,
            cones,
        }
    }

    /// Solve at `ctx`: the command, or `None` when the solver did not solve (or was given a
    /// non-finite measurement or reference, which it is not asked to solve).
    fn solve(&mut self, ctx: &Context, prev: Input) -> Option<Input> {
        let finite = ctx.e.iter().all(|x| x.is_finite())
            && [ctx.r.v_d, ctx.r.omega_d, prev.v, prev.omega]
                .iter()
                .all(|x| x.is_finite());
        if !finite {
            self.report.solves += 1;
            return None;
        }
        let qp = self.qp(ctx, prev);
        if !qp.b.iter().all(|x| x.is_finite()) {
            self.report.solves += 1;
            return None;
        }
        let started = Instant::now();
        let solved =
            DefaultSolver::new(&qp.p, &qp.q, &qp.a, &qp.b, &qp.cones, self.settings.clone())
                .ok()
                .and_then(|mut s| {
                    s.solve();
                    matches!(
                        s.solution.status,
                        SolverStatus::Solved | SolverStatus::AlmostSolved
                    )
                    .then(|| {
                        let ne = 3 * self.params.horizon;
                        (s.solution.x[ne], s.solution.x[ne + 1])
                    })
                });
        let took = started.elapsed().as_secs_f64();
        self.report.solves += 1;
        self.total_solve_s += took;
        self.report.max_solve_s = self.report.max_solve_s.max(took);
        let (tau1, tau2) = solved?;
        Some(Input {
            v: ctx.r.v_d * ctx.e[0].cos() - tau2,
            omega: ctx.r.omega_d - tau1,
        })
    }
}

impl<P: Path> Controller for Mpc<P> {
    type State = ();
    type Hold = ();

    fn init(&mut self, _ctx: &Context) -> Result<(), Fault> {
        self.last = None;
        Ok(())
    }

    fn sample(&mut self, ctx: &Context, _: &()) -> Result<(Input, ()), Fault> {
        let h = self.params.period;
        if let Some((t0, u)) = self.last {
            // Held until a period has passed (a relative tolerance for the step's round-off).
            if ctx.t < t0 + h * (1.0 - 1e-9) {
                return Ok((u, ()));
            }
        }
        // Before the first command the robot stands still.
        let prev = self.last.map_or(Input { v: 0.0, omega: 0.0 }, |(_, u)| u);
        let u = match self.solve(ctx, prev) {
            Some(u) if u.v.is_finite() && u.omega.is_finite() => u,
            _ => {
                self.report.failed_solves += 1;
                prev
            }
        };
        self.last = Some((ctx.t, u));
        Ok((u, ()))
    }

    fn rate(&self, _: &Context, _: &(), _: &(), _: &Input) -> Result<(), Fault> {
        Ok(())
    }
}

impl<P> Reporting for Mpc<P>
where
    P: Path,
{
    fn mpc_report(&self) -> Option<MpcReport> {
        Some(self.report())
    }
}
