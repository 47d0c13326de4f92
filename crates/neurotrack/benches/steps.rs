//! Criterion benchmarks of the closed loop on the paper's scenario (Sec. IV: 60 s at dt = 1 ms).
//!
//! - `step/<controller>`: one control step, `Simulator::sample` + `Simulator::advance` (one RK4
//!   step of plant, `theta_d` and controller states). Throughput is reported in steps/s.
//! - `run/<controller>/{metrics,series}`: one full 60 000-step paper run through
//!   [`neurotrack::run`], without and with the kept time series.
//!
//! Run: `cargo bench -p neurotrack --bench steps` (see docs/performance.md).
//! Sweeps are benchmarked in `benches/sweep.rs`, the lane kernels in `benches/lanes.rs`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use neurotrack::controllers::{build, Reporting, WithController};
use neurotrack::{run, RunOptions};
use neurotrack::{ControllerKind, RunStatus, Scenario};
use neurotrack_core::prelude::*;

/// The controllers benchmarked here.
const CONTROLLERS: [ControllerKind; 6] = [
    ControllerKind::DnnIsm,
    ControllerKind::C30,
    ControllerKind::Kanayama,
    ControllerKind::SuperTwisting,
    ControllerKind::Fosm,
    ControllerKind::ApproxLin,
];

/// Time `iters` steps of one controller on the paper scenario, restarting from `t = 0` every
/// 60 000 steps (the restart is not timed).
fn time_steps<C: Controller>(scn: &Scenario, make: &dyn Fn() -> C, iters: u64) -> Duration {
    let n_run = (scn.duration / scn.dt).round() as u64;
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let n = left.min(n_run);
        let path = scn.path().unwrap();
        let mut sim = Simulator::new(path, make(), scn.sim_config().unwrap()).unwrap();
        let start = Instant::now();
        for _ in 0..n {
            black_box(sim.sample().unwrap());
            sim.advance().unwrap();
        }
        total += start.elapsed();
        black_box(sim.pose());
        left -= n;
    }
    total
}

struct BenchStep<'a, 'g> {
    scn: &'a Scenario,
    g: &'a mut criterion::BenchmarkGroup<'g, criterion::measurement::WallTime>,
}

impl WithController for BenchStep<'_, '_> {
    type Output = ();
    fn with<C: Controller + Reporting + Clone>(self, kind: ControllerKind, ctl: C) {
        let scn = self.scn;
        self.g.bench_function(kind.as_str(), |b| {
            b.iter_custom(|n| time_steps(scn, &|| ctl.clone(), n))
        });
    }
}

fn bench_step(c: &mut Criterion) {
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let mut g = c.benchmark_group("step");
    g.throughput(Throughput::Elements(1));
    g.measurement_time(Duration::from_secs(4));
    for kind in CONTROLLERS {
        let v = BenchStep {
            scn: &scn,
            g: &mut g,
        };
        build(kind, &scn, &checked, v).unwrap();
    }
    g.finish();
}

fn bench_run(c: &mut Criterion) {
    let scn = Scenario::preset("paper").unwrap();
    let n_steps = (scn.duration / scn.dt).round() as u64;
    let mut g = c.benchmark_group("run");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(5));
    g.throughput(Throughput::Elements(n_steps));
    for kind in CONTROLLERS {
        for (label, keep_series) in [("metrics", false), ("series", true)] {
            let opts = RunOptions {
                keep_series,
                ..Default::default()
            };
            g.bench_function(format!("{kind}/{label}"), |b| {
                b.iter(|| {
                    let r = run(black_box(&scn), kind, opts).unwrap();
                    assert_eq!(r.status, RunStatus::Ok);
                    r
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_step, bench_run);
criterion_main!(benches);
