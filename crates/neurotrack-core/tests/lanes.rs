//! The lane simulator against the scalar one: with one `f64` lane, with 2, 4 and 8 lanes of
//! `F64x`, and through every kernel of `run_batch` the CPU has, each lane must be the scalar run
//! bit for bit (the same equations in the same order, lane-wise IEEE arithmetic, the project's
//! own math). A kernel the CPU lacks is skipped, and the test says so.
#![cfg(feature = "lanes")]

use nalgebra::{Matrix2, Matrix3};
use neurotrack_core::controllers::Controller;
use neurotrack_core::error::path_errors_lanes;
use neurotrack_core::lanes::kernel::{run_batch, BatchControllers, BatchEnd, LaneIsa};
use neurotrack_core::lanes::{F64x, Real};
use neurotrack_core::lanes::{LaneConfig, LaneControl, LaneOutcome, LaneRunner, LaneSimulator};
use neurotrack_core::prelude::*;
use neurotrack_core::{
    divergence_bound, BoundAfter, MeasurementNoise, MetricsAccumulator, Requirements,
    RequirementsAccumulator, WeightMode,
};

const DT: f64 = 1e-3;

/// Every requirement, with bounds that some lanes break (so that margins of both signs, and of
/// stopped runs, are compared lane against scalar).
const REQ: Requirements = Requirements {
    error_after: Some(BoundAfter {
        t: 0.5,
        bound: 0.02,
    }),
    lateral_after: Some(BoundAfter { t: 0.2, bound: 0.5 }),
    v_max: Some(1.2),
    omega_max: Some(2.5),
    barrier: true,
    no_divergence: true,
};

/// The application's scalar run loop (`neurotrack::runner`): metrics online, the divergence
/// bound from `|e(0)|`, the stop and the time simulated.
fn scalar_run<C: Controller>(cfg: SimConfig, ctl: C, n: u64, bbox: f64) -> LaneOutcome {
    let path = Lissajous::paper();
    let mut sim = match Simulator::new(path, ctl, cfg) {
        Ok(s) => s,
        Err(f) => {
            // The lanes know from the controller whether it has a barrier (the DNN ones).
            let has_barrier = std::any::type_name::<C>().contains("DnnIsm");
            return LaneOutcome {
                metrics: Metrics::NONE,
                fault: Some(f),
                simulated_s: 0.0,
                requirements: RequirementsAccumulator::new(REQ, has_barrier).finish(Some(&f)),
            };
        }
    };
    let period = cfg.robot.map_or(1, |r| r.period);
    let mut acc = MetricsAccumulator::new(1.0).with_control_period(period);
    // The barrier's bound: the paper's `Delta^+`, which every DNN controller of these tests has.
    let mut req = None;
    let mut e_bound = f64::INFINITY;
    let mut fault = None;
    for k in 0..=n {
        let rec = match sim.sample() {
            Ok(r) => r,
            Err(f) => {
                fault = Some(f);
                break;
            }
        };
        if k == 0 {
            e_bound = divergence_bound(bbox, rec.e.norm());
            sim.set_divergence_bound(e_bound);
        }
        let has_barrier = rec.diag.barrier.is_finite();
        let r = req.get_or_insert(RequirementsAccumulator::new(REQ, has_barrier));
        let (lateral, heading) = path_errors_lanes(&rec.pose.into(), &rec.r, rec.r.theta_d);
        acc.push_errors(rec.t, rec.e.norm(), lateral, heading);
        r.push_errors(rec.t, rec.e.norm(), lateral, e_bound);
        r.push_barrier(rec.t, rec.diag.barrier, DnnParams::paper().delta_bar);
        if k < n {
            r.push_command(rec.t, rec.commanded.v, rec.commanded.omega);
        }
        if k == n {
            break;
        }
        acc.push_applied(rec.input.v, rec.input.omega, cfg.dt, rec.saturated);
        if let Err(f) = sim.advance() {
            fault = Some(f);
            break;
        }
    }
    LaneOutcome {
        metrics: acc.finish(),
        fault,
        simulated_s: sim.time(),
        requirements: req
            .unwrap_or(RequirementsAccumulator::new(REQ, false))
            .finish(fault.as_ref()),
    }
}

