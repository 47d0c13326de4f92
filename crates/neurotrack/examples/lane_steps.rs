//! Run `N` closed-loop steps of four lanes (`LaneSimulator::sample` + `advance`) of one
//! controller on the paper's scenario (four initial poses 2 mm apart): the lanes' counterpart of
//! the `steps` example, for instruction counting.
//!
//! ```sh
//! cargo build --profile profiling -p neurotrack --example lane_steps
//! valgrind --tool=callgrind target/profiling/examples/lane_steps dnn-ism 15000
//! valgrind --tool=callgrind target/profiling/examples/lane_steps dnn-ism 0   # setup only
//! ```
//! Instructions per run-step = (I(15000) - I(0)) / (4 x 15000) (docs/performance.md, "Lanes").
//!
//! With a third argument, `x86-64`, `x86-64-v3` or `x86-64-v3-vector`, the steps are one batch of
//! the sweep's run loop (`LaneRunner`, metrics included) on that compiled kernel
//! (`neurotrack::sweep::LaneKernel`: the default build's, the AVX2 copy with libm lane by lane,
//! and the AVX2 + FMA copy with vectorised exp/sin/cos of `--lane-math vector`):
//!
//! ```sh
//! valgrind --tool=callgrind target/profiling/examples/lane_steps dnn-ism 15000 x86-64-v3
//! ```

use neurotrack::sweep::LaneKernel;
use neurotrack::{ControllerKind, Scenario};
use neurotrack_core::lanes::kernel::{BatchControllers, BatchEnd, BatchRequest};
use neurotrack_core::lanes::{LaneConfig, LaneControl, LaneRunner, LaneSimulator, WideF64x4};
use neurotrack_core::prelude::*;

/// The paper's configuration with four initial poses 2 mm apart.
fn configs(scn: &Scenario) -> Vec<SimConfig> {
    let c = scn.sim_config().unwrap();
    (0..4)
        .map(|i| SimConfig {
            pose0: Pose::new(c.pose0.x + 0.002 * i as f64, c.pose0.y, c.pose0.theta),
            ..c
        })
        .collect()
}

/// `n` steps of one batch on `kernel`; the number of lanes that ran to the end.
fn run_on(scn: &Scenario, ctls: BatchControllers<'_>, n: u64, kernel: LaneKernel) -> u64 {
    let cfgs = configs(scn);
    let path = scn.path().unwrap();
    let runner = LaneRunner {
        n_steps: n,
        window_start: 0.0,
        bbox_diagonal: f64::NAN,
    };
    let mut poll = |_| true;
    match kernel.run_batch(&BatchRequest::new(ctls, &cfgs, &path, runner, &mut poll)) {
        BatchEnd::Done(o) => o[..4].iter().filter(|o| o.fault.is_none()).count() as u64,
        other => panic!("{other:?}"),
    }
}

fn run<C: LaneControl + Clone>(scn: &Scenario, ctl: C, n: u64) -> u64 {
    let cfgs = configs(scn);
    let lanes = C::gather::<WideF64x4>(&vec![ctl; 4]).unwrap();
    let cfg = LaneConfig::<WideF64x4>::gather(&cfgs).unwrap();
    let mut sim = LaneSimulator::new(scn.path().unwrap(), lanes, cfg);
    for _ in 0..n {
        std::hint::black_box(sim.sample());
        sim.advance();
    }
    sim.live()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let kind: ControllerKind = match args.next() {
        Some(name) => name.parse().unwrap_or_else(|e| panic!("{e}")),
        None => ControllerKind::DnnIsm,
    };
    let n: u64 = args
        .next()
        .map_or(15_000, |s| s.parse().expect("a step count"));
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let c = &scn.controllers;
    if let Some(kernel) = args.next() {
        let kernel = LaneKernel::ALL
            .into_iter()
            .find(|k| k.name() == kernel)
            .unwrap_or_else(|| panic!("kernel {kernel}: x86-64, x86-64-v3 or x86-64-v3-vector"));
        let dnn_family = matches!(
            kind,
            ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism
        );
        let dnn = dnn_family.then(|| [scn.dnn_ism(kind, &checked).unwrap().0; 4]);
        let ctls = match kind {
            ControllerKind::C30 => BatchControllers::C30(&[c.c30; 4]),
            ControllerKind::Kanayama => BatchControllers::Kanayama(&[c.kanayama; 4]),
            ControllerKind::SuperTwisting => {
                BatchControllers::SuperTwisting(&[c.super_twisting; 4])
            }
            _ => match &dnn {
                Some(d) => BatchControllers::DnnIsm(d),
                None => panic!("{kind} has no lane form"),
            },
        };
        let done = run_on(&scn, ctls, n, kernel);
        println!(
            "{kind}: {n} steps of 4 lanes on {}, {done} ran to the end",
            kernel.name()
        );
        return;
    }
    let live = match kind {
        ControllerKind::C30 => run(&scn, c.c30, n),
        ControllerKind::Kanayama => run(&scn, c.kanayama, n),
        ControllerKind::SuperTwisting => run(&scn, c.super_twisting, n),
        ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => {
            run(&scn, scn.dnn_ism(kind, &checked).unwrap().0, n)
        }
        other => panic!("{other} has no lane form"),
    };
    println!("{kind}: {n} steps of 4 lanes, live lanes {live:#06b}");
}
