//! The metrics of the field against mathematics: the lateral and heading errors by construction
//! in the reference's frame, the jerks against the exact second difference of a cubic, the
//! saturation fraction by counting, and the invariants that tie them to `|e|` in a closed loop.

use neurotrack_core::error::path_errors_lanes;
use neurotrack_core::prelude::*;
use neurotrack_core::{LanePose, Robot};
use proptest::prelude::*;
use std::f64::consts::PI;

fn reference(x_d: f64, y_d: f64, theta_d: f64) -> RefSample {
    RefSample {
        x_d,
        y_d,
        theta_d,
        v_d: 1.0,
        omega_d: 0.0,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    // A pose placed `along` ahead of the reference and `left` to its left, turned by `phi` plus
    // `turns` whole turns: the lateral error is `left`, the heading error `phi`.
    #[test]
    fn lateral_and_heading_errors_by_construction(
        x_d in -5.0f64..5.0, y_d in -5.0f64..5.0, theta_d in -20.0f64..20.0,
        along in -2.0f64..2.0, left in -2.0f64..2.0, phi in -3.1f64..3.1, turns in -4i32..4,
    ) {
        let (s, c) = theta_d.sin_cos();
        let pose = LanePose {
            x: x_d + along * c - left * s,
            y: y_d + along * s + left * c,
            theta: theta_d + phi + 2.0 * PI * f64::from(turns),
        };
        let (lateral, heading) = path_errors_lanes(&pose, &reference(x_d, y_d, theta_d), theta_d);
        prop_assert!((lateral - left).abs() <= 1e-12 * (1.0 + x_d.abs() + y_d.abs()), "{lateral} vs {left}");
        prop_assert!((heading - phi).abs() <= 1e-12 * (1.0 + theta_d.abs()), "{heading} vs {phi}");
    }
}

/// `v = c t^3` sampled every `h`: the second difference over `h^2` is exactly `6 c t`, so the
/// integrated squared jerk is `sum_{j=1}^{N-1} (6 c j h)^2 h = 36 c^2 h^3 (N-1) N (2N-1) / 6`.
fn isj_of_cubic(c: f64, h: f64, n: u64) -> f64 {
    let n = n as f64;
    36.0 * c * c * h.powi(3) * (n - 1.0) * n * (2.0 * n - 1.0) / 6.0
}

#[test]
fn the_jerks_of_a_cubic_input_are_its_exact_second_difference() {
    let (n, h) = (400u64, 0.01);
    let mut acc = MetricsAccumulator::new(0.0);
    for j in 0..=n {
        let t = j as f64 * h;
        acc.push_errors(t, 0.0, 0.0, 0.0);
        if j < n + 1 {
            acc.push_applied(2.0 * t.powi(3), -0.5 * t.powi(3), h, false);
        }
    }
    let m = acc.finish();
    let (want_v, want_w) = (isj_of_cubic(2.0, h, n), isj_of_cubic(-0.5, h, n));
    assert!(
        (m.isj_v - want_v).abs() <= 1e-9 * want_v,
        "{} vs {want_v}",
        m.isj_v
    );
    assert!(
        (m.isj_omega - want_w).abs() <= 1e-9 * want_w,
        "{} vs {want_w}",
        m.isj_omega
    );
}

#[test]
fn the_jerks_are_sampled_at_the_control_period() {
    // The same cubic held for `p` steps of `h / p`: the command sequence is the one above, so
    // the jerks are too (to round-off), and not the staircase's jumps at `dt`.
    let (n, h, p) = (200u64, 0.02, 20u32);
    let dt = h / f64::from(p);
    let mut acc = MetricsAccumulator::new(0.0).with_control_period(p);
    for k in 0..=(n * u64::from(p)) {
        let t = (k / u64::from(p)) as f64 * h;
        acc.push_errors(k as f64 * dt, 0.0, 0.0, 0.0);
        acc.push_applied(t.powi(3), 0.0, dt, false);
    }
    let m = acc.finish();
    let want = isj_of_cubic(1.0, h, n);
    assert!(
        (m.isj_v - want).abs() <= 1e-9 * want,
        "{} vs {want}",
        m.isj_v
    );
    assert_eq!(m.isj_omega, 0.0);
}

#[test]
fn the_saturation_fraction_counts_the_limited_steps_and_the_jerks_need_three_samples() {
    let mut acc = MetricsAccumulator::new(0.0);
    for k in 0..10 {
        acc.push_errors(k as f64 * 0.1, 0.0, 0.0, 0.0);
        acc.push_applied(0.0, 0.0, 0.1, k % 10 < 3);
    }
    let m = acc.finish();
    assert!((m.saturation_fraction - 0.3).abs() < 1e-12);
    let mut two = MetricsAccumulator::new(0.0);
    two.push_errors(0.0, 1.0, 0.0, 0.0);
    two.push_applied(1.0, 1.0, 0.1, false);
    two.push_applied(2.0, 1.0, 0.1, false);
    let m = two.finish();
    assert!(m.isj_v.is_nan() && m.isj_omega.is_nan());
    // Without path errors given, their metrics are not available (not zero).
    let mut plain = MetricsAccumulator::new(0.0);
    plain.push_error(0.0, 1.0);
    let m = plain.finish();
    assert!(m.rms_lateral.is_nan() && m.max_heading.is_nan());
    assert_eq!(m.rms_e, 1.0);
}

fn circle() -> Circle {
    Circle {
        radius: 1.0,
        rate: 0.3,
        phase: 0.0,
        center: nalgebra::Vector2::zeros(),
    }
}

fn run(cfg: SimConfig) -> (Metrics, usize, usize) {
    let mut sim = Simulator::new(circle(), Kanayama::default(), cfg).unwrap();
    let period = cfg.robot.map_or(1, |r| r.period);
    let mut acc = MetricsAccumulator::new(2.0).with_control_period(period);
    let (mut limited, mut steps) = (0, 0);
    let n = 8000;
    for k in 0..=n {
        let rec = sim.sample().unwrap();
        let (lat, head) = path_errors_lanes(&rec.pose.into(), &rec.r, rec.r.theta_d);
        acc.push_errors(rec.t, rec.e.norm(), lat, head);
        if k == n {
            break;
        }
        // Counted independently of the flag: the input on the wheels is not the command.
        if rec.input != rec.commanded {
            limited += 1;
        }
        steps += 1;
        acc.push_applied(rec.input.v, rec.input.omega, cfg.dt, rec.saturated);
        sim.advance().unwrap();
    }
    (acc.finish(), limited, steps)
}

#[test]
fn in_a_closed_loop_the_path_errors_are_bounded_by_e_and_the_fraction_is_counted() {
    let mut cfg = SimConfig::paper();
    cfg.pose0 = Pose::new(1.3, -0.4, 2.0);
    let (m, limited, _) = run(cfg);
    // |e|^2 = e1^2 + |p_d - p|^2 and |lateral| <= |p_d - p|, |wrap(e1)| <= |e1|.
    assert!(
        m.rms_lateral <= m.rms_e && m.max_lateral <= m.max_e,
        "{m:?}"
    );
    assert!(m.rms_heading <= m.rms_e && m.max_heading <= PI, "{m:?}");
    assert!(m.rms_lateral > 0.0 && m.isj_v > 0.0);
    assert_eq!((m.saturation_fraction, limited), (0.0, 0));
    // A robot whose v_max is below the circle's v_d, without delay: the flagged fraction is the
    // counted one.
    let mut robot = Robot::with_period(1);
    robot.v_max = 0.8 * circle().radius * circle().rate;
    robot.omega_max = 1.0;
    cfg.robot = Some(robot);
    let (m, limited, steps) = run(cfg);
    let counted = limited as f64 / steps as f64;
    assert!(counted > 0.5, "{counted}");
    assert!(
        (m.saturation_fraction - counted).abs() < 1e-9,
        "{} vs {counted}",
        m.saturation_fraction
    );
}