fn lane_run<T: Real, C: LaneControl + Clone>(
    cfgs: &[SimConfig],
    ctls: &[C],
    n: u64,
    bbox: f64,
) -> Vec<LaneOutcome> {
    let cfg = LaneConfig::<T>::gather(cfgs).expect("same structure");
    let ctl = C::gather::<T>(ctls).expect("same structure");
    let mut sim = LaneSimulator::new(Lissajous::paper(), ctl, cfg);
    let runner = LaneRunner {
        n_steps: n,
        window_start: 1.0,
        bbox_diagonal: bbox,
        requirements: REQ,
    };
    let out = runner.run(&mut sim, |_| true).unwrap();
    out[..T::LANES].to_vec()
}

/// Four variants of the paper's scenario: disturbance amplitudes and initial poses differ.
fn configs() -> Vec<SimConfig> {
    (0..4)
        .map(|i| {
            let f = i as f64;
            SimConfig {
                dt: DT,
                pose0: Pose::new(1.01 + 0.01 * f, -0.01 * f, 1.5 + 0.05 * (f - 1.5)),
                d1: Disturbance::sinusoid(0.5 - 0.1 * f, 3.0, 0.0, 0.3),
                d2: Disturbance::sinusoid(0.2 + 0.1 * f, 1.0, core::f64::consts::FRAC_PI_2, 0.3),
                saturation: None,
                noise: None,
                robot: None,
            }
        })
        .collect()
}

fn dnn(p: f64, opts: DnnIsmOptions, weights: WeightMode, rho: f64) -> DnnIsm {
    let id = DnnParams {
        p: Matrix3::identity() * p,
        weights,
        ..DnnParams::paper()
    };
    let w1 = Matrix3::new(0.12, 0.85, 0.43, 0.67, 0.05, 0.91, 0.38, 0.59, 0.24);
    let w2 = Matrix2::new(0.77, 0.31, 0.46, 0.92);
    DnnIsm::builder(id, rho)
        .options(opts)
        .initial_weights(w1, w2)
        .build()
}

fn constant_lin(kx: f64) -> ApproxLin {
    ApproxLin {
        gains: ApproxLinGains::Constant {
            kx,
            ky: 9.0,
            ktheta: 4.5,
        },
    }
}

fn bl() -> DnnIsmOptions {
    DnnIsmOptions {
        switch: SwitchLaw::BoundaryLayer { eps: 0.05 },
        ..Reading::Working.options()
    }
}

/// One `f64` lane is the scalar run, bit for bit: metrics, stop reason, stop time.
fn assert_one_lane_is_scalar<C: Controller + LaneControl + Clone>(
    cfg: SimConfig,
    ctl: C,
    n: u64,
    bbox: f64,
) -> LaneOutcome {
    let want = scalar_run(cfg, ctl.clone(), n, bbox);
    let got = lane_run::<f64, C>(&[cfg], &[ctl], n, bbox);
    assert_same(&got[0], &want, "one f64 lane");
    want
}

/// Bit for bit (NaN, "not available", equals NaN).
fn assert_same(got: &LaneOutcome, want: &LaneOutcome, what: &str) {
    let bits = |o: &LaneOutcome| o.metrics.available().map(|(_, v)| v.map(f64::to_bits));
    assert_eq!(
        bits(got),
        bits(want),
        "{what}: metrics against the scalar run"
    );
    assert_eq!(got.fault, want.fault, "{what}: stop");
    // The margins through their `Debug` text, which tells NaN and the sign of zero apart.
    assert_eq!(
        format!("{:?}", got.requirements),
        format!("{:?}", want.requirements),
        "{what}: requirements' margins against the scalar run"
    );
    assert!(
        got.requirements.iter().count() >= 5,
        "{what}: every requirement but the barrier applies"
    );
    assert_eq!(
        got.simulated_s.to_bits(),
        want.simulated_s.to_bits(),
        "{what}"
    );
}

