//! Scenario features beyond the paper: saturation, measurement noise, waypoint splines,
//! band-limited noise, the boundary layer.

use neurotrack::ControllerKind;
use neurotrack::RunOptions;
use neurotrack::Scenario;
use neurotrack::WaypointSpline;
use neurotrack_core::reference::Path;
use proptest::prelude::*;

fn short(preset: &str, t: f64) -> Scenario {
    let mut s = Scenario::preset(preset).unwrap();
    s.duration = t;
    s
}

// Saturation |v| <= v_max, |omega| <= omega_max holds for every applied input.
#[test]
fn saturation_bounds_every_input() {
    let mut scn = short("paper", 3.0);
    scn.saturation = Some(neurotrack::scenario::SaturationCfg {
        v_max: 0.45,
        omega_max: 0.8,
    });
    for ctl in ["dnn-ism", "c30", "super-twisting"] {
        let r = neurotrack::run(&scn, ctl.parse().unwrap(), RunOptions::default()).unwrap();
        assert!(
            r.series
                .iter()
                .all(|row| row.v.abs() <= 0.45 && row.omega.abs() <= 0.8),
            "{ctl}"
        );
        if ctl == "dnn-ism" {
            // The switching law saturates at once: the bound is active.
            assert!(
                r.series.iter().any(|row| row.omega.abs() == 0.8),
                "{ctl}: bound never active"
            );
        }
    }
}

// Measurement noise is a pure function of its seed: same seed, same run; another seed differs.
#[test]
fn noise_is_reproducible_by_seed() {
    let scn = short("noisy", 2.0);
    let bits = |r: &neurotrack::RunResult| -> Vec<[u64; 5]> {
        r.series
            .iter()
            .map(|w| [w.x, w.y, w.theta, w.v, w.omega].map(f64::to_bits))
            .collect()
    };
    let a = neurotrack::run(&scn, ControllerKind::C30, RunOptions::default()).unwrap();
    let b = neurotrack::run(&scn, ControllerKind::C30, RunOptions::default()).unwrap();
    assert!(bits(&a) == bits(&b), "same seed, different runs");
    let mut other = scn.clone();
    other.noise.as_mut().unwrap().seed += 1;
    let c = neurotrack::run(&other, ControllerKind::C30, RunOptions::default()).unwrap();
    assert!(bits(&a) != bits(&c), "another seed, same run");
}

// The natural cubic spline interpolates the waypoints (at their chord-length times), is C2 at the
// knots, has zero curvature vector at the ends, and its analytic derivatives match finite
// differences of its position.
#[test]
fn waypoint_spline_is_c2_and_consistent() {
    let pts = [[0.0, 0.0], [2.0, 0.5], [3.5, 2.0], [3.0, 4.0], [1.0, 4.5]];
    let speed = 0.5;
    let s = WaypointSpline::new(&pts, speed).unwrap();
    let mut u = 0.0;
    for (i, p) in pts.iter().enumerate() {
        if i > 0 {
            let q = pts[i - 1];
            u += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
        }
        let c = s.eval(u / speed);
        assert!(
            (c.p[0] - p[0]).abs() < 1e-12 && (c.p[1] - p[1]).abs() < 1e-12,
            "knot {i}"
        );
        if i > 0 && i < pts.len() - 1 {
            let (l, r) = (s.eval(u / speed - 1e-9), s.eval(u / speed + 1e-9));
            assert!((l.dp - r.dp).norm() < 1e-6, "C1 at knot {i}");
            assert!((l.ddp - r.ddp).norm() < 1e-5, "C2 at knot {i}");
        }
    }
    assert!(s.eval(0.0).ddp.norm() < 1e-12 && s.eval(s.end_time()).ddp.norm() < 1e-9);
    let h = 1e-5;
    for k in 1..40 {
        let t = s.end_time() * k as f64 / 40.0;
        let (a, b, c) = (s.eval(t - h), s.eval(t), s.eval(t + h));
        let dp = (c.p - a.p) / (2.0 * h);
        let ddp = (c.p - 2.0 * b.p + a.p) / (h * h);
        assert!((dp - b.dp).norm() < 1e-6, "x' at t = {t}");
        assert!((ddp - b.ddp).norm() < 1e-3, "x'' at t = {t}");
    }
}

// A waypoint path shorter than the horizon is refused, naming the field.
#[test]
fn waypoint_path_must_cover_the_horizon() {
    let mut scn = short("waypoints", 1000.0);
    scn.window_start = 0.0;
    let e = scn.check().unwrap_err().to_string();
    assert!(
        e.contains("reference.points") && e.contains("ends at"),
        "{e}"
    );
}

// The boundary layer removes the chattering: far less total variation of omega than s/|s|.
#[test]
fn boundary_layer_removes_chattering() {
    let scn = short("paper", 10.0);
    let unit = neurotrack::run(&scn, ControllerKind::DnnIsm, RunOptions::default()).unwrap();
    let bl = neurotrack::run(&scn, ControllerKind::DnnIsmBl, RunOptions::default()).unwrap();
    let (a, b) = (
        unit.metrics.tv_omega_per_s.unwrap(),
        bl.metrics.tv_omega_per_s.unwrap(),
    );
    assert!(b * 100.0 < a, "tv_omega: unit {a}, boundary layer {b}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, .. ProptestConfig::default() })]
    // Band-limited noise never exceeds its stated amplitude (the bound used by Assumption 1).
    #[test]
    fn band_limited_noise_within_amplitude(amp in 0.0f64..0.6, fmax in 0.1f64..20.0, n in 1usize..8, seed in 0u64..1000) {
        let mut scn = short("paper", 1.0);
        scn.disturbance.d1 = neurotrack::scenario::ChannelCfg {
            band_limited: Some(neurotrack::scenario::BandLimitedCfg { amplitude: amp, max_freq: fmax, n, seed }),
            ..Default::default()
        };
        let cfg = scn.sim_config().unwrap();
        let (lo, hi) = cfg.d1.bounds();
        prop_assert!((hi - amp).abs() < 1e-12 && (lo + amp).abs() < 1e-12);
        for k in 0..2000 {
            let v = cfg.d1.value(k as f64 * 0.05);
            prop_assert!(v.abs() <= amp + 1e-12);
        }
    }
}

// Waypoints far outside any robot's workspace (a fuzz finding: 1e89 m gave NaN velocities) are
// refused with the field named, before any arithmetic can overflow.
#[test]
fn waypoints_must_be_finite_and_bounded() {
    for bad in [1e89, f64::INFINITY] {
        let e = WaypointSpline::new(&[[0.0, 0.0], [bad, 1.0], [2.0, 0.0]], 0.3).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("reference.points") && msg.contains("waypoint 1"),
            "{msg}"
        );
    }
}
