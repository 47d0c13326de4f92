//! `scan_velocities` against its documented contract: the extremes of `v_d` and `|omega_d|` on
//! the grid `t_k = min(k step, horizon)`, `k = 0..=ceil(horizon / step)`, with a velocity reversal
//! between two grid points reported as `v_min = 0` at the first of them.
//!
//! The paths with stops and reversals are polynomials, exact in floating point at the grid
//! points, so the stop times are exact; the others are compared with tolerances.

use nalgebra::Vector2;
use neurotrack_core::reference::{scan_velocities, Circle, Curve, CurvePoint, Lissajous, Path};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs() + b.abs())
}

/// Motion along the x axis with the given velocity and acceleration (position unused).
struct AlongX<F: Fn(f64) -> (f64, f64)>(F);

impl<F: Fn(f64) -> (f64, f64)> Path for AlongX<F> {
    fn eval(&self, t: f64) -> CurvePoint {
        let (v, a) = (self.0)(t);
        CurvePoint {
            p: Vector2::zeros(),
            dp: Vector2::new(v, 0.0),
            ddp: Vector2::new(a, 0.0),
        }
    }
}

#[test]
fn circle_has_constant_speed_and_turn_rate() {
    for rate in [0.45, -0.45, 2.3] {
        let c = Curve::Circle(Circle {
            radius: 1.6,
            rate,
            phase: 0.8,
            center: Vector2::new(0.5, -0.3),
        });
        let (vmin, _, vmax, wmax) = scan_velocities(&c, 20.0, 0.01);
        let v = 1.6 * rate.abs();
        assert!(close(vmin, v, 1e-12), "v_min {vmin} vs r|W| = {v}");
        assert!(close(vmax, v, 1e-12), "v_max {vmax} vs r|W| = {v}");
        assert!(close(wmax, rate.abs(), 1e-12), "omega_max {wmax} vs |W|");
    }
}

#[test]
fn a_stop_on_a_grid_point_is_reported_at_that_point() {
    // x' = max(1.5 - t, 0): at rest from t = 1.5 = 6 * 0.25 on (exact in floating point).
    let stop = AlongX(|t: f64| if t < 1.5 { (1.5 - t, -1.0) } else { (0.0, 0.0) });
    assert_eq!(
        scan_velocities(&stop, 3.0, 0.25),
        (0.0, 1.5, 1.5, 0.0),
        "(v_min, t_at_v_min, v_max, omega_max)"
    );
    // x' = 1.5 - t: the velocity is zero on the grid point t = 1.5 and reverses there.
    let turn = AlongX(|t: f64| (1.5 - t, -1.0));
    let (vmin, tmin, vmax, wmax) = scan_velocities(&turn, 3.0, 0.25);
    assert_eq!(
        (vmin, tmin),
        (0.0, 1.5),
        "the stop is at 1.5, not one step early"
    );
    assert_eq!((vmax, wmax), (1.5, 0.0));
}

#[test]
fn every_point_after_a_second_reversal_counts() {
    // x' = (t - 1.25)(t - 2.75)(t + 1)^2 reverses between 1.0 and 1.5 and between 2.5 and 3.0;
    // its largest speed on the grid is at 3.0, the first point after the second reversal.
    let vel = |t: f64| (t - 1.25) * (t - 2.75) * (t + 1.0) * (t + 1.0);
    let acc = |t: f64| {
        let (a, b, c) = (t - 1.25, t - 2.75, t + 1.0);
        b * c * c + a * c * c + 2.0 * a * b * c
    };
    let path = AlongX(move |t| (vel(t), acc(t)));
    let (horizon, step) = (3.0, 0.5);
    let grid_max = (0..=6)
        .map(|k| vel(k as f64 * step).abs())
        .fold(0.0, f64::max);
    assert_eq!(grid_max, vel(3.0).abs(), "the test's premise");
    let (vmin, tmin, vmax, wmax) = scan_velocities(&path, horizon, step);
    assert_eq!(
        (vmin, tmin),
        (0.0, 1.0),
        "the first reversal, at its first point"
    );
    assert_eq!(
        vmax, grid_max,
        "v_max includes the point after the second reversal"
    );
    assert_eq!(wmax, 0.0, "a straight path does not turn");
}

/// `v_d` and `omega_d` of `x = c_x + a_x cos(w t)`, `y = c_y + a_y sin(2 w t)` (Sec. IV formulas).
fn lissajous_v_omega(w: f64, ax: f64, ay: f64, t: f64) -> (f64, f64) {
    let (dx, dy) = (-ax * w * (w * t).sin(), 2.0 * ay * w * (2.0 * w * t).cos());
    let (ddx, ddy) = (
        -ax * w * w * (w * t).cos(),
        -4.0 * ay * w * w * (2.0 * w * t).sin(),
    );
    let v2 = dx * dx + dy * dy;
    (v2.sqrt(), (dx * ddy - dy * ddx) / v2)
}

