//! `mpc` against an independent solution and its own rules: without limits its first input is
//! the finite-horizon LQR gain of the same LTV model (a backward Riccati recursion, not a QP);
//! with limits its commands respect them; it holds its command between solves; a solve that
//! fails holds the last command and is counted; its parameters are checked by name.

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Vector3};
use neurotrack::controllers::{Mpc, MpcLimits, MpcParams, Reporting};
use neurotrack::{ControllerKind, RunStatus, Scenario};
use neurotrack_core::controllers::{Context, Controller};
use neurotrack_core::prelude::*;
use neurotrack_core::reference::sample;

fn context(t: f64, pose: Pose) -> Context {
    let path = Lissajous::paper();
    Context::new(t, pose, sample(&path, t, path.eval(t).tangent_angle()))
}

/// `tau_0 = -K_0 e_0` of `min sum_{j=1}^N e_j^T Q e_j + sum_{j=0}^{N-1} tau_j^T R tau_j` with
/// `e_{j+1} = A_j e_j + B tau_j`, `A_j = I + h A(t + j h)`, `B = h [[1, 0], [0, 1], [0, 0]]`:
/// `P_N = Q`, `K_j = (R + B^T P_{j+1} B)^-1 B^T P_{j+1} A_j`, `P_j = Q + A_j^T P_{j+1} (A_j - B K_j)`.
fn lqr_first_input(p: &MpcParams, t: f64, e0: Vector3<f64>) -> (f64, f64) {
    let path = Lissajous::paper();
    let h = p.period;
    let q = Matrix3::from_diagonal(&Vector3::from(p.q));
    let r = Matrix2::new(p.r[0], 0.0, 0.0, p.r[1]);
    let b = Matrix3x2::new(h, 0.0, 0.0, h, 0.0, 0.0);
    let a = |j: usize| {
        let s = sample(&path, t + j as f64 * h, 0.0);
        Matrix3::new(
            1.0,
            0.0,
            0.0,
            0.0,
            1.0,
            h * s.omega_d,
            h * s.v_d,
            -h * s.omega_d,
            1.0,
        )
    };
    let mut pn = q;
    let mut k0 = Matrix2x3::zeros();
    for j in (0..p.horizon).rev() {
        let aj = a(j);
        let k = (r + b.transpose() * pn * b).try_inverse().unwrap() * b.transpose() * pn * aj;
        if j == 0 {
            k0 = k;
        }
        pn = q + aj.transpose() * pn * (aj - b * k);
    }
    let tau = -k0 * e0;
    (tau[0], tau[1])
}

#[test]
fn without_limits_the_first_input_is_the_finite_horizon_lqr_gain() {
    let params = MpcParams::default();
    for (t, pose) in [
        (0.0, Pose::new(1.05, -0.04, 1.45)),
        (7.3, Pose::new(0.2, 0.3, 4.0)),
        (21.0, Pose::new(-0.9, -0.4, 1.2)),
    ] {
        let mut mpc = Mpc::new(params, MpcLimits::NONE, Lissajous::paper());
        let c = context(t, pose);
        mpc.init(&c).unwrap();
        let (u, ()) = mpc.sample(&c, &()).unwrap();
        // The command is the inverse of eq. (6) of tau_0.
        let (tau1, tau2) = (c.r.omega_d - u.omega, c.r.v_d * c.e[0].cos() - u.v);
        let (w1, w2) = lqr_first_input(&params, t, c.e);
        let tol = 1e-5 * (1.0 + w1.abs().max(w2.abs()));
        assert!(
            (tau1 - w1).abs() < tol && (tau2 - w2).abs() < tol,
            "t = {t}: ({tau1}, {tau2}) vs ({w1}, {w2})"
        );
    }
}

#[test]
fn it_holds_between_solves_and_a_failed_solve_holds_the_last_command() {
    let mut mpc = Mpc::new(MpcParams::default(), MpcLimits::NONE, Lissajous::paper());
    let c0 = context(0.0, Pose::new(1.05, -0.04, 1.45));
    mpc.init(&c0).unwrap();
    let (u0, ()) = mpc.sample(&c0, &()).unwrap();
    // 10 ms later (< h = 20 ms): the same command, no solve.
    let (u1, ()) = mpc
        .sample(&context(0.01, Pose::new(1.06, -0.03, 1.47)), &())
        .unwrap();
    assert_eq!(u0, u1);
    assert_eq!(mpc.mpc_report().unwrap().solves, 1);
    // A non-finite measurement: the solve fails, the last command is held and counted.
    let mut bad = context(0.02, Pose::new(1.06, -0.03, 1.47));
    bad.e[1] = f64::NAN;
    let (u2, ()) = mpc.sample(&bad, &()).unwrap();
    assert_eq!(u2, u0);
    let rep = mpc.mpc_report().unwrap();
    assert_eq!((rep.solves, rep.failed_solves), (2, 1));
}

#[test]
fn with_a_robot_its_commands_respect_the_limits() {
    // The TurtleBot3 Burger on the paper's lemniscate (it needs up to 0.47 m/s of a 0.22 m/s
    // robot) with acceleration limits added: every command the MPC computes is inside them (the
    // robot layer would clip it otherwise: the saturation fraction shows what is left).
    let mut scn = Scenario::preset("paper").unwrap();
    scn.duration = 8.0;
    scn.set_robot("turtlebot3-burger").unwrap();
    let mut cfg = scn.robot_cfg().unwrap().unwrap();
    cfg.a_max = Some(1.0);
    cfg.alpha_max = Some(5.0);
    cfg.control_period = Some(0.02);
    scn.robot = Some(neurotrack::scenario::RobotSpec::Table(cfg));
    let r = neurotrack::run(&scn, ControllerKind::Mpc, Default::default()).unwrap();
    assert_ne!(r.status, RunStatus::Diverged);
    let tol = 1e-6;
    for w in r.series.windows(2) {
        assert!(w[1].v.abs() <= 0.22 + tol && w[1].omega.abs() <= 2.84 + tol);
        assert!(
            (w[1].v - w[0].v).abs() <= 1.0 * 0.02 + tol,
            "{} -> {}",
            w[0].v,
            w[1].v
        );
    }
    let m = r.mpc.unwrap();
    assert_eq!(m.failed_solves, 0);
    assert_eq!(m.solves, 401);
    // Almost every step is within the limits already: the robot layer rarely changes the
    // command (the QP's limits on v are linearised in e1 after the first step).
    assert!(
        r.metrics.saturation_fraction.unwrap() < 0.05,
        "{:?}",
        r.metrics
    );
}

#[test]
fn its_parameters_are_checked_by_name() {
    let bad = |f: fn(&mut MpcParams)| {
        let mut p = MpcParams::default();
        f(&mut p);
        p.validate().unwrap_err().field
    };
    assert!(MpcParams::default().validate().is_ok());
    assert_eq!(bad(|p| p.horizon = 0), "horizon");
    assert_eq!(bad(|p| p.horizon = 201), "horizon");
    assert_eq!(bad(|p| p.period = 0.0), "period");
    assert_eq!(bad(|p| p.q[1] = -1.0), "q");
    assert_eq!(bad(|p| p.r[0] = 0.0), "r");
    let mut scn = Scenario::preset("paper").unwrap();
    scn.controllers.mpc.horizon = 0;
    let e = neurotrack::run(&scn, ControllerKind::Mpc, Default::default()).unwrap_err();
    assert!(e.to_string().contains("controllers.mpc.horizon"), "{e}");
}
