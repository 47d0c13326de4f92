//! The robot layer between the controller and the plant: the control period holds the command,
//! the delay shifts it, the limits bound it as `robot.rs` documents, the controller sees the
//! quantised pose, and a batch of lanes with a robot is its scalar runs bit for bit.

use neurotrack_core::controllers::{Context, StatelessLaw};
use neurotrack_core::lanes::{F64x, LaneConfig, LaneControl, LaneRunner, LaneSimulator};
use neurotrack_core::prelude::*;
use neurotrack_core::{limit_command, LaneInput, Robot, StatesInput, Wheels};

const STEPS: u64 = 3000;

fn cfg(robot: Robot) -> SimConfig {
    SimConfig {
        robot: Some(robot),
        ..SimConfig::paper()
    }
}

/// Every record of a scalar run (stops at the first failure).
fn records<C: Controller>(ctl: C, cfg: SimConfig, n: u64) -> Vec<StepRecord> {
    let mut sim = Simulator::new(Lissajous::paper(), ctl, cfg).expect("starts");
    let mut out = Vec::new();
    for k in 0..=n {
        let Ok(rec) = sim.sample() else { break };
        out.push(rec);
        if k == n || sim.advance().is_err() {
            break;
        }
    }
    out
}

/// c30's law on a record's pose and reference (its `r` carries `theta_d`).
fn c30_at(rec: &StepRecord, pose: Pose) -> Input {
    Maghenem::paper().law(&Context::new(rec.t, pose, rec.r))
}

#[test]
fn the_command_is_held_over_the_control_period() {
    let period = 20;
    let recs = records(Maghenem::paper(), cfg(Robot::with_period(period)), STEPS);
    assert_eq!(recs.len() as u64, STEPS + 1);
    for (k, rec) in recs.iter().enumerate() {
        let start = &recs[k - k % period as usize];
        // The command of the period's first step, computed from the pose measured then.
        assert_eq!(rec.input, start.input, "step {k}");
        assert_eq!(start.input, c30_at(start, start.pose), "step {k}");
    }
    // And it does change from one period to the next.
    assert_ne!(recs[0].input, recs[period as usize].input);
}

#[test]
fn the_command_reaches_the_wheels_after_the_delay() {
    let delay = 7;
    let robot = Robot {
        delay,
        ..Robot::with_period(1)
    };
    let recs = records(Maghenem::paper(), cfg(robot), STEPS);
    for (k, rec) in recs.iter().enumerate() {
        if k < delay as usize {
            // Nothing has arrived: the robot stands still.
            assert_eq!(rec.input, Input::new(0.0, 0.0), "step {k}");
        } else {
            assert_eq!(rec.input, recs[k - delay as usize].commanded, "step {k}");
        }
        // What the controller computes is its law on the pose of its own step.
        assert_eq!(rec.commanded, c30_at(rec, rec.pose), "step {k}");
    }
    // A delay that is not a multiple of the period: a command sent at a sample arrives between
    // two samples, `delay` steps later.
    let robot = Robot {
        delay: 5,
        ..Robot::with_period(4)
    };
    let recs = records(Maghenem::paper(), cfg(robot), 400);
    for (k, rec) in recs.iter().enumerate().skip(5) {
        let sent = (k - 5) - (k - 5) % 4;
        assert_eq!(rec.input, recs[sent].commanded, "step {k}");
    }
}

#[test]
fn the_controller_sees_the_quantised_pose() {
    let q = [0.01, 0.02, 0.05];
    let robot = Robot {
        pose_quantum: q,
        ..Robot::with_period(10)
    };
    let recs = records(Maghenem::paper(), cfg(robot), STEPS);
    let round = |x: f64, q: f64| (x / q).round() * q;
    for rec in recs.iter().step_by(10) {
        let p = rec.pose;
        let seen = Pose::new(round(p.x, q[0]), round(p.y, q[1]), round(p.theta, q[2]));
        assert_eq!(rec.input, c30_at(rec, seen), "t = {}", rec.t);
        // (The initial pose lies on the grid.)
        if rec.t > 0.0 {
            assert_ne!(rec.input, c30_at(rec, p), "t = {}", rec.t);
        }
    }
}

fn limited() -> Robot {
    Robot {
        v_max: 0.3,
        omega_max: 1.0,
        a_max: 2.0,
        alpha_max: 5.0,
        ..Robot::with_period(20)
    }
}

