//! Scalar runs against batched lanes, side by side in one run (see docs/performance.md, "Lanes").
//!
//! - `lane-step/<controller>/{scalar,<kernel>}`: one control step of the paper scenario per
//!   run, scalar (`sample` + `advance`) and as one batch of the sweep's run loop on each kernel
//!   this CPU has; the throughput is in run-steps.
//! - `study/{lanes-1,lanes-<kernel>}`: the README's Monte-Carlo study cut to 40 samples of 10 s
//!   (5 controllers, 200 runs) through `run_sweep` on one thread, one run at a time and in lanes
//!   on each kernel this CPU has.
//!
//! Run: `cargo bench -p neurotrack --bench lanes`.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use neurotrack::sweep::{run_sweep, LaneKernel, LaneWidth, SweepOptions, SweepSpec};
use neurotrack::{ControllerKind, Scenario};
use neurotrack_core::controllers::Controller;
use neurotrack_core::lanes::kernel::{run_batch, BatchControllers, BatchEnd};
use neurotrack_core::lanes::{LaneControl, LaneRunner};
use neurotrack_core::prelude::*;

/// `n` variants of the paper scenario (initial poses differ).
fn configs(scn: &Scenario, n: usize) -> Vec<SimConfig> {
    let c = scn.sim_config().unwrap();
    (0..n)
        .map(|i| SimConfig {
            pose0: Pose::new(c.pose0.x + 0.0005 * i as f64, c.pose0.y, c.pose0.theta),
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
        let mut sim = Simulator::new(scn.path().unwrap(), ctl.clone(), configs(scn, 1)[0]).unwrap();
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

/// `iters` run-steps as batches of the sweep's run loop on `kernel` (`iters / lanes` lane steps).
fn time_kernel(
    scn: &Scenario,
    ctls: BatchControllers<'_>,
    kernel: LaneKernel,
    iters: u64,
) -> Duration {
    let mut total = Duration::ZERO;
    let w = kernel.lanes();
    let mut left = iters.div_ceil(w as u64);
    let (cfgs, path) = (configs(scn, w), scn.path().unwrap());
    while left > 0 {
        let n = left.min(60_000);
        let runner = LaneRunner {
            n_steps: n,
            window_start: 0.0,
            bbox_diagonal: f64::NAN,
            requirements: Default::default(),
        };
        let start = Instant::now();
        let end = black_box(run_batch(kernel.isa(), ctls, &cfgs, &path, runner, |_| {
            true
        }));
        total += start.elapsed();
        assert!(
            matches!(end, BatchEnd::Done(o) if o[..w].iter().all(|o| o.fault.is_none())),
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
    let ctls = vec![ctl; 8];
    for kernel in LaneKernel::ALL.into_iter().filter(|k| k.available()) {
        let w = kernel.lanes();
        g.bench_function(format!("{name}/{}", kernel.name()), |b| {
            b.iter_custom(|n| time_kernel(scn, batch(&ctls[..w]), kernel, n))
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
    let mut variants = vec![("lanes-1".to_string(), LaneWidth::One, None)];
    for k in LaneKernel::ALL.into_iter().filter(|k| k.available()) {
        variants.push((format!("lanes-{}", k.name()), LaneWidth::Four, Some(k)));
    }
    for (name, lanes, kernel) in variants {
        g.bench_function(name, |b| {
            b.iter(|| {
                let o = run_sweep(
                    &spec,
                    &SweepOptions {
                        jobs: Some(1),
                        lanes,
                        kernel,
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