#[test]
fn lissajous_extremes_are_those_of_the_grid() {
    // A horizon that is not a multiple of the step: the last grid point is the horizon itself.
    let (w, ax, ay) = (0.37, 1.3, 0.8);
    let l = Lissajous {
        w0: w,
        a_x: ax,
        a_y: ay,
        center: Vector2::new(0.4, -0.7),
    };
    let (horizon, step): (f64, f64) = (23.05, 0.1);
    let n = (horizon / step).ceil() as usize;
    let grid: Vec<f64> = (0..=n).map(|k| (k as f64 * step).min(horizon)).collect();
    assert_eq!(*grid.last().unwrap(), horizon);
    let vs: Vec<(f64, f64)> = grid
        .iter()
        .map(|&t| lissajous_v_omega(w, ax, ay, t))
        .collect();
    let vmin_want = vs.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let vmax_want = vs.iter().map(|p| p.0).fold(0.0, f64::max);
    let wmax_want = vs.iter().map(|p| p.1.abs()).fold(0.0, f64::max);

    let (vmin, tmin, vmax, wmax) = scan_velocities(&l, horizon, step);
    assert!(close(vmin, vmin_want, 1e-10), "{vmin} vs {vmin_want}");
    assert!(close(vmax, vmax_want, 1e-10), "{vmax} vs {vmax_want}");
    assert!(close(wmax, wmax_want, 1e-10), "{wmax} vs {wmax_want}");
    assert!(grid.contains(&tmin), "t_at_v_min {tmin} is a grid point");
    let at_tmin = lissajous_v_omega(w, ax, ay, tmin).0;
    assert!(
        close(at_tmin, vmin_want, 1e-10),
        "v_d(t_at_v_min) = {at_tmin}"
    );
}

#[test]
fn a_reversal_between_grid_points_is_a_zero_speed() {
    // x' = 1.1 - t changes sign between 1.0 and 1.5; the speed never reaches 0 on the grid.
    let path = AlongX(|t: f64| (1.1 - t, -1.0));
    let (vmin, tmin, _, _) = scan_velocities(&path, 3.0, 0.5);
    assert_eq!((vmin, tmin), (0.0, 1.0));
    // The same without reversal (x' = 3.1 - t > 0 on [0, 3]): the smallest speed, at the end.
    let path = AlongX(|t: f64| (3.1 - t, -1.0));
    let (vmin, tmin, vmax, _) = scan_velocities(&path, 3.0, 0.5);
    assert!(close(vmin, 0.1, 1e-12) && tmin == 3.0, "({vmin}, {tmin})");
    assert_eq!(vmax, 3.1);
}

#[test]
fn the_turn_rate_is_not_taken_where_a_stop_is_reported() {
    // Unit speed with heading theta = 2.5 t^2, so omega_d = 5 t. Between t = 0 and 1 the
    // velocity turns by 2.5 rad (more than a right angle): a reversal, so v_d is taken as 0
    // there, and omega_d = (x' y'' - y' x'') / v_d^2 (Sec. IV) is not defined at that point.
    // Only t = 0 (omega_d = 0) counts.
    let path = Turning;
    let (vmin, tmin, vmax, wmax) = scan_velocities(&path, 1.0, 1.0);
    assert_eq!((vmin, tmin), (0.0, 0.0));
    assert!(close(vmax, 1.0, 1e-12), "{vmax}");
    assert_eq!(wmax, 0.0, "omega_d at the reported stop is not counted");
    // Where the turn is slower than a right angle per step, every point counts: max 5 t on
    // the grid t = 0, 0.25, ..., 1 is 5.
    let (vmin, _, _, wmax) = scan_velocities(&path, 1.0, 0.25);
    assert!(
        close(vmin, 1.0, 1e-12) && close(wmax, 5.0, 1e-12),
        "({vmin}, {wmax})"
    );
}

/// Unit speed along the heading `theta = 2.5 t^2`.
struct Turning;

impl Path for Turning {
    fn eval(&self, t: f64) -> CurvePoint {
        let (th, dth) = (2.5 * t * t, 5.0 * t);
        let u = Vector2::new(th.cos(), th.sin());
        CurvePoint {
            p: Vector2::zeros(),
            dp: u,
            ddp: Vector2::new(-u[1], u[0]) * dth,
        }
    }
}
