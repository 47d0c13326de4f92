//! Scalar runs against batched lanes, side by side in one run (see docs/performance.md, "Lanes").
//!
//! - `lane-step/<controller>/{scalar,lanes-4}`: one control step of the paper scenario per
//!   run, `sample` + `advance`; the throughput is in run-steps (a lanes-4 step is four).
//! - `study/{lanes-1,lanes-4}`: the README's Monte-Carlo study cut to 40 samples of 10 s
//!   (5 controllers, 200 runs) through `run_sweep` on one thread.
//!
//! Run: `cargo bench -p neurotrack --bench lanes`.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use neurotrack::sweep::{run_sweep, LaneWidth, SweepOptions, SweepSpec};
use neurotrack::{ControllerKind, Scenario};
use neurotrack_core::controllers::Controller;
use neurotrack_core::lanes::{LaneConfig, LaneControl, LaneSimulator, WideF64x4};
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

fn bench_pair<C: Controller + LaneControl + Clone>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    scn: &Scenario,
    name: &str,
    ctl: C,
) {
    g.bench_function(format!("{name}/scalar"), |b| {
        b.iter_custom(|n| time_scalar(scn, &ctl, n))
    });
    g.bench_function(format!("{name}/lanes-4"), |b| {
        b.iter_custom(|n| time_lanes(scn, &ctl, n))
    });
}

fn lane_step(c: &mut Criterion) {
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let mut g = c.benchmark_group("lane-step");
    g.throughput(Throughput::Elements(1));
    g.measurement_time(Duration::from_secs(4));
    let (dnn, _) = scn.dnn_ism(ControllerKind::DnnIsm, &checked).unwrap();
    bench_pair(&mut g, &scn, "dnn-ism", dnn);
    bench_pair(&mut g, &scn, "c30", scn.controllers.c30);
    bench_pair(&mut g, &scn, "kanayama", scn.controllers.kanayama);
    bench_pair(
        &mut g,
        &scn,
        "super-twisting",
        scn.controllers.super_twisting,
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
    for lanes in [LaneWidth::One, LaneWidth::Four] {
        g.bench_function(format!("lanes-{}", lanes.get()), |b| {
            b.iter(|| {
                let o = run_sweep(
                    &spec,
                    &SweepOptions {
                        jobs: Some(1),
                        lanes,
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