#[test]
fn one_f64_lane_is_the_scalar_run_bit_for_bit() {
    let n = 3000;
    let bbox = 2.8;
    for cfg in configs() {
        assert_one_lane_is_scalar(cfg, Maghenem::paper(), n, bbox);
        let printed = Maghenem {
            as_printed: true,
            ..Maghenem::paper()
        };
        assert_one_lane_is_scalar(cfg, printed, n, bbox);
        // Gains that are not powers of two: a reassociated product changes the last bit.
        let odd = Maghenem {
            kx: 3.7,
            ky: 2.3,
            ktheta: 4.1,
            as_printed: false,
        };
        assert_one_lane_is_scalar(cfg, odd, n, bbox);
        assert_one_lane_is_scalar(cfg, Kanayama::default(), n, bbox);
        assert_one_lane_is_scalar(cfg, SuperTwisting::default(), n, bbox);
        assert_one_lane_is_scalar(cfg, Fosm::default(), n, bbox);
        assert_one_lane_is_scalar(cfg, ApproxLin::default(), n, bbox);
        assert_one_lane_is_scalar(cfg, constant_lin(3.0), n, bbox);
        let working = Reading::Working.options();
        for ctl in [
            dnn(280.0, working, WeightMode::Adaptive, 2.245),
            dnn(280.0, bl(), WeightMode::Adaptive, 2.245),
            dnn(280.0, working, WeightMode::Off, 2.245),
            dnn(280.0, working, WeightMode::Frozen, 2.245),
            dnn(
                280.0,
                Reading::AsPrinted.options(),
                WeightMode::Adaptive,
                2.245,
            ),
        ] {
            assert_one_lane_is_scalar(cfg, ctl, n, bbox);
        }
    }
}

#[test]
fn one_f64_lane_stops_as_the_scalar_run() {
    let cfg = configs()[1];
    // The printed reading crosses the barrier; the paper's P = 2800 I with the initial pose
    // far off crosses it at t = 0; a tiny bounding box trips the divergence rule.
    let printed = assert_one_lane_is_scalar(
        cfg,
        dnn(
            2800.0,
            Reading::AsPrinted.options(),
            WeightMode::Adaptive,
            2.245,
        ),
        5000,
        2.8,
    );
    assert!(printed.fault.is_some());
    let far = SimConfig {
        pose0: Pose::new(1.5, 0.3, 1.5),
        ..cfg
    };
    let at_zero = assert_one_lane_is_scalar(
        far,
        dnn(
            2800.0,
            Reading::Working.options(),
            WeightMode::Adaptive,
            2.245,
        ),
        100,
        2.8,
    );
    assert_eq!(at_zero.simulated_s, 0.0);
    assert!(at_zero.fault.is_some());
    // |e(0)| = 0.147 here: a negative "diagonal" puts the bound below it.
    let bound = assert_one_lane_is_scalar(cfg, Kanayama::default(), 3000, -0.12);
    assert!(matches!(
        bound.fault.map(|f| f.reason),
        Some(neurotrack_core::StopReason::ErrorBound { .. })
    ));
    // Noise and saturation.
    let noisy = SimConfig {
        noise: Some(MeasurementNoise {
            std: nalgebra::Vector3::new(1e-3, 1e-3, 2e-3),
            seed: 9,
        }),
        saturation: Some((1.2, 2.5)),
        ..cfg
    };
    assert_one_lane_is_scalar(noisy, Maghenem::paper(), 3000, 2.8);
    assert_one_lane_is_scalar(
        noisy,
        dnn(280.0, bl(), WeightMode::Adaptive, 2.245),
        3000,
        2.8,
    );
}

/// Four runs in lanes of widths 2, 4 and 8 (the runs repeated to fill the lanes) against the
/// four scalar runs, bit for bit.
fn assert_four_lanes_are_scalar<C: Controller + LaneControl + Clone>(
    cfgs: &[SimConfig],
    ctls: [C; 4],
    n: u64,
) -> Vec<LaneOutcome> {
    let want: Vec<LaneOutcome> = cfgs
        .iter()
        .zip(ctls.clone())
        .map(|(cfg, ctl)| scalar_run(*cfg, ctl, n, 2.8))
        .collect();
    let check = |got: &[LaneOutcome], first: usize| {
        for (i, g) in got.iter().enumerate() {
            let width = got.len();
            assert_same(g, &want[(first + i) % 4], &format!("lane {i} of {width}"));
        }
    };
    let (c8, k8): (Vec<SimConfig>, Vec<C>) =
        (0..8).map(|i| (cfgs[i % 4], ctls[i % 4].clone())).unzip();
    check(&lane_run::<F64x<2>, C>(&cfgs[..2], &ctls[..2], n, 2.8), 0);
    check(&lane_run::<F64x<2>, C>(&cfgs[2..], &ctls[2..], n, 2.8), 2);
    check(&lane_run::<F64x<8>, C>(&c8, &k8, n, 2.8), 0);
    let got = lane_run::<F64x<4>, C>(cfgs, &ctls, n, 2.8);
    check(&got, 0);
    got.to_vec()
}