#[test]
fn the_applied_command_respects_every_limit() {
    let robot = Robot {
        wheels: Some(Wheels {
            radius: 0.033,
            track: 0.16,
            speed_max: 8.0,
            accel_max: 60.0,
        }),
        ..limited()
    };
    let period_s = 20.0 * 1e-3;
    for ctl_recs in [
        records(Maghenem::paper(), cfg(robot), STEPS),
        records(Kanayama::default(), cfg(robot), STEPS),
    ] {
        let mut saturated = 0;
        for w in ctl_recs.windows(2) {
            let (a, b) = (w[0].input, w[1].input);
            let tol = 1e-12;
            assert!(b.v.abs() <= robot.v_max + tol && b.omega.abs() <= robot.omega_max + tol);
            assert!(
                (b.v - a.v).abs() <= robot.a_max * period_s + tol,
                "{a:?} -> {b:?}"
            );
            assert!((b.omega - a.omega).abs() <= robot.alpha_max * period_s + tol);
            let wh = robot.wheels.unwrap();
            let wheel = |u: Input| {
                let h = 0.5 * wh.track;
                [
                    (u.v + u.omega * h) / wh.radius,
                    (u.v - u.omega * h) / wh.radius,
                ]
            };
            let (wa, wb) = (wheel(a), wheel(b));
            for i in 0..2 {
                assert!(wb[i].abs() <= wh.speed_max * (1.0 + 1e-12), "{b:?}");
                assert!((wb[i] - wa[i]).abs() <= wh.accel_max * period_s * (1.0 + 1e-9));
            }
            saturated += usize::from(b != w[1].commanded);
        }
        // The limits are active on this path (the lemniscate needs up to 0.47 m/s).
        assert!(saturated > 100, "{saturated}");
    }
}

#[test]
fn limit_command_follows_its_rules() {
    let none = Robot::with_period(1);
    let u = |v: f64, omega: f64| LaneInput { v, omega };
    let zero = u(0.0, 0.0);
    // No limit: the command as computed.
    assert_eq!(limit_command(&none, u(3.0, -2.0), zero, 0.02), u(3.0, -2.0));
    // Speed limits clamp each.
    let r = Robot {
        v_max: 1.0,
        omega_max: 0.5,
        ..none
    };
    assert_eq!(limit_command(&r, u(3.0, -2.0), zero, 0.02), u(1.0, -0.5));
    // Acceleration: at most a_max T from the previous command.
    let r = Robot {
        a_max: 2.0,
        alpha_max: 10.0,
        ..none
    };
    let got = limit_command(&r, u(1.0, -1.0), u(0.5, 0.0), 0.1);
    assert!(
        (got.v - 0.7).abs() < 1e-15 && (got.omega + 1.0).abs() < 1e-15,
        "{got:?}"
    );
    // Wheel speeds: both scaled by the same factor (the turning radius kept), the faster
    // wheel at its limit.
    let wheels = Wheels {
        radius: 0.05,
        track: 0.4,
        speed_max: 10.0,
        accel_max: f64::INFINITY,
    };
    let r = Robot {
        wheels: Some(wheels),
        ..none
    };
    let got = limit_command(&r, u(1.0, 2.0), zero, 0.02);
    // Wheels (1 +- 0.4) / 0.05 = 28, 12 rad/s: scaled by 10/28.
    assert!((got.v - 10.0 / 28.0).abs() < 1e-15, "{got:?}");
    assert!((got.v / got.omega - 0.5).abs() < 1e-15);
    assert!(((got.v + got.omega * 0.2) / 0.05 - 10.0).abs() < 1e-12);
    // Wheel acceleration: the change scaled, so that the faster wheel changes by accel_max T.
    let r = Robot {
        wheels: Some(Wheels {
            speed_max: f64::INFINITY,
            accel_max: 100.0,
            ..wheels
        }),
        ..none
    };
    let got = limit_command(&r, u(1.0, 2.0), zero, 0.02);
    // Change of the faster wheel: 28 rad/s > 100 x 0.02 = 2 rad/s: scaled by 2/28.
    assert!((got.v - 2.0 / 28.0).abs() < 1e-15 && (got.omega - 4.0 / 28.0).abs() < 1e-15);
}

#[test]
fn the_internal_states_follow_the_chosen_command() {
    let dnn = || DnnIsm::builder(DnnParams::paper(), 2.245).build();
    let applied = Robot {
        v_max: 0.35,
        ..Robot::with_period(10)
    };
    let computed = Robot {
        states: StatesInput::Computed,
        ..applied
    };
    let a = records(dnn(), cfg(applied), 2000);
    let c = records(dnn(), cfg(computed), 2000);
    // The limit clips (from the first command on: v = 0.41 m/s at t = 0), and the runs differ.
    assert!(a.iter().any(|r| r.input != r.commanded));
    assert_eq!(a[0].input, c[0].input);
    assert!(a.iter().zip(&c).any(|(x, y)| x.input != y.input));
    // With a limit that never clips, the choice changes no bit.
    let loose = Robot {
        v_max: 10.0,
        ..applied
    };
    let a = records(dnn(), cfg(loose), 2000);
    let c = records(
        dnn(),
        cfg(Robot {
            states: StatesInput::Computed,
            ..loose
        }),
        2000,
    );
    assert!(a.iter().all(|r| r.input == r.commanded));
    assert_eq!(a, c);
}

