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

use neurotrack::{ControllerKind, Scenario};
use neurotrack_core::lanes::{LaneConfig, LaneControl, LaneSimulator, WideF64x4};
use neurotrack_core::prelude::*;

fn run<C: LaneControl + Clone>(scn: &Scenario, ctl: C, n: u64) -> u64 {
    let c = scn.sim_config().unwrap();
    let cfgs: Vec<SimConfig> = (0..4)
        .map(|i| SimConfig {
            pose0: Pose::new(c.pose0.x + 0.002 * i as f64, c.pose0.y, c.pose0.theta),
            ..c
        })
        .collect();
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
