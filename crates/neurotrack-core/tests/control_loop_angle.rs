//! The control loop takes the reference heading modulo 2 pi: fed the same run with `theta_d`
//! continuous and wrapped to (-pi, pi] (the lemniscate's heading crosses pi at t = 3.751 s),
//! c30 (whose law is linear in `e1`) and a stateful super-twisting loop give the same commands
//! to round-off (the wrap `theta_d - 2 pi` and its undoing are each rounded once).

use neurotrack_core::controllers::Controller;
use neurotrack_core::prelude::*;
use neurotrack_core::{unwrap_near, ControlLoop, LoopConfig};

#[test]
fn a_wrapped_reference_heading_gives_the_continuous_ones_commands() {
    let cfg = SimConfig {
        dt: 1e-3,
        pose0: Pose::new(1.01, 0.0, 1.5),
        d1: Disturbance::sinusoid(0.5, 3.0, 0.0, 0.3),
        d2: Disturbance::sinusoid(0.5, 1.0, core::f64::consts::FRAC_PI_2, 0.3),
        saturation: None,
        noise: None,
        robot: None,
    };
    let mut sim = Simulator::new(Lissajous::paper(), Kanayama::default(), cfg).unwrap();
    let mut trace = Vec::new();
    for _ in 0..6000 {
        let rec = sim.sample().unwrap();
        trace.push((rec.t, rec.pose, rec.r));
        sim.advance().unwrap();
    }
    let crossed = trace
        .iter()
        .any(|(_, _, r)| r.theta_d > core::f64::consts::PI);
    assert!(crossed, "the heading passes pi within 6 s");
    fn check<C: Controller + Clone>(c: C, trace: &[(f64, Pose, RefSample)]) {
        let cfg = LoopConfig::new(1e-3);
        let mut continuous = ControlLoop::new(c.clone(), cfg).unwrap();
        let mut wrapped = ControlLoop::new(c, cfg).unwrap();
        for (t, pose, r) in trace {
            let a = continuous.update(*t, *pose, *r).unwrap();
            let mut w = *r;
            let tau = core::f64::consts::TAU;
            w.theta_d = r.theta_d - tau * libm::round(r.theta_d / tau);
            let b = wrapped.update(*t, *pose, w).unwrap();
            for (x, y) in [(a.v, b.v), (a.omega, b.omega)] {
                assert!(
                    (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                    "t = {t}: {x} against {y}"
                );
            }
        }
    }
    check(Maghenem::paper(), &trace);
    check(SuperTwisting::default(), &trace);
}

#[test]
fn unwrap_near_keeps_a_nearby_angle_bit_for_bit_and_shifts_a_wrapped_one() {
    use core::f64::consts::{PI, TAU};
    assert_eq!(unwrap_near(3.0, 2.9).to_bits(), 3.0f64.to_bits());
    assert_eq!(unwrap_near(-3.1, 3.1), -3.1 + TAU);
    assert_eq!(
        unwrap_near(0.1 + 2.0 * TAU, 0.0),
        0.1 + 2.0 * TAU - 2.0 * TAU
    );
    assert_eq!(unwrap_near(PI - 1e-9, -PI + 1e-9), PI - 1e-9 - TAU);
    assert!(unwrap_near(f64::NAN, 0.0).is_nan());
}
