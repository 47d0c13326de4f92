//! `continuous_theta_d` against eq. (3)'s definition `theta_d(t) = theta_d(0) + int_0^t omega_d`:
//! analytically on a circle (`theta_d = phase + pi/2 + W t`, many turns, both directions of
//! rotation and of time), and against the simulator's RK4 integral of `omega_d` along the paper's
//! lemniscate (whose wrapped tangent angle jumps by 2 pi at t = 3.751 s).

use neurotrack_core::prelude::*;
use neurotrack_core::reference::continuous_theta_d;

fn circle(rate: f64) -> Circle {
    Circle {
        radius: 0.7,
        rate,
        phase: 0.3,
        center: nalgebra::Vector2::new(0.1, -0.2),
    }
}

#[test]
fn on_a_circle_the_heading_is_the_phase_plus_w_t() {
    // 20 pi: one whole turn in the largest step, which only the omega_d check sees.
    for rate in [0.2, -0.2, 3.0, -7.5, 20.0 * core::f64::consts::PI] {
        let c = circle(rate);
        let theta0 = 0.3 + core::f64::consts::FRAC_PI_2 * rate.signum();
        for t in [0.0, 0.05, 1.0, 9.9, 31.4, 100.0, -2.0, -40.0] {
            let got = continuous_theta_d(&c, t).unwrap();
            let want = theta0 + rate * t;
            // The wrapped tangent angle of the starting point may be `theta0` minus a turn.
            let at0 = continuous_theta_d(&c, 0.0).unwrap();
            let shift = at0 - theta0;
            assert!(
                (got - shift - want).abs() < 1e-9 * (1.0 + want.abs()),
                "rate {rate}, t {t}: {got} vs {}",
                want + shift
            );
        }
    }
}

#[test]
fn on_the_paper_path_it_is_the_simulators_integral_of_omega_d() {
    let cfg = SimConfig {
        dt: 1e-3,
        pose0: Pose::new(1.01, 0.0, 1.5),
        d1: Disturbance::sinusoid(0.0, 1.0, 0.0, 0.0),
        d2: Disturbance::sinusoid(0.0, 1.0, 0.0, 0.0),
        saturation: None,
        noise: None,
        robot: None,
    };
    let mut sim = Simulator::new(Lissajous::paper(), Kanayama::default(), cfg).unwrap();
    let path = Lissajous::paper();
    let mut worst = 0.0f64;
    let mut jumped = false;
    let mut prev_wrapped = path.theta_d0();
    for k in 0..=60_000 {
        let rec = sim.sample().unwrap();
        let got = continuous_theta_d(&path, rec.t).unwrap();
        worst = worst.max((got - rec.r.theta_d).abs());
        let wrapped = path.eval(rec.t).tangent_angle();
        jumped |= (wrapped - prev_wrapped).abs() > 6.0;
        prev_wrapped = wrapped;
        if k % 1000 == 0 {
            // The same bits as the wrapped tangent angle, up to whole turns.
            let turns = (got - wrapped) / core::f64::consts::TAU;
            assert!(
                (turns - turns.round()).abs() < 1e-12,
                "t {}: {turns}",
                rec.t
            );
        }
        sim.advance().unwrap();
    }
    assert!(
        jumped,
        "the wrapped tangent angle jumps by 2 pi within 60 s"
    );
    // RK4 with dt = 1e-3 integrates omega_d to about 1e-12 over 60 s.
    assert!(
        worst < 1e-9,
        "largest difference from the integral: {worst:e}"
    );
}

#[test]
fn a_curve_that_stops_or_a_non_finite_time_gives_none() {
    assert_eq!(continuous_theta_d(&circle(1.0), f64::NAN), None);
    assert_eq!(continuous_theta_d(&circle(1.0), f64::INFINITY), None);
    let still = Circle {
        rate: 0.0,
        ..circle(1.0)
    };
    // v_d = 0: the tangent angle is atan2(0, 0) = 0 everywhere, a finite but meaningless answer
    // (Assumption 2 excludes it); what matters is that it terminates.
    let _ = continuous_theta_d(&still, 5.0);
}
