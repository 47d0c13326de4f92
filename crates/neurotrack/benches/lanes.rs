//! Scalar runs against batched lanes, side by side in one run (see docs/performance.md, "Lanes").
//!
//! - `lane-step/<controller>/{scalar,lanes-4}`: one control step of the paper scenario per
//!   run, `sample` + `advance`; the throughput is in run-steps (a lanes-4 step is four).
//! - `lane-step/<controller>/{x86-64,x86-64-v3,x86-64-v3-vector}`: the same steps as one batch of
//!   the sweep's run loop (`LaneRunner`, metrics included) on each compiled lane kernel
//!   (`neurotrack::sweep::LaneKernel`: the default build's, the AVX2 copy with libm lane by lane,
//!   and the AVX2 + FMA copy with vectorised exp/sin/cos of `--lane-math vector`; the last two
//!   skipped where the CPU lacks x86-64-v3).
//! - `study/{lanes-1,lanes-4,lanes-4-vector}`: the README's Monte-Carlo study cut to 40 samples of 10 s
//!   (5 controllers, 200 runs) through `run_sweep` on one thread.
//!
//! Run: `cargo bench -p neurotrack --bench lanes`.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use neurotrack::sweep::{run_sweep, LaneKernel, LaneMath, LaneWidth, SweepOptions, SweepSpec};
use neurotrack::{ControllerKind, Scenario};
use neurotrack_core::controllers::Controller;
use neurotrack_core::lanes::kernel::{BatchControllers, BatchEnd, BatchRequest};
use neurotrack_core::lanes::{LaneConfig, LaneControl, LaneRunner, LaneSimulator, WideF64x4};
use neurotrack_core::prelude::*;

/// Four variants of the paper scenario (initial poses differ).
fn configs(scn: &Scenario) -> Vec<SimConfig> {
    let c = scn.sim_config().unwrap();
    (0..4)
        .map(|i| SimConfig {
            pose0: Pose::new(c.pose0.x + 0.002 * i as f64, c.pose0.y, c.pose0.theta),
            ..c
        })
        .collect()
}

/// `iters` scalar run-steps, restarting every 60 000 steps (the restart is not timed).
fn time_scalar<C: Controller + Clone>(scn: &Scenario, ctl: &C, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let n = left.min(60_000);
        let mut sim = Simulator::new(scn.path().unwrap(), ctl.clone(), configs(scn)[0]).unwrap();
        let start = Instant::now();
        for _ in 0..n {
            black_box(sim.sample().unwrap());
            sim.advance().unwrap();
        }
        total += start.elapsed();
        left -= n;
    }
    total
}

/// `iters` run-steps in batches of four lanes (`iters / 4` lane steps).
fn time_lanes<C: LaneControl + Clone>(scn: &Scenario, ctl: &C, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters.div_ceil(4);
    while left > 0 {
        let n = left.min(60_000);
        let ctls = vec![ctl.clone(); 4];
        let lanes = C::gather::<WideF64x4>(&ctls).unwrap();
        let cfg = LaneConfig::<WideF64x4>::gather(&configs(scn)).unwrap();
        let mut sim = LaneSimulator::new(scn.path().unwrap(), lanes, cfg);
        let start = Instant::now();
        for _ in 0..n {
            black_box(sim.sample());
            sim.advance();
        }
        total += start.elapsed();
        assert_eq!(sim.live(), 0b1111, "every lane runs");
        left -= n;
    }
    total
}

/// `iters` run-steps as batches of the sweep's run loop on `kernel` (`iters / 4` lane steps).
fn time_kernel(
    scn: &Scenario,
    ctls: BatchControllers<'_>,
    kernel: LaneKernel,
    iters: u64,
) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters.div_ceil(4);
    let (cfgs, path) = (configs(scn), scn.path().unwrap());
    while left > 0 {
        let n = left.min(60_000);
        let runner = LaneRunner {
            n_steps: n,
            window_start: 0.0,
            bbox_diagonal: f64::NAN,
        };
        let mut poll = |_| true;
        let req = BatchRequest::new(ctls, &cfgs, &path, runner, &mut poll);
        let start = Instant::now();
        let end = black_box(kernel.run_batch(&req));
        total += start.elapsed();
        assert!(
            matches!(end, BatchEnd::Done(o) if o[..4].iter().all(|o| o.fault.is_none())),
            "every lane runs"
        );
        left -= n;
    }
    total
}

fn bench_pair<C: Controller + LaneControl + Clone>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    scn: &Scenario,
    name: &str,
    ctl: C,
    batch: fn(&[C]) -> BatchControllers<'_>,
) {
    g.bench_function(format!("{name}/scalar"), |b| {
        b.iter_custom(|n| time_scalar(scn, &ctl, n))
    });
    g.bench_function(format!("{name}/lanes-4"), |b| {
        b.iter_custom(|n| time_lanes(scn, &ctl, n))
    });
    let ctls = vec![ctl; 4];
    let mut kernels = vec![LaneKernel::Baseline];
    if LaneKernel::x86_64_v3_available() {
        kernels.extend([LaneKernel::X86_64V3, LaneKernel::X86_64V3Vector]);
    }
    for kernel in kernels {
        g.bench_function(format!("{name}/{}", kernel.name()), |b| {
            b.iter_custom(|n| time_kernel(scn, batch(&ctls), kernel, n))
        });
    }
}

fn lane_step(c: &mut Criterion) {
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let mut g = c.benchmark_group("lane-step");
    g.throughput(Throughput::Elements(1));
    g.measurement_time(Duration::from_secs(4));
    let (dnn, _) = scn.dnn_ism(ControllerKind::DnnIsm, &checked).unwrap();
    bench_pair(&mut g, &scn, "dnn-ism", dnn, |c| {
        BatchControllers::DnnIsm(c)
    });
    bench_pair(&mut g, &scn, "c30", scn.controllers.c30, |c| {
        BatchControllers::C30(c)
    });
    bench_pair(&mut g, &scn, "kanayama", scn.controllers.kanayama, |c| {
        BatchControllers::Kanayama(c)
    });
    bench_pair(
        &mut g,
        &scn,
        "super-twisting",
        scn.controllers.super_twisting,
        |c| BatchControllers::SuperTwisting(c),
    );
    g.finish();
}

fn study(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/paper-mc.toml");
    let mut f = SweepSpec::from_file(&path).unwrap().file;
    f.monte_carlo.as_mut().unwrap().samples = 40;
    f.duration = Some(10.0);
    let spec = SweepSpec::from_sweep_file(f, path.parent().unwrap()).unwrap();
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    g.throughput(Throughput::Elements(200));
    for (name, lanes, lane_math) in [
        ("lanes-1", LaneWidth::One, LaneMath::Exact),
        ("lanes-4", LaneWidth::Four, LaneMath::Exact),
        ("lanes-4-vector", LaneWidth::Four, LaneMath::Vector),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let o = run_sweep(
                    &spec,
                    &SweepOptions {
                        jobs: Some(1),
                        lanes,
                        lane_math,
                        ..Default::default()
                    },
                )
                .unwrap();
                assert_eq!(o.rows.len(), 200);
                o
            })
        });
    }
    g.finish();
}

criterion_group!(benches, lane_step, study);
criterion_main!(benches);
