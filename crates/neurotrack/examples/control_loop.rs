//! The paper's DNN + ISM controller (working reading, preset `paper`) in a fixed-rate control
//! loop, against the unicycle simulated in another thread. The two threads exchange messages over
//! `std::sync::mpsc` channels only: pose measurements one way, commands the other, as a robot
//! program and its robot would.
//!
//! ```sh
//! cargo run --release -p neurotrack --example control_loop            # 5 s, as fast as possible
//! cargo run --release -p neurotrack --example control_loop -- --realtime --duration 5
//! ```
//!
//! The controller thread keeps its own reference (it integrates `theta_d` from `omega_d`, eq. (3))
//! and calls `ControlLoop::update` once per measurement. It reports the RMS tracking error, the
//! same figure from the simulator (`neurotrack::run`) for comparison, and the worst latency of one
//! `update` call and of a whole measurement-to-command round trip.

use std::sync::mpsc;
use std::thread;
use std::time::{Duration, Instant};

use neurotrack::Scenario;
use neurotrack_core::error::tracking_error;
use neurotrack_core::prelude::*;
use neurotrack_core::reference::sample;
use neurotrack_core::rk4_step;
use neurotrack_core::unicycle_rate;

/// A pose measurement taken at `t` (step `k`).
struct Measurement {
    k: u64,
    t: f64,
    pose: Pose,
}

/// The command to hold from step `k` on.
struct Command {
    k: u64,
    input: Input,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut duration = 5.0;
    let mut realtime = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--realtime" => realtime = true,
            "--duration" => duration = args.next().ok_or("--duration needs a value")?.parse()?,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let mut scn = Scenario::preset("paper")?;
    scn.duration = duration;
    let checked = scn.check()?;
    let (ctl, _warnings) = scn.dnn_ism(neurotrack::ControllerKind::DnnIsm, &checked)?;
    let cfg = scn.sim_config()?;
    let dt = scn.dt;
    let n_steps = (duration / dt).round() as u64;

    let (to_ctl, from_plant) = mpsc::channel::<Measurement>();
    let (to_plant, from_ctl) = mpsc::channel::<Command>();

    // The robot: the perturbed unicycle (1), integrated by RK4 over each period with the command
    // held; it "measures" its pose at every tick and waits for the command of that tick.
    let plant = thread::spawn(move || -> Result<Duration, String> {
        let mut pose = cfg.pose0;
        let start = Instant::now();
        let mut worst_round_trip = Duration::ZERO;
        for k in 0..=n_steps {
            let t = k as f64 * dt;
            if realtime {
                let due = start + Duration::from_secs_f64(t);
                if let Some(wait) = due.checked_duration_since(Instant::now()) {
                    thread::sleep(wait);
                }
            }
            let sent = Instant::now();
            to_ctl
                .send(Measurement { k, t, pose })
                .map_err(|e| e.to_string())?;
            if k == n_steps {
                break;
            }
            let cmd = from_ctl.recv().map_err(|e| e.to_string())?;
            worst_round_trip = worst_round_trip.max(sent.elapsed());
            assert_eq!(cmd.k, k, "commands arrive in order");
            let u = cmd.input;
            let y = rk4_step(t, dt, &pose.to_vector(), |t, p| {
                let d = nalgebra::Vector2::new(cfg.d1.value(t), cfg.d2.value(t));
                Ok::<_, ()>(unicycle_rate(&Pose::from_vector(p), &u, &d))
            })
            .map_err(|_| "plant step failed".to_string())?;
            pose = Pose::from_vector(&y);
        }
        Ok(worst_round_trip)
    });

    // The robot program: reference model (3) and the control loop.
    let path = scn.path()?;
    let mut lp = ControlLoop::new(ctl, LoopConfig::new(dt))?;
    let mut theta_d = path.theta_d0();
    let (mut sum_sq, mut n) = (0.0, 0u64);
    let mut latencies = Vec::with_capacity(n_steps as usize);
    let wall = Instant::now();
    for m in from_plant.iter() {
        let r = sample(&path, m.t, theta_d);
        let e = tracking_error(&m.pose, &r);
        if m.t >= 1.0 - 1e-12 {
            sum_sq += e.norm_squared();
            n += 1;
        }
        if m.k == n_steps {
            break;
        }
        let t0 = Instant::now();
        let input = lp.update(m.t, m.pose, r)?;
        latencies.push(t0.elapsed());
        to_plant.send(Command { k: m.k, input })?;
        theta_d = rk4_step(m.t, dt, &nalgebra::Vector1::new(theta_d), |t, _| {
            Ok::<_, ()>(nalgebra::Vector1::new(sample(&path, t, 0.0).omega_d))
        })
        .map_err(|_| "reference step failed")?[0];
    }
    let elapsed = wall.elapsed();
    let worst_round_trip = plant.join().map_err(|_| "plant thread panicked")??;

    let rms = (sum_sq / n as f64).sqrt();
    let sim = neurotrack::run(
        &{
            let mut s = scn.clone();
            s.window_start = 1.0;
            s
        },
        neurotrack::ControllerKind::DnnIsm,
        neurotrack::RunOptions {
            keep_series: false,
            ..Default::default()
        },
    )?;
    println!(
        "dnn-ism (paper, working reading), {duration} s at {} Hz, {} ({:.3} s wall)",
        1.0 / dt,
        if realtime {
            "real time"
        } else {
            "as fast as possible"
        },
        elapsed.as_secs_f64()
    );
    println!("updates: {n_steps}");
    println!("rms |e| over [1, {duration}] s: {rms:.4e} (loop + plant thread)");
    println!(
        "rms |e| over [1, {duration}] s: {:.4e} (Simulator, same scenario)",
        sim.metrics.rms_e.unwrap_or(f64::NAN)
    );
    latencies.sort();
    let us = |q: f64| latencies[((latencies.len() - 1) as f64 * q) as usize].as_secs_f64() * 1e6;
    println!(
        "ControlLoop::update latency: median {:.2} us, p99 {:.2} us, worst {:.1} us",
        us(0.5),
        us(0.99),
        us(1.0)
    );
    println!(
        "worst measurement-to-command round trip (channels + update): {:.1} us",
        worst_round_trip.as_secs_f64() * 1e6
    );
    Ok(())
}
