//! Regulated Pure Pursuit against its geometry: the carrot's curvature on a line and on a circle
//! (exact), the curvature regulation `R / r_min`, the rotation in place, the pull on the
//! along-track error, and a closed loop that tracks a circle.

use nalgebra::Vector2;
use neurotrack_core::controllers::{Controller, Rpp, RppParams};
use neurotrack_core::prelude::*;
use neurotrack_core::reference::sample;

fn line(heading: f64) -> Line {
    Line {
        start: Vector2::new(0.5, -0.2),
        speed: 0.4,
        heading,
    }
}

/// The context of a robot at `pose` while the reference is at its time `t`.
fn ctx<P: Path>(path: &P, t: f64, pose: Pose) -> Context {
    let theta_d = path.eval(t).tangent_angle();
    Context::new(t, pose, sample(path, t, theta_d))
}

fn stepped<P: Path + Clone>(params: RppParams, path: &P, t: f64, pose: Pose) -> (Input, f64) {
    let mut rpp = Rpp::new(params, path.clone());
    let c = ctx(path, t, pose);
    rpp.init(&c).unwrap();
    let s = rpp.step(&c);
    (s.input, s.curvature)
}

#[test]
fn on_a_line_the_carrot_curvature_is_minus_two_y0_over_l_squared() {
    // The robot beside the reference point, `y0` to the left of a line, heading along it: the
    // carrot is on the line at distance L, so y_l = -y0 and kappa = -2 y0 / L^2; the radius
    // L^2 / (2 y0) = 1.8 m is above r_min (no regulation) and e_along = 0 (v = v_d).
    let heading = 0.7;
    let path = line(heading);
    let (t, y0, l) = (2.0, 0.1, 0.6);
    let p = path.eval(t).p;
    let (s, c) = heading.sin_cos();
    let pose = Pose::new(p[0] - y0 * s, p[1] + y0 * c, heading);
    let (u, kappa) = stepped(RppParams::default(), &path, t, pose);
    let want = -2.0 * y0 / (l * l);
    assert!((kappa - want).abs() < 1e-9, "{kappa} vs {want}");
    assert!((u.v - 0.4).abs() < 1e-12, "{u:?}");
    assert!((u.omega - 0.4 * want).abs() < 1e-9, "{u:?}");
}

#[test]
fn on_a_tight_circle_the_curvature_is_the_circles_and_the_speed_is_regulated() {
    // On a circle of radius R = 0.5 m < r_min = 0.9 m, on the path and tangent to it: every
    // carrot on the circle gives kappa = 1/R, and v = v_d R / r_min, omega = v / R.
    let circle = Circle {
        radius: 0.5,
        rate: 0.6,
        phase: 0.3,
        center: Vector2::new(1.0, 2.0),
    };
    let t = 4.0;
    let c = circle.eval(t);
    let pose = Pose::new(c.p[0], c.p[1], c.tangent_angle());
    let (u, kappa) = stepped(RppParams::default(), &circle, t, pose);
    assert!((kappa - 2.0).abs() < 1e-9, "{kappa}");
    let v = 0.5 * 0.6 * 0.5 / 0.9;
    assert!(
        (u.v - v).abs() < 1e-9 && (u.omega - v * 2.0).abs() < 1e-8,
        "{u:?}"
    );
    // Without the regulation (r_min = 0): v = v_d.
    let free = RppParams {
        regulated_linear_scaling_min_radius: 0.0,
        ..RppParams::default()
    };
    let (u, _) = stepped(free, &circle, t, pose);
    assert!((u.v - 0.3).abs() < 1e-9, "{u:?}");
    // The smallest regulated speed holds.
    let floor = RppParams {
        regulated_linear_scaling_min_speed: 0.25,
        ..RppParams::default()
    };
    let (u, _) = stepped(floor, &circle, t, pose);
    assert!((u.v - 0.25).abs() < 1e-12, "{u:?}");
}

#[test]
fn facing_away_it_rotates_in_place_towards_the_carrot() {
    let path = line(0.0);
    let t = 1.0;
    let p = path.eval(t).p;
    // Heading 0.9 rad: the carrot, straight ahead on the line, is 0.9 rad (> 0.785) to the right.
    let (u, _) = stepped(RppParams::default(), &path, t, Pose::new(p[0], p[1], 0.9));
    assert_eq!((u.v, u.omega), (0.0, -1.8));
    let (u, _) = stepped(RppParams::default(), &path, t, Pose::new(p[0], p[1], -0.9));
    assert_eq!((u.v, u.omega), (0.0, 1.8));
}

#[test]
fn behind_the_reference_it_speeds_up_by_k_along_times_the_lag() {
    let path = line(0.0);
    let (t, lag) = (3.0, 0.05);
    let p = path.eval(t).p;
    let (u, _) = stepped(
        RppParams::default(),
        &path,
        t,
        Pose::new(p[0] - lag, p[1], 0.0),
    );
    assert!((u.v - (0.4 + lag)).abs() < 1e-12, "{u:?}");
    let pure = RppParams {
        k_along: 0.0,
        ..RppParams::default()
    };
    let (u, _) = stepped(pure, &path, t, Pose::new(p[0] - lag, p[1], 0.0));
    assert!((u.v - 0.4).abs() < 1e-12, "{u:?}");
}

#[test]
fn it_tracks_a_wide_circle_in_a_closed_loop() {
    let circle = Circle {
        radius: 2.0,
        rate: 0.15,
        phase: 0.0,
        center: Vector2::zeros(),
    };
    let mut cfg = SimConfig::paper();
    cfg.pose0 = Pose::new(2.1, -0.05, 1.5);
    let mut sim = Simulator::new(circle, Rpp::new(RppParams::default(), circle), cfg).unwrap();
    let mut last = f64::NAN;
    for _ in 0..40_000 {
        last = sim.sample().unwrap().e.norm();
        sim.advance().unwrap();
    }
    assert!(last < 0.1, "|e(40 s)| = {last}");
}

#[test]
fn the_parameters_are_checked_by_name() {
    let bad = |f: fn(&mut RppParams)| {
        let mut p = RppParams::default();
        f(&mut p);
        p.validate().unwrap_err().field
    };
    assert!(RppParams::default().validate().is_ok());
    assert_eq!(bad(|p| p.lookahead_dist = 0.0), "lookahead_dist");
    assert_eq!(bad(|p| p.k_along = -1.0), "k_along");
    assert_eq!(bad(|p| p.min_lookahead_dist = 2.0), "min_lookahead_dist");
    assert_eq!(
        bad(|p| p.regulated_linear_scaling_min_speed = f64::NAN),
        "regulated_linear_scaling_min_speed"
    );
}
