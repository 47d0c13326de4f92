//! Criterion benchmarks of the closed loop on the paper's scenario (Sec. IV: 60 s at dt = 1 ms).
//!
//! - `step/<controller>`: one control step, `Simulator::sample` + `Simulator::advance` (one RK4
//!   step of plant, `theta_d` and controller states). Throughput is reported in steps/s.
//! - `run/<controller>/{metrics,series}`: one full 60 000-step paper run through
//!   [`neurotrack::runner::run`], without and with the kept time series.
//!
//! Run: `cargo bench -p neurotrack --bench steps` (see docs/performance.md).
//! A 100-run sweep benchmark is to be added here by the lead (not yet written).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use neurotrack::runner::{run, RunOptions};
use neurotrack::Scenario;
use neurotrack_core::prelude::*;

/// Controller names of `neurotrack run` benchmarked here.
const CONTROLLERS: &[&str] = &["dnn-ism", "c30", "kanayama", "super-twisting"];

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

fn bench_step(c: &mut Criterion) {
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let cc = scn.controllers.clone();
    let mut g = c.benchmark_group("step");
    g.throughput(Throughput::Elements(1));
    g.measurement_time(Duration::from_secs(4));
    let (dnn, _) = scn.dnn_ism("dnn-ism", &checked).unwrap();
    g.bench_function("dnn-ism", |b| {
        b.iter_custom(|n| time_steps(&scn, &|| dnn, n))
    });
    let c30 = Maghenem {
        kx: cc.c30.kx,
        ky: cc.c30.ky,
        ktheta: cc.c30.ktheta,
        as_printed: cc.c30.as_printed,
    };
    g.bench_function("c30", |b| b.iter_custom(|n| time_steps(&scn, &|| c30, n)));
    let kan = Kanayama {
        kx: cc.kanayama.kx,
        ky: cc.kanayama.ky,
        ktheta: cc.kanayama.ktheta,
    };
    g.bench_function("kanayama", |b| {
        b.iter_custom(|n| time_steps(&scn, &|| kan, n))
    });
    let st = SuperTwisting {
        k1: cc.super_twisting.k1,
        k2: cc.super_twisting.k2,
        k_lin: cc.super_twisting.k_lin,
        k3: cc.super_twisting.k3,
    };
    g.bench_function("super-twisting", |b| {
        b.iter_custom(|n| time_steps(&scn, &|| st, n))
    });
    g.finish();
}

fn bench_run(c: &mut Criterion) {
    let scn = Scenario::preset("paper").unwrap();
    let n_steps = (scn.duration / scn.dt).round() as u64;
    let mut g = c.benchmark_group("run");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(5));
    g.throughput(Throughput::Elements(n_steps));
    for name in CONTROLLERS {
        for (label, keep_series) in [("metrics", false), ("series", true)] {
            let opts = RunOptions {
                keep_series,
                progress: false,
            };
            g.bench_function(format!("{name}/{label}"), |b| {
                b.iter(|| {
                    let r = run(black_box(&scn), name, opts).unwrap();
                    assert_eq!(r.status, "ok");
                    r
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_step, bench_run);
criterion_main!(benches);