#[test]
fn lanes_of_every_width_are_the_scalar_runs_bit_for_bit() {
    let n = 5000;
    let cfgs = configs();
    let gains = |k: f64| Maghenem {
        kx: k,
        ky: 0.7 * k,
        ktheta: 1.3 * k,
        as_printed: false,
    };
    assert_four_lanes_are_scalar(&cfgs, [gains(4.0), gains(3.1), gains(5.3), gains(4.7)], n);
    let kan = |kx: f64| Kanayama {
        kx,
        ..Kanayama::default()
    };
    assert_four_lanes_are_scalar(&cfgs, [kan(4.0), kan(3.3), kan(2.1), kan(5.0)], n);
    let st = |k2: f64| SuperTwisting {
        k2,
        ..SuperTwisting::default()
    };
    assert_four_lanes_are_scalar(&cfgs, [st(2.2), st(1.7), st(3.1), st(2.9)], n);
    // FOSM (its arcsine lane by lane) and approximate linearisation, scheduled and constant.
    let fosm = |k1: f64, eps: f64| Fosm {
        k1,
        eps,
        ..Fosm::default()
    };
    assert_four_lanes_are_scalar(
        &cfgs,
        [
            fosm(50.0, 0.55),
            fosm(40.0, 0.7),
            fosm(60.0, 0.3),
            fosm(45.0, 0.9),
        ],
        n,
    );
    let sched = |zeta: f64, a: f64| ApproxLin {
        gains: ApproxLinGains::Scheduled { zeta, a },
    };
    assert_four_lanes_are_scalar(
        &cfgs,
        [
            sched(0.7, 4.0),
            sched(0.5, 3.1),
            sched(0.9, 5.3),
            sched(0.3, 2.0),
        ],
        n,
    );
    assert_four_lanes_are_scalar(
        &cfgs,
        [
            constant_lin(3.0),
            constant_lin(1.5),
            constant_lin(4.2),
            constant_lin(2.7),
        ],
        n,
    );
    // The switching dnn-ism (chattering amplifies any last-bit difference), its variants, and
    // a batch in which lanes stop at different times (the printed reading crosses its barrier).
    let working = Reading::Working.options();
    let w = |p: f64, rho: f64| dnn(p, working, WeightMode::Adaptive, rho);
    assert_four_lanes_are_scalar(
        &cfgs,
        [w(280.0, 2.245), w(300.0, 2.0), w(250.0, 2.5), w(280.0, 1.9)],
        n,
    );
    let b = dnn(280.0, bl(), WeightMode::Adaptive, 2.245);
    assert_four_lanes_are_scalar(&cfgs, [b; 4], n);
    let off = dnn(280.0, working, WeightMode::Off, 2.245);
    assert_four_lanes_are_scalar(&cfgs, [off; 4], n);
    let printed = |p: f64| dnn(p, Reading::AsPrinted.options(), WeightMode::Adaptive, 2.245);
    let got = assert_four_lanes_are_scalar(
        &cfgs,
        [
            printed(2800.0),
            printed(280.0),
            printed(1500.0),
            printed(600.0),
        ],
        n,
    );
    let ends: Vec<f64> = got.iter().map(|o| o.simulated_s).collect();
    assert!(
        got[0].fault.is_some() && ends.iter().any(|t| *t != ends[0]),
        "{ends:?}"
    );
    // Noise and saturation in every lane.
    let noisy: Vec<SimConfig> = cfgs
        .iter()
        .enumerate()
        .map(|(i, c)| SimConfig {
            noise: Some(MeasurementNoise {
                std: nalgebra::Vector3::new(1e-3, 1e-3, 2e-3),
                seed: 9 + i as u64,
            }),
            saturation: Some((1.2 + 0.1 * i as f64, 2.5)),
            ..*c
        })
        .collect();
    assert_four_lanes_are_scalar(&noisy, [b; 4], n);
    assert_four_lanes_are_scalar(&noisy, [gains(4.0); 4], n);
}

