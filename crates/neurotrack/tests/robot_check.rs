//! `robot-check`: the time scale against the reference's analytic peaks, the grid of cells,
//! each cell equal to the run it stands for, the output set, and the refusals.

use neurotrack::{
    fit_time_scale, robot_check, ControllerKind, RobotCheckOptions, RunOptions, RunStatus,
    Scenario, Timing, HEADROOM,
};

fn circle_on(robot: &str, duration: f64) -> Scenario {
    let mut scn = Scenario::preset("circle").unwrap();
    scn.duration = duration;
    scn.set_robot(robot).unwrap();
    scn
}

#[test]
fn the_time_scale_is_set_by_the_tightest_limit_of_the_circle() {
    // The circle: v_d = R W = 0.3 m/s and omega_d = W = 0.3 rad/s, constant (no rates). The
    // Burger: v_max = 0.22, omega_max = 2.84, wheels r = 0.033 m, b = 0.160 m, no wheel-speed
    // limit in the preset: v_max binds, 0.3 / (0.8 * 0.22) = 1.7045..., rounded up to 1.71.
    let scn = circle_on("turtlebot3-burger", 5.0);
    let cfg = scn.robot_cfg().unwrap().unwrap();
    let ts = fit_time_scale(&scn, &cfg).unwrap();
    assert_eq!(HEADROOM, 0.8);
    assert_eq!((ts.factor, ts.limit.as_str()), (1.71, "v_max"), "{ts:?}");
    assert!((ts.peak_v_d - 0.3).abs() < 1e-9 && (ts.peak_omega_d - 0.3).abs() < 1e-9);
    assert!(ts.peak_a_d < 1e-9 && ts.peak_alpha_d < 1e-9, "{ts:?}");
    // A robot that the circle fits: no slow-down.
    let mut fast = cfg.clone();
    fast.v_max = Some(1.0);
    let ts = fit_time_scale(&scn, &fast).unwrap();
    assert_eq!((ts.factor, ts.limit.as_str()), (1.0, "none"));
    // omega binds when it is the tighter one: 0.3 / (0.8 * 0.1) = 3.75 exactly (not rounded up
    // to 3.76 by the round-off of the sampled peak).
    fast.omega_max = Some(0.1);
    let ts = fit_time_scale(&scn, &fast).unwrap();
    assert_eq!((ts.factor, ts.limit.as_str()), (3.75, "omega_max"));
}

#[test]
fn every_cell_is_the_run_it_stands_for_and_the_set_is_complete() {
    let scn = circle_on("turtlebot3-burger", 3.0);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rc");
    let opts = RobotCheckOptions {
        controllers: Some(vec![ControllerKind::C30, ControllerKind::Kanayama]),
        ..Default::default()
    };
    let check = robot_check(&scn, &out, &opts).unwrap();
    // 2 controllers x 2 timings x 4 periods x 2 delays.
    assert_eq!(check.verdicts.len(), 32);
    assert_eq!(check.periods_s, vec![scn.dt, 0.010, 0.020, 0.050]);
    for name in [
        "verdicts.json",
        "verdicts.md",
        "robot_check_rms_e.svg",
        "robot_check_rms_e.png",
        "report.html",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("verdicts.json")).unwrap()).unwrap();
    assert_eq!(json["verdicts"].as_array().unwrap().len(), 32);
    assert_eq!(json["robot"], "turtlebot3-burger");
    // A cell: the same scenario run directly, with the robot at that period and delay.
    for v in check
        .verdicts
        .iter()
        .filter(|v| v.control_period_s == 0.020)
    {
        let mut s = scn.clone();
        let mut cfg = s.robot_cfg().unwrap().unwrap();
        cfg.control_period = Some(0.020);
        cfg.delay = Some(v.delay_s);
        s.robot = Some(neurotrack::scenario::RobotSpec::Table(cfg));
        if v.reference == Timing::TimeScaled {
            *s.reference.time_scale_mut() = 1.71;
        }
        assert_eq!(v.time_scale, s.reference.time_scale());
        let r = neurotrack::run(&s, v.controller, RunOptions::default()).unwrap();
        assert_eq!(r.status, v.status);
        assert_eq!(r.metrics.rms_e, v.rms_e);
        assert_eq!(r.metrics.saturation_fraction, v.saturation_fraction);
    }
    // The circle as it is asks 0.3 m/s of a 0.22 m/s robot: saturated most of the time.
    let as_is = check
        .verdicts
        .iter()
        .find(|v| v.reference == Timing::AsIs && v.delay_s == 0.0)
        .unwrap();
    assert!(as_is.saturation_fraction.unwrap() > 0.5, "{as_is:?}");
    // A second check replaces the set neurotrack wrote; a file it did not write is kept from
    // being replaced without `force`.
    robot_check(&scn, &out, &opts).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let e = robot_check(&scn, &out, &opts).unwrap_err();
    assert!(e.to_string().contains("--force"), "{e}");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    let forced = RobotCheckOptions {
        force: true,
        ..opts.clone()
    };
    robot_check(&scn, &out, &forced).unwrap();
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn a_scenario_without_a_robot_is_refused_naming_the_field_before_any_output() {
    let mut scn = Scenario::preset("circle").unwrap();
    scn.duration = 1.0;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("none");
    let e = robot_check(&scn, &out, &RobotCheckOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("robot") && msg.contains("--robot"), "{msg}");
    assert!(!out.exists());
    let e = robot_check(
        &circle_on("turtlebot3-burger", 1.0),
        &out,
        &RobotCheckOptions {
            controllers: Some(vec![]),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("controllers"), "{e}");
    assert!(!out.exists());
}

#[test]
fn a_slow_reference_on_a_fast_robot_tracks_at_every_period() {
    // The Jackal (2 m/s) and the circle at 0.3 m/s: no slow-down, and c30 tracks everywhere.
    let scn = circle_on("clearpath-jackal", 20.0);
    let dir = tempfile::tempdir().unwrap();
    let check = robot_check(
        &scn,
        &dir.path().join("j"),
        &RobotCheckOptions {
            controllers: Some(vec![ControllerKind::C30]),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(check.time_scale.factor, 1.0);
    assert!(
        check.verdicts.iter().all(|v| v.status == RunStatus::Ok),
        "{:?}",
        check.verdicts
    );
}