#[test]
fn lanes_with_a_robot_are_the_scalar_runs_bit_for_bit() {
    let robot = Robot {
        delay: 30,
        wheels: Some(Wheels {
            radius: 0.033,
            track: 0.16,
            speed_max: 8.0,
            accel_max: 60.0,
        }),
        pose_quantum: [0.001, 0.001, 0.002],
        ..limited()
    };
    let cfgs: Vec<SimConfig> = (0..4)
        .map(|i| SimConfig {
            pose0: Pose::new(1.01 + 0.01 * i as f64, 0.0, 1.5),
            ..cfg(robot)
        })
        .collect();
    let working = Reading::Working.options();
    let ctls: Vec<DnnIsm> = [2.245, 2.0, 2.5, 1.9]
        .iter()
        .map(|rho| {
            DnnIsm::builder(DnnParams::paper(), *rho)
                .options(working)
                .build()
        })
        .collect();
    let runner = LaneRunner {
        n_steps: STEPS,
        window_start: 1.0,
        bbox_diagonal: 2.8,
        requirements: Default::default(),
    };
    let lane_cfg = LaneConfig::<F64x<4>>::gather(&cfgs).expect("one structure");
    let lane_ctl = DnnIsm::gather::<F64x<4>>(&ctls).expect("one structure");
    let mut sim = LaneSimulator::new(Lissajous::paper(), lane_ctl, lane_cfg);
    let got = runner.run(&mut sim, |_| true).expect("not cancelled");
    for i in 0..4 {
        let lane_cfg = LaneConfig::one(&cfgs[i]);
        let one = DnnIsm::gather::<f64>(&ctls[i..=i]).expect("one");
        let mut sim = LaneSimulator::new(Lissajous::paper(), one, lane_cfg);
        let want = runner.run(&mut sim, |_| true).expect("not cancelled");
        let bits = |o: &neurotrack_core::lanes::LaneOutcome| {
            o.metrics.available().map(|(_, v)| v.map(f64::to_bits))
        };
        assert_eq!(bits(&got[i]), bits(&want[0]), "lane {i}");
        assert_eq!(got[i].fault, want[0].fault, "lane {i}");
    }
    // Lanes with different robots do not share a batch.
    let mut mixed = cfgs.clone();
    mixed[3].robot = Some(Robot::with_period(1));
    assert!(LaneConfig::<F64x<4>>::gather(&mixed).is_none());
}

/// Records compared bit for bit (`Debug` prints every double's shortest round trip; NaN
/// diagnostics compare equal).
fn same(a: &[StepRecord], b: &[StepRecord]) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

#[test]
fn a_robot_that_sets_nothing_is_no_robot_bit_for_bit() {
    let dnn = || DnnIsm::builder(DnnParams::paper(), 2.245).build();
    let none = records(dnn(), SimConfig::paper(), STEPS);
    let empty = records(dnn(), cfg(Robot::with_period(1)), STEPS);
    assert!(same(&none, &empty));
    let none = records(SuperTwisting::default(), SimConfig::paper(), STEPS);
    let empty = records(SuperTwisting::default(), cfg(Robot::with_period(1)), STEPS);
    assert!(same(&none, &empty));
    // And the comparison can tell: a period of 2 steps differs.
    let two = records(SuperTwisting::default(), cfg(Robot::with_period(2)), STEPS);
    assert!(!same(&none, &two));
}

#[test]
fn held_measurement_integrates_the_states_on_the_last_sample() {
    // The identifier reads the measured e at every stage; held, it reads the sample's. The first
    // period is the same in both (the same first command, the same plant), the second sample
    // differs.
    let dnn = || DnnIsm::builder(DnnParams::paper(), 2.245).build();
    let held = Robot {
        held_measurement: true,
        ..Robot::with_period(10)
    };
    let a = records(dnn(), cfg(Robot::with_period(10)), 200);
    let b = records(dnn(), cfg(held), 200);
    assert!(same(&a[..10], &b[..10]));
    assert_eq!(a[10].pose, b[10].pose);
    assert_ne!(a[10].input, b[10].input);
}