#[test]
fn gather_takes_exactly_one_item_per_lane() {
    let cfgs = configs();
    assert!(LaneConfig::<F64x<4>>::gather(&[]).is_none());
    assert!(LaneConfig::<F64x<4>>::gather(&cfgs[..3]).is_none());
    assert!(LaneConfig::<F64x<4>>::gather(&cfgs).is_some());
    let ctls = [Maghenem::paper(); 5];
    assert!(Maghenem::gather::<F64x<4>>(&ctls[..3]).is_none());
    assert!(Maghenem::gather::<F64x<4>>(&ctls).is_none());
    assert!(Maghenem::gather::<F64x<4>>(&ctls[..4]).is_some());
    assert!(Kanayama::gather::<F64x<4>>(&[]).is_none());
    assert!(SuperTwisting::gather::<f64>(&[SuperTwisting::default(); 2]).is_none());
    let d = dnn(280.0, bl(), WeightMode::Adaptive, 2.245);
    assert!(DnnIsm::gather::<F64x<4>>(&[d; 3]).is_none());
    assert!(DnnIsm::gather::<F64x<4>>(&[]).is_none());
    assert!(Fosm::gather::<F64x<2>>(&[Fosm::default(); 2]).is_some());
    // Scheduled and constant gains do not share a batch.
    let mixed = [ApproxLin::default(), constant_lin(3.0)];
    assert!(ApproxLin::gather::<F64x<2>>(&mixed).is_none());
    assert!(ApproxLin::gather::<F64x<2>>(&[mixed[1]; 2]).is_some());
}

/// `run_batch` on every kernel this CPU has, against the scalar runs: the dispatch to AVX2 and
/// AVX-512 changes no bit.
#[test]
fn every_available_kernel_gives_the_scalar_runs_bit_for_bit() {
    let n = 3000;
    let cfgs = configs();
    let working = Reading::Working.options();
    let ctls = [2.245, 2.0, 2.5, 1.9].map(|rho| dnn(280.0, working, WeightMode::Adaptive, rho));
    let want: Vec<LaneOutcome> = cfgs
        .iter()
        .zip(ctls)
        .map(|(cfg, ctl)| scalar_run(*cfg, ctl, n, 2.8))
        .collect();
    let runner = LaneRunner {
        n_steps: n,
        window_start: 1.0,
        bbox_diagonal: 2.8,
        requirements: REQ,
    };
    for isa in LaneIsa::ALL {
        if !isa.available() {
            println!("kernel {} skipped: this CPU does not have it", isa.name());
            continue;
        }
        let w = isa.lanes();
        let c: Vec<DnnIsm> = (0..w).map(|i| ctls[i % 4]).collect();
        let f: Vec<SimConfig> = (0..w).map(|i| cfgs[i % 4]).collect();
        let path = Lissajous::paper();
        let end = run_batch(isa, BatchControllers::DnnIsm(&c), &f, &path, runner, |_| {
            true
        });
        let BatchEnd::Done(got) = end else {
            panic!("kernel {}: {end:?}", isa.name())
        };
        for (i, g) in got.iter().enumerate().take(w) {
            assert_same(g, &want[i % 4], &format!("kernel {} lane {i}", isa.name()));
        }
        // The wrong number of runs for the kernel is refused, not run.
        let short = run_batch(
            isa,
            BatchControllers::DnnIsm(&c[..w - 1]),
            &f,
            &path,
            runner,
            |_| true,
        );
        assert_eq!(short, BatchEnd::Incompatible, "kernel {}", isa.name());
        // FOSM (with its lane-by-lane arcsine) on the same kernel.
        let fosm: Vec<Fosm> = (0..w).map(|_| Fosm::default()).collect();
        let end = run_batch(
            isa,
            BatchControllers::Fosm(&fosm),
            &f,
            &path,
            runner,
            |_| true,
        );
        let BatchEnd::Done(got) = end else {
            panic!("kernel {}: {end:?}", isa.name())
        };
        for (i, g) in got.iter().enumerate().take(w) {
            let want = scalar_run(cfgs[i % 4], Fosm::default(), n, 2.8);
            assert_same(g, &want, &format!("kernel {} fosm lane {i}", isa.name()));
        }
    }
}
